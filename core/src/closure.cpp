#include "grasp/core/closure.h"

#include <algorithm>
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

/// ε of a hull: the distance to its nearest facet when the origin is strictly inside, else 0.
double epsilon_of(const Hull& h) {
  constexpr double kInside = 1e-12;
  return h.ok && h.min_offset > kInside ? h.min_offset : 0.0;
}

}  // namespace

Result<ClosureMetrics> closure_metrics(const std::vector<WrenchContact>& contacts, Vec2 reference,
                                       double torque_scale, double mu) {
  if (contacts.size() < 2) {
    return Error{ErrorCode::kInvalidArgument,
                 "closure needs at least 2 contacts, got " + std::to_string(contacts.size())};
  }
  if (!std::isfinite(torque_scale) || torque_scale <= 0) {
    return Error{ErrorCode::kInvalidArgument, "torque_scale must be a positive number (1/mm)"};
  }
  if (!std::isfinite(mu) || mu < 0 || mu > 100) {
    return Error{ErrorCode::kInvalidArgument, "mu must be within [0, 100]"};
  }
  if (!std::isfinite(reference.x) || !std::isfinite(reference.y)) {
    return Error{ErrorCode::kInvalidArgument, "reference must be a finite point"};
  }
  ClosureMetrics m;
  m.mu = mu;
  m.torque_scale = torque_scale;
  m.reference = reference;
  std::vector<double> frictionless, cone;
  for (size_t k = 0; k < contacts.size(); ++k) {
    const WrenchContact& c = contacts[k];
    const double len = norm(c.normal);
    if (!std::isfinite(c.point.x) || !std::isfinite(c.point.y) || !std::isfinite(len) ||
        len < 1e-12) {
      return Error{ErrorCode::kInvalidArgument,
                   "contact " + std::to_string(k) +
                       " needs a finite point and a non-zero finite inward normal"};
    }
    const Vec2 n = (1.0 / len) * c.normal, t = rot90(n);
    m.contacts.push_back({c.point, n, c.link});
    push_wrench(frictionless, c.point, n, reference, torque_scale);
    push_wrench(cone, c.point, n + mu * t, reference, torque_scale);
    push_wrench(cone, c.point, n - mu * t, reference, torque_scale);
  }
  const Hull h0 = hull3(frictionless);
  m.epsilon_frictionless = epsilon_of(h0);
  m.form_closure = m.epsilon_frictionless >= kFormClosureMinEpsilon;
  const Hull h = mu > 0 ? hull3(cone) : h0;
  m.epsilon = epsilon_of(h);
  m.volume = h.ok ? h.volume : 0.0;
  return m;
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
