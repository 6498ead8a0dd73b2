// Trays of MPEG-7 parts (docs/method.md, "Obstacles"): each tested part is planned with the
// other parts as obstacles, and an independent search written here -- poses sampled around the
// part and locally climbed, every one scored through the code of POST /v1/grasps/evaluate
// (evaluate_parsed) with the part's outline and the other parts as obstacles, 20 000 poses per
// part -- must find no feasible enveloping grasp where the planner answers "no enveloping grasp".
// Each part's line prints the planner's Q (also ranked by Q alone, as the oracle maximises Q)
// beside the oracle's. Seeded: the same poses every run. Skipped when the silhouettes are absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "grasp/api/request.h"
#include "grasp/api/service.h"
#include "grasp/core/search.h"
#include "shapes.h"  // tests/core: thread_executor
#include "trays.h"   // tests/support

namespace grasp {
namespace {

using api::evaluate_parsed;
using api::EvaluateRequest;
using nlohmann::json;

constexpr int kRandomPoses = 12000;
constexpr int kClimbPoses = 8000;
constexpr int kSeeds = 10;
constexpr int kBatch = 50;

struct Scored {
  HandPose pose;
  double q = -1;  ///< -1: not feasible and enveloping
  /// What the climb maximises: 10 + Q for a feasible enveloping pose; for another feasible pose
  /// the parts (palm, index finger, thumb) that touch plus a tenth per touching link; -1 for an
  /// infeasible one.
  double grade = -1;
  bool index_touch = false, thumb_touch = false;  ///< a link of the finger touches the part
};

/// The oracle: its own sampling and climbing, scoring only through the evaluate contract.
class Oracle {
 public:
  Oracle(const Polygon& part, const std::vector<Polygon>& obstacles, unsigned seed)
      : rng_(seed), exec_(testing::thread_executor(2)) {
    req_.polygon = part;
    req_.obstacles = obstacles;
    centre_ = area_centroid(part);
  }

  int poses() const { return poses_; }
  /// The evaluate contract's Q of one pose (-1: not feasible and enveloping); not counted.
  double q_of(const HandPose& pose) {
    const double q = score({pose}).front().q;
    --poses_;
    return q;
  }

  /// The best feasible enveloping Q found (-1: none).
  double run() {
    // 1. Palm poses pressed onto the part; each finger closed alone (every joint of it at one
    // angle, 7.5° steps, the other finger open) to the first curl at which it touches the part,
    // then both together at those curls and ±3.75° around them.
    std::vector<Scored> seeds;
    double best = -1;
    const auto keep = [&](const std::vector<Scored>& scored) {
      for (const Scored& s : scored) {
        best = std::max(best, s.q);
        if (s.grade >= 0) seeds.push_back(s);
      }
      std::stable_sort(seeds.begin(), seeds.end(),
                       [](const Scored& x, const Scored& y) { return x.grade > y.grade; });
      if (seeds.size() > kSeeds) seeds.resize(kSeeds);
    };
    constexpr int kPalms = 20, kCurls = 13;
    while (poses_ + kPalms * (2 * kCurls + 9) <= kRandomPoses) {
      std::vector<HandPose> palms, closing;
      for (int k = 0; k < kPalms; ++k) {
        palms.push_back(random_palm());
        for (int c = 0; c < kCurls; ++c) closing.push_back(curled(palms.back(), 7.5 * c, 0, 0));
        for (int c = 0; c < kCurls; ++c) closing.push_back(curled(palms.back(), 0, 7.5 * c, 0));
      }
      const std::vector<Scored> closed = score(closing);
      keep(closed);
      std::vector<HandPose> both;
      for (int k = 0; k < kPalms; ++k) {
        int ci = -1, ct = -1;
        for (int c = 0; c < kCurls && ci < 0; ++c) {
          if (closed[static_cast<size_t>(k * 2 * kCurls + c)].index_touch) ci = c;
        }
        for (int c = 0; c < kCurls && ct < 0; ++c) {
          if (closed[static_cast<size_t>(k * 2 * kCurls + kCurls + c)].thumb_touch) ct = c;
        }
        if (ci < 0 || ct < 0) continue;
        for (const double di : {-3.75, 0.0, 3.75}) {
          for (const double dt : {-3.75, 0.0, 3.75}) {
            both.push_back(curled(palms[static_cast<size_t>(k)], 7.5 * ci + di, 7.5 * ct + dt, 0));
          }
        }
      }
      if (!both.empty()) keep(score(both));
    }
    // 2. The best seeds climbed on their grade.
    if (seeds.empty()) return best;
    const int per_seed = (kRandomPoses + kClimbPoses - poses_) / static_cast<int>(seeds.size());
    for (const Scored& seed : seeds) best = std::max(best, climb(seed, per_seed));
    while (poses_ < kRandomPoses + kClimbPoses) {  // what the division left
      for (const Scored& s : score({random_palm()})) best = std::max(best, s.q);
    }
    return best;
  }

