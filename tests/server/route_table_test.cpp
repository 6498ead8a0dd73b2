// The route table (server/src/route_table.h): every endpoint of the OpenAPI document graspd
// serves is in it with the same method and nothing else is; a concrete path of each template
// routes back to it; the httplib pattern of each matches that path and no longer one.
#include "route_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

namespace grasp::server::detail {
namespace {

/// A template with each "{name}" replaced by a value.
std::string concrete(const std::string& templ) {
  return std::regex_replace(templ, std::regex(R"(\{[^}]+\})"), "x7");
}

TEST(RouteTable, IsTheOpenApiDocumentsEndpoints) {
  std::ifstream in(GRASP_OPENAPI_PATH);
  ASSERT_TRUE(in) << GRASP_OPENAPI_PATH;
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::set<std::pair<std::string, std::string>> documented, routed;
  for (const auto& [path, item] : doc.at("paths").items()) {
    for (const auto& [method, op] : item.items()) documented.insert({path, method});
  }
  for (const Route& r : routes()) {
    routed.insert({r.path, r.method == "POST" ? "post" : "get"});
  }
  EXPECT_EQ(routed, documented);
}

TEST(RouteTable, EachTemplateRoutesBackToItself) {
  for (const Route& r : routes()) {
    const std::string path = concrete(r.path);
    const RouteInfo info = match_route(path);
    EXPECT_EQ(std::string(info.name), r.path) << path;
    EXPECT_EQ(info.v1, r.path.starts_with("/v1/")) << path;
    EXPECT_EQ(std::string(info.allow), r.method == "POST" ? "POST" : "GET, HEAD") << path;
    const std::regex pattern(route_pattern(r));
    EXPECT_TRUE(std::regex_match(path, pattern)) << route_pattern(r) << " " << path;
    EXPECT_FALSE(std::regex_match(path + "/more", pattern)) << route_pattern(r);
    if (r.directory) {
      EXPECT_EQ(std::string(match_route(r.path + "/").name), r.path);
    }
  }
}

TEST(RouteTable, PathsOfNoEndpointAreUnmatched) {
  for (const char* path : {"", "/nope", "/ui/a/b", "/v1/grasps/", "/v1/grasps/h/other.svg",
                           "/v1/grasps/h/render.svg/x", "/docsx", "/livez/", "//", "/v1"}) {
    EXPECT_EQ(match_route(path).id, RouteId::kNone) << path;
  }
  // The literal segment wins where a template would also fit: evaluate is not a contour hash.
  EXPECT_EQ(match_route("/v1/grasps/evaluate").id, RouteId::kEvaluate);
  EXPECT_EQ(match_route("/v1/grasps/sha256:ab/wrench.svg").id, RouteId::kRender);
}

TEST(RouteTable, TheIndexListsEveryDescribedEndpoint) {
  const std::string index = endpoint_index();
  for (const Route& r : routes()) {
    if (!r.summary.empty()) {
      EXPECT_NE(index.find(" " + r.path + " "), std::string::npos) << r.path;
    }
  }
  EXPECT_NE(index.find("render.svg|render.png|curve.svg|sheet.svg|wrench.svg"), std::string::npos);
}

}  // namespace
}  // namespace grasp::server::detail
