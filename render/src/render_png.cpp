// PNG pictures drawn with OpenCV: a grasp, and contact sheets of many grasps.

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "grasp/render/render.h"
#include "render_scene.h"

namespace grasp::render {

using namespace api;  // NOLINT(google-build-using-namespace): the contract this library implements

namespace {

using detail::Caption;
using detail::GraspScene;
using detail::Rgb;
using nlohmann::json;

constexpr int kShift = 4;  // sub-pixel bits of drawing coordinates
constexpr double kOne = 1 << kShift;

cv::Scalar bgr(const Rgb& c) {
  return {double(c.b), double(c.g), double(c.r)};
}

/// A drawing surface: the picture and where the scene's origin lies on it.
struct Canvas {
  cv::Mat& img;
  Vec2 origin;
  cv::Point at(Vec2 p) const {
    return {cvRound((p.x + origin.x) * kOne), cvRound((p.y + origin.y) * kOne)};
  }
  cv::Point pixel(Vec2 p) const { return {cvRound(p.x + origin.x), cvRound(p.y + origin.y)}; }
};

template <typename Points>
std::vector<cv::Point> to_points(const Canvas& c, const Points& pts) {
  std::vector<cv::Point> out;
  out.reserve(pts.size());
  for (const Vec2& p : pts) out.push_back(c.at(p));
  return out;
}

int thickness(double px) {
  return std::max(1, cvRound(px));
}

void line(const Canvas& c, Vec2 a, Vec2 b, const Rgb& colour, double width) {
  cv::line(c.img, c.at(a), c.at(b), bgr(colour), thickness(width), cv::LINE_AA, kShift);
}

void arrow(const Canvas& c, Vec2 a, Vec2 b, const Rgb& colour, double width, bool dashed = false) {
  const Vec2 d = b - a;
  const double len = norm(d);
  if (len <= 0) return;
  const Vec2 u = (1.0 / len) * d, n = rot90(u);
  const double head = std::min(std::max(4.0 * width, 7.0), 0.6 * len);
  const Vec2 base = b - head * u;
  if (dashed) {
    const double dash = 6.0, gap = 4.0, shaft = len - head;
    for (double s = 0; s < shaft; s += dash + gap)
      line(c, a + s * u, a + std::min(s + dash, shaft) * u, colour, width);
  } else {
    line(c, a, base, colour, width);
  }
  const std::vector<cv::Point> tip =
      to_points(c, std::array<Vec2, 3>{b, base + 0.45 * head * n, base - 0.45 * head * n});
  cv::fillConvexPoly(c.img, tip, bgr(colour), cv::LINE_AA, kShift);
}

/// Hershey simplex at roughly `size` px per line.
void put_text(const Canvas& c, Vec2 at, double size, const std::string& s, const Rgb& colour,
              bool bold = false) {
  const double scale = size / 30.0;
  cv::putText(c.img, s, c.pixel(at), cv::FONT_HERSHEY_SIMPLEX, scale, bgr(colour),
              std::max(1, cvRound(scale * (bold ? 2.2 : 1.4))), cv::LINE_AA);
}

/// Width in px of put_text's text.
double text_width(const std::string& s, double size) {
  const double scale = size / 30.0;
  int baseline = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, std::max(1, cvRound(scale * 1.4)),
                         &baseline)
      .width;
}

void draw_drawing(const Canvas& c, const GraspScene& s) {
  for (const Polygon& p : s.obstacles) {
    const std::vector<std::vector<cv::Point>> o = {to_points(c, p)};
    cv::fillPoly(c.img, o, bgr(detail::kObstacleFill), cv::LINE_AA, kShift);
    cv::polylines(c.img, o, true, bgr(detail::kObstacleStroke), 1, cv::LINE_AA, kShift);
  }
  const std::vector<std::vector<cv::Point>> object = {to_points(c, s.object)};
  cv::fillPoly(c.img, object, bgr(detail::kObjectFill), cv::LINE_AA, kShift);
  cv::polylines(c.img, object, true, bgr(detail::kObjectStroke), 1, cv::LINE_AA, kShift);
  arrow(c, s.arrow_from, s.arrow_to, detail::kArrow, std::max(1.5, s.font / 6.0), true);
  for (const detail::SceneLink& l : s.links) {
    const auto colours = detail::link_colours(l.id);
    cv::fillConvexPoly(c.img, to_points(c, l.inner), bgr(colours.inner), cv::LINE_AA, kShift);
    cv::fillConvexPoly(c.img, to_points(c, l.outer), bgr(colours.outer), cv::LINE_AA, kShift);
  }
  for (const detail::SceneLink& l : s.links) {
    if (!l.contact) continue;
    const int r = cvRound(s.contact_radius * kOne);
    cv::circle(c.img, c.at(*l.contact), r + static_cast<int>(kOne), cv::Scalar(255, 255, 255),
               cv::FILLED, cv::LINE_AA, kShift);
    cv::circle(c.img, c.at(*l.contact), r, bgr(detail::kContact), cv::FILLED, cv::LINE_AA, kShift);
  }
  const double w = std::max(1.2, s.font / 9.0);
  arrow(c, s.palm, s.palm + s.axis_px * s.d, detail::kAxisD, w);
  arrow(c, s.palm, s.palm + s.axis_px * s.t, detail::kAxisT, w);
  const Vec2 nudge{-0.3 * s.font, 0.35 * s.font};
  put_text(c, s.palm + (s.axis_px + 0.5 * s.font) * s.d + nudge, 0.9 * s.font, "d", detail::kAxisD,
           true);
  put_text(c, s.palm + (s.axis_px + 0.5 * s.font) * s.t + nudge, 0.9 * s.font, "t", detail::kAxisT,
           true);
}

void draw_legend(const Canvas& c, const GraspScene& s, double y) {
  const double f = std::min(0.85 * s.font, 0.92 * s.width / 46.0);  // the line fits the width
  double x = 0.04 * s.width;
  auto swatch = [&](int link, const std::string& label) {
    const auto colours = detail::link_colours(link);
    const double side = 0.9 * f;
    cv::rectangle(c.img, c.pixel({x, y - 0.8 * f}), c.pixel({x + side, y + 0.1 * f}),
                  bgr(colours.inner), cv::FILLED);
    cv::rectangle(c.img, c.pixel({x + side, y - 0.8 * f}), c.pixel({x + 2 * side, y + 0.1 * f}),
                  bgr(colours.outer), cv::FILLED);
    put_text(c, {x + 2.2 * f, y}, f, label, detail::kMuted);
    x += 2.2 * f + text_width(label, f) + 1.2 * f;
  };
  swatch(0, "index");
  swatch(kPalm, "palm");
  swatch(4, "thumb");
  const std::string strips = "light: inner A_n, dark: outer B_n";
  put_text(c, {x, y}, f, strips, detail::kMuted);
  x += text_width(strips, f) + 1.2 * f;
  cv::circle(c.img, c.at({x, y - 0.35 * f}), cvRound(0.35 * f * kOne), bgr(detail::kContact),
             cv::FILLED, cv::LINE_AA, kShift);
  put_text(c, {x + 0.7 * f, y}, f, "contact", detail::kMuted);
}

void draw_caption(const Canvas& c, const GraspScene& s) {
  const auto lines = detail::caption_lines(s, true);
  const double x = 0.04 * s.width;
  double y = s.caption_top + s.font;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const bool bad = !s.feasible && k + 1 == lines.size();
    put_text(c, {x, y}, k == 1 ? 1.15 * s.font : s.font, lines[k],
             bad ? detail::kBad : detail::kText, k <= 1 && lines.size() > 1);
    y += detail::kLineHeight * s.font;
  }
  if (s.legend) draw_legend(c, s, y + 0.2 * s.font);
}