 private:
  double u() { return static_cast<double>(rng_()) / 4294967296.0; }
  double gauss() {  // Box-Muller from the raw bits
    const double a = std::max(1e-12, u()), b = u();
    return std::sqrt(-2 * std::log(a)) * std::cos(2 * 3.14159265358979 * b);
  }

  /// A palm on the outline: at a point drawn along it (uniform in arc length), facing it
  /// along the inward normal there turned by up to ±15°, its inner strip pressed 0.3-2.5 mm in.
  HandPose random_palm() {
    const HandModel hand;
    const Polygon& poly = req_.polygon;
    const std::size_t n = poly.size();
    if (perimeter_.empty()) {
      double total = 0;
      for (std::size_t k = 0; k < n; ++k) {
        total += norm(poly[(k + 1) % n] - poly[k]);
        perimeter_.push_back(total);
      }
      inward_ = signed_area(poly) > 0 ? 1.0 : -1.0;
    }
    const double at = u() * perimeter_.back();
    const std::size_t k = static_cast<std::size_t>(
        std::lower_bound(perimeter_.begin(), perimeter_.end(), at) - perimeter_.begin());
    const Vec2 a = poly[k % n], b = poly[(k + 1) % n];
    const double len = std::max(1e-9, norm(b - a));
    const double t = std::clamp(1 - (perimeter_[k] - at) / len, 0.0, 1.0);
    const Vec2 point = a + t * (b - a);
    const Vec2 in = inward_ * rot90((1.0 / len) * (b - a));  // rot90 of a ccw edge points inward
    const double angle = std::atan2(in.y, in.x) * 180 / 3.14159265358979 + 30 * (u() - 0.5);
    const Vec2 dir = unit_deg(angle);
    HandPose p;
    p.palm_angle_deg = angle;
    p.palm = point - (hand.strip_mm - (0.3 + 2.2 * u())) * dir;
    return p;
  }

  /// The index finger's joints at index_deg, the thumb's at thumb_deg, each ± noise_deg / 2.
  HandPose curled(HandPose p, double index_deg, double thumb_deg, double noise_deg) {
    for (int n : kJoints) {
      const double base = n < kPalm ? index_deg : thumb_deg;
      p.joint_deg[static_cast<size_t>(n)] = std::clamp(base + noise_deg * (u() - 0.5), 0.0, 90.0);
    }
    return p;
  }

  /// Gaussian moves of every pose number, in rounds of kBatch; the best move of a round is kept
  /// when it improves, else the spread halves.
  double climb(Scored at, int budget) {
    double spread = 1;
    for (int used = 0; used + kBatch <= budget; used += kBatch) {
      std::vector<HandPose> batch;
      for (int k = 0; k < kBatch; ++k) {
        HandPose p = at.pose;
        p.palm = p.palm + Vec2{spread * gauss(), spread * gauss()};
        p.palm_angle_deg += 2 * spread * gauss();
        for (int n : kJoints) {
          double& j = p.joint_deg[static_cast<size_t>(n)];
          j = std::clamp(j + 4 * spread * gauss(), 0.0, 90.0);
        }
        batch.push_back(p);
      }
      const std::vector<Scored> s = score(batch);
      const auto top = std::max_element(
          s.begin(), s.end(), [](const Scored& a, const Scored& b) { return a.grade < b.grade; });
      if (top->grade > at.grade) {
        at = *top;
      } else {
        spread = std::max(0.05, spread * 0.5);
      }
    }
    return at.q;
  }

  std::vector<Scored> score(const std::vector<HandPose>& poses) {
    req_.poses = poses;
    poses_ += static_cast<int>(poses.size());
    auto out = evaluate_parsed(req_, exec_);
    EXPECT_TRUE(out.ok());
    std::vector<Scored> s(poses.size());
    if (!out.ok()) return s;
    const json& grasps = out.value()["grasps"];
    for (size_t k = 0; k < poses.size(); ++k) {
      s[k].pose = poses[k];
      const json& g = grasps[k];
      bool part[3] = {false, false, false};  // index finger, palm, thumb
      int links = 0;
      for (const json& link : g["links"]) {
        if (link["contact"].is_null()) continue;
        const int id = link["id"].get<int>();
        part[id < kPalm ? 0 : id == kPalm ? 1 : 2] = true;
        ++links;
      }
      s[k].index_touch = part[0];
      s[k].thumb_touch = part[2];
      if (!g["feasible"].get<bool>()) continue;
      if (g["enveloping"].get<bool>()) {
        s[k].q = g["q"].get<double>();
        s[k].grade = 10 + s[k].q;
        continue;
      }
      s[k].grade = part[0] + part[1] + part[2] + 0.1 * links;
    }
    return s;
  }

