#pragma once
// Internal: what a grasp picture shows, laid out in output pixels (x right, y down), shared by
// the SVG and the PNG renderers so both draw the same picture.

#include <array>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "grasp/api/problem.h"
#include "grasp/core/geometry.h"
#include "grasp/core/hand.h"

namespace grasp::render::detail {

using nlohmann::json;

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  std::string hex() const;
};

/// Colours: index finger blue, palm green, thumb orange; inner strip light, outer dark.
struct LinkColours {
  Rgb inner, outer;
};
LinkColours link_colours(int link);
inline constexpr Rgb kObjectFill{226, 226, 226};
inline constexpr Rgb kObjectStroke{70, 70, 70};
inline constexpr Rgb kObstacleFill{150, 120, 100};
inline constexpr Rgb kObstacleStroke{90, 70, 55};
inline constexpr Rgb kContact{200, 20, 30};
inline constexpr Rgb kArrow{60, 60, 60};
inline constexpr Rgb kText{20, 20, 20};
inline constexpr Rgb kMuted{110, 110, 110};
inline constexpr Rgb kBad{200, 20, 30};
inline constexpr Rgb kGood{20, 130, 60};
inline constexpr Rgb kAxisD{200, 20, 30};
inline constexpr Rgb kAxisT{20, 130, 60};

struct SceneLink {
  int id = 0;
  std::string name;
  std::array<Vec2, 4> inner, outer;
  std::optional<Vec2> contact;
};

/// One grasp picture: drawing on top, a caption band below. Pixels.
struct GraspScene {
  double width = 0, height = 0;  ///< whole picture
  double font = 12;              ///< caption font size, px
  double caption_top = 0;        ///< y where the caption band starts
  double px_per_mm = 1;
  Polygon object;
  /// The RESULT's "obstacles", clipped to the drawing (20 mm around the object and the hand).
  std::vector<Polygon> obstacles;
  std::array<SceneLink, kLinkCount> links;
  Vec2 palm;           ///< midpoint of the palm's inner surface
  Vec2 d, t;           ///< unit: approach direction (toward the object), toward the index finger
  double axis_px = 0;  ///< length of the palm frame's axes
  Vec2 arrow_from, arrow_to;  ///< approach arrow, ending behind the palm
  double contact_radius = 3;

  std::string label;  ///< "best grasp", "alternative 1"
  double q = 0, xi_index = 0, xi_thumb = 0, approach_deg = 0;
  bool feasible = false;
  int caption_lines = 4;  ///< lines of caption_lines(); 1 when compact
  bool legend = false;    ///< a legend line below the caption
};

enum class Caption {
  kCompact,     ///< one line: Q and the approach angle (contact sheets)
  kFull,        ///< label, Q, xi_ind and xi_th, approach angle and feasibility
  kFullLegend,  ///< the same and a colour legend
};

/// The GRASP a RESULT holds: 0 best, k the k-th alternative. 422 when it has none such.
api::ApiResult<const json*> pick_grasp(const json& result, int which);
/// "best grasp", "alternative k".
std::string grasp_label(int which);

/// Lays out a grasp of `result` (a RESULT) with the polygon aligned on object.centroid, in a
/// picture width_px wide and at most max_height_px high.
GraspScene grasp_scene(const json& result, const json& grasp, const Polygon& polygon_mm,
                       double width_px, double max_height_px, bool y_down, Caption caption);

/// Caption lines of a scene (UTF-8 for SVG, ASCII for PNG's Hershey fonts).
std::vector<std::string> caption_lines(const GraspScene& s, bool ascii);
/// Caption line height in fonts.
inline constexpr double kLineHeight = 1.35;

/// Fixed decimals, never "-0.00".
std::string fixed(double v, int decimals);

/// Runs f, turning a malformed RESULT (a key missing or of the wrong type) into a 422.
template <typename F>
auto guard_result(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const json::exception& e) {
    return api::make_problem(
        422, "invalid-argument",
        std::string("not a RESULT of a plan (render takes the JSON of run_plan or "
                    "plan_image): ") +
            e.what());
  } catch (const std::exception& e) {
    return api::make_problem(500, "internal-error", std::string("internal error: ") + e.what());
  }
}

}  // namespace grasp::render::detail
