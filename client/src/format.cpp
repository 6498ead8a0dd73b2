#include "grasp/client/format.h"

#include <cstdio>
#include <ostream>
#include <sstream>
#include <string>

namespace grasp::client {
namespace {

using nlohmann::json;

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);  // "-0.000"
  return s;
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}

std::string lpad(std::string s, std::size_t width) {
  if (s.size() < width) s.insert(0, width - s.size(), ' ');
  return s;
}

std::string yes_no(const json& b) {
  return b.get<bool>() ? "yes" : "no";
}

std::string angles(const json& list) {
  std::string out = "[";
  for (std::size_t k = 0; k < list.size(); ++k) {
    out += (k ? ", " : "") + fixed(list[k].get<double>(), 2);
  }
  return out + "]";
}

std::string palm_text(const json& palm) {
  return "x " + fixed(palm.at("x").get<double>(), 3) + " mm  y " +
         fixed(palm.at("y").get<double>(), 3) + " mm  angle " +
         fixed(palm.at("angle_deg").get<double>(), 2) + " deg";
}

/// before + q_robust + after, or nothing for a grasp without one (an older server's answer).
std::string robust_text(const json& g, const char* before, const char* after) {
  if (!g.contains("q_robust")) return "";
  return before + fixed(g.at("q_robust").get<double>(), 6) + after;
}

/// "  start      a replan's grasp, settled here\n" when a replan gave the grasp its start; then
/// "  refined    Q 0.60 -> 0.78, q_robust ... (1000 poses, 18 kept)\n" for a refined grasp;
/// nothing for one the refinement did not run on (or an older server's answer).
std::string refinement_text(const json& g) {
  std::string start = g.value("start", "") == "replan"
                          ? "  start      a replan's grasp, settled on this outline\n"
                          : "";
  const auto r = g.find("refinement");
  if (r == g.end() || !r->value("refined", false)) return start;
  return start + "  refined    Q " + fixed(r->at("q_before").get<double>(), 6) + " -> " +
         fixed(g.at("q").get<double>(), 6) + ", q_robust " +
         fixed(r->at("q_robust_before").get<double>(), 6) + " -> " +
         fixed(g.at("q_robust").get<double>(), 6) + "   (" +
         std::to_string(r->at("evaluations").get<int>()) + " poses scored, " +
         std::to_string(r->at("accepted").get<int>()) + " moves kept)\n";
}

/// "  refined Q +12.3 %" (Q against the start's) for an alternative's one-line summary.
std::string refined_short(const json& g) {
  const auto r = g.find("refinement");
  if (r == g.end() || !r->value("refined", false)) return "";
  const double before = r->at("q_before").get<double>();
  const double gain = before > 0 ? 100.0 * (g.at("q").get<double>() / before - 1.0) : 0.0;
  return "  refined Q " + std::string(gain >= 0 ? "+" : "") + fixed(gain, 1) + " %";
}

void print_grasp(const json& g, std::ostream& out) {
  out << "  approach   " << fixed(g.at("approach_deg").get<double>(), 2) << " deg\n"
      << "  Q          " << fixed(g.at("q").get<double>(), 6) << "   (xi_ind "
      << fixed(g.at("xi_index").get<double>(), 6) << ", xi_th "
      << fixed(g.at("xi_thumb").get<double>(), 6) << ")\n"
      << robust_text(g, "  q_robust   ", "\n") << refinement_text(g) << "  feasible   "
      << yes_no(g.at("feasible")) << "   enveloping " << yes_no(g.at("enveloping"))
      << "   converged " << yes_no(g.at("converged")) << "   iterations "
      << g.at("iterations").get<int>() << "\n"
      << "  palm       " << palm_text(g.at("palm")) << "\n"
      << "  joints     index " << angles(g.at("joints_deg").at("index")) << " deg   thumb "
      << angles(g.at("joints_deg").at("thumb")) << " deg\n"
      << "  contacts   " << pad("link", 16) << pad("l_mid mm", 10) << pad("length mm", 11)
      << pad("depth mm", 10) << "weight\n";
  for (const json& link : g.at("links")) {
    const json& c = link.at("contact");
    out << "             " << pad(link.at("name").get<std::string>(), 16);
    if (c.is_null()) {
      out << "-\n";
    } else {
      out << pad(fixed(c.at("l_mid_mm").get<double>(), 3), 10)
          << pad(fixed(c.at("length_mm").get<double>(), 3), 11)
          << pad(fixed(c.at("depth_mm").get<double>(), 3), 10)
          << fixed(c.at("weight").get<double>(), 3) << "\n";
    }
  }
}

void print_object(const json& response, std::ostream& out) {
  const json& o = response.at("object");
  out << "object     " << o.at("vertices").get<int>() << " vertices, area "
      << fixed(o.at("area_mm2").get<double>(), 2) << " mm^2, centroid ("
      << fixed(o.at("centroid")[0].get<double>(), 3) << ", "
      << fixed(o.at("centroid")[1].get<double>(), 3) << ") mm\n"
      << "hash       " << response.at("contour_hash").get<std::string>() << "\n";
}

