#include "grasp/api/response.h"

#include <algorithm>
#include <charconv>
#include <system_error>

#include "fields.h"
#include "grasp/api/sha256.h"

namespace grasp::api {
namespace {

using nlohmann::json;

/// Fixed-point text of v with kCanonicalDecimals places; never "-0.000000".
std::string fixed_text(double v) {
  char buf[64];
  const auto r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, kCanonicalDecimals);
  std::string s(buf, r.ec == std::errc() ? r.ptr : buf);
  if (s.find_first_not_of("-0.") == std::string::npos && !s.empty() && s[0] == '-') s.erase(0, 1);
  return s;
}

double round_fixed(double v) {
  const std::string s = fixed_text(v);
  double out = v;
  std::from_chars(s.data(), s.data() + s.size(), out);
  return out == 0.0 ? 0.0 : out;  // -0 -> +0
}

json xy(Vec2 p) {
  return json::array({p.x, p.y});
}

json quad_json(const std::array<Vec2, 4>& quad) {
  json out = json::array();
  for (const Vec2& p : quad) out.push_back(xy(p));
  return out;
}

json contact_json(const std::optional<Contact>& c) {
  if (!c) return nullptr;
  return {{"center", xy(c->center)},
          {"l_mid_mm", c->l_mid_mm},
          {"length_mm", c->length_mm},
          {"area_mm2", c->area_mm2},
          {"depth_mm", c->depth_mm},
          {"weight", c->weight},
          {"span_mm", json::array({c->s_begin_mm, c->s_end_mm})}};
}

const char* coverage_name(Coverage c) {
  return c == Coverage::kBinary ? "binary" : "area";
}

/// Counter-clockwise, from the lexicographically smallest (x, then y) vertex.
void orient_and_start(Polygon& p) {
  if (signed_area(p) < 0) std::reverse(p.begin(), p.end());
  const auto first = std::min_element(
      p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  std::rotate(p.begin(), first, p.end());
}

}  // namespace

Result<CanonicalContour> canonicalize(const Polygon& mm_polygon) {
  auto cleaned = clean_polygon(mm_polygon);
  if (!cleaned) return cleaned.error();
  Polygon p = std::move(cleaned).value();
  // Ordered before the centroid is summed, so any start vertex or orientation gives the same
  // offset to the last bit.
  orient_and_start(p);
  const Vec2 offset = area_centroid(p);
  for (Vec2& v : p) v = {round_fixed(v.x - offset.x), round_fixed(v.y - offset.y)};
  auto again = clean_polygon(p);  // rounding may merge neighbours
  if (!again) return again.error();
  p = std::move(again).value();
  orient_and_start(p);
  return CanonicalContour{std::move(p), offset};
}

Result<Polygon> canonical_contour(const Polygon& mm_polygon) {
  auto c = canonicalize(mm_polygon);
  if (!c) return c.error();
  return std::move(c).value().contour;
}

std::vector<Polygon> canonical_obstacles(const std::vector<Polygon>& obstacles_mm,
                                         const CanonicalContour& canonical,
                                         const PlanParams& params) {
  std::vector<Polygon> all;
  all.reserve(obstacles_mm.size());
  for (const Polygon& o : obstacles_mm) {
    auto cleaned = clean_polygon(o);
    if (!cleaned) continue;
    Polygon p = std::move(cleaned).value();
    for (Vec2& v : p)
      v = {round_fixed(v.x - canonical.offset.x), round_fixed(v.y - canonical.offset.y)};
    auto again = clean_polygon(p);
    if (!again) continue;
    p = std::move(again).value();
    orient_and_start(p);
    all.push_back(std::move(p));
  }
  std::vector<Polygon> out;
  for (std::size_t k : obstacles_near(canonical.contour, params, all)) out.push_back(all[k]);
  std::sort(out.begin(), out.end(), [](const Polygon& a, const Polygon& b) {
    return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end(), [](Vec2 u, Vec2 v) {
      return u.x < v.x || (u.x == v.x && u.y < v.y);
    });
  });
  return out;
}

std::string canonical_hash(const Polygon& poly, const PlanParams& params, double closure_mu,
                           const std::vector<Polygon>& obstacles) {
  Sha256 h;
  h.update("graspd contour hash\nalgorithm ");
  h.update(kAlgorithmVersion);
  h.update("\nvertices " + std::to_string(poly.size()) + "\n");
  for (const Vec2& v : poly) h.update(fixed_text(v.x) + " " + fixed_text(v.y) + "\n");
  h.update("params ");
  h.update(params_json(params).dump());
  h.update("\n");
  if (closure_mu != kDefaultClosureMu) h.update("closure mu " + json(closure_mu).dump() + "\n");
  if (!obstacles.empty()) {
    h.update("obstacles " + std::to_string(obstacles.size()) + "\n");
    for (const Polygon& o : obstacles) {
      h.update("vertices " + std::to_string(o.size()) + "\n");
      for (const Vec2& v : o) h.update(fixed_text(v.x) + " " + fixed_text(v.y) + "\n");
    }
  }
  return "sha256:" + to_hex(h.digest());
}

