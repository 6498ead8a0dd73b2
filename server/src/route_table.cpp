#include "route_table.h"

#include <cstddef>

#include "grasp/render/render.h"

namespace grasp::server::detail {
namespace {

std::vector<Route> make_routes() {
  std::vector<Route> r = {
      {RouteId::kRoot, "/", "GET", false, false, "the endpoints"},
      {RouteId::kPlan, "/v1/grasps", "POST", true, false,
       "plan a grasp (application/json REQUEST, or an image)"},
      {RouteId::kEvaluate, "/v1/grasps/evaluate", "POST", true, false,
       "score given poses (application/json EVALUATE)"},
      {RouteId::kQuality, "/v1/quality", "POST", true, false,
       "form closure and epsilon of explicit contacts (application/json)"},
      {RouteId::kResult, "/v1/grasps/{contour_hash}", "GET", true, false,
       "a cached result (canonical frame)"},
  };
  for (const render::ResultPicture& p : render::result_pictures()) {
    r.push_back({RouteId::kRender, "/v1/grasps/{contour_hash}/" + std::string(p.file), "GET", true,
                 false, ""});
  }
  const std::vector<Route> rest = {
      {RouteId::kHand, "/v1/hand", "GET", true, false,
       "the default hand, every constant and limit"},
      {RouteId::kLivez, "/livez", "GET", false, false, "alive"},
      {RouteId::kReadyz, "/readyz", "GET", false, false, "ready for plans (503 with the reason)"},
      {RouteId::kMetrics, "/metrics", "GET", false, false, "Prometheus metrics"},
      {RouteId::kOpenApi, "/openapi.json", "GET", false, false,
       "the OpenAPI 3.1 description of all of this"},
      {RouteId::kDocs, "/docs", "GET", false, true, "the API reference, rendered from it"},
      {RouteId::kDocs, "/docs/{asset}", "GET", false, false, ""},
      {RouteId::kUi, "/ui", "GET", false, true,
       "the web viewer: plan and look at grasps in a browser"},
      {RouteId::kUi, "/ui/{asset}", "GET", false, false, ""},
      {RouteId::kProblems, "/problems", "GET", false, true, "every problem type"},
      {RouteId::kProblems, "/problems/{slug}", "GET", false, false,
       "what an error's \"type\" means and what to do"},
  };
  r.insert(r.end(), rest.begin(), rest.end());
  return r;
}

bool is_parameter(std::string_view segment) {
  return segment.size() > 2 && segment.front() == '{' && segment.back() == '}';
}

/// Whether path fits the template: the same segments, "{name}" standing for any non-empty one.
bool fits(std::string_view path, std::string_view templ) {
  for (;;) {
    if (path.empty() || templ.empty()) return path.empty() && templ.empty();
    if (path.front() != '/' || templ.front() != '/') return false;
    path.remove_prefix(1);
    templ.remove_prefix(1);
    const std::size_t p_end = std::min(path.find('/'), path.size());
    const std::size_t t_end = std::min(templ.find('/'), templ.size());
    const std::string_view p = path.substr(0, p_end), t = templ.substr(0, t_end);
    if (is_parameter(t) ? p.empty() : p != t) return false;
    path.remove_prefix(p_end);
    templ.remove_prefix(t_end);
  }
}

const char* allow_of(const Route& r) {
  return r.method == "POST" ? "POST" : "GET, HEAD";
}

}  // namespace

const std::vector<Route>& routes() {
  static const std::vector<Route> kRoutes = make_routes();
  return kRoutes;
}

RouteInfo match_route(std::string_view path) {
  for (const Route& r : routes()) {
    const bool dir = r.directory && path.size() == r.path.size() + 1 && path.back() == '/' &&
                     path.substr(0, r.path.size()) == r.path;
    if (dir || fits(path, r.path)) return {r.id, r.path.c_str(), allow_of(r), r.v1};
  }
  return {};
}

std::string route_pattern(const Route& route) {
  std::string out;
  std::string_view t = route.path;
  while (!t.empty()) {
    const std::size_t open = t.find('{');
    const std::string_view literal = t.substr(0, open);
    for (const char c : literal) {
      if (c == '.') out += '\\';
      out += c;
    }
    if (open == std::string_view::npos) break;
    out += "([^/]+)";
    t.remove_prefix(std::min(t.find('}', open) + 1, t.size()));
  }
  if (route.directory) out += "/?";
  return out;
}

std::string endpoint_index() {
  std::string out;
  std::string pictures;
  for (const Route& r : routes()) {
    if (r.id == RouteId::kRender) {
      pictures += (pictures.empty() ? r.path : r.path.substr(r.path.rfind('/') + 1)) + "|";
    }
  }
  if (!pictures.empty()) pictures.pop_back();
  for (const Route& r : routes()) {
    const bool first_picture =
        r.id == RouteId::kRender &&
        r.path.ends_with(std::string(render::result_pictures().front().file));
    if (r.summary.empty() && !first_picture) continue;
    const std::string path = first_picture ? pictures : r.path;
    std::string line = "  " + r.method + (r.method.size() < 4 ? "  " : " ") + path;
    line.resize(std::max<std::size_t>(line.size() + 2, 37), ' ');
    out += line + (first_picture ? "its pictures" : r.summary) + "\n";
  }
  return out;
}

}  // namespace grasp::server::detail
