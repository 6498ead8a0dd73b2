#include "grasp/api/request.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "fields.h"
#include "grasp/api/json_reader.h"
#include "grasp/api/simple_polygon.h"

namespace grasp::api {
namespace {

using detail::Errors;
using detail::ObjectReader;
using detail::pointer_join;
using nlohmann::json;

// ---------------------------------------------------------------- JSON text

/// Thrown from the parser callback to stop parsing.
struct ParseRejected : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parser callback: limits nesting depth and rejects a key repeated within one object (nlohmann
/// would keep the last silently; a repeated key is almost always an editing mistake).
class ParseGuard {
 public:
  explicit ParseGuard(int max_depth) : max_depth_(max_depth) {}
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth + 1 > max_depth_) {
          throw ParseRejected("JSON nesting is deeper than " + std::to_string(max_depth_) +
                              " levels");
        }
        if (event == json::parse_event_t::object_start) keys_.emplace_back();
        break;
      case json::parse_event_t::object_end:
        keys_.pop_back();
        break;
      case json::parse_event_t::key:
        if (!keys_.back().insert(parsed.get<std::string>()).second) {
          throw ParseRejected("key " + detail::quote(parsed.get<std::string>()) +
                              " appears twice in one object");
        }
        break;
      default:
        break;
    }
    return true;
  }

 private:
  int max_depth_;
  std::vector<std::set<std::string>> keys_;
};

// ---------------------------------------------------------------- fields

const std::vector<std::string_view> kLinkNames = {"index_distal", "index_middle", "index_proximal",
                                                  "palm",         "thumb_distal", "thumb_proximal"};
const std::vector<std::string_view> kJointNames = {"index_distal", "index_middle", "index_proximal",
                                                   "thumb_distal", "thumb_proximal"};
const std::vector<std::string_view> kUnits = {"mm", "cm", "m", "in"};

std::vector<std::string_view> generator_names() {
  std::vector<std::string_view> out = {"implementation"};
  for (const auto& f : detail::kGeneratorDoubles) out.push_back(f.name);
  for (const auto& f : detail::kGeneratorInts) out.push_back(f.name);
  return out;
}

std::vector<std::string_view> search_names() {
  std::vector<std::string_view> out = {"mode", "alternatives", "warm_start",
                                       "rank", "refine",       "refine_evaluations"};
  for (const auto& f : detail::kSearchDoubles) out.push_back(f.name);
  for (const auto& f : detail::kSearchInts) out.push_back(f.name);
  return out;
}

std::vector<std::string_view> quality_names() {
  std::vector<std::string_view> out = {"angle_unit", "contact_length_unit"};
  for (const auto& f : detail::kQualityFields) out.push_back(f.name);
  return out;
}

std::string num(double v) {
  return json(v).dump();
}

// ---------------------------------------------------------------- sections

double read_units(const ObjectReader& root) {
  std::string units = "mm";
  root.choice("units", kUnits, units);
  return millimetres_per(units);
}

std::string too_many_vertices(std::size_t n, const RequestLimits& limits) {
  return "polygon has " + std::to_string(n) + " vertices; the limit is " +
         std::to_string(limits.max_vertices) + ": simplify the contour";
}

void read_polygon(const ObjectReader& root, const RequestLimits& limits, double scale,
                  Polygon& out) {
  if (root.require("object") == nullptr) return;
  const ObjectReader object = root.object("object", {"polygon"});
  const json* poly = object.require("polygon");
  if (poly == nullptr) return;
  Errors& errors = root.errors();
  const std::string ptr = object.pointer("polygon");
  if (!poly->is_array()) {
    errors.shape(ptr,
                 ptr + " must be an array of [x, y] vertices, got " + detail::type_name(*poly));
    return;
  }
  if (poly->size() > limits.max_vertices) {
    errors.value(ptr, too_many_vertices(poly->size(), limits));
    return;
  }
  out.reserve(poly->size());
  for (std::size_t k = 0; k < poly->size(); ++k) {
    std::array<double, 2> xy{};
    if (detail::read_numbers((*poly)[k], pointer_join(ptr, k), errors, xy, "an [x, y] vertex")) {
      out.push_back({scale * xy[0], scale * xy[1]});
    }
  }
}

