// SVG pictures: a grasp, the Q curve, the sheet of best grasp and alternatives, the force space.

#include <algorithm>
#include <cmath>
#include <string_view>
#include <vector>

#include "grasp/core/closure.h"
#include "grasp/render/render.h"
#include "render_scene.h"

namespace grasp::render {

using namespace api;  // NOLINT(google-build-using-namespace): the contract this library implements

std::string escape_markup(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n') out += c;
    }
  }
  return out;
}

namespace {

using detail::Caption;
using detail::fixed;
using detail::GraspScene;
using detail::Rgb;
using nlohmann::json;

constexpr std::string_view kFontFamily = "DejaVu Sans, Helvetica, Arial, sans-serif";

// ---------------------------------------------------------------- XML text

std::string escape(std::string_view text) {
  return escape_markup(text);
}

std::string n2(double v) {
  return fixed(v, 2);
}

template <typename Points>
std::string points_attr(const Points& pts) {
  std::string out;
  for (const Vec2& p : pts) {
    if (!out.empty()) out += ' ';
    out += n2(p.x) + "," + n2(p.y);
  }
  return out;
}

/// Opens a standalone SVG document w x h px.
std::string svg_open(double w, double h) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         n2(w) + "\" height=\"" + n2(h) + "\" viewBox=\"0 0 " + n2(w) + " " + n2(h) +
         "\" font-family=\"" + std::string(kFontFamily) +
         "\">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
}

std::string text(Vec2 at, double size, const std::string& s, const Rgb& colour,
                 std::string_view extra = {}) {
  return "<text x=\"" + n2(at.x) + "\" y=\"" + n2(at.y) + "\" font-size=\"" + n2(size) +
         "\" fill=\"" + colour.hex() + "\"" + (extra.empty() ? "" : " " + std::string(extra)) +
         ">" + escape(s) + "</text>\n";
}

/// A line from a to b with a filled arrowhead at b.
std::string arrow(Vec2 a, Vec2 b, double width, const Rgb& colour, std::string_view extra = {}) {
  const Vec2 d = b - a;
  const double len = norm(d);
  if (len <= 0) return {};
  const Vec2 u = (1.0 / len) * d, n = rot90(u);
  const double head = std::min(std::max(4.0 * width, 7.0), 0.6 * len);
  const Vec2 base = b - head * u;
  const std::array<Vec2, 3> tip = {b, base + 0.45 * head * n, base - 0.45 * head * n};
  return "<line x1=\"" + n2(a.x) + "\" y1=\"" + n2(a.y) + "\" x2=\"" + n2(base.x) + "\" y2=\"" +
         n2(base.y) + "\" stroke=\"" + colour.hex() + "\" stroke-width=\"" + n2(width) + "\"" +
         (extra.empty() ? "" : " " + std::string(extra)) + "/>\n<polygon points=\"" +
         points_attr(tip) + "\" fill=\"" + colour.hex() + "\"/>\n";
}

// ---------------------------------------------------------------- one grasp

std::string obstacles_svg(const GraspScene& s, const std::string& prefix) {
  std::string out;
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    out += "<polygon id=\"" + prefix + "obstacle-" + std::to_string(k) +
           "\" class=\"obstacle\" points=\"" + points_attr(s.obstacles[k]) + "\" fill=\"" +
           detail::kObstacleFill.hex() + "\" stroke=\"" + detail::kObstacleStroke.hex() +
           "\" stroke-width=\"1\" stroke-linejoin=\"round\"/>\n";
  }
  return out;
}

std::string object_svg(const GraspScene& s, const std::string& prefix) {
  return obstacles_svg(s, prefix) + "<polygon id=\"" + prefix + "object\" points=\"" +
         points_attr(s.object) + "\" fill=\"" + detail::kObjectFill.hex() + "\" stroke=\"" +
         detail::kObjectStroke.hex() + "\" stroke-width=\"1.2\" stroke-linejoin=\"round\"/>\n";
}

std::string links_svg(const GraspScene& s, const std::string& prefix) {
  std::string out;
  for (const detail::SceneLink& l : s.links) {
    const auto c = detail::link_colours(l.id);
    out += "<g id=\"" + prefix + "link-" + std::to_string(l.id) + "\" class=\"link " +
           escape(l.name) + "\">\n<title>link " + std::to_string(l.id) + " " + escape(l.name) +
           "</title>\n";
    out += "<polygon class=\"inner\" points=\"" + points_attr(l.inner) + "\" fill=\"" +
           c.inner.hex() + "\" stroke=\"" + c.outer.hex() + "\" stroke-width=\"0.6\"/>\n";
    out += "<polygon class=\"outer\" points=\"" + points_attr(l.outer) + "\" fill=\"" +
           c.outer.hex() + "\" stroke=\"" + c.outer.hex() + "\" stroke-width=\"0.6\"/>\n</g>\n";
  }
  return out;
}

std::string contacts_svg(const GraspScene& s, const std::string& prefix) {
  std::string out = "<g id=\"" + prefix + "contacts\">\n";
  for (const detail::SceneLink& l : s.links) {
    if (!l.contact) continue;
    out += "<circle cx=\"" + n2(l.contact->x) + "\" cy=\"" + n2(l.contact->y) + "\" r=\"" +
           n2(s.contact_radius) + "\" fill=\"" + detail::kContact.hex() +
           "\" stroke=\"#ffffff\" stroke-width=\"1\"><title>contact on link " +
           std::to_string(l.id) + "</title></circle>\n";
  }
  return out + "</g>\n";
}

