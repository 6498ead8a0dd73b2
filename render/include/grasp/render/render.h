#pragma once
/// Pictures out: a grasp, its Q curve and a sheet of grasps, drawn from a RESULT (the JSON of
/// run_plan or plan_image), so a service can draw cached results.
///
/// A RESULT does not carry the object's outline (plan_image's does: "image.polygon"); pass the
/// polygon the request sent, in mm. It is translated so its area centroid lands on the RESULT's
/// object.centroid, so a polygon in the request's frame and a RESULT in any translated frame
/// (a centroid frame, say) still line up. No rotation, no scaling.
///
/// Pictures:
///   render_grasp_svg    the object, each link's inner strip A_n (light) and outer strip B_n
///                       (dark) as <g id="link-N"> (N = 0..5, paper numbering), contacts as dots,
///                       the palm frame (d toward the object, t toward the index finger) and the
///                       approach arrow, with Q, xi_ind, xi_th and the approach angle
///   render_grasp_png    the same picture, drawn with OpenCV
///   render_curve_svg    Q against the approach angle with labelled axes, best and worst angles
///                       marked, infeasible angles flagged (the paper's Figs 9d, 10d)
///   render_sheet_svg    the best grasp and two alternatives side by side with their Q (Table 1)
///   render_contact_sheet_png  a grid of grasps of many objects, one caption each
///   render_wrench_svg   the force space of a grasp (the paper's Fig. 11) from its "closure":
///                       the wrench hull projected onto (fx, fy), its section at λτ = 0, the
///                       contact wrenches, the origin and the circle of radius ε; frictionless
///                       and with friction μ side by side
/// Every SVG is standalone, well-formed XML (text escaped), UTF-8.

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/problem.h"
#include "grasp/core/geometry.h"

namespace grasp::render {

// The JSON contract's types this library speaks in.
using api::ApiResult;
using api::Problem;

struct RenderOptions {
  int width_px = 640;  ///< picture width (a sheet: the whole sheet), [64, 8192]; height follows
  bool y_down = true;  ///< +y drawn downward, as in the image frame; false draws +y up
  int grasp = 0;       ///< grasp to draw: 0 the best, k >= 1 the k-th alternative
  std::string title;   ///< heading above the picture; "" for none
};

/// Problems: 422 invalid-argument for a grasp index the RESULT lacks or options out of range;
/// 422 invalid-argument for JSON that is not a RESULT (a key missing or of the wrong type).
ApiResult<std::string> render_grasp_svg(const nlohmann::json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options = {});
/// PNG bytes.
ApiResult<std::string> render_grasp_png(const nlohmann::json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options = {});
ApiResult<std::string> render_curve_svg(const nlohmann::json& result,
                                        const RenderOptions& options = {});
/// options.grasp is ignored: best, then up to two alternatives.
ApiResult<std::string> render_sheet_svg(const nlohmann::json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options = {});

/// The force-space picture of options.grasp's "closure" (the paper's Fig. 11). Two panels, the
/// frictionless wrenches (n) and the friction-cone edges (n ± μt), drawn on the same scale. A
/// wrench is (fx, fy, λτ); the picture shows the plane (fx, fy): the hull's projection onto it
/// (its shadow, light), the hull's section by the plane λτ = 0 (outlined), each wrench's force
/// (fx, fy) as an arrow from the origin in its link's colour, and the circle of radius ε, the
/// ε-ball's trace in that plane, which lies inside both. +fy is drawn down when options.y_down,
/// as in render_grasp_svg, so forces point the way they push in the grasp picture. ε is
/// recomputed from the closure's contacts, μ, λ and reference (closure_metrics). Each panel is
/// <g id="frictionless"> / <g id="friction"> with data-px-per-unit (drawing px per force unit)
/// and a <circle id="...-epsilon"> when ε > 0. 422 for a grasp without a "closure" object.
ApiResult<std::string> render_wrench_svg(const nlohmann::json& result,
                                         const RenderOptions& options = {});
/// The same picture of a closure object (a GRASP's "closure", or the answer of POST /v1/quality);
/// options.grasp is ignored.
ApiResult<std::string> render_closure_svg(const nlohmann::json& closure,
                                          const RenderOptions& options = {});

/// A whole scene (the {"objects": [RESULT...]} of a plan with objects=all): every part's outline
/// (its image.polygon), its best grasp's strips and contacts, and its pick number and Q at its
/// centroid (<g id="part-K"> in answer order, K from 1). Infeasible best grasps are drawn faded.
/// A "clearing" order's parts are numbered by "pick" + 1 ("-" unpicked), with "after 1, 3" under
/// a part whose plan assumed those picks gone, and data-pick / data-assumed-gone on its group.
/// options.grasp is ignored. 422 for JSON that is not a scene.
ApiResult<std::string> render_scene_svg(const nlohmann::json& scene,
                                        const RenderOptions& options = {});

/// One picture of a contact sheet: the best grasp of `result`.
struct ContactSheetTile {
  const nlohmann::json* result = nullptr;  ///< not owned; must outlive the call
  Polygon polygon_mm;
  std::string caption;  ///< ASCII, one short line (e.g. the file name)
};
/// PNG bytes: tiles in rows of `columns`, each tile_px square plus a caption line, Q under it.
ApiResult<std::string> render_contact_sheet_png(const std::vector<ContactSheetTile>& tiles,
                                                int columns = 6, int tile_px = 240);

/// Text and attribute values for SVG, XML or HTML: &, <, >, " and ' escaped, control characters
/// dropped.
std::string escape_markup(std::string_view text);

/// A picture of a cached RESULT, as graspd serves it (GET /v1/grasps/{contour_hash}/<file>).
struct ResultPicture {
  std::string_view file;          ///< "render.svg", "render.png", "curve.svg", ...
  std::string_view content_type;  ///< "image/svg+xml" or "image/png"
  bool needs_polygon;             ///< drawn over the object's outline (draw's polygon non-null)
  /// Draws it; polygon may be null when needs_polygon is false.
  ApiResult<std::string> (*draw)(const nlohmann::json& result, const Polygon* polygon,
                                 const RenderOptions& options);
};
/// Every picture graspd serves of a cached RESULT, in the order GET / lists them.
std::span<const ResultPicture> result_pictures();
/// The picture of that file name; nullptr for any other name.
const ResultPicture* find_result_picture(std::string_view file);

}  // namespace grasp::render
