#include "grasp/render/render.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/service.h"
#include "grasp/vision/image.h"

namespace grasp::render {
using namespace api;     // NOLINT(google-build-using-namespace)
using namespace vision;  // NOLINT(google-build-using-namespace): pictures of planned images
namespace {

using nlohmann::json;

// ---------------------------------------------------------------- XML well-formedness

/// A small XML 1.0 well-formedness check: one root element, properly nested and matching tags,
/// quoted attributes without '<' and without repeats, only the five predefined entities and
/// character references, comments and processing instructions closed. Sets `why` on failure.
class XmlChecker {
 public:
  explicit XmlChecker(std::string_view s) : s_(s) {}

  bool check(std::string& why) {
    int roots = 0;
    while (pos_ < s_.size()) {
      const std::size_t lt = s_.find('<', pos_);
      if (!text(s_.substr(pos_, lt == std::string_view::npos ? std::string_view::npos : lt - pos_),
                stack_.empty())) {
        return fail(why, "bad character data");
      }
      if (lt == std::string_view::npos) break;
      pos_ = lt;
      if (starts("<?")) {
        if (!skip_past("?>")) return fail(why, "unclosed processing instruction");
      } else if (starts("<!--")) {
        if (!skip_past("-->")) return fail(why, "unclosed comment");
      } else if (starts("</")) {
        pos_ += 2;
        const std::string name = read_name();
        skip_space();
        if (name.empty() || !starts(">")) return fail(why, "bad end tag");
        ++pos_;
        if (stack_.empty() || stack_.back() != name)
          return fail(why, "end tag </" + name + "> does not match");
        stack_.pop_back();
      } else {
        ++pos_;
        const std::string name = read_name();
        if (name.empty()) return fail(why, "bad start tag");
        if (stack_.empty() && ++roots > 1) return fail(why, "more than one root element");
        if (!attributes(why)) return false;
        if (starts("/>")) {
          pos_ += 2;
        } else if (starts(">")) {
          ++pos_;
          stack_.push_back(name);
        } else {
          return fail(why, "start tag <" + name + "> not closed");
        }
      }
    }
    if (!stack_.empty()) return fail(why, "unclosed element <" + stack_.back() + ">");
    if (roots != 1) return fail(why, "no root element");
    return true;
  }

