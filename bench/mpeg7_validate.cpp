// mpeg7_validate: plans every silhouette of the MPEG-7 CE-Shape-1 set (docs/validation.md).
//
//   mpeg7_validate [DIR] [--threads N] [--fit-mm X] [--sheet FILE] [--csv FILE] [--limit N]
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. Each PNG is planned through vision::plan_image with {"image": {"fit_mm": 60}}
// and the default search (0-359 deg, 1 deg), one object at a time on N threads (default 2).
// Prints, per class (the file name before the last '-') and in total, the share of objects whose
// best grasp is feasible with contact on both fingers and Q > 0, the best Q's min/median/max and
// the time per object, as a Markdown table, and the mean best Q of the generator (the curve's
// first-ranked point, what search.refine false chooses) and after refinement; writes a contact
// sheet PNG of 24 results. Exits 1 when the floor (>= 95 % ok, every object within 2 s, no error)
// is missed.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_support.h"
#include "camera_capture.h"  // tests/support
#include "grasp/api/response.h"
#include "grasp/client/executor.h"
#include "grasp/render/render.h"
#include "grasp/vision/image.h"

namespace {

using grasp::bench::fixed;
using grasp::bench::read_file;

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kFloorShare = 0.95;
constexpr double kFloorSeconds = 2.0;
constexpr double kDeadlineSeconds = 30.0;  // a hang guard: a plan still running is cancelled

struct Args {
  std::string dir = "../shared/data/mpeg7";
  unsigned threads = 2;
  double fit_mm = 60;
  std::string sheet = "docs/validation-sheet.png";
  std::string csv;
  std::size_t limit = 0;          // 0: all
  std::size_t every = 1;          // every k-th file (sorted by name): a sample across the classes
  json request = json::object();  // further request fields (quality constants, search, ...)
};

struct Outcome {
  std::string file, klass;
  bool ok = false;     ///< feasible, contact on both fingers, Q > 0
  std::string reason;  ///< why not ok: "infeasible", "no thumb contact", a problem slug, ...
  double q = 0;
  /// The generator's best Q: the curve point the answer would choose unrefined (the curve keeps
  /// the generator's values, ranked as the search ranks them).
  double q_generator = 0;
  bool refined = false;  ///< the best grasp was refined
  double seconds = 0;
  int warnings = 0;
  bool error = false;  ///< a problem instead of a RESULT
  json result;         ///< kept for the contact sheet's objects only
};

bool parse_args(int argc, char** argv, Args& a) {
  std::size_t threads = a.threads;
  std::vector<std::string> dirs;
  const bool ok =
      grasp::bench::Flags("mpeg7_validate")
          .option("--threads", "planning threads (default 2)", &threads)
          .option("--fit-mm", "the silhouettes' size, mm (default 60)", &a.fit_mm)
          .option("--sheet", "the contact sheet written (default docs/validation-sheet.png)",
                  &a.sheet)
          .option("--csv", "a table of every object written here", &a.csv)
          .option("--limit", "at most this many silhouettes (default all)", &a.limit)
          .option("--every", "every K-th silhouette, sorted by name (default 1)", &a.every)
          .option("--request", "JSON fields added to every request",
                  [&](const std::string& t) { a.request = json::parse(t); })
          .positional("[DIR]")
          .parse(argc, argv, &dirs);
  a.threads = static_cast<unsigned>(std::max<std::size_t>(1, threads));
  a.every = std::max<std::size_t>(1, a.every);
  if (!dirs.empty()) a.dir = dirs.back();
  return ok;
}

std::string class_of(const std::string& stem) {
  const auto dash = stem.rfind('-');
  return dash == std::string::npos ? stem : stem.substr(0, dash);
}

bool touches(const json& grasp, int first, int last) {
  for (const json& link : grasp.at("links")) {
    const int id = link.at("id").get<int>();
    if (id >= first && id <= last && !link.at("contact").is_null()) return true;
  }
  return false;
}

/// Q of the curve point ranked first as the search ranks (feasible, enveloping, then q_robust
/// and q, or q alone; ties keep the lower angle): the best grasp search.refine false gives.
double generator_best_q(const json& result) {
  const bool by_robust = result.at("params").at("search").at("rank") == "q_robust";
  const json* best = nullptr;
  auto above = [&](const json& a, const json& b) {
    for (const char* k : {"feasible", "enveloping"}) {
      if (a.at(k).get<bool>() != b.at(k).get<bool>()) return a.at(k).get<bool>();
    }
    if (by_robust && a.at("q_robust") != b.at("q_robust"))
      return a.at("q_robust").get<double>() > b.at("q_robust").get<double>();
    return a.at("q").get<double>() > b.at("q").get<double>();
  };
  for (const json& c : result.at("curve")) {
    if (best == nullptr || above(c, *best)) best = &c;
  }
  return best == nullptr ? 0.0 : best->at("q").get<double>();
}

Outcome plan_one(const fs::path& file, const Args& args, const grasp::Executor& exec, bool keep) {
  Outcome o;
  o.file = file.filename().string();
  o.klass = class_of(file.stem().string());
  const std::string bytes = read_file(file);
  json options = args.request;
  options["image"] = {{"fit_mm", args.fit_mm}};
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(kDeadlineSeconds);
  auto r = grasp::vision::plan_image(bytes, "image/png", options, exec,
                                     [&] { return Clock::now() > deadline; });
  o.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!r) {
    o.error = true;
    o.reason = std::string(grasp::api::problem_slug(r.error())) + ": " + r.error().detail;
    return o;
  }
  const json& best = r->at("best");
  o.q = best.at("q").get<double>();
  o.q_generator = generator_best_q(*r);
  o.refined = best.at("refinement").at("refined").get<bool>();
  o.warnings = static_cast<int>(r->at("warnings").size());
  const bool feasible = best.at("feasible").get<bool>();
  const bool index = touches(best, 0, 2), thumb = touches(best, 4, 5);
  const bool palm = touches(best, 3, 3);
  o.ok = feasible && palm && index && thumb && o.q > 0;
  if (!feasible) {
    o.reason = "infeasible";
  } else if (!palm) {
    o.reason = "no palm contact";
  } else if (!index || !thumb) {
    o.reason = !index && !thumb ? "no finger contact"
               : !index         ? "no index contact"
                                : "no thumb contact";
  } else if (!(o.q > 0)) {
    o.reason = "Q = 0";
  }
  if (keep) o.result = std::move(r).value();
  return o;
}