std::string contour_hash(const Polygon& mm_polygon, const PlanParams& params) {
  auto canonical = canonicalize(mm_polygon);
  return canonical_hash(canonical ? canonical.value().contour : mm_polygon, params);
}

json translate_result(const json& result, Vec2 offset) {
  json out = result;
  const auto shift = [&](json& p) {
    if (!p.is_array() || p.size() != 2) return;
    p[0] = p[0].get<double>() + offset.x;
    p[1] = p[1].get<double>() + offset.y;
  };
  if (auto obstacles = out.find("obstacles"); obstacles != out.end() && obstacles->is_array()) {
    for (json& poly : *obstacles) {
      for (json& v : poly) shift(v);
    }
  }
  const auto shift_grasp = [&](json& g) {
    if (!g.is_object()) return;
    if (auto palm = g.find("palm"); palm != g.end()) {
      (*palm)["x"] = palm->at("x").get<double>() + offset.x;
      (*palm)["y"] = palm->at("y").get<double>() + offset.y;
    }
    if (auto links = g.find("links"); links != g.end()) {
      for (json& link : *links) {
        for (const char* strip : {"inner", "outer"}) {
          for (json& p : link.at(strip)) shift(p);
        }
        json& contact = link.at("contact");
        if (contact.is_object()) shift(contact.at("center"));
      }
    }
    if (auto closure = g.find("closure"); closure != g.end() && closure->is_object()) {
      shift(closure->at("reference"));
      for (json& c : closure->at("contacts")) shift(c.at("point"));
    }
  };
  if (auto object = out.find("object"); object != out.end() && object->is_object()) {
    shift(object->at("centroid"));
    json& bbox = object->at("bbox");
    bbox[0] = bbox[0].get<double>() + offset.x;
    bbox[1] = bbox[1].get<double>() + offset.y;
    bbox[2] = bbox[2].get<double>() + offset.x;
    bbox[3] = bbox[3].get<double>() + offset.y;
  }
  if (auto best = out.find("best"); best != out.end()) shift_grasp(*best);
  for (const char* list : {"alternatives", "grasps"}) {
    if (auto it = out.find(list); it != out.end() && it->is_array()) {
      for (json& g : *it) shift_grasp(g);
    }
  }
  return out;
}

json hand_json(const HandModel& hand) {
  json lengths = json::object(), limits = json::object();
  for (int n = 0; n < kLinkCount; ++n) lengths[link_name(n)] = hand.length(n);
  for (int n : kJoints) {
    const auto k = static_cast<std::size_t>(n);
    limits[link_name(n)] = json::array({hand.joint_min_deg[k], hand.joint_max_deg[k]});
  }
  return {{"link_length_mm", lengths},
          {"strip_mm", hand.strip_mm},
          {"joint_limits_deg", limits},
          {"max_object_extent_mm", hand.max_object_extent_mm()},
          {"min_object_extent_mm", hand.min_object_extent_mm()},
          {"min_wrap_extent_mm", hand.min_wrap_extent_mm()}};
}

json params_json(const PlanParams& params) {
  json quality = {{"angle_unit", "deg"}, {"contact_length_unit", "mm"}};
  for (const auto& f : detail::kQualityFields)
    quality[std::string(f.name)] = params.quality.*f.member;
  json generator = {{"implementation", implementation_name(params.generator.implementation)}};
  for (const auto& f : detail::kGeneratorDoubles)
    generator[std::string(f.name)] = params.generator.*f.member;
  for (const auto& f : detail::kGeneratorInts)
    generator[std::string(f.name)] = params.generator.*f.member;
  json search = {{"mode", search_mode_name(params.search.mode)},
                 {"alternatives", params.search.alternatives}};
  for (const auto& f : detail::kSearchDoubles)
    search[std::string(f.name)] = params.search.*f.member;
  for (const auto& f : detail::kSearchInts) search[std::string(f.name)] = params.search.*f.member;
  search["warm_start"] = params.search.warm_start;
  search["refine"] = params.search.refine.enabled;
  search["refine_evaluations"] = params.search.refine.max_evaluations;
  search["rank"] = rank_name(params.search.rank);
  const RasterParams& r = params.raster;
  return {{"hand", hand_json(params.hand)},
          {"quality", quality},
          {"raster",
           {{"resolution_mm", r.resolution_mm},
            {"coverage", coverage_name(r.coverage)},
            {"supersample", r.supersample}}},
          {"resolution_mm", r.resolution_mm},
          {"generator", generator},
          {"search", search}};
}