 private:
  bool fail(std::string& why, const std::string& what) {
    why = what + " at byte " + std::to_string(pos_);
    return false;
  }
  bool starts(std::string_view p) const { return s_.substr(pos_, p.size()) == p; }
  bool skip_past(std::string_view end) {
    const std::size_t at = s_.find(end, pos_);
    if (at == std::string_view::npos) return false;
    pos_ = at + end.size();
    return true;
  }
  void skip_space() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  static bool name_char(char c, bool first) {
    const auto u = static_cast<unsigned char>(c);
    return std::isalpha(u) || c == '_' || c == ':' || u >= 0x80 ||
           (!first && (std::isdigit(u) || c == '-' || c == '.'));
  }
  std::string read_name() {
    const std::size_t start = pos_;
    while (pos_ < s_.size() && name_char(s_[pos_], pos_ == start)) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }
  /// Entities and references in text or an attribute value; outside the root only whitespace.
  static bool text(std::string_view t, bool outside) {
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (outside && !std::isspace(static_cast<unsigned char>(t[k]))) return false;
      if (t[k] == '<') return false;
      if (t[k] != '&') continue;
      const std::size_t semi = t.find(';', k);
      if (semi == std::string_view::npos) return false;
      const std::string_view ref = t.substr(k + 1, semi - k - 1);
      static const std::set<std::string_view> kEntities = {"amp", "lt", "gt", "quot", "apos"};
      const bool numeric = ref.size() > 1 && ref[0] == '#';
      if (!kEntities.count(ref) && !numeric) return false;
      k = semi;
    }
    return true;
  }
  bool attributes(std::string& why) {
    std::set<std::string> seen;
    while (true) {
      const std::size_t before = pos_;
      skip_space();
      if (starts("/>") || starts(">")) return true;
      if (pos_ == before) return fail(why, "attributes must be separated by whitespace");
      const std::string name = read_name();
      if (name.empty()) return fail(why, "bad attribute");
      if (!seen.insert(name).second) return fail(why, "attribute " + name + " repeated");
      skip_space();
      if (!starts("=")) return fail(why, "attribute " + name + " has no value");
      ++pos_;
      skip_space();
      if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\''))
        return fail(why, "unquoted attribute " + name);
      const char quote = s_[pos_++];
      const std::size_t end = s_.find(quote, pos_);
      if (end == std::string_view::npos) return fail(why, "unterminated attribute " + name);
      if (!text(s_.substr(pos_, end - pos_), false))
        return fail(why, "bad attribute value of " + name);
      pos_ = end + 1;
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::vector<std::string> stack_;
};

::testing::AssertionResult WellFormed(const std::string& xml) {
  std::string why;
  if (XmlChecker(xml).check(why)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "not well-formed XML: " << why;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(XmlChecker, RejectsWhatIsNotWellFormed) {
  EXPECT_TRUE(WellFormed("<?xml version=\"1.0\"?>\n<a x=\"1\"><b/>t &amp; &#955;</a>\n"));
  EXPECT_FALSE(WellFormed("<a><b></a></b>"));
  EXPECT_FALSE(WellFormed("<a x=1/>"));
  EXPECT_FALSE(WellFormed("<a x=\"1\" x=\"2\"/>"));
  EXPECT_FALSE(WellFormed("<a>&nbsp;</a>"));
  EXPECT_FALSE(WellFormed("<a>R&D</a>"));
  EXPECT_FALSE(WellFormed("<a/><b/>"));
  EXPECT_FALSE(WellFormed("<a>"));
  EXPECT_FALSE(WellFormed("<a t=\"<\"/>"));
}

// ---------------------------------------------------------------- fixtures

/// A 70 x 50 mm ellipse, [[x, y], ...].
Polygon ellipse_polygon(Vec2 at = {}) {
  Polygon p;
  for (int k = 0; k < 96; ++k) {
    const Vec2 u = unit_deg(360.0 * k / 96);
    p.push_back(at + Vec2{35 * u.x, 25 * u.y});
  }
  return p;
}

json polygon_json(const Polygon& p) {
  json out = json::array();
  for (const Vec2& v : p) out.push_back({v.x, v.y});
  return out;
}

/// One plan shared by the tests: 36 angles, 3 alternatives.
const json& result() {
  static const json r = [] {
    const json request = {{"object", {{"polygon", polygon_json(ellipse_polygon())}}},
                          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
    auto planned = run_plan(request, serial_executor());
    EXPECT_TRUE(planned.ok());
    return planned.ok() ? *planned : json::object();
  }();
  return r;
}

std::string ok(const ApiResult<std::string>& r) {
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : to_json(r.error()).dump(2));
  return r.ok() ? *r : std::string();
}

// ---------------------------------------------------------------- pictures

TEST(RenderGrasp, SvgIsWellFormedWithOneElementPerLink) {
  const std::string svg = ok(render_grasp_svg(result(), ellipse_polygon()));
  EXPECT_TRUE(WellFormed(svg));
  for (int n = 0; n < 6; ++n) {
    EXPECT_EQ(count(svg, "id=\"link-" + std::to_string(n) + "\""), 1u) << n;
  }
  EXPECT_EQ(count(svg, "class=\"inner\""), 6u);
  EXPECT_EQ(count(svg, "class=\"outer\""), 6u);
  EXPECT_EQ(count(svg, "id=\"object\""), 1u);
  EXPECT_EQ(count(svg, "id=\"approach\""), 1u);
  EXPECT_EQ(count(svg, "id=\"palm-frame\""), 1u);
  std::size_t contacts = 0;
  for (const json& link : result()["best"]["links"]) contacts += link["contact"].is_null() ? 0 : 1;
  EXPECT_GT(contacts, 0u);
  EXPECT_EQ(count(svg, "<circle"), contacts + 1);  // + the legend's dot
  EXPECT_NE(svg.find("Q = "), std::string::npos);
  EXPECT_NE(svg.find("\u03BE<tspan baseline-shift=\"sub\" font-size=\"75%\">ind</tspan>"),
            std::string::npos);
  EXPECT_NE(svg.find(">th</tspan>"), std::string::npos);
  EXPECT_NE(svg.find("\u03B8p = "), std::string::npos);
}

TEST(RenderGrasp, TextIsEscaped) {
  RenderOptions o;
  o.title = "part <A> & \"B\" 'C'";
  const std::string svg = ok(render_grasp_svg(result(), ellipse_polygon(), o));
  EXPECT_TRUE(WellFormed(svg));
  EXPECT_NE(svg.find("part &lt;A&gt; &amp; &quot;B&quot; &apos;C&apos;"), std::string::npos);
  const std::string sheet = ok(render_sheet_svg(result(), ellipse_polygon(), o));
  EXPECT_TRUE(WellFormed(sheet));
  const std::string curve = ok(render_curve_svg(result(), o));
  EXPECT_TRUE(WellFormed(curve));
}

TEST(RenderGrasp, AlternativesAndYUpAreDrawn) {
  for (int k = 0; k <= 3; ++k) {
    RenderOptions o;
    o.grasp = k;
    o.y_down = k % 2 == 0;
    const std::string svg = ok(render_grasp_svg(result(), ellipse_polygon(), o));
    EXPECT_TRUE(WellFormed(svg)) << k;
    EXPECT_NE(svg.find(k == 0 ? "best grasp" : "alternative " + std::to_string(k)),
              std::string::npos);
  }
  RenderOptions missing;
  missing.grasp = 4;
  auto r = render_grasp_svg(result(), ellipse_polygon(), missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 422);
}

TEST(RenderGrasp, PolygonIsAlignedOnTheResultCentroid) {
  // The same outline anywhere in the plane draws the same picture.
  const std::string here = ok(render_grasp_svg(result(), ellipse_polygon()));
  const std::string there = ok(render_grasp_svg(result(), ellipse_polygon({500, -300})));
  EXPECT_EQ(here, there);
}

TEST(RenderGrasp, NotAResultIs422) {
  auto r = render_grasp_svg(json{{"best", 1}}, ellipse_polygon());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 422);
  auto c = render_curve_svg(json::object());
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().status, 422);
  RenderOptions tiny;
  tiny.width_px = 10;
  EXPECT_FALSE(render_grasp_png(result(), ellipse_polygon(), tiny).ok());
}

TEST(RenderGrasp, PngDecodesAndShowsTheHand) {
  RenderOptions o;
  o.width_px = 500;
  const std::string png = ok(render_grasp_png(result(), ellipse_polygon(), o));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const cv::Mat img =
      cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8U, const_cast<char*>(png.data())),
                   cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 500);
  // The index finger's outer strip colour (BGR 181, 113, 33) and the palm's (69, 139, 35) appear.
  auto has = [&](cv::Vec3b c) {
    for (int r = 0; r < img.rows; ++r) {
      for (int k = 0; k < img.cols; ++k) {
        if (img.at<cv::Vec3b>(r, k) == c) return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has({181, 113, 33}));
  EXPECT_TRUE(has({69, 139, 35}));
  // And it is the image graspd reads: PNG through read_image_header.
  EXPECT_TRUE(read_image_header(png, "image/png").ok());
}

TEST(RenderCurve, SvgHasLabelledAxesAndBestAndWorstMarked) {
  const std::string svg = ok(render_curve_svg(result()));
  EXPECT_TRUE(WellFormed(svg));
  EXPECT_EQ(count(svg, "id=\"curve\""), 1u);
  EXPECT_EQ(count(svg, "id=\"best\""), 1u);
  EXPECT_EQ(count(svg, "id=\"worst\""), 1u);
  EXPECT_NE(svg.find("approach angle \u03B8p (\u00B0)"), std::string::npos);
  EXPECT_NE(svg.find("id=\"y-label\""), std::string::npos);
  const std::string best_label =
      "best " + std::to_string(static_cast<int>(result()["best"]["approach_deg"].get<double>())) +
      "\u00B0";
  EXPECT_NE(svg.find(best_label), std::string::npos) << best_label;
  // One polyline vertex per approach angle.
  const auto at = svg.find("id=\"curve\" points=\"");
  ASSERT_NE(at, std::string::npos);
  const auto end = svg.find('"', at + 19);
  EXPECT_EQ(count(svg.substr(at + 19, end - at - 19), ","), result()["curve"].size());
  // q_robust beside Q, one vertex per approach angle too, and in the legend.
  const auto robust = svg.find("id=\"curve-robust\" points=\"");
  ASSERT_NE(robust, std::string::npos);
  const auto robust_end = svg.find('"', robust + 26);
  EXPECT_EQ(count(svg.substr(robust + 26, robust_end - robust - 26), ","),
            result()["curve"].size());
  EXPECT_NE(svg.find(">q_robust<"), std::string::npos);
  // The refined best lies above the curve; a hollow dot marks its start, and only when refined.
  ASSERT_TRUE(result()["best"]["refinement"]["refined"].get<bool>());
  EXPECT_EQ(count(svg, "id=\"best-before-refinement\""), 1u);
  json unrefined = result();
  unrefined["best"]["refinement"] = {{"refined", false}};
  EXPECT_EQ(count(ok(render_curve_svg(unrefined)), "best-before-refinement"), 0u);
}

TEST(RenderSheet, BestAndTwoAlternativesWithTheirQ) {
  const std::string svg = ok(render_sheet_svg(result(), ellipse_polygon()));
  EXPECT_TRUE(WellFormed(svg));
  for (const std::string panel : {"best", "alternative-1", "alternative-2"}) {
    EXPECT_EQ(count(svg, "id=\"" + panel + "\""), 1u) << panel;
    for (int n = 0; n < 6; ++n) {
      EXPECT_EQ(count(svg, "id=\"" + panel + "-link-" + std::to_string(n) + "\""), 1u)
          << panel << n;
    }
  }
  EXPECT_EQ(count(svg, "alternative-3"), 0u);
  EXPECT_EQ(count(svg, "Q = "), 3u);
  // Every id is unique.
  std::set<std::string> ids;
  for (std::size_t at = svg.find(" id=\""); at != std::string::npos;
       at = svg.find(" id=\"", at + 1)) {
    const auto end = svg.find('"', at + 5);
    EXPECT_TRUE(ids.insert(svg.substr(at + 5, end - at - 5)).second)
        << svg.substr(at + 5, end - at - 5);
  }
}

TEST(RenderSheet, ContactSheetPngHasOneTilePerResult) {
  std::vector<ContactSheetTile> tiles;
  for (int k = 0; k < 5; ++k)
    tiles.push_back({&result(), ellipse_polygon(), "ellipse-" + std::to_string(k)});
  const std::string png = ok(render_contact_sheet_png(tiles, 3, 160));
  const cv::Mat img =
      cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8U, const_cast<char*>(png.data())),
                   cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 3 * 160);
  EXPECT_GT(img.rows, 2 * 160);
  EXPECT_FALSE(render_contact_sheet_png({}, 3, 160).ok());
}

