// graspctl's command line, read by CLI11: the commands, the options each one takes, and where a
// command runs.
#include "cli_options.h"

#include <CLI/CLI.hpp>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string_view>

#include "cli_io.h"

namespace grasp::client::cli {
namespace {

constexpr std::array<const char*, 7> kCommands = {"plan",  "evaluate", "hand",   "render",
                                                  "batch", "health",   "quality"};

/// A finite decimal number, as the image options take (CLI11 would also take "inf" and "nan").
const CLI::Validator kFiniteNumber(
    [](std::string& text) -> std::string {
      double v = 0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
        return "must be a number, got '" + text + "'";
      return {};
    },
    "NUMBER");

/// A whole number in [lo, hi] (CLI11's Range says "Value x not in range" for a word, and names
/// the largest double as the bound of NonNegativeNumber).
CLI::Validator whole_number(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        long long v = 0;
        const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
        if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < lo || v > hi) {
          return "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                 "], got '" + text + "'";
        }
        return {};
      },
      "N");
}

constexpr long long kIntMax = std::numeric_limits<int>::max();

bool is(const std::string& command, std::initializer_list<std::string_view> names) {
  for (std::string_view n : names)
    if (command == n) return true;
  return false;
}

/// --homography "h11,h12,h13,h21,h22,h23,h31,h32,h33": nine finite numbers, row by row, as the
/// camera's {"homography": [[...], [...], [...]]}; nullopt otherwise.
std::optional<nlohmann::json> homography_rows(const std::string& text) {
  nlohmann::json rows = nlohmann::json::array();
  std::size_t at = 0;
  for (int k = 0; k < 9; ++k) {
    const std::size_t end = k < 8 ? text.find(',', at) : text.size();
    if (end == std::string::npos) return std::nullopt;
    double v = 0;
    const auto r = std::from_chars(text.data() + at, text.data() + end, v);
    if (r.ec != std::errc() || r.ptr != text.data() + end || !std::isfinite(v)) return std::nullopt;
    if (k % 3 == 0) rows.push_back(nlohmann::json::array());
    rows.back().push_back(v);
    at = end + 1;
  }
  return rows;
}

/// --camera JSON (the image option "camera" as JSON text) and --homography (its homography).
void add_camera_options(CLI::App& sub, Options& o) {
  sub.add_option_function<std::string>(
         "--camera",
         [&o](const std::string& v) { o.image_options["camera"] = nlohmann::json::parse(v); })
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const auto j = nlohmann::json::parse(text, nullptr, false);
            if (j.is_object()) return {};
            return "must be a JSON object, e.g. '{\"pixels_per_mm\": 4, \"rotation_deg\": 90}'";
          },
          "JSON"));
  sub.add_option_function<std::string>(
         "--homography",
         [&o](const std::string& v) {
           o.image_options["camera"] = {{"homography", *homography_rows(v)}};
         })
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            if (homography_rows(text)) return {};
            return "must be nine numbers, row by row, comma-separated (pixels to mm), got '" +
                   text + "'";
          },
          "H11,...,H33"));
}

/// --image and its options: each, when given, goes into o.image_options under its request name.
void add_image_options(CLI::App& sub, Options& o) {
  add_camera_options(sub, o);
  sub.add_option("--image", o.image);
  for (const auto& [flag, field] : {std::pair{"--pixels-per-mm", "pixels_per_mm"},
                                    {"--fit-mm", "fit_mm"},
                                    {"--threshold", "threshold"},
                                    {"--min-speck-px", "min_speck_px"}}) {
    sub.add_option_function<double>(
           flag, [&o, name = std::string(field)](double v) { o.image_options[name] = v; })
        ->check(kFiniteNumber);
  }
  for (const auto& [flag, field] :
       {std::pair{"--polarity", "polarity"}, {"--objects", "objects"}, {"--order", "order"}}) {
    sub.add_option_function<std::string>(
        flag, [&o, name = std::string(field)](const std::string& v) { o.image_options[name] = v; });
  }
}

