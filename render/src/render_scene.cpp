#include "render_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "grasp/render/render.h"

namespace grasp::render {

using namespace api;  // NOLINT(google-build-using-namespace): the contract this library implements

namespace detail {
namespace {

Vec2 point_of(const json& p) {
  return {p.at(0).get<double>(), p.at(1).get<double>()};
}

std::array<Vec2, 4> quad_of(const json& q) {
  std::array<Vec2, 4> out;
  for (std::size_t k = 0; k < 4; ++k) out[k] = point_of(q.at(k));
  return out;
}

Vec2 unit(Vec2 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : Vec2{1, 0};
}

/// mm (RESULT frame) -> output pixels.
struct Mapping {
  double scale = 1;       ///< px per mm
  double x0 = 0, y0 = 0;  ///< mm at the picture's left edge / top (y_down) or bottom (y up) edge
  double left = 0, top = 0;
  bool y_down = true;
  double extent_y = 0;  ///< mm
  Vec2 operator()(Vec2 mm) const {
    const double y = y_down ? mm.y - y0 : (y0 + extent_y) - mm.y;
    return {left + scale * (mm.x - x0), top + scale * y};
  }
};

struct Bounds {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  void add(Vec2 p) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
};

}  // namespace

std::string Rgb::hex() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

LinkColours link_colours(int link) {
  if (link == kPalm) return {{161, 217, 155}, {35, 139, 69}};
  if (link >= 4) return {{253, 190, 133}, {217, 72, 1}};
  return {{158, 202, 225}, {33, 113, 181}};
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

ApiResult<const json*> pick_grasp(const json& result, int which) {
  if (which == 0) return &result.at("best");
  const json& alternatives = result.at("alternatives");
  if (which < 0 || static_cast<std::size_t>(which) > alternatives.size()) {
    return make_problem(422, "invalid-argument",
                        "grasp " + std::to_string(which) +
                            " does not exist: 0 is the best grasp and the "
                            "RESULT has " +
                            std::to_string(alternatives.size()) + " alternatives",
                        "/grasp");
  }
  return &alternatives.at(static_cast<std::size_t>(which - 1));
}

std::string grasp_label(int which) {
  return which == 0 ? "best grasp" : "alternative " + std::to_string(which);
}

namespace {

/// Sutherland-Hodgman: poly clipped to the box (exact for the filled area of any simple polygon;
/// edges along the box where a concave polygon leaves and re-enters it).
Polygon clip_to_box(const Polygon& poly, const Box& box) {
  Polygon out = poly;
  for (int side = 0; side < 4 && !out.empty(); ++side) {
    auto in = [&](Vec2 v) {
      switch (side) {
        case 0:
          return v.x >= box.min.x;
        case 1:
          return v.x <= box.max.x;
        case 2:
          return v.y >= box.min.y;
        default:
          return v.y <= box.max.y;
      }
    };
    auto cut = [&](Vec2 a, Vec2 c) {
      const bool vertical = side < 2;
      const double edge = side == 0   ? box.min.x
                          : side == 1 ? box.max.x
                          : side == 2 ? box.min.y
                                      : box.max.y;
      const double t = vertical ? (edge - a.x) / (c.x - a.x) : (edge - a.y) / (c.y - a.y);
      return a + t * (c - a);
    };
    Polygon next;
    for (std::size_t k = 0; k < out.size(); ++k) {
      const Vec2 a = out[k], c = out[(k + 1) % out.size()];
      if (in(a)) {
        next.push_back(a);
        if (!in(c)) next.push_back(cut(a, c));
      } else if (in(c)) {
        next.push_back(cut(a, c));
      }
    }
    out = std::move(next);
  }
  return out;
}

}  // namespace

namespace {

/// The request's polygon moved onto the RESULT's object centroid.
Polygon placed_object(const json& result, const Polygon& polygon_mm) {
  const Vec2 centroid = point_of(result.at("object").at("centroid"));
  Polygon object = polygon_mm;
  if (std::abs(signed_area(object)) > 0) {
    const Vec2 shift = centroid - area_centroid(object);
    for (Vec2& v : object) v = v + shift;
  }
  return object;
}

/// The RESULT's obstacles where they come near: clipped to the box b widened by 20 mm (and b
/// widened to hold what is left).
std::vector<Polygon> near_obstacles(const json& result, Bounds& b) {
  std::vector<Polygon> out;
  const auto o = result.find("obstacles");
  if (o == result.end() || !o->is_array()) return out;
  const Box clip{{b.x0 - 20, b.y0 - 20}, {b.x1 + 20, b.y1 + 20}};
  for (const json& poly : *o) {
    Polygon p;
    for (const json& v : poly) p.push_back(point_of(v));
    p = clip_to_box(p, clip);
    if (p.size() < 3) continue;
    for (const Vec2& v : p) b.add(v);
    out.push_back(std::move(p));
  }
  return out;
}

/// The mapping of box b into the drawing area above the caption band; sets the scene's size.
Mapping fit_picture(const Bounds& b, double width_px, double max_height_px, bool y_down,
                    GraspScene& s) {
  const double lines = s.caption_lines + (s.legend ? 1.2 : 0.0);
  const double caption_h = lines * kLineHeight * s.font + 0.5 * s.font;
  const double margin = std::max(6.0, 0.03 * width_px);
  const double bw = std::max(b.x1 - b.x0, 1.0), bh = std::max(b.y1 - b.y0, 1.0);
  const double avail_h = std::max(max_height_px - caption_h - 2 * margin, 16.0);
  Mapping m;
  m.scale = std::min((width_px - 2 * margin) / bw, avail_h / bh);
  m.x0 = b.x0;
  m.y0 = b.y0;
  m.extent_y = bh;
  m.y_down = y_down;
  m.left = 0.5 * (width_px - m.scale * bw);
  m.top = margin;
  s.px_per_mm = m.scale;
  s.caption_top = m.top + m.scale * bh + margin;
  s.height = s.caption_top + caption_h;
  return m;
}

/// The GRASP's numbers of the caption.
void take_scores(const json& grasp, GraspScene& s) {
  s.q = grasp.at("q").get<double>();
  s.xi_index = grasp.at("xi_index").get<double>();
  s.xi_thumb = grasp.at("xi_thumb").get<double>();
  s.approach_deg = grasp.at("approach_deg").get<double>();
  s.feasible = grasp.at("feasible").get<bool>();
}

}  // namespace

GraspScene grasp_scene(const json& result, const json& grasp, const Polygon& polygon_mm,
                       double width_px, double max_height_px, bool y_down, Caption caption) {
  GraspScene s;
  const bool compact = caption == Caption::kCompact;
  s.caption_lines = compact ? 1 : 4;
  s.legend = caption == Caption::kFullLegend;
  s.width = width_px;
  s.font =
      compact ? std::clamp(width_px / 18.0, 9.0, 16.0) : std::clamp(width_px / 40.0, 11.0, 20.0);

  const Polygon object = placed_object(result, polygon_mm);
  const json& palm = grasp.at("palm");
  const Vec2 palm_mm{palm.at("x").get<double>(), palm.at("y").get<double>()};
  const Vec2 d_mm = unit_deg(palm.at("angle_deg").get<double>());
  double strip = 3.0;
  if (const auto p = result.find("params"); p != result.end() && p->contains("hand")) {
    strip = p->at("hand").value("strip_mm", 3.0);
  }
  const Vec2 arrow_to_mm = palm_mm - (2 * strip + 2.0) * d_mm;
  const Vec2 arrow_from_mm = palm_mm - (2 * strip + 24.0) * d_mm;

  Bounds b;
  for (const Vec2& v : object) b.add(v);
  std::array<std::array<Vec2, 4>, kLinkCount> inner_mm, outer_mm;
  const json& links = grasp.at("links");
  for (std::size_t k = 0; k < links.size() && k < kLinkCount; ++k) {
    inner_mm[k] = quad_of(links[k].at("inner"));
    outer_mm[k] = quad_of(links[k].at("outer"));
    for (const Vec2& v : inner_mm[k]) b.add(v);
    for (const Vec2& v : outer_mm[k]) b.add(v);
  }
  b.add(arrow_from_mm);
  const std::vector<Polygon> obstacles_mm = near_obstacles(result, b);
  const Mapping m = fit_picture(b, width_px, max_height_px, y_down, s);

  for (const Vec2& v : object) s.object.push_back(m(v));
  for (const Polygon& p : obstacles_mm) {
    Polygon px;
    for (const Vec2& v : p) px.push_back(m(v));
    s.obstacles.push_back(std::move(px));
  }
  for (std::size_t k = 0; k < links.size() && k < kLinkCount; ++k) {
    SceneLink& l = s.links[k];
    l.id = links[k].at("id").get<int>();
    l.name = links[k].at("name").get<std::string>();
    for (std::size_t i = 0; i < 4; ++i) {
      l.inner[i] = m(inner_mm[k][i]);
      l.outer[i] = m(outer_mm[k][i]);
    }
    const json& c = links[k].at("contact");
    if (c.is_object()) l.contact = m(point_of(c.at("center")));
  }
  s.palm = m(palm_mm);
  s.d = unit(m(palm_mm + d_mm) - s.palm);
  s.t = unit(m(palm_mm + Vec2{-d_mm.y, d_mm.x}) - s.palm);
  s.axis_px = std::max(10.0, 9.0 * m.scale);
  s.arrow_from = m(arrow_from_mm);
  s.arrow_to = m(arrow_to_mm);
  s.contact_radius = std::max(2.0, std::min(1.6 * m.scale, 6.0));
  take_scores(grasp, s);
  return s;
}

std::vector<std::string> caption_lines(const GraspScene& s, bool ascii) {
  const std::string angle = fixed(s.approach_deg, 1) + (ascii ? " deg" : "\u00B0");
  if (s.caption_lines == 1) {
    return {"Q " + fixed(s.q, 3) + "  " + angle + (s.feasible ? "" : "  infeasible")};
  }
  const std::string xi =
      ascii
          ? "xi_ind " + fixed(s.xi_index, 3) + "   xi_th " + fixed(s.xi_thumb, 3)
          : "\u03BE_ind = " + fixed(s.xi_index, 3) + " \u00B7 \u03BE_th = " + fixed(s.xi_thumb, 3);
  return {s.label, "Q = " + fixed(s.q, 3), xi,
          (ascii ? "approach " : "approach \u03B8p = ") + angle +
              (s.feasible ? ""
               : ascii    ? "  NOT feasible"
                          : "   NOT feasible")};
}

}  // namespace detail

}  // namespace grasp::render
