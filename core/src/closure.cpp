#include "grasp/core/closure.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace grasp {
namespace {

struct Hull {
  bool ok = false;        ///< qhull built a full-dimensional hull
  double min_offset = 0;  ///< smallest distance from the origin to a facet plane (signed)
  double volume = 0;
};

/// Convex hull of 3-D points by qhull (reentrant API, messages captured in memory).
Hull hull3(std::vector<double> points) {
  Hull out;
  const int n = static_cast<int>(points.size() / 3);
  if (n < 4) return out;  // fewer than 4 points never span R^3 positively
  char buffer[4096];
  FILE* err = fmemopen(buffer, sizeof buffer, "w");
  if (err == nullptr) return out;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  QHULL_LIB_CHECK
  qh_zero(qh, err);
  char options[] = "qhull Qt FA";
  const int exit_code = qh_new_qhull(qh, 3, n, points.data(), False, options, nullptr, err);
  if (exit_code == 0) {
    out.ok = true;
    out.min_offset = std::numeric_limits<double>::infinity();
    facetT* facet;
    FORALLfacets {
      out.min_offset = std::min(out.min_offset, -facet->offset);
    }
    out.volume = qh->totvol;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(err);
  return out;
}

void push_wrench(std::vector<double>& w, Vec2 p, Vec2 f, Vec2 ref, double lambda) {
  w.push_back(f.x);
  w.push_back(f.y);
  w.push_back(lambda * cross(p - ref, f));
}

constexpr double kInside = 1e-12;

/// ε of a hull: the distance to its nearest facet when the origin is strictly inside, else 0.
double epsilon_of(const Hull& h) {
  return h.ok && h.min_offset > kInside ? h.min_offset : 0.0;
}

/// Up to this many points, small_hull_epsilon finds the facets itself (every plane through three of
/// the points with all the others on one side); beyond, qhull does.
constexpr std::size_t kSmallHull = 16;

struct V3 {
  double x, y, z;
};
V3 sub(const V3& a, const V3& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
double dot3(const V3& a, const V3& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross3(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// epsilon_of(hull3(points)) for a few points, without qhull's set-up (which costs more than
/// the hull of the dozen wrenches a hand makes). A facet's plane passes through three of the
/// points with every other on one side (within a rounding tolerance); the smallest distance from
/// the origin to such a plane, measured toward the inside, is the hull's. A flat set has its
/// plane with points on both sides within the tolerance: both orientations count, and one puts
/// the origin outside or on it (0).
double small_hull_epsilon(const std::vector<double>& points) {
  const std::size_t n = points.size() / 3;
  if (n < 4) return 0.0;
  std::array<V3, kSmallHull> p{};
  double scale = 0;
  for (std::size_t k = 0; k < n; ++k) {
    p[k] = {points[3 * k], points[3 * k + 1], points[3 * k + 2]};
    scale = std::max({scale, std::abs(p[k].x), std::abs(p[k].y), std::abs(p[k].z)});
  }
  if (!(scale > 0)) return 0.0;
  const double tol = 1e-10 * scale;
  double best = std::numeric_limits<double>::infinity();
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        V3 normal = cross3(sub(p[j], p[i]), sub(p[k], p[i]));
        const double len = std::sqrt(dot3(normal, normal));
        if (!(len > 1e-9 * scale * scale)) continue;  // the three lie on a line
        normal = {normal.x / len, normal.y / len, normal.z / len};
        const double d = dot3(normal, p[i]);
        bool below = true, above = true;  // every point on the plane's negative (positive) side
        for (std::size_t m = 0; m < n && (below || above); ++m) {
          const double h = dot3(normal, p[m]) - d;
          below = below && h <= tol;
          above = above && h >= -tol;
        }
        // Outward normal +normal (points below): the origin is d inside; -normal: -d.
        if (below) best = std::min(best, d);
        if (above) best = std::min(best, -d);
        any = any || below || above;
      }
    }
  }
  return any && best > kInside ? best : 0.0;
}

/// The frictionless ε of wrench points: small_hull_epsilon for a few, qhull's hull beyond.
double wrench_epsilon(const std::vector<double>& points) {
  if (points.size() / 3 <= kSmallHull) return small_hull_epsilon(points);
  return epsilon_of(hull3(points));
}

/// What closure_metrics and form_closure refuse, with what to fix.
MaybeError check_contacts(const std::vector<WrenchContact>& contacts, Vec2 reference,
                          double torque_scale) {
  if (contacts.size() < 2) {
    return Error{ErrorCode::kInvalidArgument,
                 "closure needs at least 2 contacts, got " + std::to_string(contacts.size())};
  }
  if (!std::isfinite(torque_scale) || torque_scale <= 0) {
    return Error{ErrorCode::kInvalidArgument, "torque_scale must be a positive number (1/mm)"};
  }
  if (!std::isfinite(reference.x) || !std::isfinite(reference.y)) {
    return Error{ErrorCode::kInvalidArgument, "reference must be a finite point"};
  }
  for (size_t k = 0; k < contacts.size(); ++k) {
    const WrenchContact& c = contacts[k];
    const double len = norm(c.normal);
    if (!std::isfinite(c.point.x) || !std::isfinite(c.point.y) || !std::isfinite(len) ||
        len < 1e-12) {
      return Error{ErrorCode::kInvalidArgument,
                   "contact " + std::to_string(k) +
                       " needs a finite point and a non-zero finite inward normal"};
    }
  }
  return std::nullopt;
}

}  // namespace

Result<ClosureMetrics> closure_metrics(const std::vector<WrenchContact>& contacts, Vec2 reference,
                                       double torque_scale, double mu) {
  if (auto e = check_contacts(contacts, reference, torque_scale)) return *e;
  if (!std::isfinite(mu) || mu < 0 || mu > 100) {
    return Error{ErrorCode::kInvalidArgument, "mu must be within [0, 100]"};
  }
  ClosureMetrics m;
  m.mu = mu;
  m.torque_scale = torque_scale;
  m.reference = reference;
  std::vector<double> frictionless, cone;
  for (const WrenchContact& c : contacts) {
    const Vec2 n = (1.0 / norm(c.normal)) * c.normal, t = rot90(n);
    m.contacts.push_back({c.point, n, c.link});
    push_wrench(frictionless, c.point, n, reference, torque_scale);
    push_wrench(cone, c.point, n + mu * t, reference, torque_scale);
    push_wrench(cone, c.point, n - mu * t, reference, torque_scale);
  }
  m.epsilon_frictionless = wrench_epsilon(frictionless);
  m.form_closure = m.epsilon_frictionless >= kFormClosureMinEpsilon;
  const Hull h = hull3(mu > 0 ? cone : frictionless);  // for the volume
  m.epsilon = mu > 0 ? epsilon_of(h) : m.epsilon_frictionless;
  m.volume = h.ok ? h.volume : 0.0;
  return m;
}

Result<bool> form_closure(const std::vector<WrenchContact>& contacts, Vec2 reference,
                          double torque_scale) {
  if (auto e = check_contacts(contacts, reference, torque_scale)) return *e;
  std::vector<double> frictionless;
  frictionless.reserve(3 * contacts.size());
  for (const WrenchContact& c : contacts) {
    push_wrench(frictionless, c.point, (1.0 / norm(c.normal)) * c.normal, reference, torque_scale);
  }
  return wrench_epsilon(frictionless) >= kFormClosureMinEpsilon;
}

std::vector<WrenchContact> grasp_contacts(const Outline& object,
                                          const std::array<LinkFrame, kLinkCount>& links,
                                          double strip_mm, double contact_depth_mm) {
  std::vector<WrenchContact> out;
  const double h = strip_mm, firm = strip_mm - contact_depth_mm;
  for (int n = 0; n < kLinkCount; ++n) {
    const LinkFrame& f = links[static_cast<size_t>(n)];
    // The outline deeper than δ in A_n: offsets [0, h - δ] from the axis, the part where the
    // link presses (outline.h). u below is the depth beyond δ.
    const std::vector<StripSegment> segs =
        object.clip_to_strip(f.base, f.dir, f.normal, f.length_mm, 0.0, firm);
    struct Hit {
      Vec2 p, normal;
      double s, depth;
    };
    std::vector<Hit> hits;
    for (const StripSegment& g : segs) {
      for (Vec2 su : {g.a, g.b}) {
        const Vec2 p = f.base + su.x * f.dir + (h - contact_depth_mm - su.y) * f.normal;
        hits.push_back({p, g.inward, su.x, su.y});
      }
    }
    // Keep the boundary that faces the link (the object's inward normal along the link's push):
    // edges across the strip, such as the sides at a corner, are not where the link presses.
    std::vector<Hit> facing;
    for (const Hit& x : hits) {
      if (dot(x.normal, f.normal) > 0.2) facing.push_back(x);
    }
    if (!facing.empty()) hits.swap(facing);
    if (hits.empty()) continue;
    const auto [lo, hi] = std::minmax_element(hits.begin(), hits.end(),
                                              [](const Hit& x, const Hit& y) { return x.s < y.s; });
    if (hi->s - lo->s >= 1.0) {
      out.push_back({lo->p, lo->normal, n});
      out.push_back({hi->p, hi->normal, n});
    } else {
      const auto deepest = std::max_element(
          hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.depth < y.depth; });
      out.push_back({deepest->p, deepest->normal, n});
    }
  }
  return out;
}

}  // namespace grasp
