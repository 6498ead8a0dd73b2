#pragma once
// graspd's endpoints: the one table that the httplib registrations (Impl::install), the routing
// of every request (match_route: metrics label, Allow header, the token under /v1) and the text
// of GET / derive from.

#include <string>
#include <string_view>
#include <vector>

namespace grasp::server::detail {

enum class RouteId {
  kRoot,
  kLivez,
  kReadyz,
  kMetrics,
  kOpenApi,
  kDocs,
  kUi,
  kProblems,
  kHand,
  kPlan,
  kEvaluate,
  kQuality,
  kResult,
  kRender,
  kNone
};

/// One endpoint.
struct Route {
  RouteId id = RouteId::kNone;
  /// Path template, "{name}" standing for one non-empty segment: the metrics label too.
  std::string path;
  std::string method;      ///< "GET" (HEAD answers too) or "POST"
  bool v1 = false;         ///< under /v1: the bearer token applies when configured
  bool directory = false;  ///< path + "/" is this endpoint too ("/ui/")
  std::string summary;     ///< its line in GET /; "" for none (listed with another)
};

/// Every endpoint, in the order they are matched (the first that matches wins) and listed.
const std::vector<Route>& routes();

/// What the routing of a request needs of its endpoint.
struct RouteInfo {
  RouteId id = RouteId::kNone;
  const char* name = "unmatched";  ///< route template: the metrics label
  const char* allow = "";          ///< the Allow header for 405
  bool v1 = false;                 ///< under /v1 (bearer token when configured)
};

/// The endpoint of a request path (RouteId::kNone when there is none).
RouteInfo match_route(std::string_view path);

/// The path template as cpp-httplib's pattern (a regular expression of the whole path).
std::string route_pattern(const Route& route);

/// GET /'s list of endpoints, a line each.
std::string endpoint_index();

}  // namespace grasp::server::detail