/// The object given as an outline (mm) instead of "object": read_polygon's vertex limit.
void take_outline(const ObjectReader& root, const RequestLimits& limits, const Polygon& outline,
                  Polygon& out) {
  if (outline.size() > limits.max_vertices) {
    root.errors().value("/object/polygon", too_many_vertices(outline.size(), limits));
    return;
  }
  out = outline;
}

/// "obstacles" as sent, then `extra` (mm) after them, the limits counting both.
void read_obstacles(const ObjectReader& root, const RequestLimits& limits, double scale,
                    const std::vector<Polygon>& extra, std::vector<Polygon>& out) {
  const json* found = root.find("obstacles");
  if (found == nullptr && extra.empty()) return;
  const json none = json::array();
  const json* list = found != nullptr ? found : &none;
  Errors& errors = root.errors();
  const std::string ptr = root.pointer("obstacles");
  if (!list->is_array()) {
    errors.shape(ptr, ptr + " must be an array of polygons, got " + detail::type_name(*list));
    return;
  }
  if (list->size() + extra.size() > limits.max_obstacles) {
    errors.value(ptr, ptr + " holds " + std::to_string(list->size() + extra.size()) +
                          " obstacles; the limit is " + std::to_string(limits.max_obstacles) +
                          ": send only the obstacles near the object");
    return;
  }
  std::size_t vertices = 0;
  for (const json& poly : *list) vertices += poly.is_array() ? poly.size() : 0;
  for (const Polygon& poly : extra) vertices += poly.size();
  if (vertices > limits.max_obstacle_vertices) {
    errors.value(ptr, ptr + " has " + std::to_string(vertices) + " vertices in all; the limit is " +
                          std::to_string(limits.max_obstacle_vertices) +
                          ": simplify the obstacles");
    return;
  }
  out.resize(list->size());
  for (std::size_t k = 0; k < list->size(); ++k) {
    const json& poly = (*list)[k];
    const std::string at = pointer_join(ptr, k);
    if (!poly.is_array() || poly.size() < 3) {
      errors.shape(at, at + " must be an array of at least 3 [x, y] vertices, got " +
                           (poly.is_array() ? std::to_string(poly.size()) + " vertices"
                                            : detail::type_name(poly)));
      continue;
    }
    out[k].reserve(poly.size());
    for (std::size_t v = 0; v < poly.size(); ++v) {
      std::array<double, 2> xy{};
      if (detail::read_numbers(poly[v], pointer_join(at, v), errors, xy, "an [x, y] vertex")) {
        out[k].push_back({scale * xy[0], scale * xy[1]});
      }
    }
  }
  out.insert(out.end(), extra.begin(), extra.end());
}

/// A derived quantity may be sent back only with the value it has.
void check_derived(const ObjectReader& hand, std::string_view key, double derived,
                   std::string_view how) {
  double given = 0;
  if (!hand.number(key, given)) return;
  if (std::abs(given - derived) <= 1e-9 * std::max(1.0, std::abs(derived))) return;
  const std::string ptr = hand.pointer(key);
  hand.errors().value(ptr, ptr + " is derived (" + std::string(how) + " = " + num(derived) +
                               " mm), got " + num(given) +
                               ": change the link lengths or strip_mm instead");
}

