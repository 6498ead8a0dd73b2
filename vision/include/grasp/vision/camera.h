#pragma once
/// Camera calibration of an image request: the map from pixels (image frame: origin at the
/// top-left corner, x right, y down) to the work plane's mm, and back. A plane seen by a pinhole
/// camera maps to its picture by a homography, so mapping each traced point of an outline through
/// it is exact for a planar scene (docs/method.md, "Frames and conventions").
///
/// Conditioning: the matrix is judged on the picture it is used with. With the image's pixels
/// moved and scaled onto [-1, 1] about its centre (T_px) and the plane's mm of the four image
/// corners likewise about their centroid (T_mm, the same scale factor for a similarity), the
/// normalised matrix N = T_mm^-1 H T_px is the identity (up to a turn and a mirror) for a
/// square-on camera, so its 2-norm condition number κ(N) = σ_max / σ_min measures how far the
/// calibration is from one: an affine stretch of a : 1 gives κ = a. Accepted: every entry
/// finite, κ(N) <= kMaxHomographyCondition, and the plane's homogeneous weight w = h31 x + h32 y
/// + h33 of one sign over the whole picture with max / min <= kMaxForeshortening (the horizon
/// well outside the picture: a point's scale changes by at most that factor across it).

#include <array>
#include <optional>
#include <string>

#include "grasp/core/geometry.h"

namespace grasp::vision {

/// A plane projective map, row-major 3 x 3: p' = (h0 x + h1 y + h2, h3 x + h4 y + h5) / w,
/// w = h6 x + h7 y + h8.
struct Homography {
  std::array<double, 9> h = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  /// The mapped point; w must be non-zero (a validated map keeps it so over its picture).
  Vec2 apply(Vec2 p) const;
  /// The homogeneous weight w at p.
  double weight(Vec2 p) const { return h[6] * p.x + h[7] * p.y + h[8]; }
};

/// The largest accepted condition number of the normalised matrix (see above): a pixel at most
/// 1000 times longer one way than the other, far beyond any real camera over a table.
inline constexpr double kMaxHomographyCondition = 1e3;
/// The largest accepted ratio of the homogeneous weight over the picture: a camera whose scale
/// changes by more than 10 x across its frame sees the far side too coarsely to plan on.
inline constexpr double kMaxForeshortening = 10;

/// H scaled so that w > 0 at `at` and h8 (or the largest entry when h8 is 0) has magnitude 1:
/// the same map, one representative.
Homography normalised(const Homography& h, Vec2 at);

/// The inverse map (adjugate over the determinant); h must be non-singular.
Homography inverse(const Homography& h);

/// A square-on camera: mm = R(-rotation_deg) diag(1, -1) (px - origin_px) / pixels_per_mm: the
/// plane's origin at pixel origin_px, its +x axis rotation_deg counter-clockwise on the screen from
/// the image's +x, its +y axis a quarter turn further (up on the screen at 0), so that with the
/// plane's z = x × y pointing at the camera the plane frame is right-handed.
Homography square_on(double pixels_per_mm, Vec2 origin_px, double rotation_deg);

/// Why the entries alone are unusable (a non-finite entry, a singular matrix), or nullopt.
std::optional<std::string> matrix_fault(const Homography& h);

/// κ(N) of the normalised matrix for a width x height picture (above); infinity when singular.
double normalised_condition(const Homography& h, int width_px, int height_px);

/// Why the map is unusable over a width x height picture (matrix_fault, κ(N) above the bound, w
/// changing sign or by more than kMaxForeshortening over the picture), or nullopt.
std::optional<std::string> homography_fault(const Homography& h, int width_px, int height_px);

/// The local scale at pixel p, px per mm: 1 / sqrt(|det J(p)|), J the map's Jacobian.
double pixels_per_mm_at(const Homography& h, Vec2 p);

}  // namespace grasp::vision
