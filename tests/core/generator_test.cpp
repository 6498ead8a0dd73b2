#include "grasp/core/generator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shapes.h"

namespace grasp {
namespace {

using testing::random_blob;

HandPose random_pose(std::mt19937& rng, double radius, const HandModel& hand) {
  std::uniform_real_distribution<double> ang(0, 360), u(0, 1);
  HandPose pose;
  pose.palm_angle_deg = ang(rng);
  const Vec2 d = unit_deg(pose.palm_angle_deg);
  pose.palm = -(radius - 6 + 14 * u(rng)) * d + (20 * (u(rng) - 0.5)) * rot90(d);
  for (int n : kJoints) {
    const auto k = static_cast<size_t>(n);
    pose.joint_deg[k] =
        hand.joint_min_deg[k] + u(rng) * (hand.joint_max_deg[k] - hand.joint_min_deg[k]);
  }
  return pose;
}

// The fast counter must reproduce the literal histogram (full images O, M, O + M, histogram)
// exactly, on area-coverage and binary images.
TEST(Generator, FastCountsEqualLiteralHistogramOn500RandomPoses) {
  std::mt19937 rng(2012);
  HandModel hand;
  int poses = 0, touching = 0, outer_hit = 0;
  for (Coverage cov : {Coverage::kArea, Coverage::kBinary}) {
    for (int shape = 0; shape < 5; ++shape) {
      const double r = std::uniform_real_distribution<double>(15, 35)(rng);
      const Polygon poly = random_blob(rng, r);
      RasterParams rp;
      rp.coverage = cov;
      auto img = rasterize(poly, rp);
      const Outline outline(poly);
      ASSERT_TRUE(img.ok());
      const double radius = max_radius(poly, {0, 0});
      GraspGenerator gen(*img, outline, radius, hand, {}, {});
      auto fast = make_counter(Implementation::kFast, *img, gen.canvas_half_mm());
      auto literal = make_counter(Implementation::kLiteral, *img, gen.canvas_half_mm());
      for (int k = 0; k < 50; ++k, ++poses) {
        const auto links = place_links(hand, random_pose(rng, radius, hand));
        Histogram hf, hl;
        fast->count(links, hf);
        literal->count(links, hl);
        for (int m = 2; m < kHistogramSize; ++m) {
          ASSERT_EQ(hf[static_cast<size_t>(m)], hl[static_cast<size_t>(m)])
              << "pose " << poses << " bin " << m;
        }
        // The generator's path (object pixels only, empty blocks of lines skipped) agrees too.
        Histogram hforces;
        fast->count_forces(links, hforces);
        for (int n = 0; n < kLinkCount; ++n) {
          for (int m : {label_inner(n) + 1, label_outer(n) + 1}) {
            ASSERT_EQ(hforces[static_cast<size_t>(m)], hl[static_cast<size_t>(m)])
                << "pose " << poses << " bin " << m;
          }
        }
        // The feasibility test's path: no object in any outer strip, as count() says.
        bool clear = true;
        for (int n = 0; n < kLinkCount; ++n)
          clear = clear && hl[static_cast<size_t>(label_outer(n) + 1)] == 0;
        ASSERT_EQ(fast->outer_clear(links), clear) << "pose " << poses;
        ASSERT_EQ(literal->outer_clear(links), clear) << "pose " << poses;
        outer_hit += clear ? 0 : 1;
        for (int n = 0; n < kLinkCount; ++n) {
          if (hf[static_cast<size_t>(label_inner(n) + 1)] > 0) {
            ++touching;
            break;
          }
        }
      }
    }
  }
  EXPECT_EQ(poses, 500);
  EXPECT_GT(touching, 150);  // the poses exercise overlap, not just empty strips
  EXPECT_GT(outer_hit, 50);  // and outer strips with object as well as without
}

TEST(Generator, StripPixelCountsMatchStripArea) {
  auto img = rasterize(testing::disc(40), {});
  ASSERT_TRUE(img.ok());
  HandModel hand;
  auto fast = make_counter(Implementation::kFast, *img, 200);
  HandPose pose;
  pose.palm_angle_deg = 17;
  pose.palm = {-60, -20};
  Histogram h;
  fast->count(place_links(hand, pose), h);
  for (int n = 0; n < kLinkCount; ++n) {
    const double px = static_cast<double>(h[static_cast<size_t>(label_inner(n))] +
                                          h[static_cast<size_t>(label_inner(n) + 1)]) /
                      kFull;
    const double expected = hand.length(n) * hand.strip_mm / 0.25;  // mm^2 / (0.5 mm)^2
    EXPECT_NEAR(px, expected, 2 * (hand.length(n) + hand.strip_mm) / 0.5) << n;
  }
}

class GeneratorRuns : public ::testing::TestWithParam<int> {};

TEST_P(GeneratorRuns, LimitsHoldNoNaNAndTheLoopStopsWithinItsCap) {
  std::mt19937 rng(static_cast<unsigned>(GetParam()));
  const Polygon poly = random_blob(rng, 28);
  auto img = rasterize(poly, {});
  const Outline outline(poly);
  ASSERT_TRUE(img.ok());
  HandModel hand;
  GeneratorParams gp;
  GraspGenerator gen(*img, outline, max_radius(poly, {0, 0}), hand, gp, {});
  for (double a = 0; a < 360; a += 45) {
    const Grasp g = gen.run(a + GetParam());
    EXPECT_LE(g.iterations, gp.max_iterations + gp.feasibility_iterations + 1);
    EXPECT_GT(g.iterations, 0);
    for (int n : kJoints) {
      const auto k = static_cast<size_t>(n);
      EXPECT_TRUE(std::isfinite(g.pose.joint_deg[k]));
      EXPECT_GE(g.pose.joint_deg[k], hand.joint_min_deg[k]);
      EXPECT_LE(g.pose.joint_deg[k], hand.joint_max_deg[k]);
    }
    EXPECT_TRUE(std::isfinite(g.pose.palm.x) && std::isfinite(g.pose.palm.y));
    EXPECT_LE(norm(g.pose.palm), gen.start_distance_mm() + 1e-9);
    EXPECT_TRUE(std::isfinite(g.quality.q));
    EXPECT_GE(g.quality.q, 0.0);
    EXPECT_LE(g.quality.q, 1.0);
    EXPECT_EQ(g.approach_deg, a + GetParam());
    EXPECT_EQ(g.pose.palm_angle_deg, a + GetParam());
    // Feasible means exactly: no object pixel in any outer strip.
    Histogram h;
    gen.histogram(g.pose, h);
    bool clear = true;
    for (int n = 0; n < kLinkCount; ++n)
      clear = clear && h[static_cast<size_t>(label_outer(n) + 1)] == 0;
    EXPECT_EQ(g.feasible, clear);
  }
}
INSTANTIATE_TEST_SUITE_P(Seeds, GeneratorRuns, ::testing::Values(1, 2, 3));

TEST(Generator, LiteralAndFastFollowTheSameTrajectory) {
  const Polygon poly = testing::half_disc(60);
  RasterParams rp;
  rp.resolution_mm = 1.0;
  Polygon centred;
  const Vec2 c = area_centroid(poly);
  for (Vec2 p : poly) centred.push_back(p - c);
  auto img = rasterize(centred, rp);
  const Outline outline(centred);
  ASSERT_TRUE(img.ok());
  HandModel hand;
  GeneratorParams fast_p, literal_p;
  literal_p.implementation = Implementation::kLiteral;
  const double r = max_radius(centred, {0, 0});
  GraspGenerator fast(*img, outline, r, hand, fast_p, {}),
      literal(*img, outline, r, hand, literal_p, {});
  for (double a : {0.0, 95.0, 200.0}) {
    const Grasp f = fast.run(a), l = literal.run(a);
    EXPECT_EQ(f.iterations, l.iterations);
    EXPECT_EQ(f.quality.q, l.quality.q);
    EXPECT_EQ(f.pose.palm, l.pose.palm);
    EXPECT_EQ(f.pose.joint_deg, l.pose.joint_deg);
  }
}

TEST(Generator, FeasibleGraspsKeepTheObjectOutOfEveryOuterStrip) {
  const Polygon poly = testing::ellipse(70, 45);
  auto img = rasterize(poly, {});
  const Outline outline(poly);
  ASSERT_TRUE(img.ok());
  GraspGenerator gen(*img, outline, max_radius(poly, {0, 0}), HandModel{}, {}, {});
  int feasible = 0;
  for (double a = 0; a < 360; a += 30) feasible += gen.run(a).feasible ? 1 : 0;
  EXPECT_EQ(feasible, 12);
}

TEST(Generator, ParamsValidate) {
  GeneratorParams gp;
  EXPECT_FALSE(gp.validate().has_value());
  gp.alpha = 20;  // not << beta
  gp.beta = 10;
  EXPECT_TRUE(gp.validate().has_value());
  gp = {};
  gp.max_iterations = 0;
  EXPECT_TRUE(gp.validate().has_value());
  gp = {};
  gp.gamma = NAN;
  EXPECT_TRUE(gp.validate().has_value());
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

// Eqs (9)-(12) by hand on the first iteration from the start pose, where no strip touches:
// F(A_n) = (L_n h / r^2) / (L_n / r) = h / r = 6, F(B_n) = 0. Every joint steps α·6 = 1.5°, the
// palm λ·6 = 1.5 mm along its normal (t3). The step caps are lifted to see the raw equations.
GeneratorParams one_raw_step() {
  GeneratorParams gp;
  gp.max_iterations = 1;
  gp.min_iterations = 0;
  gp.feasibility_iterations = 0;
  gp.max_step_fraction = gp.contact_step_fraction = gp.approach_fraction = 10;
  gp.free_speedup = 1;
  gp.advance_rounds = 0;  // the equations' own step, not the advancement of free parts
  return gp;
}

TEST(GeneratorEquations, FirstStepFromTheOpenHandByHand) {
  auto img = rasterize(testing::disc(40), {});
  const Outline outline(testing::disc(40));
  ASSERT_TRUE(img.ok());
  GraspGenerator gen(*img, outline, 20.0, HandModel{}, one_raw_step(), {});
  const Grasp g = gen.run(0);
  for (int n : kJoints) EXPECT_NEAR(g.pose.joint_deg[static_cast<size_t>(n)], 1.5, 1e-12) << n;
  EXPECT_NEAR(norm(g.pose.palm), gen.start_distance_mm() - 1.5, 1e-12);
  EXPECT_EQ(g.iterations, 1);
}

// Eq. (11): what θ0 cannot absorb (its limit is [0, 0]) passes to θ1.
TEST(GeneratorEquations, ResidualOfASaturatedJointPassesTowardThePalm) {
  auto img = rasterize(testing::disc(40), {});
  const Outline outline(testing::disc(40));
  ASSERT_TRUE(img.ok());
  HandModel hand;
  hand.joint_max_deg[0] = 0;
  GraspGenerator gen(*img, outline, 20.0, hand, one_raw_step(), {});
  const Grasp g = gen.run(0);
  EXPECT_EQ(g.pose.joint_deg[0], 0.0);
  EXPECT_NEAR(g.pose.joint_deg[1], 3.0, 1e-12);  // own 1.5° + 1.5° passed on
  EXPECT_NEAR(g.pose.joint_deg[2], 1.5, 1e-12);
  EXPECT_NEAR(g.pose.joint_deg[4], 1.5, 1e-12);
}

// Eq. (12): residuals at θ2 and θ5 move the palm along links 2 and 5's inner normals, γ per degree.
TEST(GeneratorEquations, ResidualAtThePalmJointMovesThePalm) {
  auto img = rasterize(testing::disc(40), {});
  const Outline outline(testing::disc(40));
  ASSERT_TRUE(img.ok());
  HandModel hand;
  for (int n : kJoints) hand.joint_max_deg[static_cast<size_t>(n)] = 0;  // nothing can flex
  GeneratorParams gp = one_raw_step();
  gp.lambda = 0;  // isolate t2 and t5
  GraspGenerator gen(*img, outline, 20.0, hand, gp, {});
  const HandPose start = gen.start_pose(90);  // palm faces +y; flat hand: every normal is +y
  const Grasp g = gen.run(90);
  // Index residual 3 x 1.5° = 4.5°, thumb 2 x 1.5° = 3°: t = 0.4 mm/deg x 7.5° = 3 mm along +y.
  EXPECT_NEAR(g.pose.palm.x - start.palm.x, 0.0, 1e-12);
  EXPECT_NEAR(g.pose.palm.y - start.palm.y, 3.0, 1e-12);
}

// The step cap: without the advancement of free parts, no point of the hand moves more than
// 0.5 h in one iteration.
TEST(GeneratorEquations, TheFirstStepIsCappedAtHalfAStrip) {
  auto img = rasterize(testing::disc(40), {});
  const Outline outline(testing::disc(40));
  ASSERT_TRUE(img.ok());
  HandModel hand;
  GeneratorParams gp = one_raw_step();
  gp.max_step_fraction = 0.5;
  gp.contact_step_fraction = 0.2;
  gp.approach_fraction = 0.2;
  GraspGenerator gen(*img, outline, 20.0, hand, gp, {});
  const HandPose start = gen.start_pose(0);
  const Grasp g = gen.run(0);
  const auto before = place_links(hand, start), after = place_links(hand, g.pose);
  double moved = 0;
  for (int n = 0; n < kLinkCount; ++n) {
    for (int k = 0; k < 4; ++k) {
      moved = std::max(moved, norm(after[static_cast<size_t>(n)].inner[static_cast<size_t>(k)] -
                                   before[static_cast<size_t>(n)].inner[static_cast<size_t>(k)]));
    }
  }
  EXPECT_GT(moved, 0.1);
  EXPECT_LE(moved, 0.5 * hand.strip_mm + 1e-9);
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

// The advancement of free parts (GeneratorParams::advance_rounds): from the open hand, one
// iteration moves the hand many step caps closer, yet leaves every strip, inner and outer, clear
// of the object (it stops a contact cap short of it), at every approach of three shapes.
TEST(GeneratorEquations, FreePartsAdvanceToNearContactWithoutOverlap) {
  const std::pair<const char*, Polygon> shapes[] = {{"disc_60", testing::disc(60)},
                                                    {"rectangle_70x50", testing::rectangle(70, 50)},
                                                    {"triangle_70", testing::triangle(70)}};
  HandModel hand;
  for (const auto& [name, poly] : shapes) {
    auto img = rasterize(poly, {});
    ASSERT_TRUE(img.ok());
    const Outline outline(poly);
    double radius = 0;
    for (const Vec2& v : poly) radius = std::max(radius, norm(v));
    GeneratorParams gp;
    gp.max_iterations = 1;
    gp.min_iterations = 0;
    gp.feasibility_iterations = 0;
    gp.advance_rounds = 4;
    GraspGenerator advancing(*img, outline, radius, hand, gp, {});
    gp.advance_rounds = 0;
    GraspGenerator capped(*img, outline, radius, hand, gp, {});
    for (double angle = 0; angle < 360; angle += 30) {
      SCOPED_TRACE(std::string(name) + " at " + std::to_string(angle));
      const HandPose start = advancing.start_pose(angle);
      auto travel = [&](const HandPose& p) {
        const auto a = place_links(hand, start), b = place_links(hand, p);
        double moved = 0;
        for (int n = 0; n < kLinkCount; ++n) {
          for (int k = 0; k < 4; ++k) {
            moved = std::max(moved, norm(b[static_cast<size_t>(n)].inner[static_cast<size_t>(k)] -
                                         a[static_cast<size_t>(n)].inner[static_cast<size_t>(k)]));
          }
        }
        return moved;
      };
      const Grasp g = advancing.run(angle);
      Histogram h{};
      advancing.histogram(g.pose, h);
      for (int n = 0; n < kLinkCount; ++n) {
        EXPECT_EQ(h[static_cast<size_t>(label_inner(n) + 1)], 0) << "link " << n;
        EXPECT_EQ(h[static_cast<size_t>(label_outer(n) + 1)], 0) << "link " << n;
      }
      EXPECT_GT(travel(g.pose), 3 * travel(capped.run(angle).pose));
    }
  }
}

}  // namespace
}  // namespace grasp