void read_hand(const ObjectReader& root, HandModel& hand) {
  const ObjectReader h =
      root.object("hand", {"link_length_mm", "strip_mm", "joint_limits_deg", "max_object_extent_mm",
                           "min_object_extent_mm", "min_wrap_extent_mm"});
  const ObjectReader lengths = h.object("link_length_mm", kLinkNames);
  for (std::size_t n = 0; n < kLinkNames.size(); ++n)
    lengths.number(kLinkNames[n], hand.link_length_mm[n]);
  h.number("strip_mm", hand.strip_mm);
  const ObjectReader joint_limits = h.object("joint_limits_deg", kJointNames);
  for (std::size_t k = 0; k < kJoints.size(); ++k) {
    std::array<double, 2> range{};
    if (joint_limits.numbers(kJointNames[k], range, "a [min, max] pair")) {
      const auto n = static_cast<std::size_t>(kJoints[k]);
      hand.joint_min_deg[n] = range[0];
      hand.joint_max_deg[n] = range[1];
    }
  }
  check_derived(h, "max_object_extent_mm", hand.max_object_extent_mm(),
                "palm + index_proximal + thumb_proximal");
  check_derived(h, "min_object_extent_mm", hand.min_object_extent_mm(), "2 strip_mm");
  if (h.errors().empty() && !hand.validate()) {  // derived from valid lengths and limits only
    check_derived(h, "min_wrap_extent_mm", hand.min_wrap_extent_mm(),
                  "the smallest disc both fully flexed fingers reach");
  }
}

void read_quality(const ObjectReader& root, QualityParams& quality) {
  const ObjectReader q = root.object("quality", quality_names());
  for (const auto& f : detail::kQualityFields) q.number(f.name, quality.*f.member);
  std::string unit;
  q.choice("angle_unit", {"deg"}, unit);
  q.choice("contact_length_unit", {"mm"}, unit);
}

void read_raster(const ObjectReader& root, RasterParams& raster) {
  const ObjectReader r = root.object("raster", {"resolution_mm", "coverage", "supersample"});
  Errors& errors = root.errors();
  double res_top = 0, res_in = 0;
  const bool have_top = root.number("resolution_mm", res_top);
  const bool have_in = r.number("resolution_mm", res_in);
  detail::reconcile(have_top, res_top, root.pointer("resolution_mm"), have_in, res_in,
                    r.pointer("resolution_mm"), errors, raster.resolution_mm);
  std::string cov_top, cov_in, coverage;
  const bool have_cov_top = root.choice("coverage", {"area", "binary"}, cov_top);
  const bool have_cov_in = r.choice("coverage", {"area", "binary"}, cov_in);
  detail::reconcile(have_cov_top, cov_top, root.pointer("coverage"), have_cov_in, cov_in,
                    r.pointer("coverage"), errors, coverage);
  if (!coverage.empty())
    raster.coverage = coverage == "binary" ? Coverage::kBinary : Coverage::kArea;
  r.integer("supersample", raster.supersample);
}

void read_generator(const ObjectReader& root, GeneratorParams& gen) {
  const ObjectReader g = root.object("generator", generator_names());
  std::string impl;
  if (g.choice("implementation", {"fast", "literal"}, impl)) {
    gen.implementation = impl == "literal" ? Implementation::kLiteral : Implementation::kFast;
  }
  for (const auto& f : detail::kGeneratorDoubles) g.number(f.name, gen.*f.member);
  for (const auto& f : detail::kGeneratorInts) g.integer(f.name, gen.*f.member);
}

void read_search(const ObjectReader& root, SearchParams& search) {
  const ObjectReader s = root.object("search", search_names());
  for (const auto& f : detail::kSearchDoubles) s.number(f.name, search.*f.member);
  for (const auto& f : detail::kSearchInts) s.integer(f.name, search.*f.member);
  s.boolean("warm_start", search.warm_start);
  s.boolean("refine", search.refine.enabled);
  s.integer("refine_evaluations", search.refine.max_evaluations);
  std::string mode;
  if (s.choice("mode", {"fast", "exhaustive"}, mode)) {
    search.mode = mode == "exhaustive" ? SearchMode::kExhaustive : SearchMode::kFast;
  }
  std::string rank;
  if (s.choice("rank", {"q_robust", "q"}, rank)) {
    search.rank = rank == "q" ? Rank::kQ : Rank::kQRobust;
  }
  int alt_top = 0, alt_in = 0;
  const bool have_top = root.integer("alternatives", alt_top);
  const bool have_in = s.integer("alternatives", alt_in);
  detail::reconcile(have_top, alt_top, root.pointer("alternatives"), have_in, alt_in,
                    s.pointer("alternatives"), root.errors(), search.alternatives);
}