std::string palm_frame_svg(const GraspScene& s, const std::string& prefix) {
  const double w = std::max(1.2, s.font / 9.0);
  const Vec2 d_end = s.palm + s.axis_px * s.d, t_end = s.palm + s.axis_px * s.t;
  std::string out = "<g id=\"" + prefix + "palm-frame\">\n";
  out += arrow(s.palm, d_end, w, detail::kAxisD) + arrow(s.palm, t_end, w, detail::kAxisT);
  out += text(d_end + (0.5 * s.font) * s.d + Vec2{-0.3 * s.font, 0.35 * s.font}, 0.9 * s.font, "d",
              detail::kAxisD, "font-weight=\"bold\"");
  out += text(t_end + (0.5 * s.font) * s.t + Vec2{-0.3 * s.font, 0.35 * s.font}, 0.9 * s.font, "t",
              detail::kAxisT, "font-weight=\"bold\"");
  return out + "</g>\n";
}

std::string approach_svg(const GraspScene& s, const std::string& prefix) {
  return "<g id=\"" + prefix + "approach\">\n" +
         arrow(s.arrow_from, s.arrow_to, std::max(1.5, s.font / 6.0), detail::kArrow,
               "stroke-dasharray=\"6 4\"") +
         "</g>\n";
}

std::string legend_svg(const GraspScene& s, double y) {
  const double f = std::min(0.85 * s.font, 0.92 * s.width / 46.0);  // the line fits the width
  double x = 0.04 * s.width;
  std::string out = "<g id=\"legend\">\n";
  auto swatch = [&](const Rgb& light, const Rgb& dark, const std::string& label) {
    out += "<rect x=\"" + n2(x) + "\" y=\"" + n2(y - 0.8 * f) + "\" width=\"" + n2(0.9 * f) +
           "\" height=\"" + n2(0.9 * f) + "\" fill=\"" + light.hex() + "\"/>\n";
    out += "<rect x=\"" + n2(x + 0.9 * f) + "\" y=\"" + n2(y - 0.8 * f) + "\" width=\"" +
           n2(0.9 * f) + "\" height=\"" + n2(0.9 * f) + "\" fill=\"" + dark.hex() + "\"/>\n";
    out += text({x + 2.2 * f, y}, f, label, detail::kMuted);
    x += (3.4 + 0.62 * static_cast<double>(label.size())) * f;
  };
  const auto index = detail::link_colours(0), palm = detail::link_colours(kPalm),
             thumb = detail::link_colours(4);
  swatch(index.inner, index.outer, "index");
  swatch(palm.inner, palm.outer, "palm");
  swatch(thumb.inner, thumb.outer, "thumb");
  const std::string strips = "light: inner strip A\u2099 \u00B7 dark: outer strip B\u2099";
  out += text({x, y}, f, strips, detail::kMuted);
  x += (1.0 + 0.6 * 34.0) * f;
  out += "<circle cx=\"" + n2(x) + "\" cy=\"" + n2(y - 0.35 * f) + "\" r=\"" + n2(0.35 * f) +
         "\" fill=\"" + detail::kContact.hex() + "\"/>\n";
  out += text({x + 0.7 * f, y}, f, "contact", detail::kMuted);
  return out + "</g>\n";
}

std::string caption_svg(const GraspScene& s, const std::string& prefix) {
  const auto lines = detail::caption_lines(s, false);
  std::string out = "<g id=\"" + prefix + "caption\">\n";
  const double x = 0.04 * s.width;
  double y = s.caption_top + s.font;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const bool bad = !s.feasible && k + 1 == lines.size();
    const bool strong = k <= 1 && lines.size() > 1;
    if (k == 2 && lines.size() > 1) {  // xi with subscripts
      const std::string sub = "<tspan baseline-shift=\"sub\" font-size=\"75%\">";
      out += "<text x=\"" + n2(x) + "\" y=\"" + n2(y) + "\" font-size=\"" + n2(s.font) +
             "\" fill=\"" + detail::kText.hex() + "\">\u03BE" + sub +
             "ind</tspan> = " + fixed(s.xi_index, 3) + " \u00B7 \u03BE" + sub +
             "th</tspan> = " + fixed(s.xi_thumb, 3) + "</text>\n";
    } else {
      out += text({x, y}, k == 1 ? 1.15 * s.font : s.font, lines[k],
                  bad ? detail::kBad : detail::kText, strong ? "font-weight=\"bold\"" : "");
    }
    y += detail::kLineHeight * s.font;
  }
  out += "</g>\n";
  if (s.legend) out += legend_svg(s, y + 0.2 * s.font);
  return out;
}

/// The grasp picture's elements; ids prefixed (a sheet holds several grasps).
std::string grasp_body(const GraspScene& s, const std::string& prefix) {
  return object_svg(s, prefix) + approach_svg(s, prefix) + links_svg(s, prefix) +
         contacts_svg(s, prefix) + palm_frame_svg(s, prefix) + caption_svg(s, prefix);
}

std::optional<Problem> check_options(const RenderOptions& o) {
  if (o.width_px < 64 || o.width_px > 8192) {
    return make_problem(422, "invalid-argument",
                        "width_px must be 64 to 8192, got " + std::to_string(o.width_px),
                        "/width_px");
  }
  return std::nullopt;
}

double title_height(const RenderOptions& o, double font) {
  return o.title.empty() ? 0.0 : 2.0 * font;
}

// ---------------------------------------------------------------- the curve

