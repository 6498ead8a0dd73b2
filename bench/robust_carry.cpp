// robust_carry: what the robust ranking buys when the part is seen again a little moved
// (docs/validation.md, "Robust choice of the approach").
//
//   robust_carry [DIR] [--every K] [--captures N] [--turn DEG] [--threads N] [--pairs]
//                [--search JSON]
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. For every K-th silhouette (sorted by name, default 50) it makes N camera-like
// captures (default 6; tests/support/camera_capture.h): the picture padded for turns, turned by
// a random angle within +-DEG about its centre (default 1) and shifted by a random sub-pixel
// amount (+-0.5 px along x and y), blurred (sigma 0.7 px) and thresholded again, so each outline
// is traced afresh with its own edge. Every capture is planned at the scale of the first one
// (60 mm across) with search.rank "q" and with "q_robust" (0-359 deg, 1 deg). Each capture's
// chosen approach is carried over by the known motion (a turn by a adds a to it) to every other
// capture of the part and planned there alone; the kept share of an ordered pair is that Q over
// the chosen grasp's Q (0 when it is infeasible or does not envelop there; a capture whose
// outline is refused makes no pair and is counted apart). Prints, per rank, the share of pairs
// that keep >= 90 %, the 10th percentile and the mean of the kept share, and the mean chosen Q.
// The captures are drawn from a fixed seed, so a run is repeatable. --pairs prints every pair that
// keeps under 90 %, with the generator's Q (before refinement) on both sides. --search adds
// request fields to "search" of every plan (e.g. '{"robust_replans": 0}').

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "camera_capture.h"  // tests/support
#include "grasp/client/executor.h"
#include "grasp/vision/image.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kFitMm = 60;

struct Capture {
  grasp::testing::CaptureMotion motion;
  std::string png;
};

std::optional<json> plan(const std::string& bytes, const json& options, const grasp::Executor& ex) {
  auto r = grasp::vision::plan_image(bytes, "image/png", options, ex);
  if (!r) {
    std::fprintf(stderr, "  problem: %s\n", r.error().detail.c_str());
    return std::nullopt;
  }
  return *r;
}

struct Tally {
  std::vector<double> kept;
  double chosen_q = 0;
  int objects = 0;
  int refused = 0;  ///< captures whose outline was refused
};

/// The run's settings, from the command line.
struct Settings {
  std::string dir = "../shared/data/mpeg7";
  std::size_t every = 50;
  int captures = 6;
  double turn = 1.0;
  std::size_t threads = 2;
  bool pairs = false;
  json extra = json::object();
};

/// One capture's chosen grasp under one ranking.
struct Chosen {
  bool ok = false;
  double q = 0, approach = 0, q_generator = 0;
};

/// Every capture planned with search.rank `rank`, at the first one's scale (*ppmm, set by it).
std::vector<Chosen> choose(const std::vector<Capture>& captures, const char* rank,
                           const Settings& s, const grasp::Executor& ex, double* ppmm,
                           Tally& tally) {
  std::vector<Chosen> chosen(captures.size());
  for (std::size_t i = 0; i < captures.size(); ++i) {
    const json image = *ppmm > 0 ? json{{"pixels_per_mm", *ppmm}} : json{{"fit_mm", kFitMm}};
    json search = s.extra;
    search["rank"] = rank;
    auto res = plan(captures[i].png, {{"image", image}, {"search", search}}, ex);
    if (!res) {
      ++tally.refused;
      continue;
    }
    if (*ppmm <= 0) *ppmm = (*res)["image"]["pixels_per_mm"].get<double>();
    const json& best = (*res)["best"];
    if (!best["feasible"].get<bool>() || !best["enveloping"].get<bool>()) continue;
    chosen[i] = {true, best["q"].get<double>(), best["approach_deg"].get<double>(),
                 best["refinement"].value("q_before", best["q"].get<double>())};
    tally.chosen_q += chosen[i].q;
    ++tally.objects;
  }
  return chosen;
}

/// Each chosen approach carried to every other capture and planned there alone: the kept
/// shares of the part's ordered pairs (also added to tally).
std::vector<double> carry(const std::vector<Capture>& captures, const std::vector<Chosen>& chosen,
                          const char* rank, const Settings& s, const grasp::Executor& ex,
                          double ppmm, Tally& tally) {
  std::vector<double> shown;
  for (std::size_t i = 0; i < captures.size(); ++i) {
    if (!chosen[i].ok || chosen[i].q <= 0) continue;
    for (std::size_t j = 0; j < captures.size(); ++j) {
      if (j == i) continue;
      const double d = captures[j].motion.turn_deg - captures[i].motion.turn_deg;
      const double a = std::fmod(chosen[i].approach + d + 720.0, 360.0);
      json search = s.extra;
      search.update({{"from_deg", a}, {"to_deg", a}, {"step_deg", 1}, {"rank", rank}});
      const json options = {{"image", {{"pixels_per_mm", ppmm}}}, {"search", search}};
      auto there = plan(captures[j].png, options, ex);
      if (!there) continue;  // refused outline: counted when that capture was planned
      const json& g = (*there)["best"];
      const bool ok = g["feasible"].get<bool>() && g["enveloping"].get<bool>();
      tally.kept.push_back(ok ? g["q"].get<double>() / chosen[i].q : 0.0);
      shown.push_back(tally.kept.back());
      if (s.pairs && shown.back() < 0.9) {
        std::printf(
            "  pair %zu->%zu at %.1f: chosen Q %.3f (generator %.3f), there Q %.3f "
            "(generator %.3f)%s\n",
            i, j, a, chosen[i].q, chosen[i].q_generator, g["q"].get<double>(),
            g["refinement"].value("q_before", g["q"].get<double>()),
            ok ? "" : " not feasible or not enveloping");
      }
    }
  }
  return shown;
}

