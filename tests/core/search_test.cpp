#include "grasp/core/search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

#include "shapes.h"

namespace grasp {
namespace {

using testing::thread_executor;

SearchResult plan(const Polygon& p, PlanParams pp = {}, int threads = 2) {
  auto r = plan_grasp(p, pp, thread_executor(threads));
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : SearchResult{};
}

double mean_q(const SearchResult& r) {
  double s = 0;
  for (const auto& c : r.curve) s += c.q;
  return s / static_cast<double>(r.curve.size());
}

// Fig. 9: a circle gives the same Q at every approach angle.
class DiscCurve : public ::testing::TestWithParam<double> {};
TEST_P(DiscCurve, IsFlatFeasibleAndScoresLikeThePaper) {
  PlanParams pp;
  pp.search.mode = SearchMode::kExhaustive;  // the curve at every approach
  const SearchResult r = plan(testing::disc(GetParam()), pp);
  ASSERT_EQ(r.curve.size(), 360u);
  const double mean = mean_q(r);
  EXPECT_GE(mean, 0.55);  // 0.58 with the calibrated constants (docs/method.md)
  for (const auto& c : r.curve) {
    EXPECT_NEAR(c.q, mean, 0.02) << "approach " << c.approach_deg;
    EXPECT_TRUE(c.feasible) << "approach " << c.approach_deg;
  }
}
INSTANTIATE_TEST_SUITE_P(Diameters, DiscCurve, ::testing::Values(60.0));

struct ShapeCase {
  const char* name;
  Polygon poly;
  bool curve_varies;  ///< Fig. 10: the worst angle scores clearly lower
};

class Shapes : public ::testing::TestWithParam<int> {};

ShapeCase shape_case(int k) {
  switch (k) {
    case 0:
      return {"half_disc_65", testing::half_disc(65), true};
    case 1:
      return {"rectangle_80x70", testing::rectangle(80, 70), true};
    case 2:
      return {"ellipse_70x60", testing::ellipse(70, 60), true};
    case 3:
      return {"triangle_70", testing::triangle(70), false};
    default:
      return {"rounded_square_50", testing::rounded_square(50, 15), false};
  }
}

TEST_P(Shapes, BestGraspIsFeasibleTouchesWithPalmIndexAndThumbAndScoresWell) {
  const ShapeCase sc = shape_case(GetParam());
  SCOPED_TRACE(sc.name);
  PlanParams pp;
  pp.search.step_deg = 2;
  const SearchResult r = plan(sc.poly, pp);
  const Grasp& b = r.best;
  EXPECT_TRUE(b.feasible);
  EXPECT_TRUE(b.contacts[kPalm].has_value());
  EXPECT_TRUE(b.contacts[0] || b.contacts[1] || b.contacts[2]);
  EXPECT_TRUE(b.contacts[4] || b.contacts[5]);
  EXPECT_GE(b.quality.q, 0.5);
  EXPECT_LE(b.quality.q, 0.9);
  const auto worst =
      std::min_element(r.curve.begin(), r.curve.end(),
                       [](const CurvePoint& a, const CurvePoint& c) { return a.q < c.q; });
  if (sc.curve_varies) {
    EXPECT_LT(worst->q, b.quality.q - 0.25);
  }
  // Alternatives: distinct approach angles, feasible, no better than the best.
  for (const Grasp& alt : r.alternatives) {
    EXPECT_TRUE(alt.feasible);
    EXPECT_LE(alt.q_robust, b.q_robust);  // ranked by the robust score (rank "q_robust")
    const double sep = std::fmod(std::abs(alt.approach_deg - b.approach_deg), 360.0);
    EXPECT_GE(std::min(sep, 360 - sep), pp.search.alternative_separation_deg);
  }
}
INSTANTIATE_TEST_SUITE_P(Fixtures, Shapes, ::testing::Range(0, 5));

TEST(Search, ResultsAreBitIdenticalFor1And2And8Threads) {
  std::mt19937 rng(99);
  const Polygon blob = testing::random_blob(rng, 30);
  PlanParams pp;
  pp.search.step_deg = 3;
  const SearchResult one = plan(blob, pp, 1), two = plan(blob, pp, 2), eight = plan(blob, pp, 8);
  for (const SearchResult* r : {&two, &eight}) {
    ASSERT_EQ(r->curve.size(), one.curve.size());
    for (size_t k = 0; k < one.curve.size(); ++k) {
      EXPECT_EQ(r->curve[k].q, one.curve[k].q);
      EXPECT_EQ(r->curve[k].q_robust, one.curve[k].q_robust);
      EXPECT_EQ(r->curve[k].iterations, one.curve[k].iterations);
    }
    EXPECT_EQ(r->best.pose.palm, one.best.pose.palm);
    EXPECT_EQ(r->best.pose.joint_deg, one.best.pose.joint_deg);
    EXPECT_EQ(r->best.approach_deg, one.best.approach_deg);
    ASSERT_EQ(r->alternatives.size(), one.alternatives.size());
  }
}

// A half-turn maps the lattice and the hand onto themselves exactly; the outline's contacts are
// summed in another edge order, so Q(θ) and Q(θ + 180°) agree to rounding, not to the bit.
TEST(Search, HalfTurnSymmetricShapesGiveHalfTurnSymmetricCurves) {
  PlanParams pp;
  pp.search.step_deg = 5;
  for (const Polygon& p : {testing::rectangle(80, 70), testing::ellipse(70, 60)}) {
    const SearchResult r = plan(p, pp);
    ASSERT_EQ(r.curve.size(), 72u);
    for (size_t k = 0; k < 36; ++k) EXPECT_NEAR(r.curve[k].q, r.curve[k + 36].q, 1e-9) << k;
  }
}

// The generator's curve: the replans' perturbed copies are not quarter-turn symmetric, and a grasp
// a replan's start improves (docs/method.md, "Replans") breaks the period on purpose.
TEST(Search, QuarterTurnSymmetricSquareGivesAQuarterPeriodicCurve) {
  PlanParams pp;
  pp.search.step_deg = 5;
  pp.search.robust_replans = 0;
  const SearchResult r = plan(testing::rounded_square(70, 15), pp);
  ASSERT_EQ(r.curve.size(), 72u);
  for (size_t k = 0; k < 54; ++k) EXPECT_NEAR(r.curve[k].q, r.curve[k + 18].q, 1e-9) << k;
}

TEST(Search, LiteralAndFastPickTheSameBestGraspOnFiveShapes) {
  PlanParams fast;
  fast.raster.resolution_mm = 1.0;
  fast.search.step_deg = 30;
  PlanParams literal = fast;
  literal.generator.implementation = Implementation::kLiteral;
  for (int k = 0; k < 5; ++k) {
    const ShapeCase sc = shape_case(k);
    SCOPED_TRACE(sc.name);
    const SearchResult f = plan(sc.poly, fast), l = plan(sc.poly, literal);
    EXPECT_EQ(f.best.approach_deg, l.best.approach_deg);
    EXPECT_EQ(f.best.quality.q, l.best.quality.q);
    EXPECT_EQ(f.best.pose.joint_deg, l.best.pose.joint_deg);
    for (size_t a = 0; a < f.curve.size(); ++a) EXPECT_EQ(f.curve[a].q, l.curve[a].q);
  }
}

TEST(Search, ResultsComeBackInTheCallersFrame) {
  // A half disc: no symmetry, so one approach is best by a margin, not by rounding.
  Polygon moved = testing::half_disc(70);
  for (Vec2& p : moved) p = p + Vec2{250, -40};
  PlanParams pp;
  pp.search.step_deg = 45;
  const SearchResult here = plan(testing::half_disc(70), pp), there = plan(moved, pp);
  ASSERT_EQ(here.best.approach_deg, there.best.approach_deg);
  ASSERT_EQ(here.curve.size(), there.curve.size());
  EXPECT_NEAR(there.best.pose.palm.x - here.best.pose.palm.x, 250, 0.75);
  EXPECT_NEAR(there.best.pose.palm.y - here.best.pose.palm.y, -40, 0.75);
  ASSERT_TRUE(there.best.contacts[kPalm].has_value());
  EXPECT_NEAR(there.best.contacts[kPalm]->center.x, here.best.contacts[kPalm]->center.x + 250,
              0.75);
}

TEST(Search, StopPredicateCancels) {
  auto planner = Planner::create(testing::disc(60), {});
  ASSERT_TRUE(planner.ok());
  std::atomic<int> calls{0};
  auto r = planner->search(serial_executor(), [&] { return ++calls > 3; });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCancelled);
  EXPECT_LE(calls.load(), 360);
}

TEST(Search, EvaluateScoresAPoseWithoutMovingIt) {
  auto planner = Planner::create(testing::ellipse(70, 60), {});
  ASSERT_TRUE(planner.ok());
  const Grasp g = planner->generate(90);
  const Grasp e = planner->evaluate(g.pose);
  EXPECT_EQ(e.pose.palm, g.pose.palm);
  EXPECT_EQ(e.pose.joint_deg, g.pose.joint_deg);
  EXPECT_EQ(e.quality.q, g.quality.q);
  EXPECT_EQ(e.feasible, g.feasible);
  HandPose away = g.pose;
  away.palm = away.palm + Vec2{0, -500};
  EXPECT_EQ(planner->evaluate(away).quality.q, 0.0);
}

// Q is continuous in the pose: moving a returned grasp in 0.05 mm and 0.1° steps across the
// moment a contact begins never makes Q jump by more than 0.05.
TEST(Search, QIsContinuousAcrossTheMomentAContactBegins) {
  for (const Polygon& p :
       {testing::triangle(70), testing::half_disc(65), testing::ellipse(70, 60)}) {
    auto planner = Planner::create(p, {});
    ASSERT_TRUE(planner.ok());
    for (double approach : {0.0, 45.0, 100.0, 200.0}) {
      const Grasp g = planner->generate(approach);
      ASSERT_TRUE(g.contacts[kPalm].has_value()) << approach;
      // The palm backs away along its normal by the strip depth and 1 mm: its contact ends.
      const Vec2 back = -1.0 * unit_deg(g.pose.palm_angle_deg);
      double last = g.quality.q;
      bool palm_left = false;
      for (int k = 1; k <= 80; ++k) {
        HandPose pose = g.pose;
        pose.palm = pose.palm + (0.05 * k) * back;
        const Grasp e = planner->evaluate(pose);
        EXPECT_LE(std::abs(e.quality.q - last), 0.05) << "approach " << approach << " step " << k;
        last = e.quality.q;
        palm_left = palm_left || !e.contacts[kPalm];
      }
      EXPECT_TRUE(palm_left) << "the sweep must cross the end of the palm contact, approach "
                             << approach << ", depth " << g.contacts[kPalm]->depth_mm;
      // Each finger joint opens 4° in 0.1° steps.
      for (int joint : {0, 4}) {
        const bool touching = g.contacts[static_cast<size_t>(joint)].has_value();
        last = g.quality.q;
        bool changed = false;
        for (int k = 1; k <= 40; ++k) {
          HandPose pose = g.pose;
          pose.joint_deg[static_cast<size_t>(joint)] -= 0.1 * k;
          const Grasp e = planner->evaluate(pose);
          EXPECT_LE(std::abs(e.quality.q - last), 0.05)
              << "approach " << approach << " joint " << joint << " step " << k;
          last = e.quality.q;
          changed = changed || (e.contacts[static_cast<size_t>(joint)].has_value() != touching);
        }
        (void)changed;  // not every joint's contact ends within 4°: the palm sweep is the witness
      }
    }
  }
}

// A disc under the hand's reach (the default thumb cannot wrap it) has no enveloping grasp: the
// search says so by marking every grasp, and ranks by Q among them.
TEST(Search, ASmallDiscHasNoEnvelopingGrasp) {
  const SearchResult r = plan(testing::disc(30), [] {
    PlanParams pp;
    pp.search.step_deg = 30;
    return pp;
  }());
  EXPECT_FALSE(r.best.enveloping);
  for (const CurvePoint& c : r.curve) EXPECT_FALSE(c.enveloping) << c.approach_deg;
  const SearchResult big = plan(testing::disc(60), [] {
    PlanParams pp;
    pp.search.step_deg = 30;
    return pp;
  }());
  EXPECT_TRUE(big.best.enveloping);
  for (const CurvePoint& c : big.curve) EXPECT_TRUE(c.enveloping) << c.approach_deg;
}

TEST(Search, BadInputGivesErrorsNotCrashes) {
  struct Case {
    Polygon poly;
    ErrorCode code;
    const char* says;
  };
  const Case cases[] = {
      {{}, ErrorCode::kDegenerateObject, "at least 3"},
      {{{0, 0}, {10, 10}, {20, 20}}, ErrorCode::kDegenerateObject, "zero area"},
      {{{0, 0}, {NAN, 1}, {5, 5}}, ErrorCode::kInvalidArgument, "finite"},
      {testing::disc(400), ErrorCode::kObjectTooLarge, "up to 160 mm"},
      {testing::disc(2), ErrorCode::kObjectTooSmall, "smallest"},
  };
  for (const Case& c : cases) {
    auto r = plan_grasp(c.poly, {});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, c.code);
    EXPECT_NE(r.error().message.find(c.says), std::string::npos) << r.error().message;
  }
  PlanParams pp;
  pp.search.step_deg = 0;
  EXPECT_FALSE(plan_grasp(testing::disc(60), pp).ok());
  pp = {};
  pp.search.from_deg = 200;
  pp.search.to_deg = 100;
  auto r = plan_grasp(testing::disc(60), pp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("must not exceed"), std::string::npos);
  pp = {};
  pp.search.alternatives = 1000;
  EXPECT_FALSE(plan_grasp(testing::disc(60), pp).ok());
  pp = {};
  pp.raster.resolution_mm = 5;  // coarser than a strip
  EXPECT_FALSE(plan_grasp(testing::disc(60), pp).ok());
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

TEST(SearchWarmStart, IsBitIdenticalForAnyThreadCountAndCheaperThanColdStarts) {
  PlanParams warm;
  warm.search.step_deg = 2;
  warm.search.warm_start = true;
  warm.search.robust_replans = 0;  // the curves as the sweeps left them
  PlanParams cold = warm;
  cold.search.warm_start = false;
  cold.search.mode = SearchMode::kExhaustive;  // every approach, as the warm chains run
  const Polygon p = testing::ellipse(70, 60);
  const SearchResult w1 = plan(p, warm, 1), w2 = plan(p, warm, 2), w8 = plan(p, warm, 8);
  const SearchResult c2 = plan(p, cold, 2);
  long warm_iterations = 0, cold_iterations = 0;
  for (size_t k = 0; k < w1.curve.size(); ++k) {
    EXPECT_EQ(w1.curve[k].q, w2.curve[k].q);
    EXPECT_EQ(w1.curve[k].q, w8.curve[k].q);
    warm_iterations += w1.curve[k].iterations;
    cold_iterations += c2.curve[k].iterations;
  }
  EXPECT_EQ(w1.best.pose.palm, w8.best.pose.palm);
  EXPECT_LT(warm_iterations * 3, cold_iterations);
  // Chunk starts are cold: the same grasp as the cold search there.
  EXPECT_EQ(w1.curve[0].q, c2.curve[0].q);
  EXPECT_EQ(w1.curve[15].q, c2.curve[15].q);
  EXPECT_TRUE(w1.best.feasible);
  EXPECT_NEAR(w1.best.quality.q, c2.best.quality.q, 0.05);
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

/// q_robust's term for a neighbour, as docs/method.md states it: its Q, or 0 when it is
/// infeasible or does not envelop while the point itself does.
double neighbour_term(const CurvePoint& self, const CurvePoint& other) {
  if (!other.feasible || (self.enveloping && !other.enveloping)) return 0;
  return other.q;
}

/// min(Q, the terms of the `half` nearest curve points on each side), the curve a full circle.
std::vector<double> window_min_of(const std::vector<CurvePoint>& curve, int half) {
  const int n = static_cast<int>(curve.size());
  std::vector<double> out;
  for (int k = 0; k < n; ++k) {
    double m = curve[k].q;
    for (int d = -half; d <= half; ++d) {
      const int j = ((k + d) % n + n) % n;
      if (j != k) m = std::min(m, neighbour_term(curve[k], curve[j]));
    }
    out.push_back(m);
  }
  return out;
}

TEST(SearchRobust, WithoutPalmOffsetsQRobustIsTheWindowMinimumOfTheCurve) {
  PlanParams pp;
  pp.search.step_deg = 2;
  pp.search.robust_window_deg = 5;  // two neighbours on each side
  pp.search.robust_offset_mm = 0;
  pp.search.robust_replans = 0;              // replans: ReplansLowerTheTopApproachesOnly
  pp.search.mode = SearchMode::kExhaustive;  // every neighbour on the curve
  const SearchResult r = plan(testing::rectangle(80, 70), pp);
  ASSERT_EQ(r.curve.size(), 180u);
  const std::vector<double> want = window_min_of(r.curve, 2);
  int lowered = 0;
  for (size_t k = 0; k < r.curve.size(); ++k) {
    EXPECT_EQ(r.curve[k].q_robust, want[k]) << "approach " << r.curve[k].approach_deg;
    lowered += r.curve[k].q_robust < r.curve[k].q;
  }
  EXPECT_GT(lowered, 20);  // the rectangle's curve has slopes: the window bites

  // A step larger than the window takes no neighbour: an approach 10° away is not within 3°.
  pp.search.step_deg = 10;
  pp.search.robust_window_deg = 3;
  const SearchResult coarse = plan(testing::rectangle(80, 70), pp);
  for (const CurvePoint& c : coarse.curve) EXPECT_EQ(c.q_robust, c.q) << c.approach_deg;

  // Neither window nor offsets: q_robust is Q.
  pp.search.robust_window_deg = 0;
  const SearchResult plain = plan(testing::rectangle(80, 70), pp);
  for (const CurvePoint& c : plain.curve) EXPECT_EQ(c.q_robust, c.q);
}

TEST(SearchRobust, PalmOffsetsLowerItFurtherAndTheBestIsRebuiltFromItsParts) {
  PlanParams pp;
  pp.search.step_deg = 5;
  pp.search.robust_window_deg = 5;   // one neighbour on each side
  pp.search.refine.enabled = false;  // the generator's best (refinement: refine_test.cpp)
  pp.search.robust_replans = 0;      // replans: ReplansLowerTheTopApproachesOnly
  for (const Polygon& p : {testing::ellipse(70, 60), testing::half_disc(65)}) {
    auto planner = Planner::create(p, pp);
    ASSERT_TRUE(planner.ok());
    auto r = planner->search(thread_executor(2));
    ASSERT_TRUE(r.ok());
    const std::vector<double> window = window_min_of(r->curve, 1);
    int lowered = 0;
    for (size_t k = 0; k < r->curve.size(); ++k) {
      EXPECT_LE(r->curve[k].q_robust, window[k]);
      EXPECT_GE(r->curve[k].q_robust, 0.0);
      lowered += r->curve[k].q_robust < window[k];
    }
    EXPECT_GT(lowered, 0);  // some 0.5 mm palm offset costs Q somewhere
    // The best's q_robust: the window's minimum and the offsets of its own pose (evaluate).
    const Grasp& b = r->best;
    const size_t k = static_cast<size_t>(std::lround(b.approach_deg / pp.search.step_deg));
    EXPECT_EQ(r->curve[k].q_robust, b.q_robust);
    const Grasp again = planner->evaluate(b.pose);
    EXPECT_NEAR(again.quality.q, b.quality.q, 1e-9);
    EXPECT_LE(again.q_robust, again.quality.q);
    EXPECT_NEAR(std::min(again.q_robust, window[k]), b.q_robust, 1e-9);
  }
}

/// Index of the curve point ranked first: feasible, enveloping, then by key, then the lower
/// angle (by_robust: q_robust, then Q).
size_t first_ranked(const std::vector<CurvePoint>& curve, bool by_robust) {
  size_t best = 0;
  const auto above = [&](const CurvePoint& a, const CurvePoint& b) {
    if (a.feasible != b.feasible) return a.feasible;
    if (a.enveloping != b.enveloping) return a.enveloping;
    if (by_robust && a.q_robust != b.q_robust) return a.q_robust > b.q_robust;
    return a.q > b.q;
  };
  for (size_t k = 1; k < curve.size(); ++k) {
    if (above(curve[k], curve[best])) best = k;
  }
  return best;
}

TEST(SearchRobust, RankQKeepsThePapersBestAndRankQRobustTakesTheMostRobust) {
  PlanParams by_q;
  by_q.search.step_deg = 3;
  by_q.search.rank = Rank::kQ;
  by_q.search.refine.enabled = false;          // the choice among the generator's grasps
  by_q.search.robust_replans = 0;              // replans lower the top of one ranking only
  by_q.search.mode = SearchMode::kExhaustive;  // both rankings over the same, whole curve
  PlanParams by_robust = by_q;
  by_robust.search.rank = Rank::kQRobust;
  int differ = 0;
  for (int s = 0; s < 5; ++s) {
    const ShapeCase sc = shape_case(s);
    SCOPED_TRACE(sc.name);
    const SearchResult q = plan(sc.poly, by_q), rob = plan(sc.poly, by_robust);
    ASSERT_EQ(q.curve.size(), rob.curve.size());
    for (size_t k = 0; k < q.curve.size(); ++k) {
      EXPECT_EQ(q.curve[k].q, rob.curve[k].q);  // the ranking changes nothing but the choice
      EXPECT_EQ(q.curve[k].q_robust, rob.curve[k].q_robust);
    }
    EXPECT_EQ(q.best.approach_deg, q.curve[first_ranked(q.curve, false)].approach_deg);
    EXPECT_EQ(rob.best.approach_deg, rob.curve[first_ranked(rob.curve, true)].approach_deg);
    EXPECT_GE(rob.best.q_robust, q.best.q_robust);
    EXPECT_LE(rob.best.quality.q, q.best.quality.q);
    for (const Grasp& alt : rob.alternatives) EXPECT_LE(alt.q_robust, rob.best.q_robust);
    differ += q.best.approach_deg != rob.best.approach_deg;
  }
  EXPECT_GT(differ, 0);  // on some fixture the robust choice is another approach
}

TEST(SearchRobust, ReplansLowerTheTopApproachesOnlyAndMayGiveThemABetterStart) {
  PlanParams without;
  without.search.step_deg = 3;
  without.search.refine.enabled = false;
  without.search.robust_replans = 0;
  without.search.mode = SearchMode::kExhaustive;  // the same curve with and without replans
  PlanParams with = without;
  with.search.robust_replans = 4;
  with.search.robust_replan_candidates = 12;
  int lowered_somewhere = 0, better_start = 0;
  for (int s = 0; s < 5; ++s) {
    const ShapeCase sc = shape_case(s);
    SCOPED_TRACE(sc.name);
    const SearchResult a = plan(sc.poly, without), b = plan(sc.poly, with);
    ASSERT_EQ(a.curve.size(), b.curve.size());
    int lowered = 0;
    for (size_t k = 0; k < a.curve.size(); ++k) {
      EXPECT_EQ(a.curve[k].q, b.curve[k].q);  // the curve is the sweep's
      EXPECT_LE(b.curve[k].q_robust, a.curve[k].q_robust);
      lowered += b.curve[k].q_robust < a.curve[k].q_robust;
    }
    EXPECT_LE(lowered, with.search.robust_replan_candidates);  // the top ones only
    lowered_somewhere += lowered;
    // The best grasp is the sweep's at its approach, or one settled there from a replan's start
    // that is feasible, envelops when the sweep's does, and scores its offsets no lower.
    const auto at = std::find_if(b.curve.begin(), b.curve.end(), [&](const CurvePoint& c) {
      return c.approach_deg == b.best.approach_deg;
    });
    ASSERT_NE(at, b.curve.end());
    EXPECT_TRUE(b.best.feasible);
    EXPECT_TRUE(b.best.enveloping || !at->enveloping);
    better_start += b.best.quality.q != at->q;
    // Whatever start it came from, the answer is the truth of this outline: the pose scored as
    // placed gives its Q.
    auto planner = Planner::create(sc.poly, with);
    ASSERT_TRUE(planner);
    EXPECT_NEAR(planner->evaluate(b.best.pose).quality.q, b.best.quality.q, 1e-12);
  }
  EXPECT_GT(lowered_somewhere, 0);  // some replan of some fixture's top approach costs Q
  RecordProperty("better_start", better_start);
}

TEST(SearchRobust, IsBitIdenticalFor1And2Threads) {
  std::mt19937 rng(7);
  const Polygon blob = testing::random_blob(rng, 30);
  PlanParams pp;
  pp.search.step_deg = 4;
  const SearchResult one = plan(blob, pp, 1), two = plan(blob, pp, 2);
  ASSERT_EQ(one.curve.size(), two.curve.size());
  for (size_t k = 0; k < one.curve.size(); ++k) {
    EXPECT_EQ(one.curve[k].q_robust, two.curve[k].q_robust);
    EXPECT_LE(one.curve[k].q_robust, one.curve[k].q);
  }
  EXPECT_EQ(one.best.approach_deg, two.best.approach_deg);
  EXPECT_EQ(one.best.q_robust, two.best.q_robust);
}

TEST(SearchRobust, BadWindowOrOffsetSaysWhatToFix) {
  PlanParams pp;
  pp.search.robust_window_deg = -1;
  auto r = plan_grasp(testing::disc(60), pp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("robust_window_deg must be within [0, 180]"), std::string::npos)
      << r.error().message;
  pp = {};
  pp.search.robust_offset_mm = NAN;
  r = plan_grasp(testing::disc(60), pp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("robust_offset_mm must be within [0, 5] mm"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

/// The curve point at approach deg, or null.
const CurvePoint* point_at(const SearchResult& r, double deg) {
  for (const CurvePoint& c : r.curve) {
    if (std::abs(c.approach_deg - deg) < 1e-9) return &c;
  }
  return nullptr;
}

TEST(SearchModes, FastRunsTheExhaustiveGraspsAtFewerApproachesAndTheChosenWindowsWhole) {
  PlanParams exhaustive;
  exhaustive.search.mode = SearchMode::kExhaustive;
  PlanParams fast;  // the default
  ASSERT_EQ(fast.search.mode, SearchMode::kFast);
  for (const Polygon& p : {testing::rectangle(80, 70), testing::half_disc(65)}) {
    const SearchResult e = plan(p, exhaustive, 2), f = plan(p, fast, 2);
    ASSERT_EQ(e.curve.size(), 360u);
    EXPECT_LT(f.curve.size() * 2, e.curve.size());  // fewer than half the approaches run
    for (const CurvePoint& c : f.curve) {
      const CurvePoint& x = e.curve[static_cast<size_t>(std::lround(c.approach_deg))];
      EXPECT_EQ(c.q, x.q) << c.approach_deg;  // the same cold run at the same approach
      EXPECT_EQ(c.feasible, x.feasible);
      EXPECT_EQ(c.enveloping, x.enveloping);
      EXPECT_EQ(c.iterations, x.iterations);
    }
    std::vector<const Grasp*> chosen = {&f.best};
    for (const Grasp& a : f.alternatives) chosen.push_back(&a);
    for (const Grasp* g : chosen) {  // every neighbour of q_robust's window ran
      for (int d = -3; d <= 3; ++d) {
        EXPECT_NE(point_at(f, std::fmod(g->approach_deg + d + 360.0, 360.0)), nullptr)
            << g->approach_deg << " " << d;
      }
    }
    EXPECT_GE(f.best.q_robust, e.best.q_robust - 0.02);
    EXPECT_GE(f.best.quality.q, e.best.quality.q - 0.02);
  }
}

TEST(SearchModes, ACoarseStepOrAWarmStartRunsEveryApproachInBothModes) {
  for (const bool warm : {false, true}) {
    PlanParams fast;
    fast.search.step_deg = warm ? 2 : 5;
    fast.search.warm_start = warm;
    fast.search.refine.enabled = false;
    PlanParams exhaustive = fast;
    exhaustive.search.mode = SearchMode::kExhaustive;
    const SearchResult f = plan(testing::ellipse(70, 60), fast),
                       e = plan(testing::ellipse(70, 60), exhaustive);
    ASSERT_EQ(f.curve.size(), e.curve.size());
    for (size_t k = 0; k < f.curve.size(); ++k) EXPECT_EQ(f.curve[k].q_robust, e.curve[k].q_robust);
    EXPECT_EQ(f.best.pose.palm, e.best.pose.palm);
    EXPECT_EQ(f.best.q_robust, e.best.q_robust);
  }
}

TEST(SearchModes, FastRunsEveryApproachWhenTheBestKeepsNoRobustScore) {
  PlanParams fast;
  fast.search.robust_offset_mm = 5;  // a palm 5 mm off lets go of the disc: q_robust 0 everywhere
  fast.search.refine.enabled = false;
  fast.search.robust_replans = 0;
  PlanParams exhaustive = fast;
  exhaustive.search.mode = SearchMode::kExhaustive;
  const SearchResult f = plan(testing::disc(60), fast), e = plan(testing::disc(60), exhaustive);
  ASSERT_EQ(e.best.q_robust, 0.0);
  EXPECT_EQ(f.curve.size(), 360u);  // the ranking falls to Q: every approach is run
  EXPECT_EQ(f.best.approach_deg, e.best.approach_deg);
  EXPECT_EQ(f.best.quality.q, e.best.quality.q);
  // With rank q the fast search runs every approach from the start.
  fast.search.robust_offset_mm = 0.5;
  fast.search.rank = Rank::kQ;
  fast.search.step_deg = 2;
  EXPECT_EQ(plan(testing::ellipse(70, 60), fast).curve.size(), 180u);
}

TEST(SearchModes, BadCoarseStepSaysWhatToFix) {
  PlanParams pp;
  pp.search.coarse_step_deg = -1;
  auto r = plan_grasp(testing::disc(60), pp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("search.coarse_step_deg must be within [0, 90]"),
            std::string::npos)
      << r.error().message;
  EXPECT_STREQ(search_mode_name(SearchMode::kFast), "fast");
  EXPECT_STREQ(search_mode_name(SearchMode::kExhaustive), "exhaustive");
}

}  // namespace
}  // namespace grasp