struct Axis {
  double lo = 0, hi = 1, step = 0.1;
  double px0 = 0, px1 = 1;  ///< pixels of lo and hi
  double operator()(double v) const { return px0 + (v - lo) / (hi - lo) * (px1 - px0); }
};

double nice_step(double span, int max_ticks, std::initializer_list<double> steps) {
  for (double s : steps) {
    if (span / s <= max_ticks) return s;
  }
  return span / max_ticks;
}

std::string curve_axes(const Axis& x, const Axis& y, double font) {
  std::string out = "<g id=\"axes\" stroke=\"#444444\" stroke-width=\"1\">\n";
  out += "<line x1=\"" + n2(x.px0) + "\" y1=\"" + n2(y.px0) + "\" x2=\"" + n2(x.px1) + "\" y2=\"" +
         n2(y.px0) + "\"/>\n<line x1=\"" + n2(x.px0) + "\" y1=\"" + n2(y.px0) + "\" x2=\"" +
         n2(x.px0) + "\" y2=\"" + n2(y.px1) + "\"/>\n</g>\n<g id=\"ticks\">\n";
  for (double v = x.lo; v <= x.hi + 1e-9; v += x.step) {
    const double px = x(v);
    out += "<line x1=\"" + n2(px) + "\" y1=\"" + n2(y.px0) + "\" x2=\"" + n2(px) + "\" y2=\"" +
           n2(y.px0 + 5) + "\" stroke=\"#444444\"/>\n";
    out += "<line x1=\"" + n2(px) + "\" y1=\"" + n2(y.px0) + "\" x2=\"" + n2(px) + "\" y2=\"" +
           n2(y.px1) + "\" stroke=\"#e6e6e6\"/>\n";
    out += text({px, y.px0 + 5 + 1.1 * font}, font, fixed(v, 0), detail::kText,
                "text-anchor=\"middle\"");
  }
  for (double v = y.lo; v <= y.hi + 1e-9; v += y.step) {
    const double py = y(v);
    out += "<line x1=\"" + n2(x.px0 - 5) + "\" y1=\"" + n2(py) + "\" x2=\"" + n2(x.px0) +
           "\" y2=\"" + n2(py) + "\" stroke=\"#444444\"/>\n";
    if (v > y.lo) {
      out += "<line x1=\"" + n2(x.px0) + "\" y1=\"" + n2(py) + "\" x2=\"" + n2(x.px1) + "\" y2=\"" +
             n2(py) + "\" stroke=\"#e6e6e6\"/>\n";
    }
    out += text({x.px0 - 8, py + 0.35 * font}, font, fixed(v, 1), detail::kText,
                "text-anchor=\"end\"");
  }
  out += "</g>\n";
  out += text({0.5 * (x.px0 + x.px1), y.px0 + 5 + 2.6 * font}, 1.05 * font,
              "approach angle \u03B8p (\u00B0)", detail::kText,
              "id=\"x-label\" text-anchor=\"middle\"");
  const Vec2 yl{x.px0 - 3.2 * font, 0.5 * (y.px0 + y.px1)};
  out +=
      text(yl, 1.05 * font, "Q", detail::kText,
           "id=\"y-label\" text-anchor=\"middle\" font-style=\"italic\" transform=\"rotate(-90 " +
               n2(yl.x) + " " + n2(yl.y) + ")\"");
  return out;
}

/// A marked angle: a dashed vertical, a dot, a label "best 40° Q 0.653".
std::string mark(const Axis& x, const Axis& y, double angle, double q, const std::string& what,
                 const Rgb& colour, double font, bool label_below) {
  const double px = x(angle), py = y(q);
  const bool right_half = px > 0.5 * (x.px0 + x.px1);
  const std::string anchor = right_half ? "end" : "start";
  const double dx = right_half ? -6.0 : 6.0;
  const double ty = label_below ? py + 1.5 * font : py - 0.8 * font;
  return "<g id=\"" + what + "\">\n<line x1=\"" + n2(px) + "\" y1=\"" + n2(y.px0) + "\" x2=\"" +
         n2(px) + "\" y2=\"" + n2(py) + "\" stroke=\"" + colour.hex() +
         "\" stroke-dasharray=\"4 3\"/>\n<circle cx=\"" + n2(px) + "\" cy=\"" + n2(py) +
         "\" r=\"4.5\" fill=\"" + colour.hex() + "\"/>\n" +
         text({px + dx, ty}, font, what + " " + fixed(angle, 0) + "\u00B0, Q " + fixed(q, 3),
              colour, "font-weight=\"bold\" text-anchor=\"" + anchor + "\"") +
         "</g>\n";
}

// ---------------------------------------------------------------- the force space (Fig. 11)

struct Wrench {
  Vec2 f;          ///< force (fx, fy)
  double tau = 0;  ///< λτ
  int link = -1;
};

/// The wrenches of a closure object: the contact normals (frictionless), or their cone edges.
std::vector<Wrench> wrenches_of(const std::vector<WrenchContact>& contacts, Vec2 ref, double lambda,
                                double mu, bool friction) {
  std::vector<Wrench> out;
  for (const WrenchContact& c : contacts) {
    const Vec2 t = rot90(c.normal);
    const std::vector<Vec2> forces = friction
                                         ? std::vector<Vec2>{c.normal + mu * t, c.normal - mu * t}
                                         : std::vector<Vec2>{c.normal};
    for (const Vec2& f : forces) out.push_back({f, lambda * cross(c.point - ref, f), c.link});
  }
  return out;
}

