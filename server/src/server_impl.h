#pragma once
// Server internals shared by server.cpp (lifecycle, hardening, errors, logging) and routes.cpp
// (the endpoints).

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "client_watch.h"
#include "connection_watchdog.h"
#include "event_log.h"
#include "exact_bodies.h"
#include "fair_server.h"
#include "grasp/api/plan_input.h"
#include "grasp/api/problem.h"
#include "grasp/api/request.h"
#include "grasp/api/service.h"
#include "grasp/server/metrics.h"
#include "grasp/server/prepared_plans.h"
#include "grasp/server/result_cache.h"
#include "grasp/server/server.h"
#include "grasp/server/worker_pool.h"
#include "memory_return.h"
#include "route_table.h"
#include "waiters.h"

namespace grasp::server {

using Clock = std::chrono::steady_clock;

namespace detail {

/// One request, from its headers to its access-log line. Everything cpp-httplib calls for a
/// request (pre-routing, handler, error handler, logger) runs on one thread, so it lives in a
/// thread_local.
struct RequestContext {
  bool active = false;
  bool expect_seen = false;  ///< began in the Expect: 100-continue handler
  bool answered = false;     ///< the body is ours: the error handler must leave it alone
  Clock::time_point start;
  std::string id;
  RouteInfo route;
  std::string cache;  ///< "hit" / "miss" / "similar" for plan answers, else ""
  bool gzip = false;  ///< the client accepts gzip (its Accept-Encoding, taken off in pre_route)
};

RequestContext& context();

/// The openapi.json text embedded at build time.
extern const char* const kOpenApiJson;

}  // namespace detail

struct Server::Impl {
  Impl(const Config& config, Hooks hooks);

  // ---- wiring (server.cpp)
  using Handler = void (Impl::*)(const httplib::Request&, httplib::Response&);
  /// The endpoint that answers a route of the table (route_table.h).
  static Handler handler_of(detail::RouteId id);
  void install();
  httplib::Server::HandlerResponse pre_route(const httplib::Request& req, httplib::Response& res);
  int expect_continue(const httplib::Request& req, httplib::Response& res);
  void on_error(const httplib::Request& req, httplib::Response& res);
  void on_exception(const httplib::Request& req, httplib::Response& res,
                    const std::exception_ptr& ep);
  void on_logged(const httplib::Request& req, const httplib::Response& res);
  detail::RequestContext& begin(const httplib::Request& req, bool from_expect);
  std::optional<api::Problem> check_auth(const httplib::Request& req) const;
  std::optional<api::Problem> check_body_headers(const httplib::Request& req,
                                                 const detail::RouteInfo& r) const;

  /// Writes p as application/problem+json (500 details replaced by a generic text and logged);
  /// close: end the connection after this answer (its body was not read); extension: members
  /// added to the problem object (RFC 9457 extension members).
  void problem(httplib::Response& res, api::Problem p, bool close = false,
               const nlohmann::json& extension = nullptr) const;
  void json_answer(httplib::Response& res, int status, const nlohmann::json& body) const;
  /// Response::set_content without its copy (cpp-httplib 0.11.4 takes only a const reference):
  /// the body moves in and replaces any Content-Type.
  static void move_content(httplib::Response& res, std::string body, const char* type) {
    res.body = std::move(body);
    res.headers.erase("Content-Type");
    res.set_header("Content-Type", type);
  }
  Gauges gauges() const;
  bool overloaded() const;
  detail::ConnectionWatchdog::Limits watchdog_limits() const;
  void on_cut(const std::string& peer, const char* phase);  ///< the watchdog cut a connection

  // ---- endpoints (routes.cpp)
  void handle_root(const httplib::Request& req, httplib::Response& res);
  void handle_livez(const httplib::Request& req, httplib::Response& res);
  void handle_readyz(const httplib::Request& req, httplib::Response& res);
  void handle_metrics(const httplib::Request& req, httplib::Response& res);
  void handle_openapi(const httplib::Request& req, httplib::Response& res);
  void handle_ui(const httplib::Request& req,
                 httplib::Response& res);  ///< the web viewer (docs/ui.md)
  /// GET /docs: the API reference, Redoc's rendering of openapi.json (docs_assets.h)
  void handle_docs(const httplib::Request& req, httplib::Response& res);
  /// GET /problems, /problems/{slug}: the problem catalogue as HTML (problem_pages.cpp)
  void handle_problem(const httplib::Request& req, httplib::Response& res);
  void handle_hand(const httplib::Request& req, httplib::Response& res);
  void handle_plan(const httplib::Request& req, httplib::Response& res);
  void handle_evaluate(const httplib::Request& req, httplib::Response& res);
  void handle_quality(const httplib::Request& req, httplib::Response& res);
  void handle_result(const httplib::Request& req, httplib::Response& res);
  /// GET /v1/grasps/{contour_hash}/{render.svg, render.png, curve.svg, sheet.svg}
  void handle_render(const httplib::Request& req, httplib::Response& res);
  void warm_up();
  /// Similar outlines tried per plan request, at most, held here and then in the shared index.
  static constexpr std::size_t kSimilarCandidates = 2;
  /// A similar hit (api/similar.h): answers res and returns true when a stored result of the
  /// same part, aligned onto plan's outline and re-verified there, is good enough; false
  /// (counted) when the request must be planned fully.
  bool answer_similar(httplib::Response& res, const api::PreparedPlan& plan,
                      const api::ShapeKey& shape, const api::DecodedImage* image,
                      const std::string& client);

