// The endpoints of graspd (docs/api.md, server/openapi.json).

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "content_type.h"
#include "embedded_assets.h"
#include "entity_tag.h"
#include "grasp/api/elapsed.h"
#include "grasp/api/response.h"
#include "grasp/api/scene.h"
#include "grasp/api/service.h"
#include "grasp/api/sha256.h"
#include "grasp/api/similar.h"
#include "grasp/core/shape_match.h"
#include "grasp/render/render.h"
#include "grasp/vision/image.h"
#include "server_impl.h"

namespace grasp::server {
namespace {

using httplib::Request;
using httplib::Response;
using nlohmann::json;

using api::ms_since;
using api::seconds_since;

const char* outcome_label(const api::ApiResult<json>& r) {
  if (r.ok()) return "ok";
  if (r.error().status == 503) return "cancelled";
  return r.error().status >= 500 ? "error" : "invalid";
}

/// An If-None-Match that matches: 304 with the tag, no body.
bool not_modified(const Request& req, Response& res, const std::string& etag) {
  if (!req.has_header("If-None-Match") ||
      !detail::if_none_match(req.get_header_value("If-None-Match"), etag)) {
    return false;
  }
  res.set_header("ETag", etag);
  res.status = 304;
  detail::context().answered = true;
  return true;
}

}  // namespace

// ------------------------------------------------------------------ inputs

api::ApiResult<long> Server::Impl::take_deadline(json& request) const {
  long deadline = config.deadline_ms;
  if (!request.is_object()) return deadline;
  const auto it = request.find("deadline_ms");
  if (it == request.end()) return deadline;
  const bool whole =
      it->is_number_integer() ||
      (it->is_number_float() && std::isfinite(it->get<double>()) &&
       std::floor(it->get<double>()) == it->get<double>() && std::abs(it->get<double>()) < 1e12);
  if (!whole) {
    return api::make_problem(400, "invalid-request",
                             "deadline_ms must be a whole number of milliseconds", "/deadline_ms");
  }
  const double v = it->get<double>();
  if (v < 1 || v > static_cast<double>(config.max_deadline_ms)) {
    return api::make_problem(422, "invalid-argument",
                             "deadline_ms must be in [1, " +
                                 std::to_string(config.max_deadline_ms) +
                                 "] ms (the most this graspd allows, --max-deadline-ms)",
                             "/deadline_ms");
  }
  deadline = static_cast<long>(v);
  request.erase(it);
  return deadline;
}

api::ApiResult<api::PlanBody> Server::Impl::read_plan_body(const Request& req) const {
  const std::string media = detail::media_type(req.get_header_value("Content-Type"));
  if (media == "application/json") return api::read_json_body(req.body, limits);
  // Multipart or a raw image (pre-routing admits no other type).
  if (media == "multipart/form-data") {
    std::vector<std::string> types;  // the parts' media types, alive while the views are
    for (const auto& file : req.files)
      types.push_back(detail::media_type(file.second.content_type));
    std::vector<api::FormPart> parts;
    std::size_t k = 0;
    for (const auto& [name, part] : req.files) parts.push_back({name, types[k++], part.content});
    return api::read_multipart_body(parts, limits);
  }
  const std::vector<std::pair<std::string, std::string>> query(req.params.begin(),
                                                               req.params.end());
  return api::read_raw_image_body(req.body, media, query);
}

api::ApiResult<Server::Impl::PlanInput> Server::Impl::read_plan_input(const Request& req) const {
  auto body = read_plan_body(req);
  if (!body) return body.error();
  auto deadline = take_deadline(body->request);
  if (!deadline) return deadline.error();
  auto input = api::plan_input(*body, hooks.image_decoder, limits);
  if (!input) return input.error();
  return PlanInput{std::move(input).value(), *deadline};
}

// ------------------------------------------------------------------ sweeps

std::shared_ptr<const detail::ClientWatch> Server::Impl::client_watch() {
  const detail::ServedConnection* c = detail::this_connection();
  return c != nullptr ? std::make_shared<detail::ClientWatch>(c->stream.socket()) : nullptr;
}

api::Problem Server::Impl::evaluate_stopped(bool client_gone, std::size_t poses,
                                            const std::vector<std::size_t>& not_scored) const {
  const std::string counts = std::to_string(not_scored.size()) + " of " + std::to_string(poses) +
                             " poses were not scored (\"not_scored\" lists their indices)";
  if (client_gone) {
    return api::make_problem(
        503, "cancelled",
        "the client closed its connection before every pose was scored: " + counts);
  }
  if (cancel_all.load()) {
    return api::make_problem(503, "cancelled",
                             "graspd is shutting down and stopped this evaluation: " + counts +
                                 "; retry them on another instance");
  }
  return api::make_problem(503, "cancelled",
                           "the request's deadline passed before every pose was scored: " + counts +
                               "; send those again, raise deadline_ms (at most " +
                               std::to_string(config.max_deadline_ms) +
                               ") or use a coarser resolution_mm");
}

std::optional<api::Problem> Server::Impl::admit(const std::string& client,
                                                Admission::Ticket& ticket) {
  if (draining.load()) {
    metrics.count_rejection("draining");
    return api::make_problem(
        503, "shutting-down",
        "graspd is shutting down and starts no new sweeps: retry on another instance or once "
        "it is back");
  }
  ticket = admission.try_admit(client);
  if (ticket) return std::nullopt;
  if (ticket.refusal() == Admission::Refusal::kClientLimit) {
    metrics.count_rejection("client_limit");
    return api::make_problem(
        429, "too-many-requests",
        "this client (" + client + ") already has " + std::to_string(config.client_sweeps) +
            " sweeps queued or running, its share (--client-sweeps): wait for one to finish");
  }
  metrics.count_rejection("queue_full");
  return api::make_problem(
      503, "overloaded",
      std::to_string(admission.capacity()) +
          " sweeps are queued or running, the most graspd takes (--queue-depth): retry after "
          "Retry-After seconds");
}

StopPredicate Server::Impl::stop_at(Clock::time_point deadline, const std::string& key,
                                    std::shared_ptr<const detail::ClientWatch> peer,
                                    std::shared_ptr<std::atomic<bool>> abandoned) const {
  return [this, deadline, key, peer = std::move(peer), abandoned = std::move(abandoned)] {
    if (cancel_all.load(std::memory_order_relaxed) || Clock::now() >= deadline) return true;
    // The leader's client left: stop unless another request waits for this sweep's result.
    if (peer && peer->client_closed() && waiters.count(key) <= 1) {
      abandoned->store(true);
      return true;
    }
    return false;
  };
}

api::ApiResult<json> Server::Impl::sweep_plan(const api::PreparedPlan& plan,
                                              const std::string& client, Clock::time_point deadline,
                                              std::shared_ptr<const detail::ClientWatch> peer) {
  Admission::Ticket ticket;
  if (auto p = admit(client, ticket)) return *p;
  return run_sweep(plan, deadline, std::move(peer), pool.executor());
}

api::ApiResult<json> Server::Impl::run_sweep(const api::PreparedPlan& plan,
                                             Clock::time_point deadline,
                                             std::shared_ptr<const detail::ClientWatch> peer,
                                             const Executor& exec) {
  const auto t0 = Clock::now();
  auto abandoned = std::make_shared<std::atomic<bool>>(false);
  auto r = api::plan_prepared(plan, exec,
                              stop_at(deadline, plan.contour_hash, std::move(peer), abandoned));
  if (r.ok() && r->contains("object") && r.value()["object"].is_object()) {
    // The canonical contour, kept with the cached RESULT for the render routes (never answered).
    json points = json::array();
    for (const Vec2& v : plan.canonical.contour) points.push_back({v.x, v.y});
    r.value()["object"]["polygon"] = std::move(points);
  }
  const bool gone = !r.ok() && abandoned->load();
  metrics.observe_sweep("plan", gone ? "abandoned" : outcome_label(r), seconds_since(t0));
  if (gone) {
    log.info("sweep_abandoned", {{"request_id", detail::context().id},
                                 {"contour_hash", plan.contour_hash},
                                 {"ms", std::round(ms_since(t0) * 100) / 100}});
    return api::make_problem(503, "cancelled",
                             "the client closed its connection before the sweep finished: the "
                             "sweep was stopped (nothing waited for it)");
  }
  if (!r.ok() && api::problem_slug(r.error()) == "cancelled") {
    return api::make_problem(
        503, "cancelled",
        cancel_all.load()
            ? "graspd is shutting down and cancelled this sweep: retry on another instance"
            : "the request's deadline passed before every approach angle was tried: retry "
              "later, raise deadline_ms (at most " +
                  std::to_string(config.max_deadline_ms) + ") or use a coarser search.step_deg");
  }
  return r;
}

// ------------------------------------------------------------------ /v1

void Server::Impl::handle_plan(const Request& req, Response& res) {
  std::optional<ReadyPlan> ready = ready_plan(req, res);
  if (!ready) return;  // answered: a problem, or a scene
  detail::RequestContext& ctx = detail::context();
  const api::PreparedPlan& plan = ready->prepared->plan;
  // Plan answers vary with Accept-Encoding (gzip or not); each coding has its own tag.
  res.set_header("Vary", "Accept-Encoding");
  const bool gzip = ctx.gzip && !ready->image && !plan.frame;
  std::string etag = ready->prepared->etag;
  if (gzip) etag.insert(etag.size() - 1, "-gzip");
  if (not_modified(req, res, etag)) return;
  const auto deadline = ctx.start + std::chrono::milliseconds(ready->prepared->deadline_ms);
  const std::string client = req.remote_addr;  // never a client-sent header
  // Not held here: a similar part's grasps, re-verified on this outline, may answer instead.
  if (ready->similar) return answer_exact_similar(res, *ready->similar);
  std::optional<api::ShapeKey> shape;
  if (!cache.find_local(plan.contour_hash)) {
    shape = api::shape_key(plan);
    if (config.similar_cache && api::similar_allowed(plan) &&
        answer_similar(res, plan, *shape, ready->image ? &*ready->image : nullptr, client)) {
      remember_similar(*ready, res.body);
      return;
    }
  }
  const ResultCache::Outcome outcome = cached_or_swept(req, plan, deadline, shape);
  if (!outcome.value) return problem(res, *outcome.problem);
  res.set_header("ETag", etag);
  answer_plan(res, outcome, plan, ready->image ? &*ready->image : nullptr, gzip);
}

std::optional<Server::Impl::ReadyPlan> Server::Impl::ready_plan(const Request& req, Response& res) {
  // A byte-identical JSON body prepared before: no parse, canonicalisation or hash again.
  const bool json_body =
      detail::media_type(req.get_header_value("Content-Type")) == "application/json";
  if (json_body) {
    if (PreparedPlans::EntryPtr prepared = prepared_plans.find(req.body))
      return ReadyPlan{std::move(prepared), std::nullopt, {}, nullptr};
  }
  // A byte-identical image body (with the same query) decoded before: no decoding again.
  const std::string key = json_body ? std::string() : body_key(req);
  if (!key.empty()) {
    if (detail::ExactBodies::EntryPtr known = exact_bodies.find(key))
      return ReadyPlan{known->prepared, known->image, key, known->similar};
  }
  auto input = read_plan_input(req);
  if (!input) {
    problem(res, input.error());
    return std::nullopt;
  }
  if (!input->plan.scene.empty()) {
    handle_scene(req, res, *input);
    return std::nullopt;
  }
  auto made = api::prepare_plan(input->plan.request);
  if (!made) {
    problem(res, made.error());
    return std::nullopt;
  }
  api::PreparedPlan fresh = std::move(made).value();
  // A frame changes the answer (pose_base), not the plan: it joins the tag, not the hash.
  std::string tag = detail::make_etag(
      fresh.frame ? fresh.contour_hash + '@' + api::frame_key(*fresh.frame) : fresh.contour_hash,
      fresh.canonical.offset);
  auto prepared = std::make_shared<const PreparedPlans::Entry>(
      PreparedPlans::Entry{std::move(fresh), input->deadline_ms, std::move(tag)});
  if (json_body && !input->plan.image) prepared_plans.put(req.body, prepared);
  if (!key.empty() && input->plan.image) {
    exact_bodies.put(key, std::make_shared<const detail::ExactBodies::Entry>(
                              detail::ExactBodies::Entry{prepared, *input->plan.image, nullptr}));
  }
  return ReadyPlan{std::move(prepared), std::move(input->plan.image), key, nullptr};
}

std::string Server::Impl::body_key(const Request& req) {
  // Everything the answer depends on: the media type, the query, the bytes (or each part's).
  std::string framed = detail::media_type(req.get_header_value("Content-Type"));
  const auto field = [&](std::string_view text) {
    framed += '\n';
    framed += std::to_string(text.size());
    framed += ':';
    framed += text;
  };
  for (const auto& [name, value] : req.params) {
    field(name);
    field(value);
  }
  for (const auto& [name, part] : req.files) {
    field(name);
    field(part.content_type);
    field(part.content);
  }
  field(req.body);
  return api::sha256_hex(framed);
}

void Server::Impl::remember_similar(const ReadyPlan& ready, const std::string& answer) {
  if (ready.body_key.empty() || !ready.image) return;
  json stored = json::parse(answer, nullptr, false);
  if (!stored.is_object()) return;
  for (const char* per_request : {"timing_ms", "cache", "request_id"}) stored.erase(per_request);
  exact_bodies.put(
      ready.body_key,
      std::make_shared<const detail::ExactBodies::Entry>(detail::ExactBodies::Entry{
          ready.prepared, *ready.image, std::make_shared<const json>(std::move(stored))}));
}

void Server::Impl::answer_exact_similar(Response& res, const json& stored) {
  detail::RequestContext& ctx = detail::context();
  ctx.cache = "hit";
  json out = stored;
  out["timing_ms"] = {{"total", ms_since(ctx.start)}, {"sweep", 0.0}};
  out["cache"] = ctx.cache;
  out["request_id"] = ctx.id;
  json_answer(res, 200, out);
}

ResultCache::Outcome Server::Impl::cached_or_swept(const Request& req,
                                                   const api::PreparedPlan& plan,
                                                   Clock::time_point deadline,
                                                   const std::optional<api::ShapeKey>& shape) {
  detail::RequestContext& ctx = detail::context();
  const auto waiting = waiters.join(plan.contour_hash);
  auto outcome = cache.get_or_compute(
      plan.contour_hash,
      [&] {
        // Only a leader looks for its socket: one scan of the descriptors per sweep.
        return sweep_plan(plan, req.remote_addr, deadline, client_watch());
      },
      deadline, shape ? &*shape : nullptr);
  ctx.cache = outcome.source == ResultCache::Source::kHit ? "hit" : "miss";
  if (outcome.source == ResultCache::Source::kMiss) {
    memory_return.after_sweep(cache.stats().evicted_bytes);
  }
  return outcome;
}

void Server::Impl::answer_plan(Response& res, const ResultCache::Outcome& outcome,
                               const api::PreparedPlan& plan, const api::DecodedImage* image,
                               bool gzip) {
  const Vec2 offset = plan.canonical.offset;
  detail::RequestContext& ctx = detail::context();
  const bool miss = outcome.source == ResultCache::Source::kMiss;
  const double sweep_ms = miss ? outcome.value->sweep_ms : 0.0;
  if (image != nullptr || plan.frame) {  // built per request: palm_px, pose_base
    json out = api::plan_answer(outcome.value->result(), plan, image);
    out["timing_ms"] = {{"total", ms_since(ctx.start)}, {"sweep", sweep_ms}};
    out["cache"] = ctx.cache;
    out["request_id"] = ctx.id;
    return json_answer(res, 200, out);
  }
  // The stored bytes of this offset's answer, with the per-request fields spliced in.
  res.status = 200;
  ctx.answered = true;
  if (gzip) {
    res.set_header("Content-Encoding", "gzip");
    return move_content(res,
                        plan_answer_gzip(*outcome.value, offset, ms_since(ctx.start), sweep_ms,
                                         ctx.cache, ctx.id, !miss),
                        "application/json");
  }
  move_content(res,
               plan_answer_text(*outcome.value, offset, ms_since(ctx.start), sweep_ms, ctx.cache,
                                ctx.id, !miss),
               "application/json");
}

void Server::Impl::handle_scene(const Request& req, Response& res, const PlanInput& input) {
  detail::RequestContext& ctx = detail::context();
  const std::vector<api::ScenePart>& scene = input.plan.scene;
  auto prepared = api::prepare_scene(scene);  // a bad scene costs no sweep slot
  if (!prepared) return problem(res, prepared.error());
  Admission::Ticket ticket;  // one sweep slot for the whole scene
  if (auto p = admit(req.remote_addr, ticket)) return problem(res, *p);
  const auto deadline = ctx.start + std::chrono::milliseconds(input.deadline_ms);
  // Each step's parts one per worker, each swept serially; the scene's deadline stops them all.
  auto answer = api::plan_scene(
      *prepared, input.plan.order, pool.executor(),
      [&](std::size_t k, const api::PreparedPlan& plan) -> api::ApiResult<json> {
        const ResultCache::Outcome o = cache.get_or_compute(
            plan.contour_hash,
            [&] { return run_sweep(plan, deadline, nullptr, serial_executor()); }, deadline);
        if (!o.value) return *o.problem;
        const bool hit = o.source == ResultCache::Source::kHit;
        json part = api::plan_answer(o.value->result(), plan, &scene[k].image);
        part["timing_ms"] = {{"sweep", hit ? 0.0 : o.value->sweep_ms}};
        part["cache"] = hit ? "hit" : "miss";
        part["request_id"] = ctx.id;
        return part;
      });
  if (!answer) return problem(res, answer.error());
  const double total_ms = ms_since(ctx.start);
  std::string source = "hit";
  for (json& part : answer->objects) {
    part["timing_ms"]["total"] = total_ms;
    if (part["cache"] == "miss") source = "miss";
  }
  if (source == "miss") memory_return.after_sweep(cache.stats().evicted_bytes);
  ctx.cache = source;
  json out = {{"objects", std::move(answer->objects)},
              {"warnings", std::move(answer->warnings)},
              {"timing_ms", {{"total", ms_since(ctx.start)}}},
              {"request_id", ctx.id}};
  json_answer(res, 200, out);
}

bool Server::Impl::answer_similar(Response& res, const api::PreparedPlan& plan,
                                  const api::ShapeKey& shape, const api::DecodedImage* image,
                                  const std::string& client) {
  detail::RequestContext& ctx = detail::context();
  // The nearest signatures held here; when none of them aligns, those of the shared index.
  for (const bool local : {true, false}) {
    for (const SimilarPtr& candidate : cache.similar_candidates(shape, kSimilarCandidates, local)) {
      // The same outline stored elsewhere (Redis): the exact path answers it.
      if (candidate->seed.contour_hash == plan.contour_hash) return false;
      const auto alignment = align_outlines(candidate->seed.contour, plan.canonical.contour);
      if (!alignment || !api::same_part(*alignment)) continue;
      Admission::Ticket ticket;                 // re-verification is a sweep's work, however short
      if (admit(client, ticket)) return false;  // the full plan answers the refusal
      const auto t0 = Clock::now();
      auto verdict = api::verify_similar(plan, candidate->seed, *alignment, pool.executor());
      metrics.observe_sweep("similar", verdict && verdict->accepted ? "ok" : "rejected",
                            seconds_since(t0));
      if (!verdict) return false;  // the outline cannot be planned: the full plan says why
      if (!verdict->accepted) {
        // The part's nearest match does not carry over: plan it fully.
        cache.count_similar(ResultCache::SimilarOutcome::kRejected);
        log.info("similar_rejected", {{"request_id", ctx.id},
                                      {"contour_hash", plan.contour_hash},
                                      {"source_hash", candidate->seed.contour_hash},
                                      {"reason", verdict->reason}});
        return false;
      }
      cache.count_similar(ResultCache::SimilarOutcome::kHit);
      ctx.cache = "similar";
      json out = api::plan_answer(verdict->result, plan, image);
      out["timing_ms"]["total"] = ms_since(ctx.start);
      out["cache"] = "similar";
      out["request_id"] = ctx.id;
      json_answer(res, 200, out);
      return true;
    }
  }
  cache.count_similar(ResultCache::SimilarOutcome::kUnmatched);
  return false;
}

void Server::Impl::handle_evaluate(const Request& req, Response& res) {
  detail::RequestContext& ctx = detail::context();
  auto body = api::read_json_body(req.body, limits);
  if (!body) return problem(res, body.error());
  auto deadline_ms = take_deadline(body->request);
  if (!deadline_ms) return problem(res, deadline_ms.error());
  // Typed (and validated) before taking a ticket: a bad request costs no queue slot.
  auto input = api::evaluate_input(*body, hooks.image_decoder, limits);
  if (!input) return problem(res, input.error());
  Admission::Ticket ticket;
  if (auto p = admit(req.remote_addr, ticket)) return problem(res, *p);
  // Between poses: the deadline, a shutdown's cancel, and the client (it may leave mid-way).
  const auto deadline = ctx.start + std::chrono::milliseconds(*deadline_ms);
  auto gone = std::make_shared<std::atomic<bool>>(false);
  const StopPredicate stop = [this, deadline, gone, peer = client_watch()] {
    if (cancel_all.load(std::memory_order_relaxed) || Clock::now() >= deadline) return true;
    if (peer && peer->client_closed()) {
      gone->store(true);
      return true;
    }
    return false;
  };
  const auto t0 = Clock::now();
  std::vector<std::size_t> not_scored;
  auto r = api::evaluate_parsed(input->request, pool.executor(), stop, &not_scored);
  const bool stopped = !r && !not_scored.empty();
  metrics.observe_sweep("evaluate", stopped && gone->load() ? "abandoned" : outcome_label(r),
                        seconds_since(t0));
  if (stopped) {
    const std::size_t poses = input->request.poses.size();
    if (gone->load()) {
      log.info("sweep_abandoned", {{"request_id", ctx.id},
                                   {"not_scored", not_scored.size()},
                                   {"ms", std::round(ms_since(t0) * 100) / 100}});
    }
    return problem(
        res, evaluate_stopped(gone->load(), poses, not_scored), false,
        {{"poses", poses}, {"scored", poses - not_scored.size()}, {"not_scored", not_scored}});
  }
  if (!r) return problem(res, r.error());
  json out = std::move(r).value();
  if (input->image && !input->image->info.is_null()) out["image"] = input->image->info;
  out["timing_ms"]["total"] = ms_since(ctx.start);
  out["request_id"] = ctx.id;
  json_answer(res, 200, out);
}

void Server::Impl::handle_quality(const Request& req, Response& res) {
  // Small and bounded (qhull on a few wrenches): answered on the HTTP thread, no sweep slot.
  auto r = api::run_quality_text(req.body, limits);
  if (!r) return problem(res, r.error());
  json_answer(res, 200, *r);
}

void Server::Impl::handle_result(const Request& req, Response& res) {
  detail::RequestContext& ctx = detail::context();
  const std::string hash = req.matches.size() > 1 ? req.matches[1].str() : std::string();
  CachedPtr value = cache.find(hash);
  if (!value) {
    return problem(
        res,
        api::make_problem(404, "not-found",
                          "no result is cached under \"" + hash +
                              "\" (hashes look like sha256:<64 hex>; graspd keeps the most recent "
                              "--cache-entries results): POST /v1/grasps plans it"));
  }
  const std::string etag = detail::make_etag(hash, Vec2{0, 0});
  if (not_modified(req, res, etag)) return;
  res.set_header("ETag", etag);
  json out = value->result();  // the canonical frame: the contour's area centroid at the origin
  if (out.contains("object")) out["object"].erase("polygon");
  out["timing_ms"] = {{"total", ms_since(ctx.start)}, {"sweep", 0.0}};
  out["cache"] = "hit";
  out["request_id"] = ctx.id;
  ctx.cache = "hit";
  json_answer(res, 200, out);
}

void Server::Impl::handle_render(const Request& req, Response& res) {
  detail::RequestContext& ctx = detail::context();
  const std::string hash = req.matches.size() > 1 ? req.matches[1].str() : std::string();
  const std::string picture = req.path.substr(req.path.rfind('/') + 1);
  render::RenderOptions options;
  for (const auto& [name, text] : req.params) {
    if (name != "grasp" && name != "width_px") {
      return problem(res, api::make_problem(400, "invalid-request",
                                            "unknown query parameter " + name +
                                                "; a picture takes grasp, width_px"));
    }
    const json value = json::parse(text, nullptr, false);
    if (req.get_param_value_count(name) != 1 || !value.is_number_integer()) {
      return problem(res, api::make_problem(
                              400, "invalid-request",
                              "query parameter " + name + " must be given once, a whole number"));
    }
    const auto v = value.get<long long>();
    if (name == "grasp") {
      if (v < 0 || v > 1000) {
        return problem(
            res, api::make_problem(422, "invalid-argument",
                                   "grasp must be 0 (the best) or k >= 1 (the k-th alternative)"));
      }
      options.grasp = static_cast<int>(v);
    } else {
      if (v < 64 || v > 8192) {
        return problem(
            res, api::make_problem(422, "invalid-argument", "width_px must be in [64, 8192]"));
      }
      options.width_px = static_cast<int>(v);
    }
  }
  CachedPtr value = cache.find(hash);
  if (!value) {
    return problem(res, api::make_problem(
                            404, "not-found",
                            "no result is cached under \"" + hash +
                                "\" (graspd keeps the most recent --cache-entries results): POST "
                                "/v1/grasps plans it, then its pictures can be drawn"));
  }
  ctx.cache = "hit";
  const json result = value->result();
  std::optional<Polygon> polygon;
  if (const auto o = result.find("object");
      o != result.end() && o->is_object() && o->contains("polygon")) {
    polygon = api::polygon_from_json((*o)["polygon"]);
  }
  const render::ResultPicture* kind = render::find_result_picture(picture);
  if (kind == nullptr) {  // not reached: the route table lists only these pictures
    return problem(res, api::make_problem(404, "not-found", "no picture " + picture));
  }
  if (!polygon && kind->needs_polygon) {
    return problem(res,
                   api::make_problem(500, "internal-error", "the cached result has no polygon"));
  }
  api::ApiResult<std::string> drawn = kind->draw(result, polygon ? &*polygon : nullptr, options);
  if (!drawn) return problem(res, drawn.error());
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.status = 200;
  res.set_content(*drawn, std::string(kind->content_type).c_str());
  ctx.answered = true;
}

void Server::Impl::handle_hand(const Request&, Response& res) {
  json_answer(res, 200, api::defaults_json(limits));
}

// ------------------------------------------------------------------ operations

void Server::Impl::handle_root(const Request&, Response& res) {
  res.status = 200;
  res.set_content("graspd " GRASPD_VERSION
                  ": plans enveloping grasps of planar objects for a two-fingered hand.\n\n" +
                      detail::endpoint_index() +
                      "\nDocs: GET /docs, and docs/api.md in the graspd repository.\n",
                  "text/plain; charset=utf-8");
}

void Server::Impl::handle_livez(const Request&, Response& res) {
  json_answer(res, 200, {{"status", "alive"}});
}

void Server::Impl::handle_readyz(const Request&, Response& res) {
  std::string why;
  if (!warmed.load()) {
    why = "starting: the warm-up plan has not finished";
  } else if (draining.load()) {
    why = "draining: graspd is shutting down";
  } else if (admission.admitted() >= admission.capacity()) {
    why = "overloaded: " + std::to_string(admission.capacity()) +
          " sweeps are queued or running (--queue-depth)";
  } else if (http.queued() >= config.http_queue) {
    why = "overloaded: " + std::to_string(config.http_queue) +
          " connections wait for an HTTP thread (--http-queue)";
  }
  if (!why.empty()) return problem(res, api::make_problem(503, "not-ready", why));
  const Gauges g = gauges();
  json redis = {{"enabled", g.cache.redis.enabled}};
  if (g.cache.redis.enabled) {
    // Ready either way: without Redis graspd answers from its own cache and computes.
    redis["up"] = g.cache.redis.up;
    redis["url"] = config.redis;
  }
  json_answer(res, 200,
              {{"status", "ready"},
               {"workers", g.workers},
               {"sweeps",
                {{"queued", g.sweeps_queued},
                 {"in_flight", g.sweeps_in_flight},
                 {"capacity", g.queue_capacity}}},
               {"redis", std::move(redis)}});
}

void Server::Impl::handle_metrics(const Request&, Response& res) {
  res.status = 200;
  res.set_content(metrics.render(gauges()), "text/plain; version=0.0.4; charset=utf-8");
}

void Server::Impl::handle_openapi(const Request&, Response& res) {
  res.status = 200;
  res.set_content(detail::kOpenApiJson, "application/json");
}

namespace {

/// An embedded file with its entity tag (304 when the client has it) and the page's policy.
void serve_asset(const Request& req, Response& res, const detail::Asset& asset,
                 const char* content_security_policy) {
  const std::string etag(asset.etag);
  if (not_modified(req, res, etag)) return;
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Content-Security-Policy", content_security_policy);
  res.status = 200;
  res.set_content(asset.body.data(), asset.body.size(), std::string(asset.content_type).c_str());
}

}  // namespace

void Server::Impl::handle_ui(const Request& req, Response& res) {
  const auto asset = detail::ui_asset(req.path);
  if (!asset) {
    return problem(res, api::make_problem(404, "not-found",
                                          "the web viewer has no file " + req.path + "; open /ui"));
  }
  // Everything the page loads or calls is graspd itself; images are the user's own (blob:).
  serve_asset(req, res, *asset,
              "default-src 'self'; img-src 'self' data: blob:; object-src 'none'; base-uri 'none'; "
              "frame-ancestors 'none'");
}

void Server::Impl::handle_docs(const Request& req, Response& res) {
  const auto asset = detail::docs_asset(req.path);
  if (!asset) {
    return problem(res,
                   api::make_problem(404, "not-found",
                                     "the API reference has no file " + req.path + "; open /docs"));
  }
  // Redoc draws /openapi.json: styles injected at run time, the search index in a worker it
  // starts from a blob; nothing from elsewhere.
  serve_asset(req, res, *asset,
              "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
              "font-src 'self' data:; worker-src 'self' blob:; object-src 'none'; base-uri 'none'; "
              "frame-ancestors 'none'");
}

void Server::Impl::warm_up() {
  json disc = json::array();
  for (int k = 0; k < 48; ++k) {
    const Vec2 p = 30.0 * unit_deg(7.5 * k);
    disc.push_back({p.x, p.y});
  }
  const json request = {{"object", {{"polygon", disc}}},
                        {"search", {{"from_deg", 0}, {"to_deg", 330}, {"step_deg", 30}}}};
  const auto t0 = Clock::now();
  auto r = api::run_plan(request, pool.executor());
  if (!r) {
    log.error("warm_up_failed", {{"detail", r.error().detail}});
    return;
  }
  warmed.store(true);
  log.info("ready", {{"warm_up_ms", std::round(ms_since(t0) * 100) / 100},
                     {"workers", pool.threads()},
                     {"queue_depth", admission.capacity()},
                     {"http_threads", config.http_threads}});
  if (hooks.on_ready) hooks.on_ready();
}

}  // namespace grasp::server