/// Convex hull of planar points, counter-clockwise (Andrew's monotone chain); for drawing only,
/// the metrics come from qhull (closure_metrics).
std::vector<Vec2> hull2(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (const Vec2& q : p) {  // lower chain
    while (k >= 2 && cross(h[k - 1] - h[k - 2], q - h[k - 2]) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

/// The hull of the wrenches cut by the plane λτ = 0: the hull of the wrenches on the plane and
/// of the points where segments between wrenches on either side cross it (every edge of the
/// 3-D hull is such a segment, and every such point lies in the hull).
std::vector<Vec2> section_at_zero_torque(const std::vector<Wrench>& w) {
  constexpr double kOnPlane = 1e-12;
  std::vector<Vec2> pts;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (std::abs(w[i].tau) <= kOnPlane) pts.push_back(w[i].f);
    for (std::size_t j = i + 1; j < w.size(); ++j) {
      if ((w[i].tau > kOnPlane && w[j].tau < -kOnPlane) ||
          (w[i].tau < -kOnPlane && w[j].tau > kOnPlane)) {
        const double s = w[i].tau / (w[i].tau - w[j].tau);
        pts.push_back(w[i].f + s * (w[j].f - w[i].f));
      }
    }
  }
  return hull2(pts);
}

struct ForcePanel {
  std::string id, heading, verdict;
  std::vector<Wrench> wrenches;
  double epsilon = 0;
};

struct ForceFrame {
  Vec2 origin;       ///< px
  double scale = 1;  ///< px per force unit
  bool y_down = true;
  Vec2 operator()(Vec2 f) const {
    return {origin.x + scale * f.x, origin.y + (y_down ? 1 : -1) * scale * f.y};
  }
};

std::string polygon_svg(const std::string& id, const std::vector<Vec2>& pts, const ForceFrame& m,
                        std::string_view style) {
  if (pts.size() < 3) return {};
  std::vector<Vec2> px;
  px.reserve(pts.size());
  for (const Vec2& p : pts) px.push_back(m(p));
  return "<polygon id=\"" + id + "\" points=\"" + points_attr(px) + "\" " + std::string(style) +
         "/>\n";
}

std::string force_panel_svg(const ForcePanel& p, const ForceFrame& m, double size, double font) {
  const Rgb hull_stroke{90, 90, 90};
  std::string out = "<g id=\"" + p.id + "\" data-px-per-unit=\"" + fixed(m.scale, 4) +
                    "\" data-epsilon=\"" + fixed(p.epsilon, 6) + "\">\n";
  out += text({0.5 * size, 1.3 * font}, 1.05 * font, p.heading, detail::kText,
              "font-weight=\"bold\" text-anchor=\"middle\"");
  // Axes through the origin and the unit circle (|f| = 1: a frictionless contact's force).
  const double half = 0.5 * (size - 2.0 * font) - 0.2 * font;  // the drawing square
  const std::string axis = "stroke=\"#bdbdbd\" stroke-width=\"1\"";
  out += "<g id=\"" + p.id + "-axes\">\n<line x1=\"" + n2(m.origin.x - half) + "\" y1=\"" +
         n2(m.origin.y) + "\" x2=\"" + n2(m.origin.x + half) + "\" y2=\"" + n2(m.origin.y) + "\" " +
         axis + "/>\n<line x1=\"" + n2(m.origin.x) + "\" y1=\"" + n2(m.origin.y - half) +
         "\" x2=\"" + n2(m.origin.x) + "\" y2=\"" + n2(m.origin.y + half) + "\" " + axis + "/>\n";
  out += "<circle cx=\"" + n2(m.origin.x) + "\" cy=\"" + n2(m.origin.y) + "\" r=\"" + n2(m.scale) +
         "\" fill=\"none\" stroke=\"#d9d9d9\" stroke-dasharray=\"2 3\"/>\n";
  out += text({m.origin.x + half - 0.2 * font, m.origin.y - 0.4 * font}, 0.9 * font, "fx",
              detail::kMuted, "text-anchor=\"end\" font-style=\"italic\"");
  out += text(
      {m.origin.x + 0.4 * font, m.origin.y + (m.y_down ? half - 0.3 * font : -half + 0.9 * font)},
      0.9 * font, "fy", detail::kMuted, "font-style=\"italic\"");
  out += "</g>\n";
  std::vector<Vec2> forces;
  for (const Wrench& w : p.wrenches) forces.push_back(w.f);
  out += polygon_svg(p.id + "-projection", hull2(forces), m,
                     "fill=\"#deebf7\" stroke=\"#9ecae1\" stroke-width=\"1\"");
  out += polygon_svg(p.id + "-section", section_at_zero_torque(p.wrenches), m,
                     "fill=\"#9ecae1\" fill-opacity=\"0.55\" stroke=\"" + hull_stroke.hex() +
                         "\" stroke-width=\"1.4\" stroke-linejoin=\"round\"");
  out += "<g id=\"" + p.id + "-wrenches\">\n";
  for (const Wrench& w : p.wrenches) {
    const Rgb c = w.link >= 0 ? detail::link_colours(w.link).outer : detail::kArrow;
    out += "<g class=\"wrench\"><title>link " + std::to_string(w.link) + ": fx " + fixed(w.f.x, 3) +
           ", fy " + fixed(w.f.y, 3) + ", \u03BB\u03C4 " + fixed(w.tau, 3) + "</title>\n" +
           arrow(m.origin, m(w.f), 1.4, c) + "</g>\n";
  }
  out += "</g>\n";
  if (p.epsilon > 0) {
    out += "<circle id=\"" + p.id + "-epsilon\" cx=\"" + n2(m.origin.x) + "\" cy=\"" +
           n2(m.origin.y) + "\" r=\"" + fixed(p.epsilon * m.scale, 3) +
           "\" fill=\"none\" stroke=\"" + detail::kBad.hex() + "\" stroke-width=\"1.8\"/>\n";
  }
  out += "<circle id=\"" + p.id + "-origin\" cx=\"" + n2(m.origin.x) + "\" cy=\"" + n2(m.origin.y) +
         "\" r=\"2.5\" fill=\"" + detail::kText.hex() + "\"/>\n";
  const double y = size + 1.0 * font;
  out +=
      text({0.5 * size, y}, font, p.epsilon > 0 ? "\u03B5 = " + fixed(p.epsilon, 4) : "\u03B5 = 0",
           detail::kBad, "font-weight=\"bold\" text-anchor=\"middle\"");
  out += text({0.5 * size, y + detail::kLineHeight * font}, 0.9 * font, p.verdict, detail::kText,
              "text-anchor=\"middle\"");
  return out + "</g>\n";
}

}  // namespace

ApiResult<std::string> render_grasp_svg(const json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result([&]() -> ApiResult<std::string> {
    auto grasp = detail::pick_grasp(result, options.grasp);
    if (!grasp) return grasp.error();
    const double w = options.width_px;
    GraspScene s = detail::grasp_scene(result, **grasp, polygon_mm, w, 1.25 * w, options.y_down,
                                       Caption::kFullLegend);
    s.label = detail::grasp_label(options.grasp);
    const double th = title_height(options, s.font);
    std::string out = svg_open(w, s.height + th);
    if (th > 0)
      out += text({0.04 * w, 1.4 * s.font}, 1.2 * s.font, options.title, detail::kText,
                  "font-weight=\"bold\"");
    out += "<g transform=\"translate(0 " + n2(th) + ")\">\n" + grasp_body(s, "") + "</g>\n</svg>\n";
    return out;
  });
}

namespace {

/// A scene part's label: its pick number (1 first) and the picks it assumes gone ("1, 3"). In
/// the "q" order the answer's position; in the "clearing" order "pick" + 1, or "-" unpicked.
struct PickMark {
  std::string number;
  std::string after;
};

PickMark pick_mark(const json& part, std::size_t position) {
  const auto gone = part.find("assumed_gone");
  if (gone == part.end()) return {std::to_string(position + 1), {}};
  PickMark out;
  out.number = part.contains("pick") ? std::to_string(part.at("pick").get<int>() + 1) : "-";
  for (const json& p : *gone) {
    out.after += (out.after.empty() ? "" : ", ") + std::to_string(p.get<int>() + 1);
  }
  return out;
}

/// data-pick (0 first) and data-assumed-gone (picks, space separated) of a clearing order's part.
std::string pick_attributes(const json& part) {
  const auto gone = part.find("assumed_gone");
  if (gone == part.end()) return {};
  std::string list;
  for (const json& p : *gone) list += (list.empty() ? "" : " ") + std::to_string(p.get<int>());
  return (part.contains("pick")
              ? " data-pick=\"" + std::to_string(part.at("pick").get<int>()) + "\""
              : std::string()) +
         " data-assumed-gone=\"" + list + "\"";
}

}  // namespace

ApiResult<std::string> render_scene_svg(const json& scene, const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result([&]() -> ApiResult<std::string> {
    const json& parts = scene.at("objects");
    if (!parts.is_array() || parts.empty()) {
      return make_problem(422, "invalid-argument",
                          "not a scene: \"objects\" must be a non-empty array of RESULTs");
    }
    auto point = [](const json& v) { return Vec2{v.at(0).get<double>(), v.at(1).get<double>()}; };
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    auto add = [&](Vec2 v) {
      x0 = std::min(x0, v.x), y0 = std::min(y0, v.y), x1 = std::max(x1, v.x),
      y1 = std::max(y1, v.y);
    };
    for (const json& r : parts) {
      for (const json& v : r.at("image").at("polygon")) add(point(v));
      for (const json& l : r.at("best").at("links")) {
        for (const char* strip : {"inner", "outer"})
          for (const json& v : l.at(strip)) add(point(v));
      }
    }
    const double w = options.width_px, margin = 0.03 * w, font = std::clamp(w / 55.0, 10.0, 18.0);
    const double th = title_height(options, font);
    const double scale = (w - 2 * margin) / std::max(x1 - x0, 1.0);
    const double h = th + 2 * margin + scale * std::max(y1 - y0, 1.0) + 1.6 * font;
    auto m = [&](Vec2 v) {
      const double y = options.y_down ? v.y - y0 : y1 - v.y;
      return Vec2{margin + scale * (v.x - x0), th + margin + scale * y};
    };
    std::string out = svg_open(w, h);
    if (th > 0)
      out += text({0.04 * w, 1.4 * font}, 1.2 * font, options.title, detail::kText,
                  "font-weight=\"bold\"");
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const json& r = parts[k];
      const json& best = r.at("best");
      const bool feasible = best.at("feasible").get<bool>();
      std::vector<Vec2> outline;
      for (const json& v : r.at("image").at("polygon")) outline.push_back(m(point(v)));
      out += "<g id=\"part-" + std::to_string(k + 1) + "\" class=\"part\"" +
             (feasible ? "" : " opacity=\"0.45\"") + pick_attributes(r) +
             ">\n<polygon class=\"object\" points=\"" + points_attr(outline) + "\" fill=\"" +
             detail::kObjectFill.hex() + "\" stroke=\"" + detail::kObjectStroke.hex() +
             "\" stroke-width=\"1.2\"/>\n";
      for (const json& l : best.at("links")) {
        const auto c = detail::link_colours(l.at("id").get<int>());
        for (const char* strip : {"inner", "outer"}) {
          std::vector<Vec2> q;
          for (const json& v : l.at(strip)) q.push_back(m(point(v)));
          const Rgb& fill = std::string(strip) == "inner" ? c.inner : c.outer;
          out += "<polygon class=\"" + std::string(strip) + "\" points=\"" + points_attr(q) +
                 "\" fill=\"" + fill.hex() + "\" stroke=\"" + c.outer.hex() +
                 "\" stroke-width=\"0.5\"/>\n";
        }
        const json& contact = l.at("contact");
        if (contact.is_object()) {
          const Vec2 p = m(point(contact.at("center")));
          out += "<circle cx=\"" + n2(p.x) + "\" cy=\"" + n2(p.y) + "\" r=\"" + n2(0.25 * font) +
                 "\" fill=\"" + detail::kContact.hex() + "\"/>\n";
        }
      }
      const Vec2 c = m(point(r.at("object").at("centroid")));
      const PickMark mark = pick_mark(r, k);
      out += text({c.x - 1.2 * font, c.y - 0.2 * font}, 1.3 * font, mark.number, detail::kText,
                  "font-weight=\"bold\"");
      out += text({c.x - 1.2 * font, c.y + 1.1 * font}, 0.9 * font,
                  (feasible ? "Q " : "infeasible, Q ") + fixed(best.at("q").get<double>(), 2),
                  detail::kText);
      if (!mark.after.empty()) {
        out += text({c.x - 1.2 * font, c.y + 2.2 * font}, 0.8 * font, "after " + mark.after,
                    detail::kMuted, "class=\"assumed-gone\"");
      }
      out += "</g>\n";
    }
    const bool clearing = parts.front().contains("assumed_gone");
    out +=
        text({margin, h - 0.5 * font}, 0.9 * font,
             std::to_string(parts.size()) +
                 (clearing ? " parts picked in order (1 first), each planned with the parts still "
                             "in place; after: the picks it assumes gone"
                           : " parts in pick order (1 first), each planned with the others as "
                             "obstacles"),
             detail::kMuted);
    return out + "</svg>\n";
  });
}