/// The object when it is not read from "object": an outline and obstacles beyond those sent.
struct GivenObject {
  const Polygon& outline;             ///< mm
  const std::vector<Polygon>& extra;  ///< mm, after the obstacles sent
};

/// Object, units, hand, quality, raster, generator: what plan and evaluate share.
void read_common(const ObjectReader& root, const RequestLimits& limits, Polygon& polygon,
                 std::vector<Polygon>& obstacles, PlanParams& params,
                 const GivenObject* given = nullptr) {
  const double scale = read_units(root);
  if (given != nullptr) {
    take_outline(root, limits, given->outline, polygon);
  } else {
    read_polygon(root, limits, scale, polygon);
  }
  read_obstacles(root, limits, scale, given != nullptr ? given->extra : std::vector<Polygon>{},
                 obstacles);
  read_hand(root, params.hand);
  read_quality(root, params.quality);
  read_raster(root, params.raster);
  read_generator(root, params.generator);
}

const std::vector<std::string_view> kCommonFields = {
    "object",        "units",    "hand",      "quality", "raster",
    "resolution_mm", "coverage", "generator", "closure", "obstacles"};

void read_closure(const ObjectReader& root, double& mu) {
  const ObjectReader c = root.object("closure", {"mu"});
  double v = 0;
  if (!c.number("mu", v)) return;
  if (!(v >= 0.0 && v <= 100.0)) {
    root.errors().value(c.pointer("mu"),
                        c.pointer("mu") + " must be within [0, 100], got " + num(v));
    return;
  }
  mu = v;
}

std::vector<std::string_view> with(std::vector<std::string_view> base,
                                   const std::vector<std::string_view>& more) {
  base.insert(base.end(), more.begin(), more.end());
  return base;
}

// ---------------------------------------------------------------- poses

void read_pose(const json& j, const std::string& ptr, Errors& errors, HandPose& pose) {
  const ObjectReader p(&j, ptr, errors, {"palm", "joints_deg"});
  p.require("palm");
  p.require("joints_deg");
  const ObjectReader palm = p.object("palm", {"x", "y", "angle_deg"});
  palm.require("x");
  palm.require("y");
  palm.require("angle_deg");
  palm.number("x", pose.palm.x);
  palm.number("y", pose.palm.y);
  palm.number("angle_deg", pose.palm_angle_deg);
  const ObjectReader joints = p.object("joints_deg", {"index", "thumb"});
  joints.require("index");
  joints.require("thumb");
  std::array<double, 3> index{};
  if (joints.numbers("index", index, "[theta0, theta1, theta2]")) {
    for (std::size_t n = 0; n < 3; ++n) pose.joint_deg[n] = index[n];
  }
  std::array<double, 2> thumb{};
  if (joints.numbers("thumb", thumb, "[theta4, theta5]")) {
    pose.joint_deg[4] = thumb[0];
    pose.joint_deg[5] = thumb[1];
  }
}

void read_poses(const ObjectReader& root, const RequestLimits& limits, std::vector<HandPose>& out) {
  const json* poses = root.require("poses");
  if (poses == nullptr) return;
  Errors& errors = root.errors();
  const std::string ptr = root.pointer("poses");
  if (!poses->is_array()) {
    errors.shape(ptr, ptr + " must be an array of poses, got " + detail::type_name(*poses));
    return;
  }
  if (poses->empty() || poses->size() > limits.max_poses) {
    errors.value(ptr, ptr + " must hold 1 to " + std::to_string(limits.max_poses) + " poses, got " +
                          std::to_string(poses->size()));
    return;
  }
  out.resize(poses->size());
  for (std::size_t k = 0; k < poses->size(); ++k)
    read_pose((*poses)[k], pointer_join(ptr, k), errors, out[k]);
}

