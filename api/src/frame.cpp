// The work plane in the robot's base frame and grasp poses there (frame.h).
#include "grasp/api/frame.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

namespace grasp::api {
namespace {

using nlohmann::json;

constexpr double kOrthonormalTolerance = 1e-6;

std::array<double, 9> multiply(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) out[3 * r + c] += a[3 * r + k] * b[3 * k + c];
    }
  }
  return out;
}

double det3(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/// The largest entry of R^T R - I.
double orthonormality_error(const std::array<double, 9>& r) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += r[3 * k + i] * r[3 * k + j];
      worst = std::max(worst, std::abs(s - (i == j ? 1.0 : 0.0)));
    }
  }
  return worst;
}

std::optional<WorkFrame> frame_of_matrix(const detail::ObjectReader& f) {
  const json& rows = *f.find("matrix");
  const std::string ptr = f.pointer("matrix");
  detail::Errors& errors = f.errors();
  if (!rows.is_array() || rows.size() != 4) {
    errors.shape(ptr, ptr + " must be 4 rows of 4 numbers (a homogeneous transform, mm)");
    return std::nullopt;
  }
  std::array<double, 16> m{};
  bool ok = true;
  for (std::size_t k = 0; k < 4; ++k) {
    ok = detail::read_numbers(rows[k], detail::pointer_join(ptr, k), errors,
                              std::span<double>(m.data() + 4 * k, 4), "a row of 4") &&
         ok;
  }
  if (!ok) return std::nullopt;
  WorkFrame out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.rotation[3 * r + c] = m[4 * r + c];
    out.translation_mm[r] = m[4 * r + 3];
  }
  if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1) {
    errors.value(ptr, ptr + "'s last row must be [0, 0, 0, 1]");
    return std::nullopt;
  }
  if (orthonormality_error(out.rotation) > kOrthonormalTolerance || det3(out.rotation) < 0) {
    errors.value(ptr, ptr +
                          "'s upper 3 x 3 must be a rotation (orthonormal within 1e-6, determinant "
                          "+1): a right-handed frame, no scale or mirror");
    return std::nullopt;
  }
  return out;
}

json row3(const std::array<double, 3>& v) {
  return json::array({v[0], v[1], v[2]});
}

}  // namespace

std::string frame_key(const WorkFrame& frame) {
  std::string key;
  auto put = [&](double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    key.append(buf, r.ptr);
    key += ',';
  };
  for (double v : frame.rotation) put(v);
  for (double v : frame.translation_mm) put(v);
  return key;
}

std::optional<WorkFrame> read_frame(const detail::ObjectReader& root) {
  if (root.find("frame") == nullptr) return std::nullopt;
  const detail::ObjectReader f = root.object("frame", {"matrix", "x", "y", "yaw_deg", "z"});
  if (!f.present()) return std::nullopt;
  const bool matrix = f.find("matrix") != nullptr;
  if (matrix) {
    for (const char* key : {"x", "y", "yaw_deg", "z"}) {
      if (f.find(key) != nullptr) {
        f.errors().shape(f.pointer(key),
                         "give /frame as a matrix or as x, y, yaw_deg and z, not "
                         "both");
        return std::nullopt;
      }
    }
    return frame_of_matrix(f);
  }
  double x = 0, y = 0, yaw = 0, z = 0;
  f.number("x", x);
  f.number("y", y);
  f.number("yaw_deg", yaw);
  f.number("z", z);
  const Vec2 cs = unit_deg(yaw);
  WorkFrame out;
  out.rotation = {cs.x, -cs.y, 0, cs.y, cs.x, 0, 0, 0, 1};
  out.translation_mm = {x, y, z};
  return out;
}