TEST(RenderImage, PlanImageResultCarriesItsPolygon) {
  cv::Mat img(240, 300, CV_8UC1, cv::Scalar(255));
  cv::ellipse(img, cv::Point(150, 120), cv::Size(105, 75), 20, 0, 360, cv::Scalar(0), cv::FILLED);
  std::vector<std::uint8_t> buf;
  ASSERT_TRUE(cv::imencode(".png", img, buf));
  const json options = {{"image", {{"pixels_per_mm", 3}}}, {"search", {{"step_deg", 30}}}};
  auto r = plan_image(std::string(buf.begin(), buf.end()), "image/png", options, serial_executor());
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  const auto poly = result_polygon(*r);
  ASSERT_TRUE(poly.has_value());
  EXPECT_GT(poly->size(), 8u);
  EXPECT_FALSE(result_polygon(result()).has_value());
  const std::string svg = ok(render_grasp_svg(*r, *poly));
  EXPECT_TRUE(WellFormed(svg));
  EXPECT_EQ(count(svg, "id=\"link-"), 6u);
}

// ---------------------------------------------------------------- force space (Fig. 11)

/// The tag that carries id="<id>" (from '<' to '>'); "" when absent.
std::string tag_with_id(const std::string& svg, const std::string& id) {
  const auto at = svg.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  const auto open = svg.rfind('<', at), close = svg.find('>', at);
  return svg.substr(open, close - open + 1);
}

