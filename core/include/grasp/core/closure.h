#pragma once
/// Wrench-space metrics beside Q: a first-order form-closure certificate and the Ferrari-Canny
/// epsilon (L1) of planar contacts, the metric the paper compares Q with in section 4 (Fig. 11).
///
/// A contact pushes on the object along its inward normal n at point p. Its planar wrench about
/// the reference point c is w = (n_x, n_y, λ (p - c) × n), λ = 1/r the torque scale. With Coulomb
/// friction μ the contact contributes the two edges of its friction cone, n ± μ t (t = n turned
/// +90°, unnormalised). The frictionless hull of a hand's few contacts is searched facet by facet
/// (every plane through three wrenches with all the others on one side); larger hulls, the
/// friction cones' and the volumes are computed by qhull.

#include <array>
#include <vector>

#include "grasp/core/geometry.h"
#include "grasp/core/hand.h"
#include "grasp/core/outline.h"
#include "grasp/core/status.h"

namespace grasp {

/// A point contact on the object: mm, unit inward normal, the link that makes it (-1 if none).
struct WrenchContact {
  Vec2 point;
  Vec2 normal;
  int link = -1;
};

/// The frictionless ε a grasp needs before it is certified as form closure. A contact normal
/// wrong by 1° (0.017 rad) moves a wrench by about that much, so a smaller ε is within what the
/// outline's own uncertainty can make or unmake: a disc's grasps (every normal through the
/// centre) score 0.004-0.014 on sub-pixel image outlines and 0.011 on a 180-gon.
inline constexpr double kFormClosureMinEpsilon = 0.02;

struct ClosureMetrics {
  /// Frictionless wrenches positively span R^3 with a margin: epsilon_frictionless >=
  /// kFormClosureMinEpsilon.
  bool form_closure = false;
  double epsilon_frictionless =
      0;               ///< ε of the frictionless wrench hull, 0 if the origin is outside
  double epsilon = 0;  ///< ε of the friction-cone wrench hull (μ)
  double mu = 0;
  double volume = 0;                    ///< volume of the friction-cone wrench hull
  double torque_scale = 0;              ///< λ, 1/mm
  Vec2 reference;                       ///< torque reference point, mm
  std::vector<WrenchContact> contacts;  ///< normals as used (unit length)
};

/// Metrics of explicit contacts. Errors (kInvalidArgument) for fewer than 2 contacts, zero or
/// non-finite normals, non-finite points, λ <= 0 or μ < 0.
Result<ClosureMetrics> closure_metrics(const std::vector<WrenchContact>& contacts, Vec2 reference,
                                       double torque_scale, double mu);

/// closure_metrics(contacts, reference, torque_scale, 0).form_closure without the friction
/// hull or the volume (what the refinement asks of every pose it keeps). Errors as
/// closure_metrics.
Result<bool> form_closure(const std::vector<WrenchContact>& contacts, Vec2 reference,
                          double torque_scale);

/// The contacts of a hand pose on an outline (same frame): for each link, the outline inside
/// A_n deeper than the contact depth δ (where the link presses, outline.h); of it, the points
/// that lie farthest apart along the link (one contact when they are within 1 mm of each other:
/// the deepest point), each with the inward normal of its edge. Only edges facing the link
/// (inward normal within ~78° of the link's push) count when there are any, so a corner's side
/// edges do not.
std::vector<WrenchContact> grasp_contacts(const Outline& object,
                                          const std::array<LinkFrame, kLinkCount>& links,
                                          double strip_mm, double contact_depth_mm);

}  // namespace grasp