/// Pointer of joint n within a pose's joints_deg.
std::string joint_pointer(const std::string& pose_ptr, int n) {
  const std::string base = pose_ptr + "/joints_deg/";
  return n <= 2 ? base + "index/" + std::to_string(n) : base + "thumb/" + std::to_string(n - 4);
}

void check_pose(const HandPose& pose, const HandModel& hand, const std::string& ptr,
                Errors& errors) {
  constexpr double kMaxCoordinate = 1e6;  // as the core's polygon limit: 1 km
  if (std::abs(pose.palm.x) > kMaxCoordinate)
    errors.value(ptr + "/palm/x", ptr + "/palm/x must be within +-1e6 mm");
  if (std::abs(pose.palm.y) > kMaxCoordinate)
    errors.value(ptr + "/palm/y", ptr + "/palm/y must be within +-1e6 mm");
  if (std::abs(pose.palm_angle_deg) > 3600.0) {
    errors.value(ptr + "/palm/angle_deg", ptr + "/palm/angle_deg must be within +-3600 degrees");
  }
  for (int n : kJoints) {
    const auto k = static_cast<std::size_t>(n);
    const double v = pose.joint_deg[k];
    if (v >= hand.joint_min_deg[k] && v <= hand.joint_max_deg[k]) continue;
    const std::string jp = joint_pointer(ptr, n);
    errors.value(jp, jp + " = " + num(v) + " lies outside the limits [" +
                         num(hand.joint_min_deg[k]) + ", " + num(hand.joint_max_deg[k]) +
                         "] of joint " + std::to_string(n) + " (" + link_name(n) +
                         ", hand.joint_limits_deg)");
  }
}

// ---------------------------------------------------------------- validation pointers

template <typename P, typename Table>
std::string probe_fields(const P& actual, const Table& table, const std::string& section) {
  for (const auto& f : table) {
    P t;
    t.*f.member = actual.*f.member;
    if (t.validate()) return section + "/" + std::string(f.name);
  }
  return section;
}

std::string hand_pointer(const HandModel& h) {
  for (std::size_t n = 0; n < kLinkNames.size(); ++n) {
    HandModel t;
    t.link_length_mm[n] = h.link_length_mm[n];
    if (t.validate()) return "/hand/link_length_mm/" + std::string(kLinkNames[n]);
  }
  for (std::size_t k = 0; k < kJoints.size(); ++k) {
    const auto n = static_cast<std::size_t>(kJoints[k]);
    HandModel t;
    t.joint_min_deg[n] = h.joint_min_deg[n];
    t.joint_max_deg[n] = h.joint_max_deg[n];
    if (t.validate()) return "/hand/joint_limits_deg/" + std::string(kJointNames[k]);
  }
  return "/hand/strip_mm";
}

std::string raster_pointer(const RasterParams& r) {
  RasterParams t;
  t.resolution_mm = r.resolution_mm;
  return t.validate() ? "/resolution_mm" : "/raster/supersample";
}

std::string generator_pointer(const GeneratorParams& g) {
  std::string p = probe_fields(g, detail::kGeneratorDoubles, "/generator");
  if (p != "/generator") return p;
  return probe_fields(g, detail::kGeneratorInts, "/generator");
}

std::string search_pointer(const SearchParams& s) {
  std::string p = probe_fields(s, detail::kSearchDoubles, "/search");
  if (p != "/search") return p;
  p = probe_fields(s, detail::kSearchInts, "/search");
  if (p != "/search") return p;
  if (s.refine.validate()) return "/search/refine_evaluations";
  SearchParams t;
  t.alternatives = s.alternatives;
  if (t.validate()) return "/alternatives";
  return s.from_deg > s.to_deg ? "/search/from_deg" : "/search";
}

