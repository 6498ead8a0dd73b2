#include "grasp/core/obstacles.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grasp/core/search.h"
#include "shapes.h"

namespace grasp {
namespace {

using testing::rectangle;
using testing::thread_executor;

Polygon moved(Polygon p, Vec2 d) {
  for (Vec2& v : p) v = v + d;
  return p;
}

/// Whether any of a grid of points of the link's rectangle (both strips) lies inside poly: an
/// independent route to ObstacleSet::overlaps, sampled every 0.1 mm.
bool sampled_overlap(const LinkFrame& f, double h, const Polygon& poly) {
  auto inside = [&](Vec2 p) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Vec2 a = poly[i], b = poly[j];
      if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y))
        in = !in;
    }
    return in;
  };
  const int along = static_cast<int>(std::ceil(f.length_mm / 0.1));
  const int across = static_cast<int>(std::ceil(2 * h / 0.1));
  for (int s = 0; s <= along; ++s) {
    for (int t = 0; t <= across; ++t) {
      const Vec2 p =
          f.base + (f.length_mm * s / along) * f.dir + (-h + 2 * h * t / across) * f.normal;
      if (inside(p)) return true;
    }
  }
  return false;
}

TEST(ObstacleSet, OverlapIsExactForCrossingContainedAndApartShapes) {
  const ObstacleSet set({rectangle(10, 10)});
  const std::array<Vec2, 4> apart = {Vec2{6, -1}, Vec2{8, -1}, Vec2{8, 1}, Vec2{6, 1}};
  const std::array<Vec2, 4> crossing = {Vec2{4, -1}, Vec2{8, -1}, Vec2{8, 1}, Vec2{4, 1}};
  const std::array<Vec2, 4> inside = {Vec2{-1, -1}, Vec2{1, -1}, Vec2{1, 1}, Vec2{-1, 1}};
  const std::array<Vec2, 4> around = {Vec2{-9, -9}, Vec2{9, -9}, Vec2{9, 9}, Vec2{-9, 9}};
  const std::array<Vec2, 4> touching = {Vec2{5, -1}, Vec2{8, -1}, Vec2{8, 1}, Vec2{5, 1}};
  EXPECT_FALSE(set.overlaps(apart));
  EXPECT_TRUE(set.overlaps(crossing));
  EXPECT_TRUE(set.overlaps(inside));
  EXPECT_TRUE(set.overlaps(around));
  EXPECT_TRUE(set.overlaps(touching));  // closed sets
  EXPECT_FALSE(ObstacleSet().overlaps(inside));
}

TEST(ObstacleSet, LinkOverlapCoversBothStrips) {
  HandModel hand;
  HandPose pose;
  pose.palm = {0, 0};
  pose.palm_angle_deg = 90;  // palm inner face on the x axis facing +y, outer strip below it
  const auto links = place_links(hand, pose);
  const LinkFrame& palm = links[kPalm];
  // A thin bar just below the palm's inner surface, within its outer strip only.
  const Vec2 c = palm.center() - (0.5 * hand.strip_mm) * palm.normal;
  const Polygon bar = {c + Vec2{-5, -0.2}, c + Vec2{5, -0.2}, c + Vec2{5, 0.2}, c + Vec2{-5, 0.2}};
  EXPECT_TRUE(ObstacleSet({bar}).overlaps(palm));
  EXPECT_TRUE(sampled_overlap(palm, hand.strip_mm, bar));
  const Polygon beyond = moved(bar, (3.0 * hand.strip_mm) * palm.normal);
  EXPECT_FALSE(ObstacleSet({beyond}).overlaps(palm));
  EXPECT_FALSE(sampled_overlap(palm, hand.strip_mm, beyond));
}

TEST(PolygonMeetsDisc, EdgesInsideAndApart) {
  const Polygon sq = rectangle(10, 10);
  EXPECT_TRUE(polygon_meets_disc(sq, {0, 0}, 1));   // centre inside
  EXPECT_TRUE(polygon_meets_disc(sq, {8, 0}, 3));   // edge within reach
  EXPECT_FALSE(polygon_meets_disc(sq, {9, 0}, 3));  // 4 mm from the edge
}