/// A numeric attribute of a tag; NaN when absent.
double attr(const std::string& tag, const std::string& name) {
  const auto at = tag.find(" " + name + "=\"");
  if (at == std::string::npos) return std::nan("");
  return std::stod(tag.substr(at + name.size() + 3));
}

std::vector<Vec2> points_of(const std::string& tag) {
  std::vector<Vec2> out;
  const auto at = tag.find(" points=\"");
  if (at == std::string::npos) return out;
  std::istringstream in(tag.substr(at + 9, tag.find('"', at + 9) - at - 9));
  double x = 0, y = 0;
  char comma = 0;
  while (in >> x >> comma >> y) out.push_back({x, y});
  return out;
}

/// Smallest distance from p to the edges of a convex polygon, negative when p is outside it.
double inside_margin(const std::vector<Vec2>& poly, Vec2 p) {
  double margin = std::numeric_limits<double>::infinity();
  const double orient = signed_area(poly) >= 0 ? 1.0 : -1.0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
    margin = std::min(margin, orient * cross(b - a, p - a) / norm(b - a));
  }
  return margin;
}

json closure_of(const json& contacts, double mu) {
  auto r = run_quality({{"contacts", contacts}, {"mu", mu}});
  EXPECT_TRUE(r.ok());
  return r.ok() ? *r : json::object();
}