ApiResult<std::string> encode_png(const cv::Mat& img) {
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", img, buf, {cv::IMWRITE_PNG_COMPRESSION, 9})) {
    return make_problem(500, "internal-error", "PNG encoding failed");
  }
  return std::string(buf.begin(), buf.end());
}

cv::Mat white(double w, double h) {
  return cv::Mat(std::max(1, static_cast<int>(std::ceil(h))),
                 std::max(1, static_cast<int>(std::ceil(w))), CV_8UC3, cv::Scalar(255, 255, 255));
}

}  // namespace

ApiResult<std::string> render_grasp_png(const json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options) {
  if (options.width_px < 64 || options.width_px > 8192) {
    return make_problem(422, "invalid-argument",
                        "width_px must be 64 to 8192, got " + std::to_string(options.width_px),
                        "/width_px");
  }
  return detail::guard_result([&]() -> ApiResult<std::string> {
    auto grasp = detail::pick_grasp(result, options.grasp);
    if (!grasp) return grasp.error();
    const double w = options.width_px;
    GraspScene s = detail::grasp_scene(result, **grasp, polygon_mm, w, 1.25 * w, options.y_down,
                                       Caption::kFullLegend);
    s.label = detail::grasp_label(options.grasp);
    const double th = options.title.empty() ? 0.0 : 2.0 * s.font;
    cv::Mat img = white(w, s.height + th);
    const Canvas c{img, {0, th}};
    if (th > 0)
      put_text(Canvas{img, {0, 0}}, {0.04 * w, 1.4 * s.font}, 1.2 * s.font, options.title,
               detail::kText, true);
    draw_drawing(c, s);
    draw_caption(c, s);
    return encode_png(img);
  });
}

