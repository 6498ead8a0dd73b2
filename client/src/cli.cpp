#include "grasp/client/cli.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <istream>
#include <iterator>
#include <mutex>
#include <optional>
#include <ostream>
#include <sstream>
#include <string_view>
#include <thread>
#include <variant>

#include "grasp/api/image.h"
#include "grasp/api/render.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"
#include "grasp/client/client.h"
#include "grasp/client/executor.h"
#include "grasp/client/format.h"

namespace grasp::client {
namespace {

using nlohmann::json;

constexpr std::string_view kTopHelp =
    R"(graspctl - grasp planner for a two-fingered robot hand (Shaaban & Mohamed 2012)

Usage:
  graspctl <command> [--server URL | --local] [options]
  graspctl <command> --help
  graspctl help [<command>]

Commands:
  plan       plan a grasp for an object contour        REQUEST.json  -> RESULT
  evaluate   score given hand poses, without moving    EVALUATE.json -> {"grasps": [...]}
  hand       print the default hand and every default constant and limit
  render     plan and draw the grasp: SVG, PNG, Q curve, sheet of alternatives, force space
  batch      plan many request files (or a folder) in parallel: JSON Lines + a summary table
  health     ask a graspd whether it is alive and ready (remote only)
  quality    form closure and Ferrari-Canny epsilon of contacts  QUALITY.json -> metrics (local by default)

Options:
  --server URL      the graspd to ask (default: $GRASPD_URL); e.g. http://127.0.0.1:8080
  --local           run the planner in this process instead (no server)
  --timeout-ms N    read/write timeout of each HTTP request (default 65000)
  --retries N       attempts in all on 503/429 answers, honouring Retry-After (default 4)
  -h, --help        help (also after a command)
  --version         print the version

Requests are JSON; lengths in mm (the object polygon may use "units": "cm", "m", "in"),
angles in degrees from +x toward +y. Unknown request fields are rejected, not ignored.
Example requests: examples/requests/*.json.

Remote mode (without --local) sends the request to graspd (docs/api.md) and prints its
answer exactly as --local would; it uses
  GRASPD_URL        base URL of the graspd service when --server is not given
  GRASPD_API_TOKEN  bearer token sent to it (Authorization: Bearer ...)

Exit codes:
  0  success; this includes a plan whose best grasp is not feasible (best.feasible false)
  1  the request was valid but planning could not finish (cancelled, internal error),
     or graspd answered 5xx (503 overloaded/cancelled after the retries, 500); `health`: not ready
  2  usage error: unknown command or option, missing or extra argument, neither --server,
     GRASPD_URL nor --local
  3  invalid request: the problem details (RFC 9457 JSON) go to stderr, exactly as the
     graspd service answers them (any 4xx, including 401 without the right token, 404)
  4  I/O error: the request file is missing or unreadable, or the output cannot be written
  5  no answer from graspd: connection refused, timeout, bad URL
  6  batch: at least one file failed (each failure is a JSON line with its problem)
)";

constexpr std::string_view kPlanHelp =
    R"(Usage: graspctl plan [--server URL | --local] [--json] [--threads N] REQUEST.json|-
       graspctl plan [--server URL | --local] [--json] --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json]

Plans a grasp (Algorithm 2 over the approach angles of "search") and prints the best grasp,
its alternatives and timing; with --json the full RESULT JSON (2-space indent).

  REQUEST.json   the request file; - reads stdin
  --server URL   ask this graspd (default $GRASPD_URL); the RESULT adds "cache" and "request_id"
  --local        plan in this process
  --json         print the RESULT JSON instead of the table
  --threads N    worker threads with --local (default: hardware concurrency); results do not
                 depend on N
  --timeout-ms N, --retries N: as in `graspctl --help`

Image input (PNG, JPEG, BMP, TIFF, PBM/PGM/PPM; the object is the largest outline, holes ignored):
  --image FILE          plan the object in this picture; REQUEST.json, if given, supplies the other
                        fields (search, hand, ...) and must not hold "object" or "units"
  --pixels-per-mm X     the picture's scale, or
  --fit-mm X            scale so the object's longer side (of its minimum rectangle) is X mm
  --polarity P          auto (default: the background covers most of the border), dark_on_light,
                        light_on_dark
  --threshold N         gray level 0-254 (light means gray > N); default Otsu's
  --min-speck-px N      drop object specks smaller than N pixels (default 64)
  --objects all         plan every part of the picture (a scene), each with all the others as
                        obstacles, printed in pick order (best Q first); largest (the default)
                        plans the largest part alone and warns of the others
Results are then in mm in the image frame (origin top-left, x right, y down, angles from +x toward
+y, i.e. clockwise on the screen); the RESULT adds "image", "warnings" and "palm_px". A scene's
JSON is {"objects": [RESULT, ...], "warnings", "timing_ms"}.

REQUEST fields: object.polygon [[x, y], ...] (required), units, hand, search {from_deg, to_deg,
step_deg, alternative_separation_deg}, alternatives, quality {s_ind, s_th, s_p},
resolution_mm, coverage, raster, generator {implementation, alpha, beta, ...}.
`graspctl hand --local` lists every field with its default.
)";

constexpr std::string_view kEvaluateHelp =
    R"(Usage: graspctl evaluate [--server URL | --local] [--json] EVALUATE.json|-

Scores hand poses on an object as given (no motion): contacts, Q, feasibility. Prints a table
per pose; with --json {"grasps": [GRASP, ...], ...}.

  EVALUATE.json  the request file; - reads stdin
  --server URL   ask this graspd (default $GRASPD_URL)
  --local        evaluate in this process
  --json         print JSON instead of the table

EVALUATE fields: object, units, hand, quality, resolution_mm, coverage, raster, generator, and
poses [{"palm": {"x", "y", "angle_deg"}, "joints_deg": {"index": [t0, t1, t2], "thumb": [t4, t5]}}]
(palm x, y in mm whatever the units; joints within the hand's joint limits).
)";

constexpr std::string_view kQualityHelp =
    R"(Usage: graspctl quality [--server URL | --local] [--json] QUALITY.json|-

Scores explicit contacts in wrench space: first-order form closure, the Ferrari-Canny
epsilon (L1) without friction and with Coulomb friction mu, and the friction-cone hull volume.
Computed in this process unless --server is given (then POST /v1/quality). Prints a table; with
--json the metrics object (as GRASP.closure, contacts with link -1).

  QUALITY.json   the request file; - reads stdin
  --server URL   ask this graspd (GRASPD_URL is not used: local by default)
  --local        compute in this process (the default)
  --json         print JSON instead of the table

QUALITY fields: contacts [{"point": [x, y], "normal": [nx, ny]}, ...] (at least 2; inward
normals, any non-zero length), mu (default 0.5), reference [x, y] (default [0, 0]),
torque_scale (lambda, default 1).
)";

constexpr std::string_view kHandHelp = R"(Usage: graspctl hand [--server URL | --local] [--json]

Prints the default hand (link lengths, strip depth, joint limits, object extents) and every
other default constant: quality (eqs 5-6), raster, generator (Algorithm 1), search, limits.
Any of them may be overridden in a request under the same names.

  --server URL  ask this graspd (GET /v1/hand; default $GRASPD_URL)
  --local       read the defaults of this build
  --json    print JSON instead of one "path value" line per constant
)";

constexpr std::string_view kRenderHelp =
    R"(Usage: graspctl render [--server URL | --local] REQUEST.json|- (--out DIR | --svg F --png F --curve F --sheet F --wrench F)
       graspctl render [--server URL | --local] --image FILE (--pixels-per-mm X | --fit-mm X) [REQUEST.json] --out DIR

Plans as `graspctl plan` does (with --server graspd plans, the drawing is made here), then
draws the result:
  grasp.svg   the object, each link's inner (light) and outer (dark) strips, contacts, the palm
              frame and approach arrow, Q, xi_ind, xi_th and the approach angle
  grasp.png   the same picture as PNG
  curve.svg   Q against the approach angle, best and worst angles marked
  sheet.svg   the best grasp and two alternatives with their Q
  wrench.svg  the grasp's force space (the paper's Fig. 11): the wrench hull projected onto
              (fx, fy) and its section at torque 0, the contact forces, the origin and the
              circle of radius epsilon, frictionless and with friction
  result.json the RESULT (with --out only)

  --out DIR        write all of them into DIR (created if missing)
  --svg FILE       write just the grasp SVG (likewise --png, --curve, --sheet, --wrench);
                   combine freely
  --grasp K        draw alternative K instead of the best grasp (0, the default, is the best)
  --width N        picture width in px (default 640; the sheet 960, the force space 800)
  --y-up           draw +y upward (default: +y down, as in images)
  --threads N      worker threads, as for plan
  --image FILE, --pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px: as for plan
  --objects all    a scene: one picture of every part with its best grasp (scene.svg with --out,
                   or --svg FILE), and result.json with --out
Prints the files written, one per line.
)";

constexpr std::string_view kBatchHelp =
    R"(Usage: graspctl batch [--server URL | --local] [--parallel N] [image options] FILE|DIR ...

Plans every request file given; a folder stands for its *.json files (sorted), and, when
--pixels-per-mm or --fit-mm is given, its images too (.png .jpg .jpeg .bmp .tif .tiff .pgm .pbm
.ppm .pnm), each planned with those image options. N requests run at once.

Standard output: one JSON line per file, in the order they finish:
  {"file": F, "ok": true, "status": 200, "ms": T, "result": RESULT}
  {"file": F, "ok": false, "status": S, "ms": T, "problem": PROBLEM}   (status 0: no answer)
Standard error: a progress bar when it is a terminal (none when redirected), then a summary
table (file, status, Q, feasible, cache, ms) and the totals.

  --parallel N     requests in flight at once (default 4)
  --server URL     ask this graspd (default $GRASPD_URL); --local plans here (one thread each)
  --pixels-per-mm X, --fit-mm X, --polarity P, --threshold N, --min-speck-px N: as for plan
  --timeout-ms N, --retries N: as in `graspctl --help`
Exit code 0 when every file was planned, 6 when any failed, 2/4 as usual.
)";

constexpr std::string_view kHealthHelp = R"(Usage: graspctl health [--server URL] [--json]

Asks graspd GET /livez and GET /readyz and prints both answers (with --json as one object
{"live": ..., "ready": ...}). Exit code 0 when ready, 1 when alive but not ready (starting,
draining, overloaded), 5 when there is no answer.

  --server URL   the graspd (default $GRASPD_URL)
  --json         print JSON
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
  std::string out_dir, svg, png, curve, sheet, wrench;
  int width = 0;  // 0: default
  int grasp = 0;
  bool y_up = false;
  // Remote mode.
  std::string server;  // --server, else $GRASPD_URL
  int timeout_ms = 0;  // 0: the client's default
  int retries = 0;     // 0: the client's default
  int parallel = 4;    // batch
};

int usage_error(std::ostream& err, const std::string& message, const std::string& command) {
  err << "graspctl: " << message << "\nTry 'graspctl " << (command.empty() ? "" : command + " ")
      << "--help'.\n";
  return kExitUsage;
}

std::optional<unsigned> parse_threads(std::string_view text) {
  unsigned v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 1 || v > 1024)
    return std::nullopt;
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
  const bool plan = o.command == "plan" || o.command == "batch", render = o.command == "render";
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
  } else if (option_value(args, k, "--objects", v, code, o, err)) {
    if (!code) o.image_options["objects"] = v;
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
  } else if (option_value(args, k, "--wrench", v, code, o, err)) {
    if (!code) o.wrench = v;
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

/// --server, --timeout-ms, --retries, --parallel (batch). As parse_picture_option.
std::optional<int> parse_remote_option(const std::vector<std::string>& args, std::size_t& k,
                                       Options& o, std::ostream& err) {
  std::string v;
  std::optional<int> code;
  auto positive = [&](const char* name, int& out) {
    if (!code) code = parse_count(name, v, o, err, out);
    if (!code && out < 1)
      code = usage_error(err, std::string(name) + " must be at least 1", o.command);
  };
  if (option_value(args, k, "--server", v, code, o, err)) {
    if (!code) o.server = v;
  } else if (option_value(args, k, "--timeout-ms", v, code, o, err)) {
    positive("--timeout-ms", o.timeout_ms);
  } else if (option_value(args, k, "--retries", v, code, o, err)) {
    positive("--retries", o.retries);
  } else if (o.command == "batch" && option_value(args, k, "--parallel", v, code, o, err)) {
    positive("--parallel", o.parallel);
    if (!code && o.parallel > 256)
      code = usage_error(err, "--parallel must be at most 256", o.command);
  } else {
    return kNotMine;
  }
  return code;
}

/// Parses the options after the command; returns an exit code on a usage error.
std::optional<int> parse_options(const std::vector<std::string>& args, std::size_t first,
                                 Options& o, std::ostream& err) {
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
      if (!t)
        return usage_error(err, "--threads must be an integer in [1, 1024], got '" + value + "'",
                           o.command);
      o.threads = *t;
    } else if (auto code = parse_picture_option(args, k, o, err); code != kNotMine) {
      if (code) return *code;
    } else if (auto remote = parse_remote_option(args, k, o, err); remote != kNotMine) {
      if (remote) return *remote;
    } else if (a.size() > 1 && a[0] == '-') {
      return usage_error(err, "unknown option '" + a + "' for " + o.command, o.command);
    } else {
      o.positional.push_back(a);
    }
  }
  return std::nullopt;
}

/// Reads a request: a file, or `in` for "-". Empty optional (and a message) on an I/O error.
std::optional<std::string> read_input(const std::string& path, std::istream& in,
                                      std::ostream& err) {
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

/// One plan or evaluate, local or remote: a RESULT, or a problem with its status (0: no answer)
/// and exit code, or an I/O error (code kExitIo, `message`).
struct Outcome {
  bool ok = false;
  json body;  // the RESULT, or the problem JSON
  int status = 200;
  int code = kExitOk;
  std::string message;  // I/O error or "no answer" text
  std::string request;  // the request text read (for render)
};

int exit_code_of(int status) {
  if (status == 0) return kExitUnavailable;
  return status >= 500 ? kExitPlanningFailed : kExitInvalidRequest;
}

Outcome from_problem(const api::Problem& p) {
  return {false, api::to_json(p), p.status, exit_code_of(p.status), {}, {}};
}

Outcome from_client(ClientResult<json> r) {
  if (r) return {true, std::move(r).value(), 200, kExitOk, {}, {}};
  const ClientError& e = r.error();
  if (e.status() == 0)
    return {false, json::object(), 0, kExitUnavailable, "graspctl: " + e.message(), {}};
  json body = api::to_json(e.problem);
  if (!e.request_id.empty()) body["request_id"] = e.request_id;
  return {false, std::move(body), e.status(), exit_code_of(e.status()), {}, {}};
}

Outcome io_failure(const std::ostringstream& why) {
  Outcome out;
  out.status = 0;
  out.code = kExitIo;
  out.message = why.str();
  while (!out.message.empty() && out.message.back() == '\n') out.message.pop_back();
  return out;
}

ClientOptions client_options(const Options& o) {
  ClientOptions c;
  c.base_url = o.server;
  while (!c.base_url.empty() && c.base_url.back() == '/') c.base_url.pop_back();
  if (const char* token = std::getenv("GRASPD_API_TOKEN"); token != nullptr) c.api_token = token;
  if (o.timeout_ms > 0) c.timeout = std::chrono::milliseconds(o.timeout_ms);
  if (o.retries > 0) c.retry.max_attempts = o.retries;
  return c;
}

/// From api's media type table; an unknown extension is sent as application/octet-stream and
/// graspd (or --local) tells the format from the bytes.
std::string media_type_of(const std::string& path) {
  return std::string(api::image_media_type_for_path(path));
}

/// Plans (or, for evaluate, scores) `request_path` ("" for none), or the picture `image_path`
/// with the request's other fields; here with --local, else on o.server.
Outcome run_one(const Options& o, const std::string& image_path, const std::string& request_path,
                std::istream& in) {
  std::ostringstream why;
  std::string text;
  if (!request_path.empty()) {
    auto read = read_input(request_path, in, why);
    if (!read) return io_failure(why);
    text = std::move(*read);
  }
  const Executor exec = thread_executor(o.threads ? o.threads : default_threads());
  const bool evaluate = o.command == "evaluate";
  Outcome out;
  if (o.command == "quality") {
    if (o.local) {
      auto r = api::run_quality_text(text);
      out =
          r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}} : from_problem(r.problem());
    } else if (auto parsed = api::parse_json_text(text); !parsed) {
      out = from_problem(parsed.problem());
    } else {
      out = from_client(Client(client_options(o)).quality(*parsed));
    }
    out.request = std::move(text);
    return out;
  }
  if (image_path.empty()) {
    if (o.local) {
      auto r = evaluate ? api::run_evaluate_text(text) : api::run_plan_text(text, exec);
      out =
          r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}} : from_problem(r.problem());
    } else {
      auto parsed = api::parse_json_text(text);
      if (!parsed) {
        out = from_problem(parsed.problem());
      } else {
        const Client client(client_options(o));
        out = from_client(evaluate ? client.evaluate(*parsed) : [&]() -> ClientResult<json> {
          auto r = client.plan(*parsed);
          if (!r) return r.error();
          return r->json;
        }());
      }
    }
    out.request = std::move(text);
    return out;
  }
  json options = json::object();
  if (!text.empty()) {
    auto parsed = api::parse_json_text(text);
    if (!parsed) return from_problem(parsed.problem());
    options = *parsed;
  }
  if (options.is_object()) options["image"] = o.image_options;
  const auto bytes = read_input(image_path, in, why);
  if (!bytes) return io_failure(why);
  if (o.local) {
    auto r = api::plan_image(*bytes, "", options, exec);
    return r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}}
             : from_problem(r.problem());
  }
  ImageRequest image;
  image.bytes = *bytes;
  image.content_type = media_type_of(image_path);
  image.options = options;
  image.multipart = true;
  auto r = Client(client_options(o)).plan_image(image);
  if (!r) return from_client(r.error());
  return from_client(r->json);
}

/// Prints an outcome's failure to err; returns its exit code.
int report(const Outcome& r, std::ostream& err) {
  if (!r.message.empty()) {
    err << r.message << "\n";
  } else {
    err << r.body.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  }
  return r.code;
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

int run_request(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  const bool image = !o.image.empty();
  if (!image && !o.image_options.empty()) {
    return usage_error(
        err,
        "--pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px and --objects go with "
        "--image",
        o.command);
  }
  if (image && o.positional.size() > 1)
    return usage_error(err, "with --image, give at most one request file", o.command);
  if (!image && o.positional.size() != 1) {
    return usage_error(err,
                       o.positional.empty() ? "missing the request file (or - for stdin)"
                                            : "expected one request file, got " +
                                                  std::to_string(o.positional.size()),
                       o.command);
  }
  const Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return report(r, err);
  if (o.json) {
    print_json(r.body, out);
  } else if (o.command == "evaluate") {
    print_evaluate_text(r.body, out);
  } else if (o.command == "quality") {
    print_quality_text(r.body, out);
  } else if (r.body.contains("objects")) {
    print_scene_text(r.body, out);
  } else {
    if (image && r.body.contains("image")) print_image_text(r.body, out);
    print_plan_text(r.body, out);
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

/// Plans (here or on the server) and finds the polygon to draw; an Outcome on failure.
std::variant<Planned, Outcome> plan_for_render(const Options& o, std::istream& in) {
  Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return r;
  if (!o.image.empty()) {
    auto polygon = api::result_polygon(r.body);
    return Planned{std::move(r.body), polygon.value_or(Polygon{})};
  }
  auto request = api::parse_json_text(r.request);
  if (!request) return from_problem(request.problem());
  auto parsed = api::parse_plan_request(*request);  // the polygon in mm, whatever the units
  if (!parsed) return from_problem(parsed.problem());
  return Planned{std::move(r.body), parsed->polygon};
}

/// render --objects all: the scene picture (and result.json with --out).
int render_scene(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.png.empty() || !o.curve.empty() || !o.sheet.empty() || !o.wrench.empty() || o.grasp != 0) {
    return usage_error(err, "a scene is one picture: --out DIR or --svg FILE", o.command);
  }
  std::string svg = o.svg, result_path;
  if (!o.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    if (ec) {
      err << "graspctl: cannot create '" << o.out_dir << "': " << ec.message() << "\n";
      return kExitIo;
    }
    if (svg.empty()) svg = (std::filesystem::path(o.out_dir) / "scene.svg").string();
    result_path = (std::filesystem::path(o.out_dir) / "result.json").string();
  }
  if (svg.empty())
    return usage_error(err, "say where to write: --out DIR or --svg FILE", o.command);
  const Outcome r = run_one(o, o.image, o.positional.empty() ? "" : o.positional[0], in);
  if (!r.ok) return report(r, err);
  api::RenderOptions ro;
  ro.width_px = o.width ? o.width : 960;
  ro.y_down = !o.y_up;
  ro.title = std::filesystem::path(o.image).filename().string();
  auto bytes = api::render_scene_svg(r.body, ro);
  if (!bytes) return report_problem(bytes.problem(), err);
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

int run_render(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
  if (!o.image_options.empty() && o.image.empty()) {
    return usage_error(
        err,
        "--pixels-per-mm, --fit-mm, --polarity, --threshold, --min-speck-px and --objects go with "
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
  api::RenderOptions ro;
  ro.width_px = o.width ? o.width : 640;
  ro.y_down = !o.y_up;
  ro.grasp = o.grasp;
  if (!o.image.empty()) ro.title = std::filesystem::path(o.image).filename().string();
  api::RenderOptions sheet_ro = ro;
  sheet_ro.width_px = o.width ? o.width : 960;
  api::RenderOptions wrench_ro = ro;
  wrench_ro.width_px = o.width ? o.width : 800;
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
      {wrench, [&] { return api::render_wrench_svg(r, wrench_ro); }},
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
  json defaults;
  if (o.local) {
    defaults = api::defaults_json();
  } else {
    const Outcome r = from_client(Client(client_options(o)).hand());
    if (!r.ok) return report(r, err);
    defaults = r.body;
  }
  if (o.json) {
    print_json(defaults, out);
  } else {
    print_defaults_text(defaults, out);
  }
  return write_output(out, err);
}

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* e :
       {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".pbm", ".ppm", ".pnm"})
    if (ext == e) return true;
  return false;
}

/// The batch's files: each FILE as given, each DIR's *.json (and images with image options),
/// sorted.
std::optional<std::vector<std::string>> batch_files(const Options& o, std::ostream& err) {
  std::vector<std::string> files;
  const bool images =
      o.image_options.contains("pixels_per_mm") || o.image_options.contains("fit_mm");
  for (const std::string& arg : o.positional) {
    std::error_code ec;
    if (!std::filesystem::is_directory(arg, ec)) {
      files.push_back(arg);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(arg, ec)) {
      const auto& p = entry.path();
      if (!entry.is_regular_file()) continue;
      if (p.extension() == ".json" || (images && is_image_file(p))) found.push_back(p.string());
    }
    if (ec) {
      err << "graspctl: cannot list '" << arg << "': " << ec.message() << "\n";
      return std::nullopt;
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

struct BatchRow {
  std::string file;
  int status = 0;
  double q = 0;
  bool feasible = false;
  std::string cache;
  double ms = 0;
  bool ok = false;
};

void draw_progress(std::size_t done, std::size_t total, std::size_t failed, std::ostream& err) {
  constexpr std::size_t kWidth = 30;
  const std::size_t fill = total ? done * kWidth / total : kWidth;
  err << "\r[" << std::string(fill, '#') << std::string(kWidth - fill, '.') << "] " << done << "/"
      << total << (failed ? "  failed " + std::to_string(failed) : "") << std::flush;
}

void print_batch_summary(const std::vector<BatchRow>& rows, double wall_ms, std::ostream& err) {
  std::size_t width = 4;
  for (const auto& r : rows) width = std::max(width, r.file.size());
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %6s  %8s  %8s  %5s  %9s\n", static_cast<int>(width),
                "file", "status", "Q", "feasible", "cache", "ms");
  err << line;
  std::size_t failed = 0;
  for (const auto& r : rows) {
    if (!r.ok) ++failed;
    std::snprintf(line, sizeof line, "%-*s  %6d  %8s  %8s  %5s  %9.1f\n", static_cast<int>(width),
                  r.file.c_str(), r.status, r.ok ? std::to_string(r.q).substr(0, 8).c_str() : "-",
                  r.ok ? (r.feasible ? "yes" : "no") : "-", r.cache.empty() ? "-" : r.cache.c_str(),
                  r.ms);
    err << line;
  }
  std::snprintf(line, sizeof line, "%zu files: %zu planned, %zu failed in %.1f ms\n", rows.size(),
                rows.size() - failed, failed, wall_ms);
  err << line;
}

int run_batch(const Options& o, std::ostream& out, std::ostream& err) {
  if (o.positional.empty()) return usage_error(err, "give request files or folders", o.command);
  if (!o.image.empty())
    return usage_error(err, "batch takes images as files, not --image", o.command);
  const auto files = batch_files(o, err);
  if (!files) return kExitIo;
  if (files->empty()) return usage_error(err, "no request files found", o.command);
  Options each = o;
  each.command = "plan";
  if (each.local) each.threads = 1;  // the parallelism is across files
  std::vector<BatchRow> rows(files->size());
  std::mutex mu;
  std::size_t next = 0, done = 0, failed = 0;
  const bool tty = &err == &std::cerr && isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto ms_since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  };
  auto work = [&] {
    std::istringstream no_stdin;
    for (;;) {
      std::size_t k;
      {
        std::lock_guard lock(mu);
        if (next >= files->size()) return;
        k = next++;
      }
      const std::string& file = (*files)[k];
      const auto start = std::chrono::steady_clock::now();
      const bool image = is_image_file(file) && !o.image_options.empty();
      const Outcome r =
          image ? run_one(each, file, "", no_stdin) : run_one(each, "", file, no_stdin);
      BatchRow row{file, r.ok ? 200 : r.status, 0, false, "", ms_since(start), r.ok};
      json line = {{"file", file}, {"ok", r.ok}, {"status", row.status}, {"ms", row.ms}};
      if (r.ok) {
        row.q = r.body.at("best").value("q", 0.0);
        row.feasible = r.body.at("best").value("feasible", false);
        row.cache = r.body.value("cache", "");
        line["result"] = r.body;
      } else {
        line["problem"] =
            r.message.empty() ? r.body : json{{"title", "No answer"}, {"detail", r.message}};
      }
      std::lock_guard lock(mu);
      rows[k] = row;
      ++done;
      if (!r.ok) ++failed;
      out << line.dump(-1, ' ', false, json::error_handler_t::replace) << "\n" << std::flush;
      if (tty) draw_progress(done, files->size(), failed, err);
    }
  };
  const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(o.parallel), files->size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n; ++t) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (tty) err << "\r\033[K";
  print_batch_summary(rows, ms_since(t0), err);
  if (const int code = write_output(out, err); code != kExitOk) return code;
  return failed ? kExitBatchFailed : kExitOk;
}

int run_health(const Options& o, std::ostream& out, std::ostream& err) {
  if (!o.positional.empty()) return usage_error(err, "health takes no arguments", o.command);
  const Client client(client_options(o));
  const auto live = client.livez();
  if (!live) {
    err << "graspctl: " << live.error().message() << " (" << o.server << ")\n";
    return live.error().status() == 0 ? kExitUnavailable : kExitPlanningFailed;
  }
  const auto ready = client.readyz();
  json ready_json;
  if (ready) {
    ready_json = *ready;
  } else if (ready.error().status() == 0) {
    err << "graspctl: " << ready.error().message() << " (" << o.server << ")\n";
    return kExitUnavailable;
  } else {
    ready_json = api::to_json(ready.error().problem);
  }
  if (o.json) {
    print_json({{"server", client.options().base_url}, {"live", *live}, {"ready", ready_json}},
               out);
  } else {
    out << "server  " << client.options().base_url << "\n";
    out << "live    " << live->dump() << "\n";
    out << "ready   " << ready_json.dump() << "\n";
  }
  if (const int code = write_output(out, err); code != kExitOk) return code;
  return ready ? kExitOk : kExitPlanningFailed;
}

std::string_view help_of(const std::string& command) {
  if (command == "plan") return kPlanHelp;
  if (command == "evaluate") return kEvaluateHelp;
  if (command == "hand") return kHandHelp;
  if (command == "render") return kRenderHelp;
  if (command == "batch") return kBatchHelp;
  if (command == "health") return kHealthHelp;
  if (command == "quality") return kQualityHelp;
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
  if (help_of(o.command).empty())
    return usage_error(err, "unknown command '" + o.command + "'", "");
  if (auto code = parse_options(args, 2, o, err)) return *code;
  if (o.help) {
    out << help_of(o.command);
    return write_output(out, err);
  }
  if (o.local && !o.server.empty())
    return usage_error(err, "--server and --local exclude each other", o.command);
  if (o.command == "health" && o.local)
    return usage_error(err, "health asks a graspd: give --server URL or set GRASPD_URL", o.command);
  if (o.command == "quality" && o.server.empty()) o.local = true;  // local by default
  if (!o.local && o.server.empty()) {
    if (const char* url = std::getenv("GRASPD_URL"); url != nullptr) o.server = url;
  }
  if (!o.local && o.server.empty()) {
    return usage_error(
        err,
        "say where to plan: --server URL (or set GRASPD_URL) for a graspd, or --local "
        "to run the planner in this process",
        o.command);
  }
  if (o.command == "health") return run_health(o, out, err);
  if (o.command == "batch") return run_batch(o, out, err);
  if (o.command == "hand") return run_hand(o, out, err);
  if (o.command == "render") return run_render(o, in, out, err);
  return run_request(o, in, out, err);
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::istream& in, std::ostream& out,
            std::ostream& err) {
  try {
    if (args.size() < 2)
      return usage_error(
          err, "missing command (plan, evaluate, hand, render, batch, health, quality)", "");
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

int run_cli(int argc, const char* const* argv, std::istream& in, std::ostream& out,
            std::ostream& err) {
  std::vector<std::string> args;
  args.reserve(static_cast<std::size_t>(argc));
  for (int k = 0; k < argc; ++k) args.emplace_back(argv[k]);
  return run_cli(args, in, out, err);
}

}  // namespace grasp::client