std::array<double, 4> quaternion_of(const std::array<double, 9>& r) {
  const double tr = r[0] + r[4] + r[8];
  std::array<double, 4> q{};  // x, y, z, w
  if (tr > 0) {
    const double s = 2 * std::sqrt(tr + 1);
    q = {(r[7] - r[5]) / s, (r[2] - r[6]) / s, (r[3] - r[1]) / s, s / 4};
  } else if (r[0] >= r[4] && r[0] >= r[8]) {
    const double s = 2 * std::sqrt(1 + r[0] - r[4] - r[8]);
    q = {s / 4, (r[1] + r[3]) / s, (r[2] + r[6]) / s, (r[7] - r[5]) / s};
  } else if (r[4] >= r[8]) {
    const double s = 2 * std::sqrt(1 + r[4] - r[0] - r[8]);
    q = {(r[1] + r[3]) / s, s / 4, (r[5] + r[7]) / s, (r[2] - r[6]) / s};
  } else {
    const double s = 2 * std::sqrt(1 + r[8] - r[0] - r[4]);
    q = {(r[2] + r[6]) / s, (r[5] + r[7]) / s, s / 4, (r[3] - r[1]) / s};
  }
  double flip = q[3] < 0 ? -1 : 1;
  if (std::abs(q[3]) < 1e-12) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(q[k]) > 1e-12) {
        flip = q[k] < 0 ? -1 : 1;
        break;
      }
    }
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (double& v : q) v *= flip / n;
  return q;
}

BasePose base_pose(const WorkFrame& frame, Vec2 palm_mm, double angle_deg) {
  const Vec2 d = unit_deg(angle_deg);
  const std::array<double, 9> palm_in_plane = {d.x, -d.y, 0, d.y, d.x, 0, 0, 0, 1};
  BasePose out;
  out.rotation = multiply(frame.rotation, palm_in_plane);
  const auto& r = frame.rotation;
  for (std::size_t k = 0; k < 3; ++k) {
    out.position_mm[k] = r[3 * k] * palm_mm.x + r[3 * k + 1] * palm_mm.y + frame.translation_mm[k];
    out.approach[k] = out.rotation[3 * k];
  }
  out.quaternion = quaternion_of(out.rotation);
  return out;
}

double pre_grasp_backoff_mm(const Polygon& outline, Vec2 palm_mm, double angle_deg,
                            double clearance_mm) {
  const Vec2 d = unit_deg(angle_deg);
  double ahead = std::numeric_limits<double>::infinity();
  for (const Vec2& q : outline) ahead = std::min(ahead, dot(q - palm_mm, d));
  if (outline.empty()) ahead = 0;
  return std::max(0.0, clearance_mm - ahead);
}

void add_poses_base(json& result, const WorkFrame& frame, const Polygon& outline,
                    double clearance_mm) {
  auto add = [&](json& grasp) {
    const json& palm = grasp.at("palm");
    const Vec2 p{palm.at("x").get<double>(), palm.at("y").get<double>()};
    const double angle = palm.at("angle_deg").get<double>();
    const BasePose pose = base_pose(frame, p, angle);
    const double back = pre_grasp_backoff_mm(outline, p, angle, clearance_mm);
    std::array<double, 3> pre = pose.position_mm;
    for (int k = 0; k < 3; ++k) pre[k] -= back * pose.approach[k];
    const auto& m = pose.rotation;
    grasp["pose_base"] = {
        {"position_mm", row3(pose.position_mm)},
        {"rotation", json::array({{m[0], m[1], m[2]}, {m[3], m[4], m[5]}, {m[6], m[7], m[8]}})},
        {"quaternion",
         {{"x", pose.quaternion[0]},
          {"y", pose.quaternion[1]},
          {"z", pose.quaternion[2]},
          {"w", pose.quaternion[3]}}},
        {"approach", row3(pose.approach)},
        {"pre_grasp", {{"position_mm", row3(pre)}, {"backoff_mm", back}}}};
  };
  add(result.at("best"));
  for (json& g : result.at("alternatives")) add(g);
}

}  // namespace grasp::api