/// Which field a failed PlanParams::validate is about (the core checks sections in this order).
std::string params_pointer(const PlanParams& p) {
  if (p.hand.validate()) return hand_pointer(p.hand);
  if (p.quality.validate()) return probe_fields(p.quality, detail::kQualityFields, "/quality");
  if (p.raster.validate()) return raster_pointer(p.raster);
  if (p.generator.validate()) return generator_pointer(p.generator);
  if (p.search.validate()) return search_pointer(p.search);
  return "/resolution_mm";  // the cross rule: resolution_mm <= hand.strip_mm
}

// ---------------------------------------------------------------- simple polygons

std::string edge_name(std::size_t e, const std::vector<std::size_t>& index) {
  const std::size_t a = index[e], b = index[(e + 1) % index.size()];
  return "edge " + std::to_string(a) + " (vertex " + std::to_string(a) + " -> " +
         std::to_string(b) + ")";
}

/// Refuses a polygon whose boundary touches or crosses itself, naming the vertices or edges
/// (numbered as sent). Polygons clean_polygon refuses (not finite, beyond 1 km, fewer than 3
/// distinct vertices, zero area) are left to it.
std::optional<Problem> check_simple(const Polygon& polygon,
                                    const std::string& pointer = "/object/polygon",
                                    const std::string& slug = "degenerate-object") {
  std::vector<Vec2> p;
  std::vector<std::size_t> index;  ///< p[k] is vertex index[k] of the request
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2 v = polygon[k];
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || std::abs(v.x) > 1e6 || std::abs(v.y) > 1e6) {
      return std::nullopt;
    }
    if (p.empty() || !(p.back() == v)) {
      p.push_back(v);
      index.push_back(k);
    }
  }
  while (p.size() > 1 && p.front() == p.back()) {
    p.pop_back();
    index.pop_back();
  }
  if (p.size() < 3) return std::nullopt;
  const Box b = bounding_box(p);
  const double extent = std::max(b.max.x - b.min.x, b.max.y - b.min.y);
  if (!(std::abs(signed_area(p)) > 1e-9 * extent * extent)) return std::nullopt;
  const std::string fix =
      ": send a simple polygon (its outer contour, each vertex once, edges meeting only at the "
      "vertices they share)";
  const std::optional<SelfContact> contact = find_self_contact(p);
  if (!contact) return std::nullopt;
  if (contact->kind == SelfContact::Kind::kSameVertex) {
    return make_problem(422, slug,
                        "polygon vertex " + std::to_string(index[contact->first]) + " and vertex " +
                            std::to_string(index[contact->second]) +
                            " are the same point, so the boundary touches itself" + fix,
                        pointer);
  }
  return make_problem(422, slug,
                      "polygon " + edge_name(contact->first, index) + " crosses or touches " +
                          edge_name(contact->second, index) + fix,
                      pointer);
  return std::nullopt;
}

}  // namespace

std::optional<Problem> check_obstacle(const Polygon& obstacle, const std::string& pointer) {
  auto cleaned = clean_polygon(obstacle);
  if (!cleaned) {
    return make_problem(422, "invalid-argument",
                        pointer + " is not an obstacle polygon: " + cleaned.error().message,
                        pointer);
  }
  return check_simple(obstacle, pointer, "invalid-argument");
}

bool detail::is_simple_polygon(const Polygon& polygon) {
  return !check_simple(polygon).has_value();
}

double millimetres_per(std::string_view units) {
  if (units == "mm") return 1.0;
  if (units == "cm") return 10.0;
  if (units == "m") return 1000.0;
  if (units == "in") return 25.4;
  return 0.0;
}