  // ---- POST /v1/grasps in steps (routes.cpp): body -> typed input -> prepared plan -> cached or
  // swept result -> the answer, built once in the caller's (or the image's) frame.
  struct PlanInput {
    api::PlanInput plan;  ///< what to plan: a polygon's or an image's outline, or a scene's parts
    long deadline_ms = 0;
  };
  /// The body of any kind as the api reads it (plan_input.h): JSON text, multipart parts, or a
  /// raw image with its query parameters.
  api::ApiResult<api::PlanBody> read_plan_body(const httplib::Request& req) const;
  /// read_plan_body, the request's deadline, then api::plan_input (the image decoded).
  api::ApiResult<PlanInput> read_plan_input(const httplib::Request& req) const;
  /// A plan ready for the cache: prepared (or found prepared for a byte-identical JSON body).
  struct ReadyPlan {
    PreparedPlans::EntryPtr prepared;
    std::optional<api::DecodedImage> image;  ///< what the image gave; nullopt for a polygon
    std::string body_key;  ///< an image body's exact_bodies key ("" for JSON bodies)
    std::shared_ptr<const nlohmann::json> similar;  ///< the similar answer this body got before
  };
  /// SHA-256 of an image or multipart body with its media type and query (exact_bodies' key).
  static std::string body_key(const httplib::Request& req);
  /// Keeps a similar hit's answer (its JSON text) for the repeat of its exact body.
  void remember_similar(const ReadyPlan& ready, const std::string& answer);
  /// The repeat of a body that got a similar hit: that answer again, an exact hit.
  void answer_exact_similar(httplib::Response& res, const nlohmann::json& stored);
  /// nullopt when res is answered already: a problem, or a scene (handle_scene).
  std::optional<ReadyPlan> ready_plan(const httplib::Request& req, httplib::Response& res);
  /// The cached result of plan, or the one its sweep makes (this request leads or waits).
  ResultCache::Outcome cached_or_swept(const httplib::Request& req, const api::PreparedPlan& plan,
                                       Clock::time_point deadline,
                                       const std::optional<api::ShapeKey>& shape);
  /// 200 with the plan's answer: a polygon's from the stored bytes (gzip: the stored gzip
  /// member), an image's built by api::plan_answer.
  void answer_plan(httplib::Response& res, const ResultCache::Outcome& outcome,
                   const api::PreparedPlan& plan, const api::DecodedImage* image, bool gzip);
  /// A scene (api::plan_scene in the request's order): each part through the results cache, one
  /// part per worker; answers the parts planned before the deadline.
  void handle_scene(const httplib::Request& req, httplib::Response& res, const PlanInput& input);
  api::ApiResult<long> take_deadline(nlohmann::json& request) const;
  /// The request's connection, watched for its client going away (null: not found).
  static std::shared_ptr<const detail::ClientWatch> client_watch();
  /// 503 for an evaluate stopped before every pose was scored.
  api::Problem evaluate_stopped(bool client_gone, std::size_t poses,
                                const std::vector<std::size_t>& not_scored) const;
  /// peer: the leader's connection (null: not found); the sweep stops once it is gone and no
  /// other request waits for the same contour_hash.
  /// The sweep of an admitted plan on exec (the pool's executor, or serial for a scene's part).
  api::ApiResult<nlohmann::json> run_sweep(const api::PreparedPlan& plan,
                                           Clock::time_point deadline,
                                           std::shared_ptr<const detail::ClientWatch> peer,
                                           const Executor& exec);
  api::ApiResult<nlohmann::json> sweep_plan(const api::PreparedPlan& plan,
                                            const std::string& client, Clock::time_point deadline,
                                            std::shared_ptr<const detail::ClientWatch> peer);

  /// A sweep's admission: 503 draining / queue full, 429 past the client's share; nullopt
  /// with the ticket when admitted.
  std::optional<api::Problem> admit(const std::string& client, Admission::Ticket& ticket);
  /// Stops at the deadline, on cancel_all, or (sets *abandoned) when peer is gone and nobody
  /// else waits for key.
  StopPredicate stop_at(Clock::time_point deadline, const std::string& key,
                        std::shared_ptr<const detail::ClientWatch> peer,
                        std::shared_ptr<std::atomic<bool>> abandoned) const;

  Config config;  ///< resolved
  Hooks hooks;    ///< image_decoder never empty (vision::image_decoder when the caller left it so)
  api::RequestLimits limits;
  detail::EventLog log;
  WorkerPool pool;
  Admission admission;
  ResultCache cache;
  PreparedPlans prepared_plans{1024, 4096};  ///< JSON plan bodies of up to 4 KB, prepared
  detail::ExactBodies exact_bodies{256};     ///< image and multipart bodies, decoded and prepared
  Metrics metrics;
  /// malloc_trim after 8 MB of evictions or 64 sweeps (memory_return.h).
  detail::MemoryReturn memory_return{8u << 20, 64};
  detail::Waiters waiters;  ///< requests per contour_hash in get_or_compute (waiters.h)
  int bound_port = -1;
  detail::FairServer http;
  std::atomic<bool> warmed{false};
  std::atomic<bool> draining{false};
  std::atomic<bool> cancel_all{false};
  std::atomic<bool> in_listen{false};       ///< Server::listen() is on its way to / in the loop
  std::atomic<bool> stop_requested{false};  ///< Server::stop() was called
  const Clock::time_point started = Clock::now();
  std::thread warm_up_thread;
};

}  // namespace grasp::server