json object_json(const ObjectInfo& info) {
  return {
      {"vertices", info.vertices},
      {"area_mm2", info.area_mm2},
      {"centroid", xy(info.centroid)},
      {"bbox", json::array({info.bbox.min.x, info.bbox.min.y, info.bbox.max.x, info.bbox.max.y})},
      {"max_radius_mm", info.max_radius_mm}};
}

ClosureFrame closure_frame(const Polygon& contour, double mu) {
  ClosureFrame f;
  f.outline = std::make_shared<const Outline>(contour);
  f.reference = area_centroid(contour);
  const double r = max_radius(contour, f.reference);
  f.torque_scale = r > 0 ? 1.0 / r : 1.0;
  f.mu = mu;
  return f;
}

json closure_json(const ClosureMetrics& m) {
  json contacts = json::array();
  for (const WrenchContact& c : m.contacts) {
    contacts.push_back({{"point", xy(c.point)}, {"normal", xy(c.normal)}, {"link", c.link}});
  }
  return {{"form_closure", m.form_closure},
          {"epsilon_frictionless", m.epsilon_frictionless},
          {"epsilon", m.epsilon},
          {"mu", m.mu},
          {"volume", m.volume},
          {"torque_scale", m.torque_scale},
          {"reference", xy(m.reference)},
          {"contacts", contacts}};
}

namespace {

/// Metrics of a grasp's contacts; a grasp with too few contacts gets zeros (no closure).
ClosureMetrics grasp_closure(const std::array<LinkFrame, kLinkCount>& frames, const ClosureFrame& f,
                             const PlanParams& params) {
  std::vector<WrenchContact> contacts =
      grasp_contacts(*f.outline, frames, params.hand.strip_mm, params.quality.contact_depth_mm);
  auto m = closure_metrics(contacts, f.reference, f.torque_scale, f.mu);
  if (m) return std::move(m).value();
  ClosureMetrics out;
  out.mu = f.mu;
  out.torque_scale = f.torque_scale;
  out.reference = f.reference;
  out.contacts = std::move(contacts);
  return out;
}

/// What the refinement did: {"refined": false} when it did not run on the grasp.
json refinement_json(const Refinement& r) {
  if (!r.refined) return {{"refined", false}};
  return {{"refined", true},
          {"q_before", r.q_before},
          {"q_robust_before", r.q_robust_before},
          {"evaluations", r.evaluations},
          {"accepted", r.accepted}};
}

}  // namespace

json grasp_json(const Grasp& g, const Planner& planner, const ClosureFrame* closure) {
  const auto& j = g.pose.joint_deg;
  const auto frames = planner.links(g);
  json links = json::array();
  for (int n = 0; n < kLinkCount; ++n) {
    const auto k = static_cast<std::size_t>(n);
    links.push_back({{"id", n},
                     {"name", link_name(n)},
                     {"length_mm", frames[k].length_mm},
                     {"inner", quad_json(frames[k].inner)},
                     {"outer", quad_json(frames[k].outer)},
                     {"contact", contact_json(g.contacts[k])}});
  }
  json w = json::array();
  for (double v : g.quality.w) w.push_back(v);
  json out = {
      {"approach_deg", g.approach_deg},
      {"palm", {{"x", g.pose.palm.x}, {"y", g.pose.palm.y}, {"angle_deg", g.pose.palm_angle_deg}}},
      {"joints_deg",
       {{"index", json::array({j[0], j[1], j[2]})}, {"thumb", json::array({j[4], j[5]})}}},
      {"q", g.quality.q},
      {"q_robust", g.q_robust},
      {"xi_index", g.quality.xi_index},
      {"xi_thumb", g.quality.xi_thumb},
      {"w", w},
      {"feasible", g.feasible},
      {"enveloping", g.enveloping},
      {"converged", g.converged},
      {"iterations", g.iterations},
      {"start", g.from_free_space ? "free_space"
                : g.from_replan   ? "replan"
                                  : "sweep"},
      {"refinement", refinement_json(g.refinement)},
      {"links", links}};
  if (closure != nullptr && closure->outline != nullptr)
    out["closure"] = closure_json(grasp_closure(frames, *closure, planner.params()));
  return out;
}