  std::mt19937 rng_;
  Executor exec_;
  EvaluateRequest req_;
  Vec2 centre_;
  int poses_ = 0;
  std::vector<double> perimeter_;
  double inward_ = 1;
};

struct Tray {
  const char* name;
  std::vector<Polygon> parts;
  std::vector<std::size_t> tested;
};

void check_tray(const Tray& tray) {
  ASSERT_FALSE(tray.parts.empty());
  for (std::size_t k : tray.tested) {
    const std::vector<Polygon> obstacles = testing::others(tray.parts, k);
    auto plan = plan_grasp(tray.parts[k], PlanParams{}, testing::thread_executor(2), {}, obstacles);
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    const bool planned = plan->best.feasible && plan->best.enveloping;
    // The oracle maximises Q; the default ranking maximises q_robust (docs/method.md), so the Q
    // comparison is with the planner ranking by Q alone (search.rank "q", the paper's).
    PlanParams by_q;
    by_q.search.rank = Rank::kQ;
    auto plan_q = plan_grasp(tray.parts[k], by_q, testing::thread_executor(2), {}, obstacles);
    ASSERT_TRUE(plan_q.ok()) << plan_q.error().message;
    const double planner_q =
        plan_q->best.feasible && plan_q->best.enveloping ? plan_q->best.quality.q : -1;
    Oracle oracle(tray.parts[k], obstacles, 1000u + static_cast<unsigned>(k));
    if (planned) {  // the contract agrees with the planner about its own answer
      EXPECT_NEAR(oracle.q_of(plan->best.pose), plan->best.quality.q, 1e-6);
    }
    const double found = oracle.run();
    EXPECT_GE(oracle.poses(), 20000);
    SCOPED_TRACE(std::string(tray.name) + " part " + std::to_string(k));
    if (!planned) {
      EXPECT_LT(found, 0) << "the planner found no enveloping grasp (after "
                          << plan->free_space.sampled << " sampled poses); the oracle found Q "
                          << found;
    }
    std::printf("%s part %zu: planner %s Q %.3f (ranked by Q: %.3f), oracle %.3f (%d poses)\n",
                tray.name, k, planned ? "enveloping" : "none", planned ? plan->best.quality.q : 0.0,
                planner_q, found, oracle.poses());
  }
}

std::vector<Polygon> polys(const std::vector<std::pair<std::string, Polygon>>& named) {
  std::vector<Polygon> out;
  for (const auto& [name, p] : named) out.push_back(p);
  return out;
}

class ClutterOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::list_silhouettes(GRASP_MPEG7_DIR).empty()) {
      GTEST_SKIP() << "MPEG-7 silhouettes not found at " << GRASP_MPEG7_DIR;
    }
  }
};

// 2 x 4 grid, 60 mm parts, 15 mm gaps: the middle parts of both rows.
TEST_F(ClutterOracle, GridTwoByFourFifteenMillimetreGaps) {
  const auto parts = polys(testing::silhouette_parts(GRASP_MPEG7_DIR, 40, 175, 8, 60));
  ASSERT_EQ(parts.size(), 8u);
  check_tray({"grid 2x4", testing::grid_tray(parts, 4, 15), {1, 2, 5}});
}

// 3 x 3 grid, 55 mm parts, 20 mm gaps: the centre part (neighbours on every side) and edges.
TEST_F(ClutterOracle, GridThreeByThreeTwentyMillimetreGaps) {
  const auto parts = polys(testing::silhouette_parts(GRASP_MPEG7_DIR, 90, 150, 9, 55));
  ASSERT_EQ(parts.size(), 9u);
  check_tray({"grid 3x3", testing::grid_tray(parts, 3, 20), {4, 1, 3}});
}

// A random layout: parts of 50-70 mm, turned at random, gaps of 10-20 mm.
TEST_F(ClutterOracle, RandomLayoutTenToTwentyMillimetreGaps) {
  std::vector<Polygon> parts;
  for (int k = 0; k < 6; ++k) {
    const auto one = testing::silhouette_parts(GRASP_MPEG7_DIR, 17 + 230 * static_cast<size_t>(k),
                                               1, 1, 50 + 4 * k);
    if (!one.empty()) parts.push_back(one.front().second);
  }
  ASSERT_EQ(parts.size(), 6u);
  check_tray({"random", testing::random_tray(parts, 3, 10, 20, 7u), {1, 4, 0}});
}

}  // namespace
}  // namespace grasp