ApiResult<std::string> render_contact_sheet_png(const std::vector<ContactSheetTile>& tiles,
                                                int columns, int tile_px) {
  if (columns < 1 || columns > 64 || tile_px < 64 || tile_px > 2048 || tiles.empty() ||
      tiles.size() > 4096) {
    return make_problem(
        422, "invalid-argument",
        "a contact sheet needs 1 to 4096 tiles, 1 to 64 columns and tiles of 64 to 2048 px");
  }
  return detail::guard_result([&]() -> ApiResult<std::string> {
    const double name_h = std::clamp(tile_px / 16.0, 9.0, 16.0) * 1.5;
    const double tile_w = tile_px, tile_h = tile_px + name_h;
    const auto cols = static_cast<std::size_t>(columns);
    const std::size_t rows = (tiles.size() + cols - 1) / cols;
    cv::Mat sheet = white(tile_w * static_cast<double>(std::min(cols, tiles.size())),
                          tile_h * static_cast<double>(rows));
    for (std::size_t k = 0; k < tiles.size(); ++k) {
      const ContactSheetTile& tile = tiles[k];
      if (tile.result == nullptr)
        return make_problem(422, "invalid-argument", "a tile has no RESULT");
      const std::size_t column = k % cols, row = k / cols;  // the tile's place in the grid
      const Vec2 corner{tile_w * static_cast<double>(column), tile_h * static_cast<double>(row)};
      GraspScene s = detail::grasp_scene(*tile.result, tile.result->at("best"), tile.polygon_mm,
                                         tile_w, tile_px, true, Caption::kCompact);
      const Canvas c{sheet, corner + Vec2{0, name_h + 0.5 * (tile_px - s.height)}};
      put_text(Canvas{sheet, corner}, {0.04 * tile_w, 0.75 * name_h}, name_h / 1.5, tile.caption,
               detail::kMuted);
      draw_drawing(c, s);
      draw_caption(c, s);
      cv::rectangle(sheet, cv::Point(cvRound(corner.x), cvRound(corner.y)),
                    cv::Point(cvRound(corner.x + tile_w) - 1, cvRound(corner.y + tile_h) - 1),
                    cv::Scalar(215, 215, 215), 1);
    }
    return encode_png(sheet);
  });
}

}  // namespace grasp::render