ApiResult<std::string> render_sheet_svg(const json& result, const Polygon& polygon_mm,
                                        const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result([&]() -> ApiResult<std::string> {
    const std::size_t count = 1 + std::min<std::size_t>(2, result.at("alternatives").size());
    const double w = options.width_px, panel_w = w / 3.0;
    std::vector<GraspScene> panels;
    for (std::size_t k = 0; k < count; ++k) {
      auto grasp = detail::pick_grasp(result, static_cast<int>(k));
      if (!grasp) return grasp.error();
      panels.push_back(detail::grasp_scene(result, **grasp, polygon_mm, panel_w, 1.3 * panel_w,
                                           options.y_down, Caption::kFull));
      panels.back().label = detail::grasp_label(static_cast<int>(k));
    }
    double caption_top = 0;
    for (const GraspScene& s : panels) caption_top = std::max(caption_top, s.caption_top);
    double h = 0;
    for (GraspScene& s : panels) {  // captions side by side, on one line
      s.height += caption_top - s.caption_top;
      s.caption_top = caption_top;
      h = std::max(h, s.height);
    }
    const double font = panels.front().font;
    const std::string title = "Best grasp and alternatives" +
                              (options.title.empty() ? std::string() : ": " + options.title);
    const double th = 2.2 * font;
    const double legend_h = 2.0 * font;
    std::string out = svg_open(w, th + h + legend_h);
    out += text({0.02 * w, 1.5 * font}, 1.2 * font, title, detail::kText, "font-weight=\"bold\"");
    for (std::size_t k = 0; k < panels.size(); ++k) {
      const std::string id = k == 0 ? "best" : "alternative-" + std::to_string(k);
      out += "<g id=\"" + id + "\" transform=\"translate(" + n2(panel_w * static_cast<double>(k)) +
             " " + n2(th) + ")\">\n";
      out += grasp_body(panels[k], id + "-") + "</g>\n";
    }
    GraspScene legend = panels.front();
    legend.width = w;
    legend.font = font;
    out += legend_svg(legend, th + h + 1.3 * font) + "</svg>\n";
    return out;
  });
}

