#pragma once
/// Recognising a part seen again (docs/method.md, "Similar parts"): a signature of an outline
/// that rigid motion does not change, and the rigid motion that lays one outline onto another.
/// Our addition to the paper; the results cache uses both to answer a part it has planned before,
/// placed again and seen again by a camera.

#include <array>
#include <optional>

#include "grasp/core/geometry.h"
#include "grasp/core/hand.h"

namespace grasp {

/// Harmonics of the centroid-distance spectrum kept in a ShapeSignature.
inline constexpr int kSignatureHarmonics = 12;

/// What recognises an outline whatever its position, rotation and start vertex (mm, mm^2). A
/// mirrored outline has the same signature: align_outlines tells it apart.
struct ShapeSignature {
  double area_mm2 = 0;  ///< 0: not an outline (never similar to anything)
  /// |DFT_k| / N of the distance to the area centroid, sampled at N points equally spaced by arc
  /// length, k = 0..K-1 (k = 0: the mean distance), mm.
  std::array<double, kSignatureHarmonics> spectrum{};
};

/// The signature of a simple polygon (either orientation); area 0 for a degenerate one.
ShapeSignature shape_signature(const Polygon& contour);

/// A relative difference of two signatures: the larger of the area's relative difference and
/// the spectra's Euclidean distance over the mean distance. 0 for the same outline moved;
/// infinity when either is not an outline.
double signature_distance(const ShapeSignature& a, const ShapeSignature& b);

/// p -> R(rotation_deg) p + translation (mm, degrees from +x toward +y). Proper: no reflection.
struct RigidMotion {
  double rotation_deg = 0;
  Vec2 translation;
  Vec2 apply(Vec2 p) const { return rotate(p, unit_deg(rotation_deg)) + translation; }
};

struct ShapeAlignment {
  RigidMotion motion;  ///< from's frame -> to's frame
  double rms_mm = 0;   ///< RMS distance of to's arc-length samples from the moved from-outline
  double max_mm = 0;   ///< the largest of those distances
};

/// The proper rigid motion that lays the outline from best onto the outline to (both simple,
/// either orientation, any rotation, any start vertex): arc-length samples matched by the
/// circular correlation of their centroid distances (each of its strongest peaks tried: a
/// symmetric part has several), the rotation of each match by least squares (2-D Procrustes),
/// refined by closest points on the outline. A mirror image does not align (its residual stays
/// large): a mirrored part is another grasp problem. nullopt for a degenerate outline.
std::optional<ShapeAlignment> align_outlines(const Polygon& from, const Polygon& to);

/// A hand pose moved with its object: the palm by m, the palm angle turned by m's rotation
/// (normalised to [0, 360)), the joints unchanged.
HandPose move_pose(const HandPose& pose, const RigidMotion& m);

}  // namespace grasp