TEST(RasterizeUnion, SumsDisjointPolygonsSaturatesOverlapAndClips) {
  RasterParams rp;
  const Polygon a = moved(rectangle(10, 10), {-20, 0});
  const Polygon b = moved(rectangle(10, 10), {20, 0});
  const Box wide{{-100, -100}, {100, 100}};
  auto ab = rasterize_union({a, b}, rp, wide);
  auto one = rasterize_union({a}, rp, wide);
  ASSERT_TRUE(ab.ok() && one.ok());
  EXPECT_EQ(ab->total(), 2 * one->total());
  EXPECT_EQ(one->total(), static_cast<int64_t>(100 / (0.5 * 0.5)) * kFull);
  auto twice = rasterize_union({a, a}, rp, wide);
  EXPECT_EQ(twice->total(), one->total());  // overlap saturates at kFull
  // A wall 1 km long clipped to the box: only the part within it is rasterised.
  const Polygon wall = {{-1e6, 30}, {1e6, 30}, {1e6, 40}, {-1e6, 40}};
  auto clipped = rasterize_union({wall}, rp, wide);
  ASSERT_TRUE(clipped.ok());
  EXPECT_LE(clipped->window.width, 2 * 100 / 0.5 + 4);
  EXPECT_GT(clipped->total(), 0);
  auto none = rasterize_union({moved(a, {500, 0})}, rp, wide);
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(none->total(), 0);
  EXPECT_EQ(none->at(0, 0), 0);
}

SearchResult search(const Polygon& object, const std::vector<Polygon>& obstacles) {
  PlanParams params;
  params.search.mode = SearchMode::kExhaustive;  // every approach: these tests read the curve
  auto pl = Planner::create(object, params, obstacles);
  EXPECT_TRUE(pl.ok()) << (pl.ok() ? "" : pl.error().message);
  auto r = pl->search(thread_executor(2));
  EXPECT_TRUE(r.ok());
  return std::move(r).value();
}

void expect_same(const SearchResult& a, const SearchResult& b) {
  ASSERT_EQ(a.curve.size(), b.curve.size());
  for (std::size_t k = 0; k < a.curve.size(); ++k) {
    EXPECT_EQ(a.curve[k].q, b.curve[k].q) << k;
    EXPECT_EQ(a.curve[k].feasible, b.curve[k].feasible) << k;
  }
  EXPECT_EQ(a.best.pose.palm, b.best.pose.palm);
}

std::vector<Grasp> grasps(const SearchResult& r) {
  std::vector<Grasp> out = {r.best};
  out.insert(out.end(), r.alternatives.begin(), r.alternatives.end());
  return out;
}

// An obstacle beyond the hand's reach changes nothing, bit for bit.
TEST(PlannerObstacles, FarObstacleLeavesThePlanAsItWas) {
  const Polygon rect = rectangle(60, 40);
  const Polygon far = moved(rectangle(10, 10), {400, 0});
  auto pl = Planner::create(rect, PlanParams{}, {far});
  ASSERT_TRUE(pl.ok());
  EXPECT_TRUE(pl->near_obstacles().empty());
  expect_same(search(rect, {}), search(rect, {far}));
}

// A wall beside the rectangle, on the side the free hand's palm takes: the best grasp still
// envelops the part and no grasp of the answer touches the wall (the fitted starts let the hand
// in between part and wall, where the flat open hand met the wall).
TEST(PlannerObstacles, WallBesideRectangleKeepsEveryGraspClearOfIt) {
  const Polygon rect = rectangle(60, 40);
  const SearchResult free = search(rect, {});
  ASSERT_TRUE(free.best.feasible);
  const double side = free.best.pose.palm.y < 0 ? -1.0 : 1.0;  // the palm's side of the part
  // 25 mm from the long face, 10 mm thick, 300 mm long.
  const Polygon wall = {{-150, side * 45}, {150, side * 45}, {150, side * 55}, {-150, side * 55}};
  const SearchResult walled = search(rect, {wall});
  ASSERT_TRUE(walled.best.feasible);
  EXPECT_TRUE(walled.best.enveloping);
  EXPECT_GT(walled.best.quality.q, 0.5);
  const HandModel hand;
  for (const Grasp& g : grasps(walled)) {
    for (const LinkFrame& f : place_links(hand, g.pose)) {
      EXPECT_FALSE(sampled_overlap(f, hand.strip_mm, wall)) << "approach " << g.approach_deg;
    }
  }
  // The wall took approaches away: those whose hand it blocks.
  auto feasible = [](const SearchResult& r) {
    int n = 0;
    for (const CurvePoint& c : r.curve) n += c.feasible;
    return n;
  };
  EXPECT_LT(feasible(walled), feasible(free) / 2);
}

