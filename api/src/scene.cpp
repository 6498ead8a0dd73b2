// A scene's parts planned together: the "q" and "clearing" orders, what a deadline leaves out.
#include "grasp/api/scene.h"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "grasp/api/response.h"

namespace grasp::api {
namespace {

using nlohmann::json;

std::string fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// "part K (by area, largest 0)": how warnings name a part.
std::string part_name(std::size_t k) {
  return "part " + std::to_string(k) + " (by area, largest 0)";
}

/// "part K at (x, y) mm": the centre of the part's bounding box, image frame.
std::string part_at(std::size_t k, const ScenePart& part) {
  const Box b = bounding_box(part.image.polygon_mm);
  return "part " + std::to_string(k) + " at (" + fixed1(0.5 * (b.min.x + b.max.x)) + ", " +
         fixed1(0.5 * (b.min.y + b.max.y)) + ") mm";
}

/// Ranks best grasps: feasible first, then higher Q.
std::pair<bool, double> rank_key(const json& result) {
  const json& best = result.at("best");
  return {best.at("feasible").get<bool>(), best.at("q").get<double>()};
}

/// A grasp a robot can make: feasible, and touching the part (Q > 0).
bool graspable(const json& result) {
  const auto [feasible, q] = rank_key(result);
  return feasible && q > 0;
}

/// One part's state through the steps of a scene.
struct PartState {
  std::optional<PlanRequest> request;  ///< with every other part as an obstacle; null: not planned
  std::vector<std::size_t> near;       ///< the other parts that can reach its hand, ascending
  std::string hash;                    ///< contour_hash of the current answer's plan
  std::optional<json> answer;          ///< its current plan, in the image's frame
  std::size_t planned_after = 0;       ///< picks made before its current plan
  std::optional<std::size_t> pick;
};

/// The scene's state: parts, picks, and what stopped or failed.
class Scene {
 public:
  Scene(const PreparedScene& scene, const Executor& exec, const ScenePartPlanner& plan)
      : parts_(*scene.parts),
        exec_(exec),
        plan_(plan),
        state_(parts_.size()),
        in_place_(parts_.size(), 1),
        sent_(scene.obstacles_sent) {}

  /// Step 0: every part planned with all the others in place.
  void start(const PreparedScene& scene);
  /// Clearing: picks the best graspable part and re-plans its neighbours, until none is left.
  void clear();
  SceneAnswer answer(SceneOrder order, json warnings);
  /// A fault (500), or the first cancellation when no part was planned at all.
  std::optional<Problem> nothing_planned() const;
  const std::optional<Problem>& fault() const { return fault_; }

 private:
  ApiResult<PreparedPlan> prepare(std::size_t k) const;
  /// Plans `which` in parallel; cancelled parts keep their previous answer (if any).
  void run(const std::vector<std::pair<std::size_t, PreparedPlan>>& which);
  std::optional<std::size_t> best_graspable() const;
  json placed(std::size_t k) const;

  const std::vector<ScenePart>& parts_;
  const Executor& exec_;
  const ScenePartPlanner& plan_;
  std::vector<PartState> state_;
  std::vector<char> in_place_;       ///< not yet picked
  std::vector<std::size_t> picked_;  ///< part indices in pick order
  std::vector<std::size_t> cancelled_;
  std::optional<Problem> first_cancel_;
  std::optional<Problem> fault_;        ///< a part's plan failed with 500: the scene's answer
  json plan_warnings_ = json::array();  ///< parts the hand cannot plan, by part index
  std::size_t sent_ = 0;                ///< obstacles the request sent itself
};

/// The other parts near part k, ascending.
std::vector<std::size_t> near_parts(const std::vector<ScenePart>& parts, std::size_t k,
                                    const PlanParams& params) {
  std::vector<Polygon> others;
  std::vector<std::size_t> index;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    if (j == k) continue;
    others.push_back(parts[j].image.polygon_mm);
    index.push_back(j);
  }
  std::vector<std::size_t> out;
  for (std::size_t i : obstacles_near(parts[k].image.polygon_mm, params, others))
    out.push_back(index[i]);
  std::sort(out.begin(), out.end());
  return out;
}

ApiResult<PreparedPlan> Scene::prepare(std::size_t k) const {
  PlanRequest request = *state_[k].request;
  request.obstacles.resize(sent_);
  for (std::size_t j = 0; j < parts_.size(); ++j) {
    if (j != k && in_place_[j]) request.obstacles.push_back(parts_[j].image.polygon_mm);
  }
  return prepare_plan(request);
}

void Scene::start(const PreparedScene& scene) {
  std::vector<std::pair<std::size_t, PreparedPlan>> todo;
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    if (!scene.plans[k]) continue;
    state_[k].request = *parts_[k].request;
    state_[k].near = scene.near[k];
    todo.emplace_back(k, *scene.plans[k]);
  }
  run(todo);
}

void Scene::run(const std::vector<std::pair<std::size_t, PreparedPlan>>& which) {
  std::vector<std::optional<ApiResult<json>>> got(which.size());
  if (!which.empty()) {
    exec_(which.size(), [&](std::size_t i) { got[i] = plan_(which[i].first, which[i].second); });
  }
  for (std::size_t i = 0; i < which.size(); ++i) {
    const std::size_t k = which[i].first;
    PartState& s = state_[k];
    const ApiResult<json>& r = *got[i];
    if (r) {
      s.answer = *r;
      s.hash = which[i].second.contour_hash;
      s.planned_after = picked_.size();
      continue;
    }
    if (r.error().status == 503) {  // stopped: the deadline (or a shutdown) covers the scene
      if (!first_cancel_) first_cancel_ = r.error();
      if (!s.answer) cancelled_.push_back(k);
      continue;
    }
    if (r.error().status >= 500) {  // a fault, not the part: the scene's problem
      if (!fault_) fault_ = r.error();
      continue;
    }
    if (!s.answer) {  // the hand cannot plan it (too small, too large): the others still are
      plan_warnings_.push_back(part_name(k) + " was not planned: " + r.error().detail);
      s.request.reset();
    }
  }
}