// The four frictionless contacts (ε = 0.35355) and the square pinched by two antipodal
// contacts (no form closure; ε = 1/3 with μ = 0.5).
const json kFour = {{{"point", {1, 0.5}}, {"normal", {-1, 0}}},
                    {{"point", {-1, -0.5}}, {"normal", {1, 0}}},
                    {{"point", {0.5, 1}}, {"normal", {0, -1}}},
                    {{"point", {-0.5, -1}}, {"normal", {0, 1}}}};
const json kPinch = {{{"point", {1, 0}}, {"normal", {-1, 0}}},
                     {{"point", {-1, 0}}, {"normal", {1, 0}}}};

TEST(RenderWrench, SvgIsWellFormedWithBothPanelsAndEveryWrench) {
  const std::string svg = ok(render_wrench_svg(result()));
  EXPECT_TRUE(WellFormed(svg));
  const std::size_t contacts = result()["best"]["closure"]["contacts"].size();
  ASSERT_GE(contacts, 2u);
  EXPECT_EQ(count(svg, "class=\"wrench\""), 3 * contacts);  // n, and n ± μt
  for (const std::string panel : {"frictionless", "friction"}) {
    EXPECT_EQ(count(svg, "id=\"" + panel + "\""), 1u) << panel;
    EXPECT_EQ(count(svg, "id=\"" + panel + "-origin\""), 1u) << panel;
    EXPECT_EQ(count(svg, "id=\"" + panel + "-projection\""), 1u) << panel;
    EXPECT_EQ(count(svg, "id=\"" + panel + "-section\""), 1u) << panel;
  }
  EXPECT_NE(svg.find("Force space (Fig. 11)"), std::string::npos);
  EXPECT_NE(svg.find("best grasp, Q = "), std::string::npos);
  for (int k = 1; k <= 3; ++k) {
    RenderOptions o;
    o.grasp = k;
    EXPECT_TRUE(WellFormed(ok(render_wrench_svg(result(), o)))) << k;
  }
}

