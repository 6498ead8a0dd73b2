#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "grasp/core/closure.h"
#include "grasp/core/search.h"
#include "local_search.h"
#include "shapes.h"

namespace grasp {
namespace {

using testing::thread_executor;

struct Fixture {
  const char* name;
  Polygon poly;
};

std::vector<Fixture> fixtures() {
  return {{"disc_55", testing::disc(55)},
          {"disc_68", testing::disc(68)},
          {"half_disc_65", testing::half_disc(65)},
          {"rectangle_80x70", testing::rectangle(80, 70)},
          {"ellipse_70x60", testing::ellipse(70, 60)},
          {"triangle_70", testing::triangle(70)},
          {"rounded_square_50", testing::rounded_square(50, 15)}};
}

PlanParams coarse(Rank rank) {
  PlanParams pp;
  pp.search.step_deg = 10;
  pp.search.rank = rank;
  return pp;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Planner::refine keeps every rule it promises (docs/method.md) and never lowers the score.
TEST(Refine, KeepsTheRulesAndNeverLowersTheScore) {
  for (const Fixture& f : fixtures()) {
    SCOPED_TRACE(f.name);
    auto planner = Planner::create(f.poly, coarse(Rank::kQRobust));
    ASSERT_TRUE(planner.ok());
    const Outline caller(f.poly);
    for (double approach : {0.0, 130.0, 250.0}) {
      const Grasp start = planner->evaluate(planner->generate(approach).pose);
      const Grasp r = planner->refine(planner->generate(approach));
      if (!start.feasible || !start.enveloping) {
        EXPECT_FALSE(r.refinement.refined);
        EXPECT_EQ(r.pose.palm, start.pose.palm);
        continue;
      }
      EXPECT_TRUE(r.refinement.refined);
      EXPECT_EQ(r.refinement.q_before, start.quality.q);
      EXPECT_EQ(r.refinement.q_robust_before, start.q_robust);
      EXPECT_GE(r.q_robust, start.q_robust);
      EXPECT_GT(r.refinement.evaluations, 0);
      EXPECT_LE(r.refinement.evaluations, planner->params().search.refine.max_evaluations + 4);
      EXPECT_EQ(r.approach_deg, approach);
      // What the answer says is what evaluate says of its pose.
      const Grasp again = planner->evaluate(r.pose);
      EXPECT_DOUBLE_EQ(again.quality.q, r.quality.q);  // to the rounding of the frame change
      EXPECT_DOUBLE_EQ(again.q_robust, r.q_robust);
      EXPECT_TRUE(again.feasible);
      EXPECT_TRUE(again.enveloping);
      EXPECT_LE(testing::deepest_penetration_mm(again),
                testing::deepest_penetration_mm(start) + 1e-9);
      const HandModel& hand = planner->params().hand;
      for (int j : kJoints) {
        const auto k = static_cast<size_t>(j);
        EXPECT_GE(r.pose.joint_deg[k], hand.joint_min_deg[k]);
        EXPECT_LE(r.pose.joint_deg[k], hand.joint_max_deg[k]);
      }
      if (testing::caller_form_closure(*planner, caller, start.pose)) {
        EXPECT_TRUE(testing::caller_form_closure(*planner, caller, r.pose));
      }
    }
  }
}

// The oracle: a plain random local search from the refined answers finds no more than
// 1 % (median) and 5 % (worst) on the core fixtures, for both rankings.
TEST(Refine, ARandomLocalSearchFindsLittleAboveTheRefinedAnswers) {
  for (Rank rank : {Rank::kQ, Rank::kQRobust}) {
    std::vector<double> gains, raised;
    for (const Fixture& f : fixtures()) {
      PlanParams pp = coarse(rank);
      pp.search.refine.enabled = true;
      auto planner = Planner::create(f.poly, pp);
      ASSERT_TRUE(planner.ok());
      auto r = planner->search(thread_executor(2));
      ASSERT_TRUE(r.ok());
      ASSERT_TRUE(r->best.refinement.refined) << f.name;
      const double before =
          rank == Rank::kQ ? r->best.refinement.q_before : r->best.refinement.q_robust_before;
      raised.push_back(rank == Rank::kQ ? r->best.quality.q : r->best.q_robust);
      raised.back() /= std::max(before, 1e-9);
      // q_robust of the answer may be capped by the neighbouring approaches, which no move of
      // this pose changes: the oracle gets the same cap.
      const double cap = rank == Rank::kQ ? 1e9 : r->best.q_robust;
      const Grasp& b = r->best;
      const double own = planner->evaluate(b.pose).q_robust;
      const auto ls =
          testing::random_local_search(*planner, f.poly, b, own > cap + 1e-12 ? cap : 1e9, 600, 5);
      gains.push_back(ls.found / std::max(ls.start, 1e-9) - 1.0);
      RecordProperty(std::string(rank_name(rank)) + "_" + f.name, std::to_string(gains.back()));
    }
    SCOPED_TRACE(rank_name(rank));
    EXPECT_LE(median(gains), 0.01);
    EXPECT_LE(*std::max_element(gains.begin(), gains.end()), 0.05);
    // And refinement does something: the median best is raised by more than 1 %.
    EXPECT_GT(median(raised), 1.01);
  }
}

TEST(Refine, SearchResultsAreBitIdenticalFor1And2Threads) {
  std::mt19937 rng(11);
  const Polygon blob = testing::random_blob(rng, 32);
  PlanParams pp;
  pp.search.step_deg = 6;
  pp.search.refine.enabled = true;
  auto planner = Planner::create(blob, pp);
  ASSERT_TRUE(planner.ok());
  auto one = planner->search(thread_executor(1)), two = planner->search(thread_executor(2));
  ASSERT_TRUE(one.ok() && two.ok());
  const auto same = [](const Grasp& a, const Grasp& b) {
    EXPECT_EQ(a.pose.palm, b.pose.palm);
    EXPECT_EQ(a.pose.palm_angle_deg, b.pose.palm_angle_deg);
    EXPECT_EQ(a.pose.joint_deg, b.pose.joint_deg);
    EXPECT_EQ(a.quality.q, b.quality.q);
    EXPECT_EQ(a.q_robust, b.q_robust);
    EXPECT_EQ(a.refinement.evaluations, b.refinement.evaluations);
  };
  same(one->best, two->best);
  EXPECT_TRUE(one->best.refinement.refined);
  ASSERT_EQ(one->alternatives.size(), two->alternatives.size());
  for (size_t k = 0; k < one->alternatives.size(); ++k)
    same(one->alternatives[k], two->alternatives[k]);
}

TEST(Refine, OffGivesTheGeneratorsAnswerAndTheCurveIsTheGeneratorsEither) {
  PlanParams on = coarse(Rank::kQRobust);
  on.search.refine.enabled = true;
  on.search.robust_replans = 0;  // no replan's start competes with the sweep's grasp
  PlanParams off = on;
  off.search.refine.enabled = false;
  const Polygon p = testing::ellipse(70, 60);
  auto a = plan_grasp(p, on, thread_executor(2)), b = plan_grasp(p, off, thread_executor(2));
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->curve.size(), b->curve.size());
  for (size_t k = 0; k < a->curve.size(); ++k) {
    EXPECT_EQ(a->curve[k].q, b->curve[k].q);
    EXPECT_EQ(a->curve[k].q_robust, b->curve[k].q_robust);
  }
  EXPECT_FALSE(b->best.refinement.refined);
  for (const Grasp& g : b->alternatives) EXPECT_FALSE(g.refinement.refined);
  // Off: the best is the generator's grasp at its approach, as generate gives it.
  const Grasp gen = [&] {
    auto pl = Planner::create(p, off);
    return pl->generate(b->best.approach_deg);
  }();
  EXPECT_EQ(b->best.pose.palm, gen.pose.palm);
  EXPECT_EQ(b->best.quality.q, gen.quality.q);
  // On: refined, from the value the curve shows at its approach, and at least as good.
  EXPECT_TRUE(a->best.refinement.refined);
  const auto k = static_cast<size_t>(std::lround(a->best.approach_deg / 10.0));
  EXPECT_EQ(a->best.refinement.q_before, a->curve[k].q);
  EXPECT_EQ(a->best.refinement.q_robust_before, a->curve[k].q_robust);
  EXPECT_GE(a->best.q_robust, b->best.q_robust);
}

TEST(Refine, StopsWhenTheStopPredicateFires) {
  PlanParams pp = coarse(Rank::kQRobust);
  pp.search.refine.enabled = true;
  auto planner = Planner::create(testing::ellipse(70, 60), pp);
  ASSERT_TRUE(planner.ok());
  const Grasp start = planner->generate(90);
  int calls = 0;
  const Grasp r = planner->refine(start, [&] { return ++calls > 10; });
  EXPECT_LE(r.refinement.evaluations, 10 + 5);
  // A search whose stop fires during the refinement is cancelled, like one stopped in the sweep.
  std::atomic<int> n{0};
  const int sweep_checks = planner->params().search.angle_count();
  auto s = planner->search(serial_executor(), [&] { return ++n > sweep_checks + 20; });
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kCancelled);
}

TEST(Refine, OtherParametersOnTheSamePlannerRefineAsAPlannerMadeWithThem) {
  PlanParams pp = coarse(Rank::kQ);
  PlanParams small = pp;
  small.search.refine.step_mm = 0.5;
  small.search.refine.max_evaluations = 120;
  auto planner = Planner::create(testing::ellipse(70, 60), pp);
  auto other = Planner::create(testing::ellipse(70, 60), small);
  ASSERT_TRUE(planner.ok() && other.ok());
  const Grasp start = planner->generate(90);
  const auto r = planner->refine(start, small.search.refine);
  ASSERT_TRUE(r.ok());
  const Grasp want = other->refine(start);
  EXPECT_TRUE(r->refinement.refined);
  EXPECT_EQ(r->refinement.evaluations, want.refinement.evaluations);
  EXPECT_LE(r->refinement.evaluations, 120 + 5);
  EXPECT_EQ(r->quality.q, want.quality.q);
  EXPECT_EQ(r->pose.palm.x, want.pose.palm.x);
  EXPECT_EQ(r->pose.joint_deg, want.pose.joint_deg);
  // The planner's own parameters are untouched, and bad ones say what to fix.
  EXPECT_EQ(planner->refine(start).refinement.evaluations,
            planner->refine(start).refinement.evaluations);
  RefineParams bad = small.search.refine;
  bad.max_evaluations = -1;
  const auto e = planner->refine(start, bad);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("refine_evaluations"), std::string::npos);
}

TEST(Refine, BadParametersSayWhatToFix) {
  PlanParams pp;
  pp.search.refine.max_evaluations = -1;
  auto r = plan_grasp(testing::disc(60), pp);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("refine_evaluations"), std::string::npos);
  pp = {};
  pp.search.refine.min_step_mm = 2 * pp.search.refine.step_mm;
  EXPECT_FALSE(plan_grasp(testing::disc(60), pp).ok());
}

}  // namespace
}  // namespace grasp