/// Camera-like captures of one silhouette picture, from rng.
std::vector<Capture> captures_of(const cv::Mat& img, const Settings& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> turn(-s.turn, s.turn), sub_px(-0.5, 0.5);
  const cv::Mat padded = grasp::testing::pad_for_turns(img);
  std::vector<Capture> captures(static_cast<std::size_t>(s.captures));
  for (Capture& c : captures) {
    c.motion = {turn(rng), sub_px(rng), sub_px(rng)};
    c.png = grasp::testing::png_bytes(grasp::testing::capture(padded, c.motion, {0.7, true}));
  }
  return captures;
}

void print_table(const char* const ranks[2], const Tally tally[2]) {
  std::printf(
      "\n| rank | chosen grasps | pairs | refused | kept >= 90 %% | kept p10 | kept mean | mean "
      "chosen Q |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int r = 0; r < 2; ++r) {
    const Tally& t = tally[r];
    const auto n = static_cast<double>(t.kept.size());
    const double good = static_cast<double>(
        std::count_if(t.kept.begin(), t.kept.end(), [](double k) { return k >= 0.9; }));
    double mean = 0;
    for (double k : t.kept) mean += k;
    std::printf("| %s | %d | %zu | %d | %.1f %% | %.2f | %.3f | %.3f |\n", ranks[r], t.objects,
                t.kept.size(), t.refused, n > 0 ? 100.0 * good / n : 0.0,
                grasp::bench::percentile(t.kept, 0.1), n > 0 ? mean / n : 0.0,
                t.objects > 0 ? t.chosen_q / t.objects : 0.0);
  }
}

bool parse(int argc, char** argv, Settings& s) {
  std::vector<std::string> dirs;
  const bool ok =
      grasp::bench::Flags("robust_carry")
          .option("--every", "every K-th silhouette (default 50)", &s.every)
          .option("--captures", "captures per silhouette, >= 2 (default 6)", &s.captures)
          .option("--turn", "largest turn of a capture, degrees (default 1)", &s.turn)
          .option("--threads", "planning threads (default 2)", &s.threads)
          .option("--search", "JSON fields added to every plan's \"search\"",
                  [&](const std::string& t) { s.extra = json::parse(t); })
          .flag("--pairs", "print every pair that keeps under 90 %", &s.pairs)
          .positional("[DIR]")
          .parse(argc, argv, &dirs);
  if (!dirs.empty()) s.dir = dirs.back();
  s.every = std::max<std::size_t>(1, s.every);
  s.captures = std::max(2, s.captures);
  s.threads = std::max<std::size_t>(1, s.threads);
  s.turn = std::fabs(s.turn);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  if (!parse(argc, argv, s)) return 2;
  if (!fs::is_directory(s.dir)) {
    std::printf("robust_carry: %s not found; nothing to measure\n", s.dir.c_str());
    return 0;
  }
  const std::vector<fs::path> files = grasp::testing::list_silhouettes(s.dir);
  const grasp::Executor ex = grasp::client::thread_executor(static_cast<unsigned>(s.threads));
  const char* const ranks[2] = {"q", "q_robust"};
  Tally tally[2];
  std::mt19937 rng(17);
  for (std::size_t f = 0; f < files.size(); f += s.every) {
    const cv::Mat img = cv::imread(files[f].string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) continue;
    const std::vector<Capture> captures = captures_of(img, s, rng);
    double ppmm = 0;  // the camera's scale: the first capture's, fitted to kFitMm
    for (int r = 0; r < 2; ++r) {
      const std::vector<Chosen> chosen = choose(captures, ranks[r], s, ex, &ppmm, tally[r]);
      std::vector<double> shown = carry(captures, chosen, ranks[r], s, ex, ppmm, tally[r]);
      std::sort(shown.begin(), shown.end());
      std::printf("%-22s rank %-8s chosen", files[f].filename().c_str(), ranks[r]);
      for (const Chosen& c : chosen) {
        if (c.ok) std::printf(" %.0f:%.3f", c.approach, c.q);
      }
      std::printf("  kept min %.2f median %.2f\n", shown.empty() ? 0.0 : shown.front(),
                  shown.empty() ? 0.0 : shown[shown.size() / 2]);
      std::fflush(stdout);
    }
  }
  print_table(ranks, tally);
  return 0;
}