TEST(RenderWrench, CircleRadiusIsEpsilonInDrawingUnits) {
  // The four contacts: ε = 0.35355 frictionless, known independently of the drawing.
  const std::string four = ok(render_closure_svg(closure_of(kFour, 0.0)));
  const double scale = attr(tag_with_id(four, "frictionless"), "data-px-per-unit");
  ASSERT_GT(scale, 10.0);
  EXPECT_NEAR(attr(tag_with_id(four, "frictionless-epsilon"), "r") / scale, 0.35355, 1e-4);
  // A planned grasp: both circles are the RESULT's ε, on the same scale in both panels.
  const std::string svg = ok(render_wrench_svg(result()));
  const json& closure = result()["best"]["closure"];
  for (const auto& [panel, key] :
       {std::pair{"frictionless", "epsilon_frictionless"}, std::pair{"friction", "epsilon"}}) {
    const double eps = closure[key].get<double>(),
                 s = attr(tag_with_id(svg, panel), "data-px-per-unit");
    if (eps == 0) {
      EXPECT_EQ(count(svg, std::string("id=\"") + panel + "-epsilon\""), 0u) << panel;
      continue;
    }
    EXPECT_NEAR(attr(tag_with_id(svg, std::string(panel) + "-epsilon"), "r"), eps * s, 2e-3)
        << panel;
  }
  EXPECT_EQ(attr(tag_with_id(svg, "frictionless"), "data-px-per-unit"),
            attr(tag_with_id(svg, "friction"), "data-px-per-unit"));
}

TEST(RenderWrench, CircleLiesInsideTheHullsSectionAndProjection) {
  for (const std::string& svg :
       {ok(render_closure_svg(closure_of(kFour, 0.5))),
        ok(render_closure_svg(closure_of(kPinch, 0.5))), ok(render_wrench_svg(result()))}) {
    for (const std::string panel : {"frictionless", "friction"}) {
      const std::string circle = tag_with_id(svg, panel + "-epsilon");
      if (circle.empty()) continue;
      const Vec2 centre{attr(circle, "cx"), attr(circle, "cy")};
      const double r = attr(circle, "r");
      for (const std::string hull : {"-section", "-projection"}) {
        const auto poly = points_of(tag_with_id(svg, panel + hull));
        ASSERT_GE(poly.size(), 3u) << panel << hull;
        EXPECT_GE(inside_margin(poly, centre), r - 0.02) << panel << hull;
      }
    }
  }
}

TEST(RenderWrench, AntipodalPinchHasACircleOnlyWithFriction) {
  const std::string svg = ok(render_closure_svg(closure_of(kPinch, 0.5)));
  EXPECT_TRUE(WellFormed(svg));
  EXPECT_EQ(count(svg, "id=\"frictionless-epsilon\""), 0u);
  EXPECT_NE(svg.find("no form closure"), std::string::npos);
  const double scale = attr(tag_with_id(svg, "friction"), "data-px-per-unit");
  EXPECT_NEAR(attr(tag_with_id(svg, "friction-epsilon"), "r") / scale, 1.0 / 3.0, 1e-4);
  // Frictionless, the two forces are opposite: a segment, so no projection polygon either.
  EXPECT_EQ(count(svg, "id=\"frictionless-projection\""), 0u);
}