void print_timing(const json& response, std::ostream& out) {
  const json& t = response.at("timing_ms");
  out << "timing     total " << fixed(t.at("total").get<double>(), 1) << " ms, sweep "
      << fixed(t.at("sweep").get<double>(), 1) << " ms\n";
}

void flatten(const json& j, const std::string& path, std::ostream& out) {
  if (j.is_object()) {
    for (const auto& item : j.items())
      flatten(item.value(), path.empty() ? item.key() : path + "." + item.key(), out);
    return;
  }
  out << pad(path, 44) << " " << j.dump() << "\n";
}

}  // namespace

void print_plan_text(const json& result, std::ostream& out) {
  print_object(result, out);
  out << "best grasp\n";
  print_grasp(result.at("best"), out);
  const json& alts = result.at("alternatives");
  out << "alternatives (" << alts.size() << ")\n";
  int rank = 1;
  for (const json& g : alts) {
    out << "  #" << rank++ << "  approach " << lpad(fixed(g.at("approach_deg").get<double>(), 2), 7)
        << " deg  Q " << fixed(g.at("q").get<double>(), 6) << robust_text(g, "  q_robust ", "")
        << "  feasible " << yes_no(g.at("feasible")) << "  enveloping "
        << yes_no(g.at("enveloping")) << refined_short(g) << "  palm " << palm_text(g.at("palm"))
        << "\n";
  }
  if (!result.contains("image")) {  // an image plan's warnings are printed with the image
    for (const json& w : result.value("warnings", json::array()))
      out << "warning    " << w.get<std::string>() << "\n";
  }
  print_timing(result, out);
}

void print_evaluate_text(const json& response, std::ostream& out) {
  print_object(response, out);
  int k = 0;
  for (const json& g : response.at("grasps")) {
    out << "pose " << k++ << "\n";
    print_grasp(g, out);
  }
  print_timing(response, out);
}

void print_defaults_text(const json& defaults, std::ostream& out) {
  out << "graspd defaults (lengths mm, angles degrees)\n";
  flatten(defaults, "", out);
}

void print_image_text(const json& result, std::ostream& out) {
  const json& image = result.at("image");
  out << "image      " << image.at("width_px").get<int>() << " x "
      << image.at("height_px").get<int>() << " px " << image.at("format").get<std::string>() << ", "
      << image.at("pixels_per_mm").get<double>() << " px/mm, polarity "
      << image.at("polarity").get<std::string>() << ", threshold "
      << image.at("threshold").get<int>() << "\n";
  const json& palm = result.at("best").at("palm_px");
  out << "palm px    x " << palm[0].get<double>() << "  y " << palm[1].get<double>() << "\n";
  for (const json& w : result.at("warnings")) out << "warning    " << w.get<std::string>() << "\n";
}

/// A scene: each part in pick order, its image line, its plan; then the scene's warnings.
void print_scene_text(const json& scene, std::ostream& out) {
  const json& parts = scene.at("objects");
  std::size_t k = 0;
  for (const json& r : parts) {
    const json& c = r.at("object").at("centroid");
    out << "part " << ++k << " of " << parts.size() << "  centroid (" << c[0].get<double>() << ", "
        << c[1].get<double>() << ") mm, " << r.value("obstacles", json::array()).size()
        << " obstacles near\n";
    if (const auto gone = r.find("assumed_gone"); gone != r.end()) {  // the clearing order
      out << "pick       "
          << (r.contains("pick") ? std::to_string(r.at("pick").get<int>() + 1)
                                 : std::string("none (no grasp)"));
      if (!gone->empty()) {
        out << ", assumes picks";
        for (const json& p : *gone) out << " " << p.get<int>() + 1;
        out << " gone";
      }
      out << "\n";
    }
    print_image_text(r, out);
    print_plan_text(r, out);
    out << "\n";
  }
  for (const json& w : scene.at("warnings")) out << "warning    " << w.get<std::string>() << "\n";
}

void print_quality_text(const json& m, std::ostream& out) {
  const auto pair = [](const json& p) {
    std::ostringstream s;
    s << "[" << p[0].get<double>() << ", " << p[1].get<double>() << "]";
    return s.str();
  };
  out << "form_closure          " << (m.at("form_closure").get<bool>() ? "true" : "false") << "\n"
      << "epsilon_frictionless  " << m.at("epsilon_frictionless").get<double>() << "\n"
      << "epsilon               " << m.at("epsilon").get<double>() << "  (mu "
      << m.at("mu").get<double>() << ")\n"
      << "volume                " << m.at("volume").get<double>() << "\n"
      << "torque_scale          " << m.at("torque_scale").get<double>() << "\n"
      << "reference             " << pair(m.at("reference")) << "\n"
      << "contacts              " << m.at("contacts").size() << "\n";
  std::size_t k = 0;
  for (const json& c : m.at("contacts")) {
    out << "  " << k++ << "  point " << pair(c.at("point")) << "  normal " << pair(c.at("normal"))
        << "\n";
  }
}

}  // namespace grasp::client
