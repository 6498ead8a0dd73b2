#include "grasp/core/outline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "shapes.h"

namespace grasp {
namespace {

/// The palm (80 mm) under a 20 x 20 square centred at the origin, its inner face `depth_mm`
/// inside the square's bottom edge, the square over palm s = [20, 40].
std::array<LinkFrame, kLinkCount> palm_under_square(double depth_mm) {
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 90;  // faces +y
  pose.palm = {-10, -10 + depth_mm};
  return place_links(hand, pose);
}

TEST(Outline, ContainsByEvenOdd) {
  const Outline o(testing::rectangle(20, 10));
  EXPECT_TRUE(o.contains({0, 0}));
  EXPECT_TRUE(o.contains({9.9, 4.9}));
  EXPECT_FALSE(o.contains({10.1, 0}));
  EXPECT_FALSE(o.contains({0, -5.1}));
  const Outline disc(testing::disc(60, 720));
  int inside = 0;
  for (int k = 0; k < 100; ++k) inside += disc.contains((29.0 * k / 100) * unit_deg(7.0 * k));
  EXPECT_EQ(inside, 100);
  EXPECT_FALSE(disc.contains({21.3, 21.3}));  // 30.1 mm from the centre
}

TEST(Outline, AFirmContactMeasuresTheFace) {
  const Outline o(testing::rectangle(20, 20));
  const Contacts c = measure_contacts(o, palm_under_square(1.0), 3.0, 0.25);
  ASSERT_TRUE(c[kPalm].has_value());
  const Contact& p = *c[kPalm];
  EXPECT_NEAR(p.center.x, 0.0, 1e-9);
  EXPECT_NEAR(p.center.y, -9.0, 1e-9);  // on the link's inner face
  EXPECT_NEAR(p.length_mm, 20.0, 1e-9);
  EXPECT_NEAR(p.l_mid_mm, 10.0, 1e-9);  // s_c = 30 on an 80 mm palm centred at s = 40
  EXPECT_NEAR(p.area_mm2, 20.0, 1e-9);
  EXPECT_NEAR(p.depth_mm, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.weight, 1.0);
  EXPECT_NEAR(p.s_begin_mm, 20.0, 1e-9);
  EXPECT_NEAR(p.s_end_mm, 40.0, 1e-9);
  for (int n : {0, 1, 2, 4, 5}) EXPECT_FALSE(c[static_cast<size_t>(n)].has_value()) << n;
  EXPECT_TRUE(touches_palm(c));
  EXPECT_FALSE(enveloping(c));
}

TEST(Outline, NoContactShallowerThanTheContactDepthAndARampToTwice) {
  const Outline o(testing::rectangle(20, 20));
  EXPECT_FALSE(measure_contacts(o, palm_under_square(0.2), 3.0, 0.25)[kPalm].has_value());
  EXPECT_FALSE(measure_contacts(o, palm_under_square(0.25), 3.0, 0.25)[kPalm].has_value());
  const auto half = measure_contacts(o, palm_under_square(0.375), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(half.has_value());
  EXPECT_NEAR(half->weight, 0.5, 1e-9);
  EXPECT_NEAR(half->length_mm, 10.0, 1e-9);  // 20 mm at weight 0.5
  EXPECT_NEAR(half->area_mm2, 20 * 0.375, 1e-9);
  const auto full = measure_contacts(o, palm_under_square(0.5), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(full.has_value());
  EXPECT_NEAR(full->weight, 1.0, 1e-9);
}

TEST(Outline, ATiltedEdgePressesOnlyWhereItIsDeep) {
  // The square turned by 2°: its bottom edge enters the palm's strip as a wedge, deep at one end.
  Polygon sq = testing::rectangle(20, 20);
  for (Vec2& v : sq) v = rotate(v, unit_deg(2.0));
  const Outline o(sq);
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 90;
  const double low = -10.0 * std::cos(2.0 * M_PI / 180) - 10.0 * std::sin(2.0 * M_PI / 180);
  pose.palm = {-10, low + 0.6};  // the lowest corner 0.6 mm inside the face
  const auto c = measure_contacts(o, place_links(hand, pose), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->depth_mm, 0.6, 1e-6);
  // Depth falls by tan 2° = 0.0349 per mm from the corner: w > 0 for 0.35 / 0.0349 = 10.0 mm.
  EXPECT_NEAR(c->s_end_mm - c->s_begin_mm, 0.35 / std::tan(2.0 * M_PI / 180), 0.05);
  EXPECT_LT(c->length_mm, 10.1);
  EXPECT_GT(c->length_mm, 5.0);
}

TEST(Outline, AnObjectThroughTheAxisFillsTheStrip) {
  const Outline o(testing::rectangle(20, 20));
  // The palm's axis 2 mm inside the square: the strip is full over the square's width.
  const auto c = measure_contacts(o, palm_under_square(5.0), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->depth_mm, 3.0, 1e-9);
  EXPECT_NEAR(c->area_mm2, 60.0, 1e-9);
  EXPECT_NEAR(c->length_mm, 20.0, 1e-9);
}

TEST(Outline, StripSegmentsCarryTheInwardNormal) {
  const Outline o(testing::rectangle(20, 20));
  const auto links = palm_under_square(1.0);
  const LinkFrame& f = links[kPalm];
  const auto segs = o.clip_to_strip(f.base, f.dir, f.normal, f.length_mm, 0.0, 3.0);
  ASSERT_FALSE(segs.empty());
  bool bottom = false;
  for (const StripSegment& g : segs) {
    if (std::abs(g.a.y - 1.0) < 1e-9 && std::abs(g.b.y - 1.0) < 1e-9) {
      bottom = true;
      EXPECT_NEAR(g.inward.x, 0.0, 1e-12);
      EXPECT_NEAR(g.inward.y, 1.0, 1e-12);  // into the square, along the palm's push
    }
  }
  EXPECT_TRUE(bottom);
}

/// clip_to_strip as a scan of every edge (the reference the edge indexes must agree with).
std::vector<StripSegment> clip_every_edge(const Polygon& poly, Vec2 base, Vec2 dir, Vec2 normal,
                                          double length, double t0, double t1) {
  std::vector<StripSegment> out;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec2 pa = poly[k], pb = poly[(k + 1) % poly.size()];
    Vec2 a{dot(pa - base, dir), dot(pa - base, normal)};
    const Vec2 d = Vec2{dot(pb - base, dir), dot(pb - base, normal)} - a;
    double lo = 0, hi = 1;
    const double p[4] = {-d.x, d.x, -d.y, d.y};
    const double q[4] = {a.x, length - a.x, a.y - t0, t1 - a.y};
    bool inside = true;
    for (int i = 0; i < 4 && inside; ++i) {
      if (p[i] == 0) {
        inside = q[i] >= 0;
      } else if (p[i] < 0) {
        lo = std::max(lo, q[i] / p[i]);
      } else {
        hi = std::min(hi, q[i] / p[i]);
      }
      inside = inside && lo <= hi;
    }
    if (!inside || norm(pb - pa) == 0) continue;
    const Vec2 b = a + hi * d;
    a = a + lo * d;
    out.push_back({{a.x, t1 - a.y}, {b.x, t1 - b.y}, {}});
  }
  return out;
}

void sort_segments(std::vector<StripSegment>& v) {
  std::sort(v.begin(), v.end(), [](const StripSegment& x, const StripSegment& y) {
    return std::tie(x.a.x, x.a.y, x.b.x, x.b.y) < std::tie(y.a.x, y.a.y, y.b.x, y.b.y);
  });
}

/// A star-shaped polygon of n vertices around the origin, radius in [r / 2, r].
Polygon wiggly(std::mt19937& rng, int n, double r) {
  std::uniform_real_distribution<double> radius(0.5 * r, r);
  Polygon p;
  for (int k = 0; k < n; ++k) p.push_back(radius(rng) * unit_deg(360.0 * k / n));
  return p;
}

TEST(Outline, TheEdgeIndexFindsWhatAScanOfEveryEdgeFinds) {
  std::mt19937 rng(23);
  std::vector<Polygon> shapes = {testing::rectangle(60, 3),
                                 testing::disc(60, 720),
                                 {{-30, -30}, {30, -29}, {-29, 30}},  // long diagonal edges
                                 wiggly(rng, 7, 40),
                                 wiggly(rng, 300, 30),
                                 wiggly(rng, 3000, 25)};
  std::uniform_real_distribution<double> at(-45, 45), angle(0, 360), len(0, 40), width(0, 4);
  for (size_t s = 0; s < shapes.size(); ++s) {
    SCOPED_TRACE(s);
    const Outline o(shapes[s]);
    for (int k = 0; k < 400; ++k) {
      const Vec2 base{at(rng), at(rng)};
      const Vec2 dir = unit_deg(k % 8 == 0 ? 90.0 * (k % 4) : angle(rng));  // some axis-aligned
      const Vec2 normal = rot90(dir);
      const double length = len(rng), t1 = k % 10 == 0 ? 0.0 : width(rng);
      std::vector<StripSegment> got = o.clip_to_strip(base, dir, normal, length, 0.0, t1);
      std::vector<StripSegment> want =
          clip_every_edge(shapes[s], base, dir, normal, length, 0.0, t1);
      sort_segments(got);
      sort_segments(want);
      ASSERT_EQ(got.size(), want.size()) << "strip " << k;
      for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_NEAR(got[i].a.x, want[i].a.x, 1e-9);
        EXPECT_NEAR(got[i].a.y, want[i].a.y, 1e-9);
        EXPECT_NEAR(got[i].b.x, want[i].b.x, 1e-9);
        EXPECT_NEAR(got[i].b.y, want[i].b.y, 1e-9);
      }
      // The axis: inside where the midpoints of its pieces are inside the polygon.
      const auto inside = o.inside_intervals(base, dir, normal, length, 0.0);
      for (int m = 0; m <= 50; ++m) {
        const double sm = length * (m + 0.5) / 51.0;
        const bool in_interval = std::any_of(
            inside.begin(), inside.end(), [&](const auto& iv) { return iv[0] < sm && sm < iv[1]; });
        const bool near_a_cut = std::any_of(inside.begin(), inside.end(), [&](const auto& iv) {
          return std::abs(iv[0] - sm) < 1e-6 || std::abs(iv[1] - sm) < 1e-6;
        });
        if (!near_a_cut) {
          EXPECT_EQ(in_interval, o.contains(base + sm * dir)) << "axis " << k;
        }
      }
    }
  }
}

/// A link's contact by brute force: the cross-section of the strip at each of many s, from the
/// crossings of every edge with the line across it, integrated by the midpoint rule.
struct SampledContact {
  double area = 0, w = 0, sw = 0, max_w = 0, depth = 0;
  double first = std::numeric_limits<double>::infinity(), last = -first;
};

SampledContact sample_contact(const Polygon& poly, const LinkFrame& f, double h, double delta,
                              int samples) {
  SampledContact out;
  const double ds = f.length_mm / samples;
  for (int i = 0; i < samples; ++i) {
    const double s = (i + 0.5) * ds;
    const Vec2 o = f.base + s * f.dir;  // the line o + t normal across the strip
    std::vector<double> t;
    for (size_t k = 0; k < poly.size(); ++k) {
      const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
      const double sa = dot(a - o, f.dir), sb = dot(b - o, f.dir);
      if ((sa > 0) == (sb > 0)) continue;
      const Vec2 x = a + (sa / (sa - sb)) * (b - a);
      t.push_back(dot(x - o, f.normal));
    }
    std::sort(t.begin(), t.end());
    // Inside between crossings 0-1, 2-3, ... (even-odd along the line).
    double measure = 0, nearest = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k + 1 < t.size(); k += 2) {
      const double lo = std::max(t[k], 0.0), hi = std::min(t[k + 1], h);
      if (hi <= lo) continue;
      measure += hi - lo;
      nearest = std::min(nearest, lo);  // t = 0 is the axis: the deepest point is nearest it
    }
    out.area += measure * ds;
    if (!std::isfinite(nearest)) continue;
    const double p = h - nearest;
    out.depth = std::max(out.depth, p);
    const double w = std::clamp(p / delta - 1.0, 0.0, 1.0);
    out.w += w * ds;
    out.sw += s * w * ds;
    out.max_w = std::max(out.max_w, w);
    if (w > 0) {
      out.first = std::min(out.first, s - 0.5 * ds);
      out.last = std::max(out.last, s + 0.5 * ds);
    }
  }
  // The deepest point is a vertex inside the strip when samples pass either side of its tip.
  for (const Vec2& v : poly) {
    const double s = dot(v - f.base, f.dir), t = dot(v - f.base, f.normal);
    if (s >= 0 && s <= f.length_mm && t >= 0 && t <= h) out.depth = std::max(out.depth, h - t);
  }
  out.max_w = std::max(out.max_w, std::clamp(out.depth / delta - 1.0, 0.0, 1.0));
  return out;
}

TEST(Outline, EveryContactNumberIsTheIntegralOfTheSampledProfile) {
  std::mt19937 rng(31);
  const std::vector<Polygon> shapes = {testing::disc(60, 720), wiggly(rng, 40, 30),
                                       wiggly(rng, 400, 30), testing::rectangle(40, 6)};
  std::uniform_real_distribution<double> at(-35, 35), angle(0, 360), len(5, 60);
  const double h = 3.0, delta = 0.25;
  constexpr int kSamples = 20000;
  int touching = 0;
  for (size_t s = 0; s < shapes.size(); ++s) {
    SCOPED_TRACE(s);
    const Outline o(shapes[s]);
    for (int k = 0; k < 40; ++k) {
      LinkFrame f;
      f.base = {at(rng), at(rng)};
      f.dir = unit_deg(angle(rng));
      f.normal = rot90(f.dir);
      f.length_mm = len(rng);
      std::array<LinkFrame, kLinkCount> links;
      links.fill(f);
      const auto c = measure_contacts(o, links, h, delta)[0];
      const SampledContact want = sample_contact(shapes[s], f, h, delta, kSamples);
      const double ds = f.length_mm / kSamples;
      if (!c) {
        // Untouched: nowhere deeper than δ by more than what one sample can miss.
        EXPECT_LT(want.max_w, 0.01) << "link " << k;
        continue;
      }
      ++touching;
      // The midpoint rule misses up to a sample's width where the profile jumps (an edge across
      // the link): a few ds of the strip's depth, or of w.
      EXPECT_NEAR(c->area_mm2, want.area, 4 * ds * h + 1e-3 * want.area) << "link " << k;
      EXPECT_NEAR(c->depth_mm, want.depth, 1e-3) << "link " << k;
      EXPECT_NEAR(c->weight, want.max_w, 4e-3) << "link " << k;
      EXPECT_NEAR(c->length_mm, want.w, 4 * ds + 1e-3 * want.w) << "link " << k;
      if (want.w > 0.05) {
        const Vec2 center = f.base + (want.sw / want.w) * f.dir + h * f.normal;
        EXPECT_NEAR(norm(c->center - center), 0.0, 4 * ds * f.length_mm / want.w + 1e-3)
            << "link " << k;
        EXPECT_NEAR(c->s_begin_mm, want.first, 2 * ds + 1e-3) << "link " << k;
        EXPECT_NEAR(c->s_end_mm, want.last, 2 * ds + 1e-3) << "link " << k;
      }
    }
  }
  EXPECT_GT(touching, 40);  // the comparison covers many contacts
}

}  // namespace
}  // namespace grasp