/// Stroke of the robust-score line of the curve picture.
constexpr const char* kRobustHex = "#e6550d";

ApiResult<std::string> render_curve_svg(const json& result, const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result([&]() -> ApiResult<std::string> {
    const json& curve = result.at("curve");
    if (!curve.is_array() || curve.empty()) {
      return make_problem(422, "invalid-argument", "the RESULT has an empty curve: nothing to plot",
                          "/curve");
    }
    const double w = options.width_px, h = 0.6 * w;
    const double font = std::clamp(w / 50.0, 10.0, 18.0);
    std::vector<Vec2> pts;       // (angle, q)
    std::vector<double> robust;  // q_robust per point, when every point has one
    std::vector<bool> feasible;
    double qmax = 0;
    bool has_robust = true;
    for (const json& c : curve) {
      pts.push_back({c.at("approach_deg").get<double>(), c.at("q").get<double>()});
      has_robust = has_robust && c.contains("q_robust");
      if (has_robust) robust.push_back(c.at("q_robust").get<double>());
      feasible.push_back(c.at("feasible").get<bool>());
      qmax = std::max(qmax, pts.back().y);
    }
    // The best grasp refined (docs/method.md) lies above the curve, which keeps the generator's
    // values: the axis holds it too, and a hollow dot marks where it started.
    const json& best = result.at("best");
    const double best_q = best.at("q").get<double>();
    qmax = std::max(qmax, best_q);
    const json refined = best.value("refinement", json::object());
    Axis x, y;
    x.lo = std::floor(pts.front().x);
    x.hi = std::max(std::ceil(pts.back().x), x.lo + 1);
    if (pts.size() > 1 && x.lo == 0 && x.hi > 300 && x.hi < 360) x.hi = 360;
    x.step = nice_step(x.hi - x.lo, 12, {1, 2, 5, 10, 15, 30, 45, 60, 90});
    y.lo = 0;
    y.hi = std::clamp(std::ceil((qmax + 0.05) * 10.0) / 10.0, 0.2, 1.0);
    y.step = y.hi > 0.5 ? 0.2 : 0.1;
    const double top = (options.title.empty() ? 2.2 : 3.4) * font;
    x.px0 = 4.8 * font;
    x.px1 = w - 1.5 * font;
    y.px0 = h - 4.2 * font;
    y.px1 = top + 1.0 * font;

    std::string out = svg_open(w, h);
    out += text({x.px0, 1.5 * font}, 1.2 * font, "Q against the approach angle", detail::kText,
                "font-weight=\"bold\"");
    if (!options.title.empty())
      out += text({x.px0, 2.8 * font}, font, options.title, detail::kMuted);
    out += curve_axes(x, y, font);
    std::vector<Vec2> line;
    line.reserve(pts.size());
    for (const Vec2& p : pts) line.push_back({x(p.x), y(p.y)});
    out += "<polyline id=\"curve\" points=\"" + points_attr(line) +
           "\" fill=\"none\" stroke=\"#2171b5\" stroke-width=\"1.8\" stroke-linejoin=\"round\"/>\n";
    if (has_robust) {
      std::vector<Vec2> low;
      for (std::size_t k = 0; k < pts.size(); ++k) low.push_back({line[k].x, y(robust[k])});
      out += "<polyline id=\"curve-robust\" points=\"" + points_attr(low) +
             "\" fill=\"none\" stroke=\"" + kRobustHex +
             "\" stroke-width=\"1.4\" stroke-dasharray=\"4 2\" stroke-linejoin=\"round\"/>\n";
    }
    std::string bad;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (feasible[k]) continue;
      bad += "<circle cx=\"" + n2(line[k].x) + "\" cy=\"" + n2(line[k].y) +
             "\" r=\"2.6\" fill=\"none\" stroke=\"" + detail::kBad.hex() +
             "\" stroke-width=\"1.2\"/>\n";
    }
    if (!bad.empty()) out += "<g id=\"infeasible\">\n" + bad + "</g>\n";
    const double best_deg = best.at("approach_deg").get<double>();
    const auto worst =
        std::min_element(pts.begin(), pts.end(), [](Vec2 a, Vec2 b) { return a.y < b.y; });
    out += mark(x, y, worst->x, worst->y, "worst", detail::kBad, font, worst->y > 0.5 * y.hi);
    out += mark(x, y, best_deg, best_q, "best", detail::kGood, font, false);
    if (refined.value("refined", false)) {
      out += "<circle id=\"best-before-refinement\" cx=\"" + n2(x(best_deg)) + "\" cy=\"" +
             n2(y(refined.at("q_before").get<double>())) + "\" r=\"3.2\" fill=\"white\" stroke=\"" +
             detail::kGood.hex() + "\" stroke-width=\"1.4\"/>\n";
    }
    // Legend, top right.
    const double lx = x.px1 - (has_robust ? 22.0 : 15.0) * font, ly = top - 0.2 * font;
    out += "<g id=\"curve-legend\">\n<line x1=\"" + n2(lx) + "\" y1=\"" + n2(ly - 0.35 * font) +
           "\" x2=\"" + n2(lx + 1.8 * font) + "\" y2=\"" + n2(ly - 0.35 * font) +
           "\" stroke=\"#2171b5\" stroke-width=\"1.8\"/>\n" +
           text({lx + 2.2 * font, ly}, 0.9 * font, "Q(\u03B8p)", detail::kText) + "<circle cx=\"" +
           n2(lx + 7.4 * font) + "\" cy=\"" + n2(ly - 0.35 * font) +
           "\" r=\"2.6\" fill=\"none\" stroke=\"" + detail::kBad.hex() +
           "\" stroke-width=\"1.2\"/>\n" +
           text({lx + 8.0 * font, ly}, 0.9 * font, "infeasible", detail::kText);
    if (has_robust) {
      out += "<line x1=\"" + n2(lx + 14.0 * font) + "\" y1=\"" + n2(ly - 0.35 * font) + "\" x2=\"" +
             n2(lx + 15.8 * font) + "\" y2=\"" + n2(ly - 0.35 * font) + "\" stroke=\"" +
             kRobustHex + "\" stroke-width=\"1.4\" stroke-dasharray=\"4 2\"/>\n" +
             text({lx + 16.2 * font, ly}, 0.9 * font, "q_robust", detail::kText);
    }
    return out + "</g>\n</svg>\n";
  });
}

