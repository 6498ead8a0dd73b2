#include "grasp/client/cli.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <istream>
#include <iterator>
#include <optional>
#include <ostream>
#include <string_view>

#include "grasp/api/image.h"
#include "grasp/api/render.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"
#include "grasp/client/executor.h"
#include "grasp/client/format.h"

namespace grasp::client {
namespace {

using nlohmann::json;

constexpr std::string_view kTopHelp = R"(graspctl - grasp planner for a two-fingered robot hand (Shaaban & Mohamed 2012)

Usage:
  graspctl <command> --local [options]
  graspctl <command> --help
  graspctl help [<command>]

Commands:
  plan       plan a grasp for an object contour        REQUEST.json  -> RESULT
  evaluate   score given hand poses, without moving    EVALUATE.json -> {"grasps": [...]}
  hand       print the default hand and every default constant and limit
  render     plan and draw the grasp: SVG, PNG, Q curve, sheet of alternatives

Options:
  --local      run the planner in this process (required until the graspd service exists)
  -h, --help   help (also after a command)
  --version    print the version

Requests are JSON; lengths in mm (the object polygon may use "units": "cm", "m", "in"),
angles in degrees from +x toward +y. Unknown request fields are rejected, not ignored.
Example requests: examples/requests/*.json.

Remote mode (without --local) arrives with the graspd service. It will use
  GRASPD_URL        base URL of the graspd service
  GRASPD_API_TOKEN  bearer token sent to it

Exit codes:
  0  success; this includes a plan whose best grasp is not feasible (best.feasible false)
  1  the request was valid but planning could not finish (cancelled, internal error)
  2  usage error: unknown command or option, missing or extra argument, remote mode
  3  invalid request: the problem details (RFC 9457 JSON) go to stderr, exactly as the
     graspd service would answer them
  4  I/O error: the request file is missing or unreadable, or the output cannot be written
)";

constexpr std::string_view kPlanHelp = R"(Usage: graspctl plan --local [--json] [--threads N] REQUEST.json|-
       graspctl plan --local [--json] --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json]

Plans a grasp (Algorithm 2 over the approach angles of "search") and prints the best grasp,
its alternatives and timing; with --json the full RESULT JSON (2-space indent).

  REQUEST.json   the request file; - reads stdin
  --local        plan in this process
  --json         print the RESULT JSON instead of the table
  --threads N    worker threads (default: hardware concurrency); results do not depend on N

Image input (PNG, JPEG, BMP, TIFF, PBM/PGM/PPM; the object is the largest outline, holes ignored):
  --image FILE          plan the object in this picture; REQUEST.json, if given, supplies the other
                        fields (search, hand, ...) and must not hold "object" or "units"
  --pixels-per-mm X     the picture's scale, or
  --fit-mm X            scale so the object's longer side (of its minimum rectangle) is X mm
  --polarity P          auto (default: the background covers most of the border), dark_on_light,
                        light_on_dark
  --threshold N         gray level 0-254 (light means gray > N); default Otsu's
  --min-speck-px N      drop object specks smaller than N pixels (default 64)
Results are then in mm in the image frame (origin top-left, x right, y down, angles from +x toward
+y, i.e. clockwise on the screen); the RESULT adds "image", "warnings" and "palm_px".

REQUEST fields: object.polygon [[x, y], ...] (required), units, hand, search {from_deg, to_deg,
step_deg, alternative_separation_deg}, alternatives, quality {s_ind, s_th, s_p},
resolution_mm, coverage, raster, generator {implementation, alpha, beta, ...}.
`graspctl hand --local` lists every field with its default.
)";

constexpr std::string_view kEvaluateHelp = R"(Usage: graspctl evaluate --local [--json] EVALUATE.json|-

Scores hand poses on an object as given (no motion): contacts, Q, feasibility. Prints a table
per pose; with --json {"grasps": [GRASP, ...], ...}.

  EVALUATE.json  the request file; - reads stdin
  --local        evaluate in this process
  --json         print JSON instead of the table

EVALUATE fields: object, units, hand, quality, resolution_mm, coverage, raster, generator, and
poses [{"palm": {"x", "y", "angle_deg"}, "joints_deg": {"index": [t0, t1, t2], "thumb": [t4, t5]}}]
(palm x, y in mm whatever the units; joints within the hand's joint limits).
)";

constexpr std::string_view kHandHelp = R"(Usage: graspctl hand --local [--json]

Prints the default hand (link lengths, strip depth, joint limits, object extents) and every
other default constant: quality (eqs 5-6), raster, generator (Algorithm 1), search, limits.
Any of them may be overridden in a request under the same names.

  --local   read the defaults of this build
  --json    print JSON instead of one "path value" line per constant
)";

constexpr std::string_view kRenderHelp = R"(Usage: graspctl render --local REQUEST.json|- (--out DIR | --svg F --png F --curve F --sheet F)
       graspctl render --local --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json] --out DIR

Plans as `graspctl plan` does, then draws the result:
  grasp.svg   the object, each link's inner (light) and outer (dark) strips, contacts, the palm
              frame and approach arrow, Q, xi_ind, xi_th and the approach angle
  grasp.png   the same picture as PNG
  curve.svg   Q against the approach angle, best and worst angles marked
  sheet.svg   the best grasp and two alternatives with their Q
  result.json the RESULT (with --out only)

  --out DIR        write all of them into DIR (created if missing)
  --svg FILE       write just the grasp SVG (likewise --png, --curve, --sheet); combine freely
  --grasp K        draw alternative K instead of the best grasp (0, the default, is the best)
  --width N        picture width in px (default 640; the sheet 960)
  --y-up           draw +y upward (default: +y down, as in images)
  --threads N      worker threads, as for plan
  --image FILE, --pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px: as for plan
Prints the files written, one per line.
)";

struct Options {
  std::string command;
  bool help = false;
  bool local = false;
  bool json = false;
  unsigned threads = 0;  // 0: default
  std::vector<std::string> positional;
  // Image input (plan, render).
  std::string image;
  nlohmann::json image_options = nlohmann::json::object();
  // Pictures (render).
  std::string out_dir, svg, png, curve, sheet;
  int width = 0;  // 0: default
  int grasp = 0;
  bool y_up = false;
};

int usage_error(std::ostream& err, const std::string& message, const std::string& command) {
  err << "graspctl: " << message << "\nTry 'graspctl " << (command.empty() ? "" : command + " ")
      << "--help'.\n";
  return kExitUsage;
}

std::optional<unsigned> parse_threads(std::string_view text) {
  unsigned v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 1 || v > 1024) return std::nullopt;
  return v;
}

/// "--name V" or "--name=V": true (value set) when args[k] is that option; an exit code in
/// `code` when its value is missing.
bool option_value(const std::vector<std::string>& args, std::size_t& k, std::string_view name,
                  std::string& value, std::optional<int>& code, const Options& o,
                  std::ostream& err) {
  const std::string& a = args[k];
  if (a == name) {
    if (k + 1 >= args.size()) {
      code = usage_error(err, std::string(name) + " needs a value", o.command);
      return true;
    }
    value = args[++k];
    return true;
  }
  if (a.size() > name.size() && a.compare(0, name.size(), name) == 0 && a[name.size()] == '=') {
    value = a.substr(name.size() + 1);
    return true;
  }
  return false;
}

std::optional<double> parse_number(const std::string& text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

/// A non-negative integer option value; an exit code on a usage error.
std::optional<int> parse_count(const char* name, const std::string& text, const Options& o,
                               std::ostream& err, int& out) {
  int n = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), n);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || n < 0) {
    return usage_error(
        err, std::string(name) + " must be a non-negative integer, got '" + text + "'", o.command);
  }
  out = n;
  return std::nullopt;
}

/// Sentinel of parse_picture_option: args[k] is none of its options.
const std::optional<int> kNotMine = -1;

/// Image and picture options of plan and render. kNotMine when args[k] is none of them,
/// nullopt when it was read, an exit code on a usage error.
std::optional<int> parse_picture_option(const std::vector<std::string>& args, std::size_t& k,
                                        Options& o, std::ostream& err) {
  const bool plan = o.command == "plan", render = o.command == "render";
  if (!plan && !render) return kNotMine;
  std::string v;
  std::optional<int> code;
  auto number = [&](const char* what, const std::string& text) -> std::optional<double> {
    const auto n = parse_number(text);
    if (!n)
      code =
          usage_error(err, std::string(what) + " must be a number, got '" + text + "'", o.command);
    return n;
  };
  if (option_value(args, k, "--image", v, code, o, err)) {
    if (!code) o.image = v;
  } else if (option_value(args, k, "--pixels-per-mm", v, code, o, err)) {
    if (!code) {
      if (auto n = number("--pixels-per-mm", v)) o.image_options["pixels_per_mm"] = *n;
    }
  } else if (option_value(args, k, "--fit-mm", v, code, o, err)) {
    if (!code) {
      if (auto n = number("--fit-mm", v)) o.image_options["fit_mm"] = *n;
    }
  } else if (option_value(args, k, "--polarity", v, code, o, err)) {
    if (!code) o.image_options["polarity"] = v;
  } else if (option_value(args, k, "--threshold", v, code, o, err)) {
    if (!code) {
      if (auto n = number("--threshold", v)) o.image_options["threshold"] = *n;
    }
  } else if (option_value(args, k, "--min-speck-px", v, code, o, err)) {
    if (!code) {
      if (auto n = number("--min-speck-px", v)) o.image_options["min_speck_px"] = *n;
    }
  } else if (!render) {
    return kNotMine;
  } else if (option_value(args, k, "--out", v, code, o, err)) {
    if (!code) o.out_dir = v;
  } else if (option_value(args, k, "--svg", v, code, o, err)) {
    if (!code) o.svg = v;
  } else if (option_value(args, k, "--png", v, code, o, err)) {
    if (!code) o.png = v;
  } else if (option_value(args, k, "--curve", v, code, o, err)) {
    if (!code) o.curve = v;
  } else if (option_value(args, k, "--sheet", v, code, o, err)) {
    if (!code) o.sheet = v;
  } else if (option_value(args, k, "--width", v, code, o, err)) {
    if (!code) code = parse_count("--width", v, o, err, o.width);
  } else if (option_value(args, k, "--grasp", v, code, o, err)) {
    if (!code) code = parse_count("--grasp", v, o, err, o.grasp);
  } else if (args[k] == "--y-up") {
    o.y_up = true;
  } else {
    return kNotMine;
  }
  return code;
}

/// Parses the options after the command; returns an exit code on a usage error.
std::optional<int> parse_options(const std::vector<std::string>& args, std::size_t first, Options& o,
                                 std::ostream& err) {
  for (std::size_t k = first; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "-h" || a == "--help") {
      o.help = true;
    } else if (a == "--local") {
      o.local = true;
    } else if (a == "--json") {
      o.json = true;
    } else if ((o.command == "plan" || o.command == "render") &&
               (a == "--threads" || a.rfind("--threads=", 0) == 0)) {
      std::string value;
      if (a == "--threads") {
        if (k + 1 >= args.size()) return usage_error(err, "--threads needs a value", o.command);
        value = args[++k];
      } else {
        value = a.substr(10);
      }
      const auto t = parse_threads(value);
      if (!t) return usage_error(err, "--threads must be an integer in [1, 1024], got '" + value + "'", o.command);
      o.threads = *t;
    } else if (auto code = parse_picture_option(args, k, o, err); code != kNotMine) {
      if (code) return *code;
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error(err, "unknown option '" + a + "' for " + o.command, o.command);
    } else {
      o.positional.push_back(a);
    }
  }
  return std::nullopt;
}

/// Reads a request: a file, or `in` for "-". Empty optional (and a message) on an I/O error.
std::optional<std::string> read_input(const std::string& path, std::istream& in, std::ostream& err) {
  if (path == "-") {
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) {
      err << "graspctl: cannot read stdin\n";
      return std::nullopt;
    }
    return text;
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    err << "graspctl: cannot open '" << path << "': " << std::strerror(errno) << "\n";
    return std::nullopt;
  }
  std::string text;
  char buf[65536];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, got);
  const bool failed = std::ferror(f) != 0;
  const int saved = errno;
  std::fclose(f);
  if (failed) {
    err << "graspctl: cannot read '" << path << "': " << std::strerror(saved) << "\n";
    return std::nullopt;
  }
  return text;
}

int write_output(std::ostream& out, std::ostream& err) {
  out.flush();
  if (!out) {
    err << "graspctl: cannot write the output\n";
    return kExitIo;
  }
  return kExitOk;
}

int report_problem(const api::Problem& p, std::ostream& err) {
  err << api::to_json(p).dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  return p.status >= 500 ? kExitPlanningFailed : kExitInvalidRequest;
}

void print_json(const json& j, std::ostream& out) {
  out << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
}

/// plan --image: the picture planned with the optional REQUEST file's other fields.
api::ApiResult<json> plan_from_image(const Options& o, std::istream& in, std::ostream& err,
                                     int& io_error) {
  json options = json::object();
  if (o.positional.size() == 1) {
    const auto text = read_input(o.positional[0], in, err);
    if (!text) {
      io_error = kExitIo;
      return api::Problem{};
    }
    auto parsed = api::parse_json_text(*text);
    if (!parsed) return parsed.problem();
    options = *parsed;
  }
  if (options.is_object()) options["image"] = o.image_options;
  const auto bytes = read_input(o.image, in, err);
  if (!bytes) {
    io_error = kExitIo;
    return api::Problem{};
  }
  return api::plan_image(*bytes, "", options,
                         thread_executor(o.threads ? o.threads : default_threads()));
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

int run_image_plan(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (o.positional.size() > 1)
    return usage_error(err, "with --image, give at most one request file", o.command);
  int io_error = 0;
  const auto result = plan_from_image(o, in, err, io_error);
  if (io_error) return io_error;
  if (!result) return report_problem(result.problem(), err);
  if (o.json) {
    print_json(*result, out);
  } else {
    print_image_text(*result, out);
    print_plan_text(*result, out);
  }
  return write_output(out, err);
}

int run_request(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.image.empty()) return run_image_plan(o, in, out, err);
  if (!o.image_options.empty()) {
    return usage_error(
        err,
        "--pixels-per-mm, --fit-mm, --polarity, --threshold and --min-speck-px go with --image",
        o.command);
  }
  if (o.positional.size() != 1) {
    return usage_error(err, o.positional.empty() ? "missing the request file (or - for stdin)"
                                                 : "expected one request file, got " +
                                                       std::to_string(o.positional.size()),
                       o.command);
  }
  const auto text = read_input(o.positional[0], in, err);
  if (!text) return kExitIo;
  const bool plan = o.command == "plan";
  const auto result =
      plan ? api::run_plan_text(*text, thread_executor(o.threads ? o.threads : default_threads()))
           : api::run_evaluate_text(*text);
  if (!result) return report_problem(result.problem(), err);
  if (o.json) {
    print_json(*result, out);
  } else if (plan) {
    print_plan_text(*result, out);
  } else {
    print_evaluate_text(*result, out);
  }
  return write_output(out, err);
}

bool write_file(const std::string& path, const std::string& bytes, std::ostream& err) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    err << "graspctl: cannot write '" << path << "': " << std::strerror(errno) << "\n";
    return false;
  }
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int saved = errno;
  if (std::fclose(f) != 0 || !ok) {
    err << "graspctl: cannot write '" << path << "': " << std::strerror(saved) << "\n";
    return false;
  }
  return true;
}

/// The RESULT to draw and the object's polygon (mm, the RESULT's frame).
struct Planned {
  json result;
  Polygon polygon;
};

api::ApiResult<Planned> plan_for_render(const Options& o, std::istream& in, std::ostream& err,
                                        int& io_error) {
  if (!o.image.empty()) {
    auto result = plan_from_image(o, in, err, io_error);
    if (!result) return result.problem();
    auto polygon = api::result_polygon(*result);
    return Planned{std::move(result).value(), polygon.value_or(Polygon{})};
  }
  const auto text = read_input(o.positional[0], in, err);
  if (!text) {
    io_error = kExitIo;
    return api::Problem{};
  }
  auto request = api::parse_json_text(*text);
  if (!request) return request.problem();
  auto parsed = api::parse_plan_request(*request);  // the polygon in mm, whatever the units
  if (!parsed) return parsed.problem();
  auto result = api::run_plan(*request, thread_executor(o.threads ? o.threads : default_threads()));
  if (!result) return result.problem();
  return Planned{std::move(result).value(), parsed->polygon};
}

int run_render(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.image_options.empty() && o.image.empty()) {
    return usage_error(
        err,
        "--pixels-per-mm, --fit-mm, --polarity, --threshold and --min-speck-px go with --image",
        o.command);
  }
  if (o.image.empty() ? o.positional.size() != 1 : o.positional.size() > 1) {
    return usage_error(err,
                       o.image.empty()
                           ? "expected one request file (or - for stdin), or --image FILE"
                           : "with --image, give at most one request file",
                       o.command);
  }
  std::string svg = o.svg, png = o.png, curve = o.curve, sheet = o.sheet, result_path;
  if (!o.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    if (ec) {
      err << "graspctl: cannot create '" << o.out_dir << "': " << ec.message() << "\n";
      return kExitIo;
    }
    const std::filesystem::path dir(o.out_dir);
    auto in_dir = [&](std::string& path, const char* name) {
      if (path.empty()) path = (dir / name).string();
    };
    in_dir(svg, "grasp.svg");
    in_dir(png, "grasp.png");
    in_dir(curve, "curve.svg");
    in_dir(sheet, "sheet.svg");
    result_path = (dir / "result.json").string();
  }
  if (svg.empty() && png.empty() && curve.empty() && sheet.empty()) {
    return usage_error(err, "say where to write: --out DIR, or --svg, --png, --curve, --sheet FILE",
                       o.command);
  }
  int io_error = 0;
  auto planned = plan_for_render(o, in, err, io_error);
  if (io_error) return io_error;
  if (!planned) return report_problem(planned.problem(), err);
  api::RenderOptions ro;
  ro.width_px = o.width ? o.width : 640;
  ro.y_down = !o.y_up;
  ro.grasp = o.grasp;
  if (!o.image.empty()) ro.title = std::filesystem::path(o.image).filename().string();
  api::RenderOptions sheet_ro = ro;
  sheet_ro.width_px = o.width ? o.width : 960;
  struct Job {
    const std::string& path;
    std::function<api::ApiResult<std::string>()> draw;
  };
  const json& r = planned->result;
  const Polygon& poly = planned->polygon;
  const std::vector<Job> jobs = {
      {svg, [&] { return api::render_grasp_svg(r, poly, ro); }},
      {png, [&] { return api::render_grasp_png(r, poly, ro); }},
      {curve, [&] { return api::render_curve_svg(r, ro); }},
      {sheet, [&] { return api::render_sheet_svg(r, poly, sheet_ro); }},
      {result_path,
       [&]() -> api::ApiResult<std::string> {
         return r.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
       }},
  };
  for (const Job& job : jobs) {
    if (job.path.empty()) continue;
    auto bytes = job.draw();
    if (!bytes) return report_problem(bytes.problem(), err);
    if (!write_file(job.path, *bytes, err)) return kExitIo;
    out << job.path << "\n";
  }
  return write_output(out, err);
}

int run_hand(const Options& o, std::ostream& out, std::ostream& err) {
  if (!o.positional.empty()) return usage_error(err, "hand takes no arguments", o.command);
  const json defaults = api::defaults_json();
  if (o.json) {
    print_json(defaults, out);
  } else {
    print_defaults_text(defaults, out);
  }
  return write_output(out, err);
}

std::string_view help_of(const std::string& command) {
  if (command == "plan") return kPlanHelp;
  if (command == "evaluate") return kEvaluateHelp;
  if (command == "hand") return kHandHelp;
  if (command == "render") return kRenderHelp;
  return {};
}

int run_command(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
                std::ostream& err) {
  Options o;
  o.command = args[1];
  if (o.command == "help") {
    if (args.size() > 3) return usage_error(err, "help takes at most one command", "");
    const std::string_view text = args.size() == 3 ? help_of(args[2]) : kTopHelp;
    if (text.empty()) return usage_error(err, "unknown command '" + args[2] + "'", "");
    out << text;
    return write_output(out, err);
  }
  if (help_of(o.command).empty()) return usage_error(err, "unknown command '" + o.command + "'", "");
  if (auto code = parse_options(args, 2, o, err)) return *code;
  if (o.help) {
    out << help_of(o.command);
    return write_output(out, err);
  }
  if (!o.local) {
    err << "graspctl: remote mode arrives with the graspd service; use --local to run the planner "
           "in this process (GRASPD_URL and GRASPD_API_TOKEN are not used yet)\n";
    return kExitUsage;
  }
  if (o.command == "hand") return run_hand(o, out, err);
  if (o.command == "render") return run_render(o, in, out, err);
  return run_request(o, in, out, err);
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  try {
    if (args.size() < 2)
      return usage_error(err, "missing command (plan, evaluate, hand, render)", "");
    const std::string& first = args[1];
    if (first == "-h" || first == "--help") {
      out << kTopHelp;
      return write_output(out, err);
    }
    if (first == "--version") {
      out << "graspctl 0.1.0 (" << api::kAlgorithmVersion << ")\n";
      return write_output(out, err);
    }
    if (first.size() > 1 && first[0] == '-') {
      return usage_error(err, "unknown option '" + first + "' (options follow the command)", "");
    }
    return run_command(args, in, out, err);
  } catch (const std::exception& e) {
    err << "graspctl: internal error: " << e.what() << "\n";
    return kExitPlanningFailed;
  }
}

int run_cli(int argc, const char* const* argv, std::istream& in, std::ostream& out, std::ostream& err) {
  std::vector<std::string> args;
  args.reserve(static_cast<std::size_t>(argc));
  for (int k = 0; k < argc; ++k) args.emplace_back(argv[k]);
  return run_cli(args, in, out, err);
}

}  // namespace grasp::client
