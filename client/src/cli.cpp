#include "grasp/client/cli.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <istream>
#include <iterator>
#include <optional>
#include <ostream>
#include <string_view>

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

Plans a grasp (Algorithm 2 over the approach angles of "search") and prints the best grasp,
its alternatives and timing; with --json the full RESULT JSON (2-space indent).

  REQUEST.json   the request file; - reads stdin
  --local        plan in this process
  --json         print the RESULT JSON instead of the table
  --threads N    worker threads (default: hardware concurrency); results do not depend on N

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

struct Options {
  std::string command;
  bool help = false;
  bool local = false;
  bool json = false;
  unsigned threads = 0;  // 0: default
  std::vector<std::string> positional;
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
    } else if (o.command == "plan" && (a == "--threads" || a.rfind("--threads=", 0) == 0)) {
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

int run_request(const Options& o, std::istream& in, std::ostream& out, std::ostream& err) {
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
  return run_request(o, in, out, err);
}

}  // namespace

int run_cli(const std::vector<std::string>& args, std::istream& in, std::ostream& out, std::ostream& err) {
  try {
    if (args.size() < 2) return usage_error(err, "missing command (plan, evaluate, hand)", "");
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
