#include "grasp/server/server.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <exception>
#include <memory>
#include <utility>

#include "content_type.h"
#include "grasp/api/elapsed.h"
#include "grasp/api/media_type.h"
#include "grasp/vision/image.h"
#include "gzip_splice.h"
#include "redis_cache.h"
#include "request_id.h"
#include "server_impl.h"
#include "task_queue.h"
#include "token_compare.h"

namespace grasp::server {
namespace {

using httplib::Request;
using httplib::Response;
using HandlerResponse = httplib::Server::HandlerResponse;
using nlohmann::json;

constexpr time_t kReadTimeoutSec = 5;
constexpr time_t kWriteTimeoutSec = 5;
constexpr time_t kKeepAliveTimeoutSec = 2;
constexpr std::size_t kKeepAliveMaxCount = 1000;
/// A request's headers must arrive within this (slowloris), its body within kBodyDeadline.
constexpr std::chrono::milliseconds kHeaderDeadline{10000};
constexpr std::chrono::milliseconds kBodyDeadline{60000};
/// Header fields a request may have (cpp-httplib 0.11.4 bounds each line to 8 KiB, not their
/// number; it adds REMOTE_ADDR, REMOTE_PORT, LOCAL_ADDR and LOCAL_PORT of its own).
constexpr std::size_t kMaxHeaderFields = 100;

detail::FairServer::Options http_options(const Config& c) {
  detail::FairServer::Options o;
  o.threads = c.http_threads;
  o.queue_capacity = c.http_queue;
  o.client_connections = c.client_connections;
  o.keep_alive = std::chrono::seconds(kKeepAliveTimeoutSec);
  o.keep_alive_max = kKeepAliveMaxCount;
  o.read_timeout = std::chrono::seconds(kReadTimeoutSec);
  o.write_timeout = std::chrono::seconds(kWriteTimeoutSec);
  return o;
}

bool has_token(std::string_view list, std::string_view method) {
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const auto comma = list.find(',', pos);
    std::string_view item =
        list.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    if (item == method) return true;
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return false;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

/// The body of the request was left unread (rejected from its headers) or will be: ends the
/// connection after the answer, since cpp-httplib 0.11.4 would otherwise read the unread body as
/// the next request. It honours no "Connection: close" set by a handler; a content provider that
/// reports failure after writing everything makes it close the socket.
void set_body_and_close(Response& res, std::string body, const std::string& type) {
  auto text = std::make_shared<std::string>(std::move(body));
  res.set_header("Connection", "close");
  res.set_content_provider(text->size(), type,
                           [text](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             sink.write(text->data() + offset, length);
                             return false;
                           });
}

/// Whether bytes of a body may follow the headers: then a request answered from its headers
/// alone must end its connection. A length-less body of a POST runs until the client closes.
bool body_may_follow(const Request& req) {
  if (req.method == "GET" || req.method == "HEAD") return false;
  return req.has_header("Transfer-Encoding") || req.get_header_value("Content-Length") != "0";
}

}  // namespace

namespace detail {

RequestContext& context() {
  thread_local RequestContext ctx;
  return ctx;
}

}  // namespace detail

// ------------------------------------------------------------------ Impl: set-up

namespace {

/// The hooks a Server runs with: graspd's image decoder unless the caller brings its own.
Hooks with_image_decoder(Hooks hooks, const Config& config) {
  if (!hooks.image_decoder) {
    // A scene's parts are each planned with the others as obstacles: at most max_obstacles + 1.
    hooks.image_decoder =
        vision::image_decoder(config.max_image_pixels, api::RequestLimits{}.max_obstacles + 1);
  }
  return hooks;
}

}  // namespace

Server::Impl::Impl(const Config& c, Hooks h)
    : config(c.resolved()),
      hooks(with_image_decoder(std::move(h), config)),
      limits{config.max_vertices, config.max_poses, 64},
      log(config.log_format, spdlog::default_logger()),
      pool(config.workers),
      admission(config.queue_depth, config.client_sweeps),
      cache(config.cache_entries, config.cache_bytes,
            make_redis_cache(
                config,
                [this](bool up, const std::string& detail) {
                  if (up) return log.info("redis_up", {{"redis", detail}});
                  log.warn("redis_down", {{"detail", detail}, {"action", "serving without Redis"}});
                })),
      http(http_options(config)) {
  install();
}

detail::ConnectionWatchdog::Limits Server::Impl::watchdog_limits() const {
  // A check walks only the connections FairServer serves: once a second cuts within 11 s.
  return {kHeaderDeadline, kBodyDeadline, std::chrono::milliseconds(1000)};
}

void Server::Impl::on_cut(const std::string& peer, const char* phase) {
  metrics.count_connection_cut(phase);
  log.warn("connection_cut", {{"remote", peer}, {"phase", phase}});
}

Server::Impl::Handler Server::Impl::handler_of(detail::RouteId id) {
  using detail::RouteId;
  switch (id) {
    case RouteId::kRoot:
      return &Impl::handle_root;
    case RouteId::kLivez:
      return &Impl::handle_livez;
    case RouteId::kReadyz:
      return &Impl::handle_readyz;
    case RouteId::kMetrics:
      return &Impl::handle_metrics;
    case RouteId::kOpenApi:
      return &Impl::handle_openapi;
    case RouteId::kDocs:
      return &Impl::handle_docs;
    case RouteId::kUi:
      return &Impl::handle_ui;
    case RouteId::kProblems:
      return &Impl::handle_problem;
    case RouteId::kHand:
      return &Impl::handle_hand;
    case RouteId::kPlan:
      return &Impl::handle_plan;
    case RouteId::kEvaluate:
      return &Impl::handle_evaluate;
    case RouteId::kQuality:
      return &Impl::handle_quality;
    case RouteId::kResult:
      return &Impl::handle_result;
    case RouteId::kRender:
      return &Impl::handle_render;
    case RouteId::kNone:
      break;
  }
  return &Impl::handle_root;  // not reached: every route of the table has a handler
}

void Server::Impl::install() {
  // The HTTP threads, keep-alive and the connection limits are the FairServer's (fair_server.h);
  // cpp-httplib's accept loop still sets these timeouts on each accepted socket.
  http.set_read_timeout(kReadTimeoutSec, 0);
  http.set_write_timeout(kWriteTimeoutSec, 0);
  http.set_payload_max_length(config.max_body_bytes);
  http.set_tcp_nodelay(true);  // headers and body go out in two writes
  // SO_REUSEADDR only: cpp-httplib's default adds SO_REUSEPORT, with which a second graspd on the
  // same port would bind too and silently share its connections.
  http.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http.set_pre_routing_handler(
      [this](const Request& req, Response& res) { return pre_route(req, res); });
  http.set_expect_100_continue_handler(
      [this](const Request& req, Response& res) { return expect_continue(req, res); });
  http.set_error_handler([this](const Request& req, Response& res) { on_error(req, res); });
  http.set_exception_handler([this](const Request& req, Response& res,
                                    const std::exception_ptr& ep) { on_exception(req, res, ep); });
  http.set_logger([this](const Request& req, const Response& res) { on_logged(req, res); });

  const auto route = [this](void (Impl::*handler)(const Request&, Response&)) {
    return [this, handler](const Request& req, Response& res) {
      if (detail::ServedConnection* c = detail::this_connection()) http.watchdog().handling(*c);
      (this->*handler)(req, res);
    };
  };
  for (const detail::Route& r : detail::routes()) {
    const std::string pattern = detail::route_pattern(r);
    if (r.method == "POST") {
      http.Post(pattern, route(handler_of(r.id)));
    } else {
      http.Get(pattern, route(handler_of(r.id)));
    }
  }
}

// ------------------------------------------------------------------ Impl: per request

detail::RequestContext& Server::Impl::begin(const Request& req, bool from_expect) {
  detail::RequestContext& ctx = detail::context();
  const bool keep =
      ctx.active && ctx.expect_seen && !from_expect;  // pre-routing after 100-continue
  if (!keep) {
    ctx = {};
    ctx.active = true;
    ctx.start = Clock::now();
    // Only the header the client sent: cpp-httplib adds its own REMOTE_ADDR-style headers, never
    // this one.
    const std::string sent = req.get_header_value("X-Request-Id");
    ctx.id = detail::valid_request_id(sent) ? sent : detail::new_request_id();
    ctx.route = detail::match_route(req.path);
  }
  ctx.expect_seen = from_expect;
  ctx.answered = false;
  return ctx;
}

std::optional<api::Problem> Server::Impl::check_auth(const Request& req) const {
  if (config.api_token.empty()) return std::nullopt;
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kScheme = "Bearer ";
  if (header.size() <= kScheme.size() ||
      !iequals(std::string_view(header).substr(0, kScheme.size()), kScheme)) {
    return api::make_problem(
        401, "unauthorized",
        "this endpoint needs \"Authorization: Bearer <token>\" with the token graspd was "
        "started with (--api-token / GRASPD_API_TOKEN)");
  }
  if (!detail::constant_time_equal(std::string_view(header).substr(kScheme.size()),
                                   config.api_token)) {
    return api::make_problem(
        401, "unauthorized",
        "the bearer token is not the one graspd was started with (--api-token / "
        "GRASPD_API_TOKEN): send that one");
  }
  return std::nullopt;
}

std::optional<api::Problem> Server::Impl::check_body_headers(const Request& req,
                                                             const detail::RouteInfo& r) const {
  if (req.has_header("Transfer-Encoding")) {
    return api::make_problem(
        411, "length-required",
        "graspd does not accept Transfer-Encoding (chunked) request bodies: send the body "
        "with a Content-Length header");
  }
  if (!req.has_header("Content-Length")) {
    return api::make_problem(
        411, "length-required",
        "a POST needs a Content-Length header giving the body's size in bytes");
  }
  if (req.get_header_value_count("Content-Length") != 1) {
    return api::make_problem(400, "bad-request", "send exactly one Content-Length header");
  }
  const std::string cl = req.get_header_value("Content-Length");
  unsigned long long length = 0;
  const auto parsed = std::from_chars(cl.data(), cl.data() + cl.size(), length);
  if (cl.empty() || parsed.ec != std::errc() || parsed.ptr != cl.data() + cl.size()) {
    if (parsed.ec == std::errc::result_out_of_range) {
      return api::make_problem(413, "payload-too-large",
                               "the body may be at most " + std::to_string(config.max_body_bytes) +
                                   " bytes (--max-body-bytes); Content-Length says " + cl);
    }
    return api::make_problem(400, "bad-request",
                             "Content-Length must be a whole number of bytes, got \"" + cl + "\"");
  }
  if (length > config.max_body_bytes) {
    return api::make_problem(413, "payload-too-large",
                             "the body may be at most " + std::to_string(config.max_body_bytes) +
                                 " bytes (--max-body-bytes); Content-Length says " + cl +
                                 ": send a smaller image or polygon");
  }
  if (req.has_header("Content-Encoding")) {
    return api::make_problem(415, "unsupported-media-type",
                             "graspd does not decode request bodies with a Content-Encoding (\"" +
                                 req.get_header_value("Content-Encoding") +
                                 "\"): send the body uncompressed");
  }
  const std::string media = detail::media_type(req.get_header_value("Content-Type"));
  const bool json = media == "application/json";
  if (r.id == detail::RouteId::kEvaluate && !json) {
    return api::make_problem(
        415, "unsupported-media-type",
        "POST /v1/grasps/evaluate takes Content-Type: application/json, got \"" +
            req.get_header_value("Content-Type") + "\"");
  }
  if (r.id == detail::RouteId::kQuality && !json) {
    return api::make_problem(415, "unsupported-media-type",
                             "POST /v1/quality takes Content-Type: application/json, got \"" +
                                 req.get_header_value("Content-Type") + "\"");
  }
  if (r.id == detail::RouteId::kPlan) {
    // An image type or application/octet-stream: the header reader checks the bytes against it.
    const bool image = api::is_image_body_type(media) && !media.empty();
    if (!json && !image && media != "multipart/form-data") {
      return api::make_problem(
          415, "unsupported-media-type",
          "POST /v1/grasps takes Content-Type application/json, multipart/form-data (an \"image\" "
          "part) or a raw image (" +
              api::supported_image_types() + ", or application/octet-stream), got \"" +
              req.get_header_value("Content-Type") + "\"");
    }
  }
  return std::nullopt;
}

HandlerResponse Server::Impl::pre_route(const Request& req, Response& res) {
  detail::RequestContext& ctx = begin(req, false);
  res.set_header("X-Request-Id", ctx.id);
  const detail::RouteInfo& r = ctx.route;
  const bool close = body_may_follow(req);
  if (const detail::ServedConnection* c = detail::this_connection(); c && c->over_limit) {
    api::Problem p = api::make_problem(
        429, "too-many-connections",
        "this client (" + req.remote_addr + ") already has " +
            std::to_string(config.client_connections) +
            " connections open to graspd, the most one address may (--client-connections): "
            "reuse them (keep-alive) instead of opening more");
    problem(res, std::move(p), true);
    return HandlerResponse::Handled;
  }
  if (req.headers.size() > kMaxHeaderFields + 4) {
    problem(
        res,
        api::make_problem(400, "bad-request",
                          "the request has " + std::to_string(req.headers.size() - 4) +
                              " header fields; send at most " + std::to_string(kMaxHeaderFields)),
        true);
    return HandlerResponse::Handled;
  }
  // cpp-httplib compresses every text or JSON answer itself, per response, whenever the client
  // accepts br or gzip, and brotli costs about 80 ms of CPU for one 47 KB plan answer
  // (docs/operations.md, "Compression"). graspd takes the header off (httplib's own Request object
  // is not const; handlers get it by const reference) and gzips plan answers itself, once per
  // cached result (gzip_splice.h); everything else goes out uncompressed.
  if (req.has_header("Accept-Encoding")) {
    const std::size_t n = req.get_header_value_count("Accept-Encoding");
    for (std::size_t k = 0; k < n; ++k) {
      ctx.gzip = ctx.gzip || detail::accepts_gzip(req.get_header_value("Accept-Encoding", k));
    }
    const_cast<Request&>(req).headers.erase("Accept-Encoding");
  }
  if (r.id == detail::RouteId::kNone) {
    problem(res,
            api::make_problem(404, "not-found",
                              "no endpoint at " + req.path + "; GET / lists the endpoints"),
            close);
    return HandlerResponse::Handled;
  }
  const std::string method = req.method;
  if (!has_token(r.allow, method)) {
    res.set_header("Allow", r.allow);
    problem(res,
            api::make_problem(405, "method-not-allowed",
                              method + " is not allowed on " + r.name + ": use " + r.allow),
            close);
    return HandlerResponse::Handled;
  }
  if (r.v1) {
    if (auto p = check_auth(req)) {
      res.set_header("WWW-Authenticate", "Bearer realm=\"graspd\"");
      problem(res, *p, close);
      return HandlerResponse::Handled;
    }
  }
  if (method == "POST") {
    if (auto p = check_body_headers(req, r)) {
      problem(res, *p, close);
      return HandlerResponse::Handled;
    }
  }
  if (detail::ServedConnection* c = detail::this_connection()) http.watchdog().body_phase(*c);
  return HandlerResponse::Unhandled;
}

int Server::Impl::expect_continue(const Request& req, Response& res) {
  // The same header checks as pre-routing, before the client sends its body.
  begin(req, true);
  if (pre_route(req, res) == HandlerResponse::Handled) return res.status;
  detail::context().expect_seen = true;
  res.headers.erase("X-Request-Id");  // set again by pre-routing
  return 100;
}

void Server::Impl::problem(Response& res, api::Problem p, bool close, const json& extension) const {
  detail::RequestContext& ctx = detail::context();
  if (p.status >= 500 && api::problem_slug(p) == "internal-error") {
    log.error("internal_error",
              {{"request_id", ctx.id}, {"route", ctx.route.name}, {"detail", p.detail}});
    p.detail = "graspd could not answer because of an internal error, logged under request id " +
               ctx.id + "; retry, and report the id if it persists";
    p.pointer.clear();
    p.errors.clear();
  }
  json body = api::to_json(p);
  if (extension.is_object()) body.update(extension);
  body["request_id"] = ctx.id;
  res.status = p.status;
  if (p.status == 503 || p.status == 429) res.set_header("Retry-After", "1");
  res.set_header("Cache-Control", "no-store");
  ctx.answered = true;
  std::string text = body.dump(-1, ' ', false, json::error_handler_t::replace);
  if (close) {
    set_body_and_close(res, std::move(text), "application/problem+json");
  } else {
    move_content(res, std::move(text), "application/problem+json");
  }
}

void Server::Impl::json_answer(Response& res, int status, const json& body) const {
  res.status = status;
  detail::context().answered = true;
  move_content(res, body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void Server::Impl::on_error(const Request& req, Response& res) {
  detail::RequestContext& ctx = detail::context();
  if (ctx.active && ctx.answered) return;  // a body of ours
  if (!ctx.active) {
    begin(req, false);
    res.set_header("X-Request-Id", ctx.id);
  }
  // cpp-httplib's own answers: a request line or header it could not parse (400), a URI over
  // its limit (414), a bad Range (416), a body over --max-body-bytes found while reading (413).
  const int status = res.status;
  std::string slug = "bad-request", detail;
  switch (status) {
    case 413:
      slug = "payload-too-large";
      detail = "the body may be at most " + std::to_string(config.max_body_bytes) +
               " bytes (--max-body-bytes)";
      break;
    case 414:
      detail = "the request target is too long: send large inputs in the body";
      break;
    case 416:
      detail = "graspd ignores Range requests: drop the Range header";
      break;
    case 404:
      slug = "not-found";
      detail = "no endpoint at " + req.path + "; GET / lists the endpoints";
      break;
    default:
      if (status >= 500) {
        slug = "internal-error";
        detail = "HTTP layer error " + std::to_string(status);
      } else {
        detail =
            "the request could not be read as HTTP/1.1 (request line, headers or multipart body): "
            "fix its "
            "framing";
      }
  }
  res.headers.erase("Content-Type");
  const bool close = status == 400 || status == 413;
  problem(res, api::make_problem(status, slug, detail), close);
}

void Server::Impl::on_exception(const Request& req, Response& res, const std::exception_ptr& ep) {
  std::string what = "unknown exception";
  try {
    if (ep) std::rethrow_exception(ep);
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
  }
  detail::RequestContext& ctx = detail::context();
  if (!ctx.active) begin(req, false);
  // Start the answer afresh: nothing a failed handler set may leak.
  res.headers.clear();
  res.body.clear();
  res.content_provider_ = nullptr;
  res.content_length_ = 0;
  res.set_header("X-Request-Id", ctx.id);
  problem(res, api::make_problem(500, "internal-error", "exception: " + what));
}

void Server::Impl::on_logged(const Request& req, const Response& res) {
  detail::RequestContext& ctx = detail::context();
  if (!ctx.active) begin(req, false);
  const double seconds = api::seconds_since(ctx.start);
  metrics.observe_request(ctx.route.name, req.method, res.status, seconds);
  const std::size_t bytes = res.body.empty() ? res.content_length_ : res.body.size();
  log.info_flat("access", {{"request_id", ctx.id},
                           {"method", req.method},
                           {"route", ctx.route.name},
                           {"path", req.path},
                           {"status", static_cast<long long>(res.status)},
                           {"bytes", static_cast<long long>(bytes)},
                           {"ms", std::round(seconds * 1e5) / 100},
                           {"cache", ctx.cache.empty() ? std::string_view("-") : ctx.cache},
                           {"remote", req.remote_addr}});
  if (detail::ServedConnection* c = detail::this_connection()) http.watchdog().answered(*c);
  ctx = {};
}

Gauges Server::Impl::gauges() const {
  Gauges g;
  g.cache = cache.stats();
  g.cache_max_entries = config.cache_entries;
  g.cache_max_bytes = config.cache_bytes;
  const std::size_t admitted = admission.admitted();
  g.sweeps_in_flight = std::min(admitted, pool.running_batches());
  g.sweeps_queued = admitted - g.sweeps_in_flight;
  g.queue_capacity = admission.capacity();
  g.workers = pool.threads();
  g.http_threads = config.http_threads;
  const detail::FairServer::Stats http_stats = http.stats();
  g.http_connections_queued = http_stats.queued;
  g.http_connections_open = http_stats.open;
  g.http_connections_idle = http_stats.idle;
  g.http_threads_busy = http_stats.busy;
  g.http_threads_returned = http_stats.parked_total;
  g.http_connections_over_client_limit = http_stats.client_limit_total;
  g.memory_trims = memory_return.trims();
  g.memory_trim_seconds = static_cast<double>(memory_return.trim_micros()) / 1e6;
  g.ready = warmed.load() && !draining.load() && !overloaded();
  g.uptime_seconds = api::seconds_since(started);
  return g;
}

bool Server::Impl::overloaded() const {
  return admission.admitted() >= admission.capacity() || http.queued() >= config.http_queue;
}

// ------------------------------------------------------------------ Server

Server::Server(const Config& config, Hooks hooks)
    : impl_(std::make_unique<Impl>(config, std::move(hooks))) {}

Server::~Server() {
  if (impl_->warm_up_thread.joinable()) impl_->warm_up_thread.join();
}

int Server::bind() {
  const Config& c = impl_->config;
  impl_->bound_port = c.port == 0 ? impl_->http.bind_to_any_port(c.host)
                                  : (impl_->http.bind_to_port(c.host, c.port) ? c.port : -1);
  return impl_->bound_port;
}

bool Server::listen() {
  impl_->warm_up_thread = std::thread([this] { impl_->warm_up(); });
  impl_->http.watchdog().start(
      impl_->watchdog_limits(),
      [this](const std::string& peer, const char* phase) { impl_->on_cut(peer, phase); });
  impl_->in_listen.store(true);
  // A stop() that came before (a signal right after start) must not be lost.
  const bool ok = impl_->stop_requested.load() || impl_->http.serve();
  impl_->in_listen.store(false);
  impl_->http.watchdog().stop();
  impl_->warm_up_thread.join();
  return ok;
}

void Server::begin_drain() {
  impl_->draining.store(true);
}

bool Server::wait_sweeps_idle(std::chrono::milliseconds timeout) {
  return impl_->admission.wait_idle(timeout);
}

void Server::cancel_sweeps() {
  impl_->cancel_all.store(true);
}

void Server::stop() {
  impl_->stop_requested.store(true);
  // cpp-httplib's stop() does nothing before its accept loop runs: while listen() is on its way
  // there, wait for it (a SIGTERM in the first milliseconds would otherwise never stop graspd).
  while (impl_->in_listen.load() && !impl_->http.is_running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->http.stop_idle();  // parked keep-alive connections close; in-flight requests go on
  impl_->http.stop();
}

bool Server::ready() const {
  return impl_->warmed.load() && !impl_->draining.load();
}

const Config& Server::config() const {
  return impl_->config;
}

}  // namespace grasp::server