/// render's pictures: where to write them and how to draw them.
void add_picture_options(CLI::App& sub, Options& o) {
  sub.add_option("--out", o.out_dir);
  sub.add_option("--svg", o.svg);
  sub.add_option("--png", o.png);
  sub.add_option("--curve", o.curve);
  sub.add_option("--sheet", o.sheet);
  sub.add_option("--wrench", o.wrench);
  sub.add_option("--width", o.width)->check(whole_number(0, kIntMax));
  sub.add_option("--grasp", o.grasp)->check(whole_number(0, kIntMax));
  sub.add_flag("--y-up", o.y_up);
}

/// One command's options. Every command takes the common ones (--server, --local, --json,
/// --timeout-ms, --retries, --help); choose_target says which of them make sense together.
void add_command(CLI::App& app, const char* name, Options& o) {
  CLI::App* sub = app.add_subcommand(name);
  sub->set_help_flag();  // graspctl's own help pages (cli_help.cpp), not CLI11's
  sub->add_flag("-h,--help", o.help);
  // Unknown options are collected, not thrown, so that the message can name them (parse_options).
  sub->allow_extras();
  sub->add_option("args", o.positional);
  sub->add_flag("--local", o.local)->excludes(sub->add_option("--server", o.server));
  sub->add_flag("--json", o.json);
  sub->add_option("--timeout-ms", o.timeout_ms)->check(whole_number(1, kIntMax));
  sub->add_option("--retries", o.retries)->check(whole_number(1, kIntMax));
  const std::string command = name;
  if (is(command, {"plan", "render"}))
    sub->add_option("--threads", o.threads)->check(whole_number(1, 1024));
  if (is(command, {"plan", "render", "batch"})) add_image_options(*sub, o);
  if (command == "render") add_picture_options(*sub, o);
  if (command == "batch") sub->add_option("--parallel", o.parallel)->check(whole_number(1, 256));
}

/// The message for what CLI11 did not take: an unknown command or option.
int stray(const std::string& arg, const std::string& command, std::ostream& err) {
  if (!command.empty())
    return usage_error(err, "unknown option '" + arg + "' for " + command, command);
  if (arg.size() > 1 && arg[0] == '-')
    return usage_error(err, "unknown option '" + arg + "' (options follow the command)", "");
  return usage_error(err, "unknown command '" + arg + "'", "");
}

}  // namespace

std::optional<int> parse_options(const std::vector<std::string>& args, Options& o,
                                 std::ostream& err) {
  CLI::App app{"", "graspctl"};
  app.set_help_flag();
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // last one wins
  app.add_flag("-h,--help", o.top_help);
  app.add_flag("--version", o.version);
  app.require_subcommand(0, 1);
  for (const char* name : kCommands) add_command(app, name, o);
  CLI::App* help = app.add_subcommand("help");
  help->set_help_flag();
  help->add_option("command", o.positional);
  std::vector<std::string> reversed;  // CLI11 pops from the back; args[0] is the program
  if (args.size() > 1) reversed.assign(args.rbegin(), args.rend() - 1);
  try {
    app.parse(reversed);
  } catch (const CLI::ExtrasError&) {
    return stray(app.remaining().empty() ? "" : app.remaining().front(), "", err);
  } catch (const CLI::ParseError& e) {
    const auto parsed = app.get_subcommands();
    std::string what = e.what();
    // CLI11 says "--threads: 1 required N missing" when the value is missing.
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr)
      what = what.substr(0, what.find(':')) + " needs a value";
    return usage_error(err, what, parsed.empty() ? "" : parsed.front()->get_name());
  }
  if (const auto parsed = app.get_subcommands(); !parsed.empty()) {
    o.command = parsed.front()->get_name();
    if (!parsed.front()->remaining().empty())
      return stray(parsed.front()->remaining().front(), o.command, err);
  }
  return std::nullopt;
}

std::optional<int> choose_target(Options& o, std::ostream& err) {
  if (o.command == "health" && o.local)
    return usage_error(err, "health asks a graspd: give --server URL or set GRASPD_URL", o.command);
  if (o.command == "quality" && o.server.empty()) o.local = true;  // local by default
  // GRASPD_URL is read here, not by CLI11's envname: it must not count as --server beside
  // --local (which excludes --server), and quality does not read it.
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
  return std::nullopt;
}

}  // namespace grasp::client::cli