std::vector<std::string> result_warnings(const SearchResult& result, const Planner& planner) {
  std::vector<std::string> out;
  if (!result.best.feasible && !planner.near_obstacles().empty()) {
    out.emplace_back(
        "no feasible grasp: at every approach angle some link of the hand still overlaps one of "
        "the " +
        std::to_string(planner.near_obstacles().size()) +
        " obstacles near the object (or holds the object in an outer strip); the obstacles "
        "leave the hand no room: move the part or its neighbours apart");
  }
  if (result.best.enveloping) return out;
  const Contacts& c = result.best.contacts;
  std::string touching;
  for (const auto& [yes, name] :
       {std::pair{touches_palm(c), "the palm"}, std::pair{touches_index(c), "the index finger"},
        std::pair{touches_thumb(c), "the thumb"}}) {
    if (yes) touching += (touching.empty() ? "" : " and ") + std::string(name);
  }
  const HandModel& hand = planner.params().hand;
  const Box& b = planner.object().bbox;
  if (!planner.near_obstacles().empty()) {
    const FreeSpaceReport& fs = result.free_space;
    const std::string looked =
        fs.ran ? "; a search of " + std::to_string(fs.sampled) + " palm poses sampled around it (" +
                     std::to_string(fs.runs) +
                     " of them clear of the obstacles, each closed by the generator) found none "
                     "either"
               : "";
    out.emplace_back(
        "no enveloping grasp: at no approach angle do the palm, the index finger and the thumb all "
        "touch the object (the best grasp touches " +
        (touching.empty() ? std::string("nothing") : touching) + ") clear of the " +
        std::to_string(planner.near_obstacles().size()) + " obstacles near it" + looked +
        " (docs/method.md, \"Obstacles\"); give the part more room");
    return out;
  }
  char buf[640];
  std::snprintf(
      buf, sizeof buf,
      "no enveloping grasp: at no approach angle do the palm, the index finger and the thumb all "
      "touch the object (the best grasp touches %s). The object is %.1f x %.1f mm; this hand "
      "wraps objects from about %.1f mm across (a disc on its %.0f mm palm, fingers fully "
      "flexed): plan a larger object, or use a hand with a shorter palm "
      "(hand.link_length_mm.palm) or longer thumb and index links",
      touching.empty() ? "nothing" : touching.c_str(), b.max.x - b.min.x, b.max.y - b.min.y,
      hand.min_wrap_extent_mm(), hand.length(kPalm));
  out.emplace_back(buf);
  return out;
}

json timing_json(const Timing& t) {
  return {{"total", t.total_ms}, {"sweep", t.sweep_ms}};
}

json result_json(const Planner& planner, const SearchResult& result, const std::string& hash,
                 const Timing& timing, const ClosureFrame* closure) {
  json alternatives = json::array();
  for (const Grasp& g : result.alternatives)
    alternatives.push_back(grasp_json(g, planner, closure));
  json curve = json::array();
  for (const CurvePoint& c : result.curve) {
    curve.push_back({{"approach_deg", c.approach_deg},
                     {"q", c.q},
                     {"q_robust", c.q_robust},
                     {"feasible", c.feasible},
                     {"enveloping", c.enveloping},
                     {"iterations", c.iterations}});
  }
  json out = {{"contour_hash", hash},
              {"warnings", result_warnings(result, planner)},
              {"algorithm_version", kAlgorithmVersion},
              {"object", object_json(planner.object())},
              {"best", grasp_json(result.best, planner, closure)},
              {"alternatives", alternatives},
              {"curve", curve},
              {"params", params_json(planner.params())},
              {"timing_ms", timing_json(timing)}};
  if (!planner.near_obstacles().empty()) {
    json obstacles = json::array();
    for (const Polygon& o : planner.near_obstacles()) {
      json poly = json::array();
      for (const Vec2& v : o) poly.push_back(xy(v));
      obstacles.push_back(std::move(poly));
    }
    out["obstacles"] = std::move(obstacles);
  }
  return out;
}

std::optional<Polygon> polygon_from_json(const nlohmann::json& j) {
  if (!j.is_array()) return std::nullopt;
  Polygon out;
  out.reserve(j.size());
  for (const auto& p : j) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return std::nullopt;
    out.push_back({p[0].get<double>(), p[1].get<double>()});
  }
  return out;
}

std::optional<Polygon> result_polygon(const nlohmann::json& result) {
  if (!result.is_object()) return std::nullopt;
  const auto image = result.find("image");
  if (image == result.end() || !image->is_object()) return std::nullopt;
  const auto poly = image->find("polygon");
  if (poly == image->end()) return std::nullopt;
  return polygon_from_json(*poly);
}

}  // namespace grasp::api