namespace {

/// The closure object's contacts, μ, λ and reference; a json::exception for what is not one.
struct ClosureInput {
  std::vector<WrenchContact> contacts;
  double mu = 0, lambda = 1;
  Vec2 reference;
};

ClosureInput closure_input(const json& c) {
  ClosureInput in;
  for (const json& k : c.at("contacts")) {
    const json& p = k.at("point");
    const json& n = k.at("normal");
    in.contacts.push_back({{p.at(0).get<double>(), p.at(1).get<double>()},
                           {n.at(0).get<double>(), n.at(1).get<double>()},
                           k.value("link", -1)});
  }
  in.mu = c.at("mu").get<double>();
  in.lambda = c.at("torque_scale").get<double>();
  const json& r = c.at("reference");
  in.reference = {r.at(0).get<double>(), r.at(1).get<double>()};
  return in;
}

ApiResult<std::string> force_space_svg(const json& closure, const RenderOptions& options,
                                       const std::string& what) {
  const ClosureInput in = closure_input(closure);
  ClosureMetrics m;
  std::string why_none;
  if (auto r = closure_metrics(in.contacts, in.reference, in.lambda, in.mu)) {
    m = std::move(r).value();
  } else {
    if (in.contacts.size() >= 2)  // bad numbers, not merely too few contacts
      return make_problem(422, "invalid-argument", r.error().message, "/closure");
    why_none = std::to_string(in.contacts.size()) + " contact" +
               (in.contacts.size() == 1 ? "" : "s") + ": no hull";
    for (const WrenchContact& c : in.contacts) {  // unit normals, as closure_metrics uses them
      const double len = norm(c.normal);
      m.contacts.push_back({c.point, len > 0 ? (1.0 / len) * c.normal : c.normal, c.link});
    }
  }
  ForcePanel free{
      "frictionless", "frictionless: n",
      why_none.empty()
          ? (m.form_closure ? "form closure" : "no form closure: origin not strictly inside")
          : why_none,
      wrenches_of(m.contacts, in.reference, in.lambda, in.mu, false), m.epsilon_frictionless};
  ForcePanel cone{"friction", "with friction \u03BC = " + fixed(in.mu, 2) + ": n \u00B1 \u03BCt",
                  why_none.empty() ? "hull volume " + fixed(m.volume, 4) : why_none,
                  wrenches_of(m.contacts, in.reference, in.lambda, in.mu, true), m.epsilon};

  const double w = options.width_px, pw = 0.5 * w;
  const double font = std::clamp(w / 50.0, 9.0, 18.0);
  const double th = 2.0 * font;
  double reach = 1.0;
  for (const Wrench& x : cone.wrenches) reach = std::max(reach, norm(x.f));
  ForceFrame frame;
  frame.y_down = options.y_down;
  frame.origin = {0.5 * pw, 2.0 * font + 0.5 * (pw - 2.0 * font)};
  frame.scale = (0.5 * (pw - 2.0 * font) - 0.6 * font) / (1.05 * reach);
  const double panel_h = pw + 3.0 * font;
  const std::vector<std::string> notes = {
      "Wrenches (fx, fy, \u03BB\u03C4) about the centroid, \u03BB = 1/r = " + fixed(in.lambda, 4) +
          " /mm; arrows: their forces (fx, fy), by link colour.",
      "Light: the hull's projection on (fx, fy); outlined: its section at \u03BB\u03C4 = 0; "
      "red: the \u03B5-ball's trace, radius \u03B5.",
  };
  std::size_t longest = 0;
  for (const std::string& s : notes) longest = std::max(longest, s.size());
  const double note_font = std::min(0.85 * font, 0.94 * w / (0.52 * static_cast<double>(longest)));
  const double h = th + panel_h + 0.6 * font + 2.0 * detail::kLineHeight * note_font;

  std::string out = svg_open(w, h);
  const std::string title = "Force space (Fig. 11)" +
                            (options.title.empty() ? "" : ": " + options.title) +
                            (what.empty() ? "" : " \u00B7 " + what);
  out += text({0.03 * w, 1.4 * font}, 1.1 * font, title, detail::kText, "font-weight=\"bold\"");
  out += "<g transform=\"translate(0 " + n2(th) + ")\">\n" +
         force_panel_svg(free, frame, pw, font) + "</g>\n";
  out += "<g transform=\"translate(" + n2(pw) + " " + n2(th) + ")\">\n" +
         force_panel_svg(cone, frame, pw, font) + "</g>\n";
  double y = th + panel_h + 0.6 * font;
  out += "<g id=\"notes\">\n";
  for (const std::string& s : notes) {
    out += text({0.03 * w, y}, note_font, s, detail::kMuted);
    y += detail::kLineHeight * note_font;
  }
  return out + "</g>\n</svg>\n";
}

}  // namespace

ApiResult<std::string> render_closure_svg(const json& closure, const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result(
      [&]() -> ApiResult<std::string> { return force_space_svg(closure, options, ""); });
}

ApiResult<std::string> render_wrench_svg(const json& result, const RenderOptions& options) {
  if (auto p = check_options(options)) return *p;
  return detail::guard_result([&]() -> ApiResult<std::string> {
    auto grasp = detail::pick_grasp(result, options.grasp);
    if (!grasp) return grasp.error();
    const auto closure = (*grasp)->find("closure");
    if (closure == (*grasp)->end() || !closure->is_object()) {
      return make_problem(422, "invalid-argument",
                          "the grasp has no \"closure\" object: nothing to draw in force space",
                          "/closure");
    }
    const json& g = **grasp;
    const std::string what = detail::grasp_label(options.grasp) +
                             ", Q = " + fixed(g.value("q", 0.0), 3) +
                             ", \u03B8p = " + fixed(g.value("approach_deg", 0.0), 1) + "\u00B0";
    return force_space_svg(*closure, options, what);
  });
}

}  // namespace grasp::render