// Starts that fit the free space: with a wall 15 mm off the long face the flat open hand meets
// it at every approach from that side, and without fitted starts (and without the free-space
// search) no enveloping grasp is left; with them the part is wrapped again.
TEST(PlannerObstacles, FittedStartsWrapAPartBesideACloseWall) {
  const Polygon rect = rectangle(60, 40);
  const Polygon wall = {{-150, 35}, {150, 35}, {150, 45}, {-150, 45}};
  PlanParams flat;
  flat.search.mode = SearchMode::kExhaustive;  // every approach: the test counts them
  flat.generator.fit_starts = false;
  flat.search.free_space.enabled = false;
  PlanParams fitted;
  fitted.search.mode = SearchMode::kExhaustive;
  fitted.search.free_space.enabled = false;
  auto before = plan_grasp(rect, flat, testing::thread_executor(2), {}, {wall});
  auto after = plan_grasp(rect, fitted, testing::thread_executor(2), {}, {wall});
  ASSERT_TRUE(before.ok() && after.ok());
  int fitted_feasible = 0, flat_feasible = 0;
  for (const CurvePoint& c : before->curve) flat_feasible += c.feasible;
  for (const CurvePoint& c : after->curve) fitted_feasible += c.feasible;
  EXPECT_GT(fitted_feasible, flat_feasible);
  EXPECT_TRUE(after->best.feasible && after->best.enveloping);
  for (const LinkFrame& f : place_links(HandModel{}, after->best.pose)) {
    EXPECT_FALSE(sampled_overlap(f, HandModel{}.strip_mm, wall));
  }
}

// The fitted start itself: where the flat open hand overlaps an obstacle, start_for gives a
// pre-shape clear of it, with every strip off the object and the obstacle.
TEST(PlannerObstacles, FittedStartIsClearWhereTheFlatStartIsNot) {
  const Polygon rect = rectangle(60, 40);
  const Polygon wall = {{-150, 35}, {150, 35}, {150, 45}, {-150, 45}};
  auto pl = Planner::create(rect, PlanParams{}, {wall});
  ASSERT_TRUE(pl.ok());
  const GraspGenerator& gen = pl->generator();
  int fitted = 0;
  for (double a = 0; a < 360; a += 15) {
    const HandPose flat = gen.start_pose(a);
    const HandPose start = gen.start_for(a);
    if (gen.clear_of_obstacles(place_links(HandModel{}, flat))) {
      EXPECT_EQ(start.palm.x, flat.palm.x);
      EXPECT_EQ(start.palm.y, flat.palm.y);
      continue;
    }
    if (!gen.fitted_start(a)) continue;
    ++fitted;
    EXPECT_TRUE(gen.clear_of_obstacles(place_links(HandModel{}, start))) << a;
    EXPECT_TRUE(gen.feasible(start)) << a;
    EXPECT_LE(norm(start.palm), gen.start_distance_mm() + 1e-9) << a;
  }
  EXPECT_GT(fitted, 0);
}

// The free-space search runs in either search mode: the fast default chooses among fewer
// approaches, and the search must still follow that choice where it is poor.
TEST(PlannerObstacles, FreeSpaceSearchRunsInEitherSearchMode) {
  const Polygon rect = rectangle(60, 40);
  const std::vector<Polygon> walls = {{{-150, 35}, {150, 35}, {150, 45}, {-150, 45}}};
  for (const SearchMode mode : {SearchMode::kFast, SearchMode::kExhaustive}) {
    PlanParams pp;
    pp.search.mode = mode;
    pp.search.free_space.below_q = 1.0;  // whatever the sweep found
    pp.search.free_space.samples = 60;
    auto r = plan_grasp(rect, pp, thread_executor(2), {}, walls);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->free_space.ran) << search_mode_name(mode);
    EXPECT_EQ(r->free_space.sampled, 60) << search_mode_name(mode);
  }
}