struct Summary {
  std::size_t n = 0, ok = 0, slow = 0, errors = 0;
  std::vector<double> q, seconds;
  std::map<std::string, int> reasons;
  void add(const Outcome& o) {
    ++n;
    ok += o.ok ? 1 : 0;
    slow += o.seconds > kFloorSeconds ? 1 : 0;
    if (o.error) {
      ++errors;
    } else {
      q.push_back(o.q);
    }
    seconds.push_back(o.seconds);
    if (!o.ok) ++reasons[o.reason.substr(0, o.reason.find(':'))];
  }
  static double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
  }
  std::string row(const std::string& name) const {
    const auto [qmin, qmax] = q.empty() ? std::pair{0.0, 0.0}
                                        : std::pair{*std::min_element(q.begin(), q.end()),
                                                    *std::max_element(q.begin(), q.end())};
    double total = 0;
    for (double s : seconds) total += s;
    std::string why;
    for (const auto& [reason, count] : reasons)
      why += (why.empty() ? "" : ", ") + std::to_string(count) + " " + reason;
    return "| " + name + " | " + std::to_string(n) + " | " +
           fixed(100.0 * static_cast<double>(ok) / static_cast<double>(n), 1) + " % | " +
           fixed(qmin, 3) + " | " + fixed(median(q), 3) + " | " + fixed(qmax, 3) + " | " +
           fixed(total / static_cast<double>(n), 2) + " | " +
           fixed(*std::max_element(seconds.begin(), seconds.end()), 2) + " | " +
           (why.empty() ? "-" : why) + " |";
  }
};

/// The contact sheet's objects: the first file of each of 24 classes spread over the alphabet.
std::vector<std::string> sheet_files(const std::vector<fs::path>& files) {
  std::map<std::string, std::string> first;  // class -> first file
  for (const fs::path& f : files) first.emplace(class_of(f.stem().string()), f.filename().string());
  std::vector<std::string> classes, out;
  for (const auto& [klass, file] : first) classes.push_back(klass);
  const std::size_t want = std::min<std::size_t>(24, classes.size());
  for (std::size_t k = 0; k < want; ++k) out.push_back(first[classes[k * classes.size() / want]]);
  return out;
}

void write_sheet(const std::vector<Outcome>& outcomes, const Args& args) {
  std::vector<grasp::render::ContactSheetTile> tiles;
  for (const Outcome& o : outcomes) {
    if (o.result.is_null()) continue;
    const auto poly = grasp::api::result_polygon(o.result);
    if (poly) tiles.push_back({&o.result, *poly, o.file});
  }
  if (tiles.empty()) return;
  auto png = grasp::render::render_contact_sheet_png(tiles, 6, 200);
  if (!png) {
    std::cerr << "mpeg7_validate: contact sheet failed: " << png.error().detail << "\n";
    return;
  }
  std::ofstream(args.sheet, std::ios::binary) << *png;
  std::cerr << "mpeg7_validate: wrote " << args.sheet << " (" << png->size() / 1024 << " KiB, "
            << tiles.size() << " tiles)\n";
}

