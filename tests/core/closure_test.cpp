#include "grasp/core/closure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "grasp/core/search.h"
#include "shapes.h"

namespace grasp {
namespace {

ClosureMetrics metrics(const std::vector<WrenchContact>& c, Vec2 ref, double lambda, double mu) {
  auto r = closure_metrics(c, ref, lambda, mu);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? r.value() : ClosureMetrics{};
}

TEST(Closure, TwoAntipodalFrictionlessContactsAreNotFormClosure) {
  const std::vector<WrenchContact> c = {{{1, 0}, {-1, 0}}, {{-1, 0}, {1, 0}}};
  const ClosureMetrics m = metrics(c, {0, 0}, 1.0, 0.0);
  EXPECT_FALSE(m.form_closure);
  EXPECT_EQ(m.epsilon_frictionless, 0.0);
  EXPECT_EQ(m.epsilon, 0.0);
}

const std::vector<WrenchContact> kFourContacts = {
    {{1, 0.5}, {-1, 0}}, {{-1, -0.5}, {1, 0}}, {{0.5, 1}, {0, -1}}, {{-0.5, -1}, {0, 1}}};

TEST(Closure, FourContactsOfTheIssueAreFormClosureWithKnownEpsilon) {
  const ClosureMetrics m = metrics(kFourContacts, {0, 0}, 1.0, 0.0);
  EXPECT_TRUE(m.form_closure);
  EXPECT_NEAR(m.epsilon_frictionless, 0.35355, 1e-4);
  EXPECT_GT(m.volume, 0.0);
}

TEST(Closure, SquarePinchedWithFrictionHasEpsilonOneThird) {
  const std::vector<WrenchContact> c = {{{1, 0}, {-1, 0}}, {{-1, 0}, {1, 0}}};
  const ClosureMetrics m = metrics(c, {0, 0}, 1.0, 0.5);
  EXPECT_FALSE(m.form_closure);
  EXPECT_NEAR(m.epsilon, 1.0 / 3.0, 1e-4);
}

TEST(Closure, EpsilonIsInvariantUnderRigidMotionsOfObjectAndContacts) {
  const ClosureMetrics base = metrics(kFourContacts, {0, 0}, 1.0, 0.3);
  for (double angle : {17.0, 90.0, 233.0}) {
    const Vec2 cs = unit_deg(angle), shift{12.5, -40};
    std::vector<WrenchContact> moved;
    for (const auto& c : kFourContacts)
      moved.push_back({rotate(c.point, cs) + shift, rotate(c.normal, cs)});
    const ClosureMetrics m = metrics(moved, shift, 1.0, 0.3);
    EXPECT_NEAR(m.epsilon_frictionless, base.epsilon_frictionless, 1e-9) << angle;
    EXPECT_NEAR(m.epsilon, base.epsilon, 1e-9) << angle;
    EXPECT_NEAR(m.volume, base.volume, 1e-9) << angle;
    EXPECT_EQ(m.form_closure, base.form_closure);
  }
}

TEST(Closure, EpsilonScalesWithTheTorqueScaleAsTheGeometryDictates) {
  // Wrench torques scale with λ; forces do not. With λ -> 2λ the hull stretches along τ only, so
  // ε can only grow, and it stays bounded by the force part (≤ 1: unit normals).
  const ClosureMetrics one = metrics(kFourContacts, {0, 0}, 1.0, 0.0);
  const ClosureMetrics two = metrics(kFourContacts, {0, 0}, 2.0, 0.0);
  EXPECT_GT(two.epsilon_frictionless, one.epsilon_frictionless);
  EXPECT_LE(two.epsilon_frictionless, 1.0);
  EXPECT_NEAR(two.volume, 2.0 * one.volume, 1e-9);  // volume is linear in the τ stretch
}

TEST(Closure, DegenerateInputGetsAClearError) {
  EXPECT_FALSE(closure_metrics({{{0, 0}, {1, 0}}}, {0, 0}, 1, 0.5).ok());
  auto zero = closure_metrics({{{0, 0}, {0, 0}}, {{1, 0}, {1, 0}}}, {0, 0}, 1, 0.5);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("contact 0"), std::string::npos);
  EXPECT_FALSE(closure_metrics({{{NAN, 0}, {1, 0}}, {{1, 0}, {1, 0}}}, {0, 0}, 1, 0.5).ok());
  EXPECT_FALSE(closure_metrics(kFourContacts, {0, 0}, 0, 0.5).ok());
  EXPECT_FALSE(closure_metrics(kFourContacts, {0, 0}, 1, -1).ok());
}

TEST(Closure, ContactsOfAPalmOnASquareFaceAreItsEnds) {
  // Palm inner strip along the bottom face of a 20 mm square, 1 mm inside it.
  const Polygon square = testing::rectangle(20, 20);
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 90;
  pose.palm = {0, -10 + 1.0};
  const auto c = grasp_contacts(Outline(square), place_links(hand, pose), hand.strip_mm, 0.25);
  std::vector<WrenchContact> palm;
  for (const auto& x : c)
    if (x.link == kPalm) palm.push_back(x);
  ASSERT_EQ(palm.size(), 2u);
  for (const auto& x : palm) {
    EXPECT_NEAR(std::abs(x.point.x), 10.0, 1e-9);  // where the face leaves the strip
    EXPECT_NEAR(x.normal.y, 1.0, 1e-12);           // inward: up into the square
  }
}

ClosureMetrics grasp_metrics(const Planner& planner, const Polygon& p, const Grasp& g, double mu) {
  const Vec2 c = area_centroid(p);
  const PlanParams& pp = planner.params();
  auto m = closure_metrics(
      grasp_contacts(Outline(p), planner.links(g), pp.hand.strip_mm, pp.quality.contact_depth_mm),
      c, 1.0 / max_radius(p, c), mu);
  EXPECT_TRUE(m.ok()) << m.error().message;
  return m.ok() ? m.value() : ClosureMetrics{};
}

Planner coarse_planner(const Polygon& p) {
  PlanParams pp;
  pp.search.step_deg = 10;
  auto planner = Planner::create(p, pp);
  EXPECT_TRUE(planner.ok());
  return std::move(planner).value();
}

std::vector<Grasp> returned_grasps(const Planner& planner) {
  auto r = planner.search(testing::thread_executor(2));
  EXPECT_TRUE(r.ok());
  std::vector<Grasp> grasps = r->alternatives;
  grasps.push_back(r->best);
  return grasps;
}

// The best grasp of the tests' rectangle fixture (80 x 70) and of the README's (70 x 50) wraps
// three faces: frictionless form closure; and for every returned grasp friction only widens the
// hull. (An alternative whose fingers only pinch two opposite faces, the palm on the third and
// the fourth free, is honestly not in form closure: the object slides out along that face.)
TEST(Closure, TheRectanglesBestGraspsAreInFormClosure) {
  for (const Polygon& p : {testing::rectangle(80, 70), testing::rectangle(70, 50)}) {
    const Planner planner = coarse_planner(p);
    const std::vector<Grasp> grasps = returned_grasps(planner);
    ASSERT_GE(grasps.size(), 2u);  // the best and at least one alternative
    const ClosureMetrics best = grasp_metrics(planner, p, grasps.back(), 0.5);
    EXPECT_TRUE(best.form_closure) << "approach " << grasps.back().approach_deg;
    EXPECT_GT(best.epsilon_frictionless, 0.0);
    for (const Grasp& g : grasps) {
      const ClosureMetrics m = grasp_metrics(planner, p, g, 0.5);
      EXPECT_GE(m.epsilon, m.epsilon_frictionless) << "approach " << g.approach_deg;
      if (m.form_closure) {
        EXPECT_GT(m.epsilon, m.epsilon_frictionless) << g.approach_deg;
      }
    }
  }
}

// A disc has no first-order form closure: every frictionless contact force passes through its
// centre, so the wrenches have no torque (rank 2) and nothing resists a rotation about it. The
// fixture is a 256-gon, so a contact at the end of a facet gets the torque of its offset from
// the facet's midpoint, at most half a facet: λ|τ| <= λ · 0.37 mm, and ε without friction can
// be no larger. With friction the same grasps hold: ε > 0 at μ = 0.5.
TEST(Closure, DiscGraspsAreRankDeficientWithoutFrictionAndHoldWithIt) {
  const Polygon p = testing::disc(60);
  const double half_facet = 0.5 * norm(p[1] - p[0]);
  const Planner planner = coarse_planner(p);
  for (const Grasp& g : returned_grasps(planner)) {
    const ClosureMetrics m = grasp_metrics(planner, p, g, 0.5);
    double max_torque = 0;
    for (const WrenchContact& c : m.contacts)
      max_torque =
          std::max(max_torque, std::abs(m.torque_scale * cross(c.point - m.reference, c.normal)));
    EXPECT_LE(max_torque, m.torque_scale * half_facet + 1e-9) << "approach " << g.approach_deg;
    EXPECT_LE(m.epsilon_frictionless, max_torque) << "approach " << g.approach_deg;
    EXPECT_LT(m.epsilon_frictionless, 0.02) << "approach " << g.approach_deg;
    EXPECT_GT(m.epsilon, 0.05) << "approach " << g.approach_deg;
  }
}

// Up to 16 wrenches the frictionless hull is searched facet by facet; beyond, qhull builds it.
// Each contact three times over is the same hull through qhull: both must give the same epsilon.
TEST(Closure, TheFacetSearchOfAFewWrenchesAgreesWithQhull) {
  std::mt19937 rng(57);
  std::uniform_real_distribution<double> u(-1, 1);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 7;  // 2..8 contacts: 6..24 wrenches when tripled
    std::vector<WrenchContact> c, tripled;
    for (int k = 0; k < n; ++k) {
      const Vec2 p = {2 * u(rng), 2 * u(rng)};
      // Mostly toward the middle (a grasp), turned by up to ~70 degrees.
      const Vec2 normal =
          rotate(-1.0 * p + Vec2{0.3 * u(rng), 0.3 * u(rng)}, unit_deg(70 * u(rng)));
      c.push_back({p, normal, k % 6});
    }
    for (int r = 0; r < 3; ++r) tripled.insert(tripled.end(), c.begin(), c.end());
    if (3 * n <= 16) continue;  // both through the facet search: nothing to compare
    const Vec2 ref = {0.2 * u(rng), 0.2 * u(rng)};
    const double lambda = 0.5 + 0.5 * (u(rng) + 1);
    const ClosureMetrics few = metrics(c, ref, lambda, 0.0);
    const ClosureMetrics many = metrics(tripled, ref, lambda, 0.0);
    EXPECT_NEAR(few.epsilon_frictionless, many.epsilon_frictionless, 1e-9) << trial;
    EXPECT_EQ(few.form_closure, many.form_closure) << trial;
    EXPECT_EQ(few.epsilon, few.epsilon_frictionless) << trial;  // mu = 0: the same hull
    const auto quick = form_closure(c, ref, lambda);
    ASSERT_TRUE(quick.ok());
    EXPECT_EQ(*quick, few.form_closure) << trial;
    (few.form_closure ? closed : open) += 1;
  }
  // Both answers occur, or the comparison says little.
  EXPECT_GT(closed, 20);
  EXPECT_GT(open, 20);
}

TEST(Closure, FormClosureAloneRefusesWhatClosureMetricsRefuses) {
  EXPECT_FALSE(form_closure({{{1, 0}, {-1, 0}}}, {0, 0}, 1.0).ok());
  EXPECT_FALSE(form_closure(kFourContacts, {0, 0}, 0.0).ok());
  std::vector<WrenchContact> zero = kFourContacts;
  zero[2].normal = {0, 0};
  EXPECT_FALSE(form_closure(zero, {0, 0}, 1.0).ok());
  const auto yes = form_closure(kFourContacts, {0, 0}, 1.0);
  ASSERT_TRUE(yes.ok());
  EXPECT_TRUE(*yes);
}

}  // namespace
}  // namespace grasp
