#pragma once
/// The work plane in the robot's base frame, and each grasp's pose there (docs/api.md, "Poses in
/// the robot's base frame").
///
/// Conventions: right-handed frames, lengths in mm, rotations as 3 x 3 matrices (row by row)
/// and unit quaternions {"x", "y", "z", "w"} (w >= 0; Hamilton, active: v_base = q v_palm q*).
/// The plan's frame (the polygon's, or the work plane's with a camera) is the plane z = 0 of the
/// work-plane frame, whose z = x × y. The palm frame: origin at the palm (the midpoint of its inner
/// surface), +x the approach (the way the palm faces, toward the object: palm.angle_deg), +y a
/// quarter turn on toward the index finger (t, docs/method.md "Frames and conventions"), +z the
/// plane's normal (x × y).

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "grasp/api/json_reader.h"
#include "grasp/core/geometry.h"

namespace grasp::api {

/// The work-plane frame in the base frame: p_base = R p_plane + t, mm.
struct WorkFrame {
  std::array<double, 9> rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< R, row by row
  std::array<double, 3> translation_mm = {0, 0, 0};              ///< t
  bool operator==(const WorkFrame&) const = default;
};

/// Reads the request's "frame": {"matrix": 4 rows of 4 numbers (mm; the last row 0 0 0 1, the
/// rotation orthonormal with determinant +1 within 1e-6)} or {"x", "y" (mm), "yaw_deg" (about
/// the base's z, from its +x toward +y), "z" (the table's height, mm)}, each defaulting to 0.
/// Absent: nullopt. Errors (400 shape, 422 values) go to root's errors under /frame.
std::optional<WorkFrame> read_frame(const detail::ObjectReader& root);

/// The frame's exact text (shortest round-trip numbers): equal keys, equal frames.
std::string frame_key(const WorkFrame& frame);

/// A palm pose in the base frame.
struct BasePose {
  std::array<double, 3> position_mm{};
  std::array<double, 9> rotation{};    ///< columns: the palm's x, y, z axes in the base frame
  std::array<double, 4> quaternion{};  ///< x, y, z, w (w >= 0)
  std::array<double, 3> approach{};    ///< the palm's +x in the base frame (unit)
};

/// The palm at `palm_mm` (the plan's frame) facing `angle_deg`, in the base frame.
BasePose base_pose(const WorkFrame& frame, Vec2 palm_mm, double angle_deg);

/// How far the palm backs off along its approach for the open hand to start `clearance_mm`
/// short of the object's nearest point ahead of the palm line: clearance - min over the outline of
/// (q - palm) · d, at least 0.
double pre_grasp_backoff_mm(const Polygon& outline, Vec2 palm_mm, double angle_deg,
                            double clearance_mm);

/// Unit quaternion {x, y, z, w} of a rotation matrix (row by row), w >= 0 (and, for a half turn,
/// its first non-zero vector component positive).
std::array<double, 4> quaternion_of(const std::array<double, 9>& r);

/// Adds "pose_base" to best and every alternative of a RESULT in the plan's frame:
/// {"position_mm": [x, y, z], "rotation": [[...], [...], [...]], "quaternion": {"x", "y", "z",
/// "w"}, "approach": [x, y, z], "pre_grasp": {"position_mm": [x, y, z], "backoff_mm": b}} (the
/// pre-grasp pose: the open hand, every joint at 0°, the same orientation, backed off along the
/// approach by pre_grasp_backoff_mm at the generator's start clearance). outline: the object's
/// outline in the RESULT's frame.
void add_poses_base(nlohmann::json& result, const WorkFrame& frame, const Polygon& outline,
                    double clearance_mm);

}  // namespace grasp::api
