// graspctl render: plans (here or on graspd), then draws the result as SVG and PNG files.
#include <filesystem>
#include <functional>
#include <istream>
#include <ostream>
#include <variant>

#include "cli_commands.h"
#include "cli_io.h"
#include "cli_outcome.h"
#include "grasp/api/request.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"
#include "grasp/render/render.h"

namespace grasp::client::cli {
namespace {

using nlohmann::json;

/// The RESULT to draw and the object's polygon (mm, the RESULT's frame).
struct Planned {
  json result;
  Polygon polygon;
};

/// Plans (here or on the server) and finds the polygon to draw; an Outcome on failure.
std::variant<Planned, Outcome> plan_for_render(const Options& o, std::istream& in) {
  Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return r;
  if (!o.image.empty()) {
    auto polygon = api::result_polygon(r.body);
    return Planned{std::move(r.body), polygon.value_or(Polygon{})};
  }
  auto request = api::parse_json_text(r.request);
  if (!request) return from_problem(request.error());
  auto parsed = api::parse_plan_request(*request);  // the polygon in mm, whatever the units
  if (!parsed) return from_problem(parsed.error());
  return Planned{std::move(r.body), parsed->polygon};
}

/// render --objects all: the scene picture (and result.json with --out).
int render_scene(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.png.empty() || !o.curve.empty() || !o.sheet.empty() || !o.wrench.empty() || o.grasp != 0) {
    return usage_error(err, "a scene is one picture: --out DIR or --svg FILE", o.command);
  }
  std::string svg = o.svg, result_path;
  if (!o.out_dir.empty()) {
    if (!make_directory(o.out_dir, err)) return kExitIo;
    if (svg.empty()) svg = (std::filesystem::path(o.out_dir) / "scene.svg").string();
    result_path = (std::filesystem::path(o.out_dir) / "result.json").string();
  }
  if (svg.empty())
    return usage_error(err, "say where to write: --out DIR or --svg FILE", o.command);
  const Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return report(r, err);
  render::RenderOptions ro;
  ro.width_px = o.width ? o.width : 960;
  ro.y_down = !o.y_up;
  ro.title = std::filesystem::path(o.image).filename().string();
  auto bytes = render::render_scene_svg(r.body, ro);
  if (!bytes) return report_problem(bytes.error(), err);
  if (!write_file(svg, *bytes, err)) return kExitIo;
  out << svg << "\n";
  if (!result_path.empty()) {
    if (!write_file(result_path, r.body.dump(2, ' ', false, json::error_handler_t::replace) + "\n",
                    err))
      return kExitIo;
    out << result_path << "\n";
  }
  return write_output(out, err);
}

}  // namespace

int run_render(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.image_options.empty() && o.image.empty()) {
    return usage_error(err,
                       "--pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px, "
                       "--objects and --order go "
                       "with "
                       "--image",
                       o.command);
  }
  if (o.image.empty() ? o.positional.size() != 1 : o.positional.size() > 1) {
    return usage_error(err,
                       o.image.empty()
                           ? "expected one request file (or - for stdin), or --image FILE"
                           : "with --image, give at most one request file",
                       o.command);
  }
  std::string svg = o.svg, png = o.png, curve = o.curve, sheet = o.sheet, wrench = o.wrench;
  std::string result_path;
  if (!o.out_dir.empty()) {
    if (!make_directory(o.out_dir, err)) return kExitIo;
    const std::filesystem::path dir(o.out_dir);
    auto in_dir = [&](std::string& path, const char* name) {
      if (path.empty()) path = (dir / name).string();
    };
    in_dir(svg, "grasp.svg");
    in_dir(png, "grasp.png");
    in_dir(curve, "curve.svg");
    in_dir(sheet, "sheet.svg");
    in_dir(wrench, "wrench.svg");
    result_path = (dir / "result.json").string();
  }
  if (svg.empty() && png.empty() && curve.empty() && sheet.empty() && wrench.empty()) {
    return usage_error(
        err, "say where to write: --out DIR, or --svg, --png, --curve, --sheet, --wrench FILE",
        o.command);
  }
  if (o.image_options.value("objects", "") == "all") return render_scene(o, in, out, err);
  auto outcome = plan_for_render(o, in);
  if (const auto* failed = std::get_if<Outcome>(&outcome)) return report(*failed, err);
  const Planned* planned = &std::get<Planned>(outcome);
  render::RenderOptions ro;
  ro.width_px = o.width ? o.width : 640;
  ro.y_down = !o.y_up;
  ro.grasp = o.grasp;
  if (!o.image.empty()) ro.title = std::filesystem::path(o.image).filename().string();
  render::RenderOptions sheet_ro = ro;
  sheet_ro.width_px = o.width ? o.width : 960;
  render::RenderOptions wrench_ro = ro;
  wrench_ro.width_px = o.width ? o.width : 800;
  struct Job {
    const std::string& path;
    std::function<api::ApiResult<std::string>()> draw;
  };
  const json& r = planned->result;
  const Polygon& poly = planned->polygon;
  const std::vector<Job> jobs = {
      {svg, [&] { return render::render_grasp_svg(r, poly, ro); }},
      {png, [&] { return render::render_grasp_png(r, poly, ro); }},
      {curve, [&] { return render::render_curve_svg(r, ro); }},
      {sheet, [&] { return render::render_sheet_svg(r, poly, sheet_ro); }},
      {wrench, [&] { return render::render_wrench_svg(r, wrench_ro); }},
      {result_path,
       [&]() -> api::ApiResult<std::string> {
         return r.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
       }},
  };
  for (const Job& job : jobs) {
    if (job.path.empty()) continue;
    auto bytes = job.draw();
    if (!bytes) return report_problem(bytes.error(), err);
    if (!write_file(job.path, *bytes, err)) return kExitIo;
    out << job.path << "\n";
  }
  return write_output(out, err);
}

}  // namespace grasp::client::cli