// The free-space search (forced here with below_q 1): deterministic for any thread count, it
// says what it did, and every grasp it adds is feasible (clear of the walls) and its own.
TEST(PlannerObstacles, FreeSpaceSearchIsDeterministicAndSaysWhatItDid) {
  const Polygon rect = rectangle(60, 40);
  const std::vector<Polygon> walls = {{{-150, 35}, {150, 35}, {150, 45}, {-150, 45}}};
  PlanParams pp;
  pp.search.step_deg = 4;
  pp.search.free_space.below_q = 1.0;
  pp.search.free_space.samples = 120;
  auto one = plan_grasp(rect, pp, thread_executor(1), {}, walls);
  auto two = plan_grasp(rect, pp, thread_executor(2), {}, walls);
  ASSERT_TRUE(one.ok() && two.ok());
  const FreeSpaceReport& r = one->free_space;
  EXPECT_TRUE(r.ran);
  EXPECT_EQ(r.sampled, 120);
  EXPECT_GT(r.runs, 0);
  EXPECT_LE(r.runs, r.sampled);
  EXPECT_LE(r.enveloping, r.runs);
  EXPECT_EQ(r.refined, std::min(r.enveloping, pp.search.free_space.refine_grasps));
  EXPECT_EQ(two->free_space.runs, r.runs);
  EXPECT_EQ(two->free_space.enveloping, r.enveloping);
  EXPECT_EQ(one->best.pose.palm.x, two->best.pose.palm.x);
  EXPECT_EQ(one->best.pose.palm.y, two->best.pose.palm.y);
  EXPECT_EQ(one->best.quality.q, two->best.quality.q);
  EXPECT_EQ(one->best.from_free_space, two->best.from_free_space);
  for (const Grasp* g : {&one->best}) {
    EXPECT_TRUE(g->feasible);
    for (const LinkFrame& f : place_links(HandModel{}, g->pose)) {
      for (const Polygon& w : walls) EXPECT_FALSE(sampled_overlap(f, HandModel{}.strip_mm, w));
    }
  }
  // Off, it does not run, and without obstacles it never does.
  pp.search.free_space.enabled = false;
  auto off = plan_grasp(rect, pp, thread_executor(2), {}, walls);
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->free_space.ran);
  pp.search.free_space.enabled = true;
  auto alone = plan_grasp(rect, pp, thread_executor(2));
  ASSERT_TRUE(alone.ok());
  EXPECT_FALSE(alone->free_space.ran);
}

// A stop that fires within the free-space search (the last stage) cancels the search.
TEST(PlannerObstacles, StopInTheFreeSpaceSearchCancels) {
  const Polygon rect = rectangle(60, 40);
  const std::vector<Polygon> walls = {{{-150, 35}, {150, 35}, {150, 45}, {-150, 45}}};
  PlanParams pp;
  pp.search.step_deg = 6;
  pp.search.free_space.below_q = 1.0;
  pp.search.free_space.samples = 60;
  pp.search.refine.enabled = false;
  auto pl = Planner::create(rect, pp, walls);
  ASSERT_TRUE(pl.ok());
  int calls = 0;
  auto full = pl->search(serial_executor(), [&] {
    ++calls;
    return false;
  });
  ASSERT_TRUE(full.ok());
  ASSERT_TRUE(full->free_space.ran);
  const int fire_at = calls - 3;  // the free-space search asks last: each draw, run
  int seen = 0;
  auto stopped = pl->search(serial_executor(), [&] { return ++seen >= fire_at; });
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.error().code, ErrorCode::kCancelled);
  EXPECT_NE(stopped.error().message.find("free-space"), std::string::npos)
      << stopped.error().message;
}