TEST(RenderWrench, GraspWithoutClosureOrMissingIs422) {
  json stripped = result();
  stripped["best"].erase("closure");
  auto r = render_wrench_svg(stripped);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 422);
  RenderOptions missing;
  missing.grasp = 4;
  auto m = render_wrench_svg(result(), missing);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().status, 422);
  auto bad = render_closure_svg(json{{"contacts", 3}});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().status, 422);
  // One contact: drawn, with no hull and ε = 0.
  json one = closure_of(kPinch, 0.5);
  one["contacts"].erase(1);
  const std::string svg = ok(render_closure_svg(one));
  EXPECT_TRUE(WellFormed(svg));
  EXPECT_EQ(count(svg, "-epsilon\""), 0u);
  EXPECT_NE(svg.find("1 contact: no hull"), std::string::npos);
}

}  // namespace
}  // namespace grasp::render

// ---------------------------------------------------------------- obstacles and scenes

namespace grasp::render {
using namespace api;     // NOLINT(google-build-using-namespace)
using namespace vision;  // NOLINT(google-build-using-namespace): pictures of planned images
namespace {

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(RenderObstacles, AResultsObstaclesAreDrawnClippedAndTheSceneShowsEveryPart) {
  const Polygon rect = {{-30, -20}, {30, -20}, {30, 20}, {-30, 20}};
  json request = {{"object", {{"polygon", {{-30, -20}, {30, -20}, {30, 20}, {-30, 20}}}}},
                  {"search", {{"step_deg", 10}}},
                  {"obstacles", {{{-150, 45}, {150, 45}, {150, 55}, {-150, 55}}}}};
  auto r = run_plan(request, serial_executor());
  ASSERT_TRUE(r.ok());
  auto svg = render_grasp_svg(*r, rect);
  ASSERT_TRUE(svg.ok());
  EXPECT_EQ(count_of(*svg, "class=\"obstacle\""), 1u);
  auto png = render_grasp_png(*r, rect);
  ASSERT_TRUE(png.ok());
  // Without obstacles nothing of the kind is drawn.
  request.erase("obstacles");
  auto plain = run_plan(request, serial_executor());
  EXPECT_EQ(count_of(*render_grasp_svg(*plain, rect), "class=\"obstacle\""), 0u);

  // A scene of two parts: one group per part, in pick order.
  json second = *plain;
  json first = *r;
  for (json* part : {&first, &second}) {
    json poly = json::array();
    for (const Vec2& v : rect) poly.push_back({v.x, v.y});
    (*part)["image"] = {{"polygon", poly}};
  }
  const json scene = {{"objects", {first, second}}, {"warnings", json::array()}};
  auto picture = render_scene_svg(scene);
  ASSERT_TRUE(picture.ok()) << to_json(picture.error()).dump();
  EXPECT_NE(picture->find("id=\"part-1\""), std::string::npos);
  EXPECT_NE(picture->find("id=\"part-2\""), std::string::npos);
  EXPECT_EQ(count_of(*picture, "class=\"object\""), 2u);
  EXPECT_FALSE(render_scene_svg(json{{"objects", json::array()}}).ok());
  EXPECT_FALSE(render_scene_svg(*plain).ok());
  EXPECT_EQ(picture->find("data-pick"), std::string::npos) << "the q order has no picks";

  // The clearing order: pick numbers, the picks assumed gone, an unpicked part marked "-".
  first["pick"] = 0;
  first["assumed_gone"] = json::array();
  second["pick"] = 1;
  second["assumed_gone"] = {0};
  json third = second;
  third.erase("pick");
  third["assumed_gone"] = {0, 1};
  const json cleared = {{"objects", {first, second, third}}, {"warnings", json::array()}};
  auto marked = render_scene_svg(cleared);
  ASSERT_TRUE(marked.ok()) << to_json(marked.error()).dump();
  EXPECT_NE(marked->find("data-pick=\"1\" data-assumed-gone=\"0\""), std::string::npos);
  EXPECT_NE(marked->find("id=\"part-3\" class=\"part\" data-assumed-gone=\"0 1\""),
            std::string::npos);
  EXPECT_EQ(count_of(*marked, "class=\"assumed-gone\""), 2u);
  EXPECT_NE(marked->find(">after 1, 2<"), std::string::npos);
  EXPECT_NE(marked->find(">-<"), std::string::npos);
}

}  // namespace
}  // namespace grasp::render
