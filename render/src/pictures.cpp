// The pictures of a cached RESULT that graspd serves, by file name: the one home of their names,
// content types and which ones need the object's outline.

#include <array>

#include "grasp/render/render.h"

namespace grasp::render {
namespace {

ApiResult<std::string> grasp_svg(const nlohmann::json& r, const Polygon* p,
                                 const RenderOptions& o) {
  return render_grasp_svg(r, *p, o);
}
ApiResult<std::string> grasp_png(const nlohmann::json& r, const Polygon* p,
                                 const RenderOptions& o) {
  return render_grasp_png(r, *p, o);
}
ApiResult<std::string> curve_svg(const nlohmann::json& r, const Polygon*, const RenderOptions& o) {
  return render_curve_svg(r, o);
}
ApiResult<std::string> sheet_svg(const nlohmann::json& r, const Polygon* p,
                                 const RenderOptions& o) {
  return render_sheet_svg(r, *p, o);
}
ApiResult<std::string> wrench_svg(const nlohmann::json& r, const Polygon*, const RenderOptions& o) {
  return render_wrench_svg(r, o);
}

constexpr std::array<ResultPicture, 5> kPictures = {{
    {"render.svg", "image/svg+xml", true, grasp_svg},
    {"render.png", "image/png", true, grasp_png},
    {"curve.svg", "image/svg+xml", false, curve_svg},
    {"sheet.svg", "image/svg+xml", true, sheet_svg},
    {"wrench.svg", "image/svg+xml", false, wrench_svg},
}};

}  // namespace

std::span<const ResultPicture> result_pictures() {
  return kPictures;
}

const ResultPicture* find_result_picture(std::string_view file) {
  for (const ResultPicture& p : kPictures) {
    if (p.file == file) return &p;
  }
  return nullptr;
}

}  // namespace grasp::render