// Walls hugging the part 1 mm away and 300 mm thick: no pose within reach clears them.
TEST(PlannerObstacles, NoRoomGivesEveryGraspInfeasible) {
  const Polygon rect = rectangle(60, 40);
  const double k = 1, t = 300;
  const std::vector<Polygon> walls = {
      {{-30 - k - t, 20 + k},
       {30 + k + t, 20 + k},
       {30 + k + t, 20 + k + t},
       {-30 - k - t, 20 + k + t}},
      {{-30 - k - t, -20 - k - t},
       {30 + k + t, -20 - k - t},
       {30 + k + t, -20 - k},
       {-30 - k - t, -20 - k}},
      {{30 + k, -20 - k}, {30 + k + t, -20 - k}, {30 + k + t, 20 + k}, {30 + k, 20 + k}},
      {{-30 - k - t, -20 - k}, {-30 - k, -20 - k}, {-30 - k, 20 + k}, {-30 - k - t, 20 + k}}};
  const SearchResult r = search(rect, walls);
  for (const CurvePoint& c : r.curve) EXPECT_FALSE(c.feasible) << c.approach_deg;
  EXPECT_FALSE(r.best.feasible);
  EXPECT_TRUE(r.alternatives.empty());
}

TEST(PlannerObstacles, InvalidObstacleIsRefusedByIndex) {
  auto pl = Planner::create(rectangle(60, 40), PlanParams{}, {rectangle(5, 5), {{0, 0}, {1, 1}}});
  ASSERT_FALSE(pl.ok());
  EXPECT_EQ(pl.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(pl.error().message.find("obstacle 1"), std::string::npos);
}

// The one feasibility rule: evaluate() of a pose through an obstacle is infeasible though no
// object lies in any outer strip.
TEST(PlannerObstacles, EvaluateRejectsAPoseThroughAnObstacle) {
  const Polygon rect = rectangle(60, 40);
  auto free = Planner::create(rect, PlanParams{});
  const Grasp best = free->search(thread_executor(2))->best;
  ASSERT_TRUE(free->evaluate(best.pose).feasible);
  const auto links = place_links(HandModel{}, best.pose);
  const Vec2 c = links[kPalm].center() - 3.0 * links[kPalm].normal;  // behind the palm
  const Polygon block = moved(rectangle(4, 4), c);
  auto blocked = Planner::create(rect, PlanParams{}, {block});
  ASSERT_TRUE(blocked.ok());
  EXPECT_FALSE(blocked->evaluate(best.pose).feasible);
}

}  // namespace
}  // namespace grasp

namespace grasp {
namespace {

// The refinement stage scores with the same feasibility rule: with a wall beside the part, a
// search that refines and Planner::refine keep every refined grasp off the wall.
TEST(PlannerObstacles, RefinedGraspsRespectObstacles) {
  const Polygon rect = rectangle(60, 40);
  PlanParams pp;
  pp.search.refine.enabled = true;
  pp.search.step_deg = 5;
  // Closest to the best grasp's outer palm face without touching it: refinement is tempted
  // across it.
  auto free = Planner::create(rect, pp);
  ASSERT_TRUE(free.ok());
  const Grasp fb = free->search(thread_executor(2))->best;
  const auto fl = place_links(pp.hand, fb.pose);
  const Vec2 back = fl[kPalm].center() - (pp.hand.strip_mm + 0.05) * fl[kPalm].normal;
  const Vec2 along = fl[kPalm].dir, out = -1.0 * fl[kPalm].normal;
  const Polygon wall = {back - 200.0 * along, back + 200.0 * along,
                        back + 200.0 * along + 10.0 * out, back - 200.0 * along + 10.0 * out};
  auto walled = Planner::create(rect, pp, {wall});
  ASSERT_TRUE(walled.ok());
  ASSERT_TRUE(walled->evaluate(fb.pose).feasible) << "the wall clears the unrefined grasp";
  const Grasp refined = walled->refine(fb);
  EXPECT_TRUE(refined.refinement.refined);
  EXPECT_TRUE(refined.feasible);
  for (const LinkFrame& f : place_links(pp.hand, refined.pose)) {
    EXPECT_FALSE(sampled_overlap(f, pp.hand.strip_mm, wall)) << "refined";
  }
  auto r = walled->search(thread_executor(2));
  ASSERT_TRUE(r.ok());
  for (const Grasp& g : grasps(*r)) {
    if (!g.feasible) continue;
    for (const LinkFrame& f : place_links(pp.hand, g.pose)) {
      EXPECT_FALSE(sampled_overlap(f, pp.hand.strip_mm, wall)) << "approach " << g.approach_deg;
    }
  }
}

}  // namespace
}  // namespace grasp