std::optional<std::size_t> Scene::best_graspable() const {
  std::optional<std::size_t> best;
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    const PartState& s = state_[k];
    if (!in_place_[k] || !s.answer || !graspable(*s.answer)) continue;
    if (!best || rank_key(*s.answer) > rank_key(*state_[*best].answer)) best = k;
  }
  return best;
}

void Scene::clear() {
  for (std::optional<std::size_t> k = best_graspable(); k && !fault_; k = best_graspable()) {
    state_[*k].pick = picked_.size();
    picked_.push_back(*k);
    in_place_[*k] = 0;
    // Once stopped, the plans made stay valid (a grasp clear of a part is clear without it).
    if (first_cancel_) continue;
    std::vector<std::pair<std::size_t, PreparedPlan>> todo;
    for (std::size_t j = 0; j < parts_.size(); ++j) {
      const PartState& s = state_[j];
      if (!in_place_[j] || !s.answer || !std::binary_search(s.near.begin(), s.near.end(), *k))
        continue;
      auto made = prepare(j);
      if (made && made->contour_hash != s.hash) todo.emplace_back(j, std::move(made).value());
    }
    run(todo);
  }
}

json Scene::placed(std::size_t k) const {
  const PartState& s = state_[k];
  json out = *s.answer;
  json gone = json::array();
  for (std::size_t p = 0; p < s.planned_after; ++p) {
    if (std::binary_search(s.near.begin(), s.near.end(), picked_[p])) gone.push_back(p);
  }
  out["assumed_gone"] = std::move(gone);
  out["part"] = k;
  if (s.pick) out["pick"] = *s.pick;
  return out;
}

SceneAnswer Scene::answer(SceneOrder order, json warnings) {
  SceneAnswer out;
  for (const json& w : plan_warnings_) warnings.push_back(w);
  std::vector<std::size_t> left;
  for (std::size_t k = 0; k < parts_.size(); ++k) {
    if (state_[k].answer && !state_[k].pick) left.push_back(k);
  }
  if (order == SceneOrder::kQ) {
    for (std::size_t k : left) out.objects.push_back(*state_[k].answer);
    sort_by_best_q(out.objects);
  } else {
    for (std::size_t k : picked_) out.objects.push_back(placed(k));
    std::stable_sort(left.begin(), left.end(), [&](std::size_t a, std::size_t b) {
      return rank_key(*state_[a].answer) > rank_key(*state_[b].answer);
    });
    for (std::size_t k : left) out.objects.push_back(placed(k));
    if (!left.empty()) {
      std::string names;
      for (std::size_t k : left) names += (names.empty() ? "" : ", ") + part_at(k, parts_[k]);
      warnings.push_back(std::to_string(left.size()) + " of " + std::to_string(parts_.size()) +
                         " parts have no grasp (no feasible best grasp with Q > 0) even with the "
                         "parts picked before them gone; they come last, unpicked: " +
                         names);
    }
  }
  if (!cancelled_.empty()) {
    std::sort(cancelled_.begin(), cancelled_.end());
    std::string names;
    for (std::size_t k : cancelled_) names += (names.empty() ? "" : ", ") + part_at(k, parts_[k]);
    warnings.push_back(std::to_string(cancelled_.size()) + " of " + std::to_string(parts_.size()) +
                       " parts were not planned, " + names +
                       " (by area, largest 0): " + first_cancel_->detail);
  }
  out.warnings = std::move(warnings);
  return out;
}

std::optional<Problem> Scene::nothing_planned() const {
  if (fault_) return fault_;
  for (const PartState& s : state_)
    if (s.answer) return std::nullopt;
  return first_cancel_;
}

}  // namespace

const char* scene_order_name(SceneOrder order) {
  return order == SceneOrder::kClearing ? "clearing" : "q";
}

void sort_by_best_q(std::vector<json>& results) {
  std::stable_sort(results.begin(), results.end(),
                   [](const json& a, const json& b) { return rank_key(a) > rank_key(b); });
}

ApiResult<PreparedScene> prepare_scene(const std::vector<ScenePart>& parts) {
  const std::size_t n = parts.size();
  PreparedScene out;
  out.parts = &parts;
  out.plans.resize(n);
  out.near.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const ApiResult<PlanRequest>& request = parts[k].request;
    auto made = request ? prepare_plan(*request) : ApiResult<PreparedPlan>(request.error());
    if (!made) {
      // The scene's own fields are wrong, or its largest part cannot be planned: say so.
      if (made.error().status == 400 || k == 0) return made.error();
      out.warnings.push_back(part_name(k) + " was not planned: " + made.error().detail);
      continue;
    }
    out.obstacles_sent = request->obstacles.size() + 1 - n;
    out.near[k] = near_parts(parts, k, request->params);
    out.plans[k] = std::move(made).value();
  }
  return out;
}

ApiResult<SceneAnswer> plan_scene(const PreparedScene& prepared, SceneOrder order,
                                  const Executor& exec, const ScenePartPlanner& plan) {
  Scene scene(prepared, exec, plan);
  scene.start(prepared);
  if (auto p = scene.nothing_planned()) return *p;
  if (order == SceneOrder::kClearing) scene.clear();
  if (scene.fault()) return *scene.fault();
  return scene.answer(order, prepared.warnings);
}

}  // namespace grasp::api