namespace {
/// The parser's message quotes the bytes it stopped at, which need not be UTF-8: bytes outside
/// ASCII become '?' so the problem serialises (strict JSON output) whatever was sent.
std::string printable(std::string what) {
  if (const auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
  for (char& c : what) {
    if (static_cast<unsigned char>(c) >= 0x80 || static_cast<unsigned char>(c) < 0x20) c = '?';
  }
  return what;
}
}  // namespace

ApiResult<json> parse_json_text(std::string_view text, const RequestLimits& limits) {
  try {
    return json::parse(text.begin(), text.end(), ParseGuard(limits.max_depth));
  } catch (const json::parse_error& e) {
    return make_problem(400, "malformed-json",
                        "request body is not valid JSON: " + printable(e.what()));
  } catch (const ParseRejected& e) {
    return make_problem(400, "malformed-json", std::string("request body rejected: ") + e.what());
  } catch (const json::out_of_range& e) {  // a number beyond the double range, e.g. 1e400
    return make_problem(
        400, "malformed-json",
        "request body rejected: " + printable(e.what()) + " (numbers must fit a double)");
  }
}

std::optional<Problem> validate_params(const PlanParams& params) {
  const auto error = params.validate();
  if (!error) return std::nullopt;
  return problem_from_error(*error, params_pointer(params));
}

namespace {

ApiResult<PlanRequest> plan_request(const json& request, const RequestLimits& limits,
                                    const GivenObject* given) {
  Errors errors;
  const ObjectReader root(&request, "", errors,
                          with(kCommonFields, {"search", "alternatives", "cache", "frame"}));
  if (!root.present()) return errors.problem();
  PlanRequest out;
  read_common(root, limits, out.polygon, out.obstacles, out.params, given);
  read_search(root, out.params.search);
  read_closure(root, out.closure_mu);
  root.object("cache", {"similar"}).boolean("similar", out.similar);
  out.frame = read_frame(root);
  if (!errors.empty()) return errors.problem();
  if (auto p = validate_params(out.params)) return *p;
  if (auto p = check_simple(out.polygon)) return *p;
  for (std::size_t k = 0; k < out.obstacles.size(); ++k) {
    if (auto p = check_obstacle(out.obstacles[k], pointer_join("/obstacles", k))) return *p;
  }
  return out;
}

ApiResult<EvaluateRequest> evaluate_request(const json& request, const RequestLimits& limits,
                                            const GivenObject* given) {
  Errors errors;
  const ObjectReader root(&request, "", errors, with(kCommonFields, {"poses"}));
  if (!root.present()) return errors.problem();
  EvaluateRequest out;
  read_common(root, limits, out.polygon, out.obstacles, out.params, given);
  read_poses(root, limits, out.poses);
  read_closure(root, out.closure_mu);
  if (!errors.empty()) return errors.problem();
  if (auto p = validate_params(out.params)) return *p;
  if (auto p = check_simple(out.polygon)) return *p;
  for (std::size_t k = 0; k < out.obstacles.size(); ++k) {
    if (auto p = check_obstacle(out.obstacles[k], pointer_join("/obstacles", k))) return *p;
  }
  for (std::size_t k = 0; k < out.poses.size(); ++k) {
    check_pose(out.poses[k], out.params.hand, pointer_join("/poses", k), errors);
  }
  if (!errors.empty()) return errors.problem();
  return out;
}

}  // namespace

ApiResult<PlanRequest> parse_plan_request(const json& request, const RequestLimits& limits) {
  return plan_request(request, limits, nullptr);
}

ApiResult<PlanRequest> parse_plan_request(const json& fields, const Polygon& outline_mm,
                                          const std::vector<Polygon>& extra_obstacles_mm,
                                          const RequestLimits& limits) {
  const GivenObject given{outline_mm, extra_obstacles_mm};
  return plan_request(fields, limits, &given);
}

ApiResult<EvaluateRequest> parse_evaluate_request(const json& request,
                                                  const RequestLimits& limits) {
  return evaluate_request(request, limits, nullptr);
}

ApiResult<EvaluateRequest> parse_evaluate_request(const json& fields, const Polygon& outline_mm,
                                                  const RequestLimits& limits) {
  const std::vector<Polygon> no_extra;
  const GivenObject given{outline_mm, no_extra};
  return evaluate_request(fields, limits, &given);
}

}  // namespace grasp::api