/// Best Q over the set: median, 10th and 90th percentiles, the share at Q >= 0.95, and what the
/// refinement added to the generator's answers.
void print_q_distribution(const Summary& total, const std::vector<Outcome>& outcomes) {
  std::vector<double> q = total.q;
  std::sort(q.begin(), q.end());
  const auto high = std::count_if(q.begin(), q.end(), [](double v) { return v >= 0.95; });
  std::cout << "best Q: median " << fixed(Summary::median(q), 3) << ", 10th percentile "
            << fixed(q.empty() ? 0 : q[q.size() / 10], 3) << ", 90th percentile "
            << fixed(q.empty() ? 0 : q[q.size() * 9 / 10], 3) << ", >= 0.95: " << high << " of "
            << q.size() << " ("
            << fixed(q.empty() ? 0
                               : 100.0 * static_cast<double>(high) / static_cast<double>(q.size()),
                     1)
            << " %)\n";
  double before = 0, after = 0;
  std::size_t counted = 0, refined = 0;
  for (const Outcome& o : outcomes) {
    if (o.error) continue;
    before += o.q_generator;
    after += o.q;
    ++counted;
    refined += o.refined ? 1 : 0;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, counted));
  std::cout << "mean best Q: generator " << fixed(before / n, 3) << ", refined "
            << fixed(after / n, 3) << " ("
            << fixed(100.0 * (after / std::max(before, 1e-12) - 1), 1)
            << " %); best grasp refined in " << refined << " of " << counted << "\n";
}

/// One row per object: file, class, ok, Q, seconds, warnings, the reason's first clause.
void write_csv(const std::vector<Outcome>& outcomes, const std::string& path) {
  std::ofstream csv(path);
  csv << "file,class,ok,q,seconds,warnings,reason\n";
  for (const Outcome& o : outcomes) {
    csv << o.file << "," << o.klass << "," << (o.ok ? 1 : 0) << "," << fixed(o.q, 4) << ","
        << fixed(o.seconds, 3) << "," << o.warnings << ",\""
        << o.reason.substr(0, o.reason.find(':')) << "\"\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, args)) return 2;
  if (!fs::is_directory(args.dir)) {
    std::cout << "mpeg7_validate: " << args.dir << " is absent; nothing to validate\n";
    return 0;
  }
  std::vector<fs::path> files = grasp::testing::list_silhouettes(args.dir);
  if (args.every > 1) {
    std::vector<fs::path> sample;
    for (std::size_t k = 0; k < files.size(); k += args.every) sample.push_back(files[k]);
    files.swap(sample);
  }
  if (args.limit && files.size() > args.limit) files.resize(args.limit);
  const grasp::Executor exec = grasp::client::thread_executor(args.threads);

  const std::vector<std::string> picks = sheet_files(files);
  std::vector<Outcome> outcomes;
  outcomes.reserve(files.size());
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < files.size(); ++k) {
    const bool keep =
        std::find(picks.begin(), picks.end(), files[k].filename().string()) != picks.end();
    outcomes.push_back(plan_one(files[k], args, exec, keep));
    if ((k + 1) % 100 == 0)
      std::cerr << "mpeg7_validate: " << k + 1 << " / " << files.size() << "\n";
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();

  std::map<std::string, Summary> by_class;
  Summary total;
  for (const Outcome& o : outcomes) {
    by_class[o.klass].add(o);
    total.add(o);
  }
  std::cout << "| class | n | ok | Q min | Q median | Q max | s/object | s max | not ok |\n"
               "|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& [name, s] : by_class) std::cout << s.row(name) << "\n";
  std::cout << total.row("**all**") << "\n\n"
            << files.size() << " objects in " << fixed(wall, 1) << " s on " << args.threads
            << " threads; fit_mm " << args.fit_mm << "; " << total.slow << " over " << kFloorSeconds
            << " s; " << total.errors << " errors\n";
  print_q_distribution(total, outcomes);
  for (const Outcome& o : outcomes) {
    if (!o.ok)
      std::cout << "not ok: " << o.file << " Q " << fixed(o.q, 3) << " " << o.reason << "\n";
  }
  if (!args.csv.empty()) write_csv(outcomes, args.csv);
  if (!args.sheet.empty()) write_sheet(outcomes, args);
  const bool floor = total.n > 0 &&
                     static_cast<double>(total.ok) >= kFloorShare * static_cast<double>(total.n) &&
                     total.slow == 0 && total.errors == 0;
  std::cout << "floor (>= 95 % ok, every object within 2 s, no error): "
            << (floor ? "met" : "MISSED") << "\n";
  return floor ? 0 : 1;
}
