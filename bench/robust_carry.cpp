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

#include "camera_capture.h"  // tests/support
#include "grasp/vision/image.h"
#include "grasp/client/executor.h"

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

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Tally {
  std::vector<double> kept;
  double chosen_q = 0;
  int objects = 0;
  int refused = 0;  ///< captures whose outline was refused
};

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7";
  std::size_t every = 50;
  int n_captures = 6;
  double turn_range = 1.0;
  unsigned threads = 2;
  bool pairs = false;
  json extra = json::object();
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--every" && k + 1 < argc) {
      every = std::max(1ul, std::stoul(argv[++k]));
    } else if (a == "--captures" && k + 1 < argc) {
      n_captures = std::max(2, std::stoi(argv[++k]));
    } else if (a == "--turn" && k + 1 < argc) {
      turn_range = std::fabs(std::stod(argv[++k]));
    } else if (a == "--search" && k + 1 < argc) {
      extra = json::parse(argv[++k]);
    } else if (a == "--pairs") {
      pairs = true;
    } else if (a == "--threads" && k + 1 < argc) {
      threads = static_cast<unsigned>(std::max(1ul, std::stoul(argv[++k])));
    } else {
      dir = a;
    }
  }
  if (!fs::is_directory(dir)) {
    std::printf("robust_carry: %s not found; nothing to measure\n", dir.c_str());
    return 0;
  }
  const std::vector<fs::path> files = grasp::testing::list_silhouettes(dir);
  const grasp::Executor ex = grasp::client::thread_executor(threads);
  const char* ranks[] = {"q", "q_robust"};
  Tally tally[2];
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> turn(-turn_range, turn_range), sub_px(-0.5, 0.5);
  for (std::size_t f = 0; f < files.size(); f += every) {
    const cv::Mat img = cv::imread(files[f].string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) continue;
    const cv::Mat padded = grasp::testing::pad_for_turns(img);
    std::vector<Capture> captures(static_cast<std::size_t>(n_captures));
    for (Capture& c : captures) {
      c.motion = {turn(rng), sub_px(rng), sub_px(rng)};
      c.png = grasp::testing::png_bytes(grasp::testing::capture(padded, c.motion, {0.7, true}));
    }
    double ppmm = 0;  // the camera's scale: the first capture's, fitted to kFitMm
    for (int r = 0; r < 2; ++r) {
      struct Chosen {
        bool ok = false;
        double q = 0, approach = 0, q_generator = 0;
      };
      std::vector<Chosen> chosen(captures.size());
      for (std::size_t i = 0; i < captures.size(); ++i) {
        const json image = ppmm > 0 ? json{{"pixels_per_mm", ppmm}} : json{{"fit_mm", kFitMm}};
        json search = extra;
        search["rank"] = ranks[r];
        auto res = plan(captures[i].png, {{"image", image}, {"search", search}}, ex);
        if (!res) {
          ++tally[r].refused;
          continue;
        }
        if (ppmm <= 0) ppmm = (*res)["image"]["pixels_per_mm"].get<double>();
        const json& best = (*res)["best"];
        if (!best["feasible"].get<bool>() || !best["enveloping"].get<bool>()) continue;
        chosen[i] = {true, best["q"].get<double>(), best["approach_deg"].get<double>(),
                     best["refinement"].value("q_before", best["q"].get<double>())};
        tally[r].chosen_q += chosen[i].q;
        ++tally[r].objects;
      }
      std::vector<double> shown;
      for (std::size_t i = 0; i < captures.size(); ++i) {
        if (!chosen[i].ok || chosen[i].q <= 0) continue;
        for (std::size_t j = 0; j < captures.size(); ++j) {
          if (j == i) continue;
          const double d = captures[j].motion.turn_deg - captures[i].motion.turn_deg;
          const double a = std::fmod(chosen[i].approach + d + 720.0, 360.0);
          json search = extra;
          search.update({{"from_deg", a}, {"to_deg", a}, {"step_deg", 1}, {"rank", ranks[r]}});
          const json options = {{"image", {{"pixels_per_mm", ppmm}}}, {"search", search}};
          auto there = plan(captures[j].png, options, ex);
          if (!there) continue;  // refused outline: counted when that capture was planned
          const json& g = (*there)["best"];
          const bool ok = g["feasible"].get<bool>() && g["enveloping"].get<bool>();
          tally[r].kept.push_back(ok ? g["q"].get<double>() / chosen[i].q : 0.0);
          shown.push_back(tally[r].kept.back());
          if (pairs && shown.back() < 0.9) {
            std::printf(
                "  pair %zu->%zu at %.1f: chosen Q %.3f (generator %.3f), there Q %.3f "
                "(generator %.3f)%s\n",
                i, j, a, chosen[i].q, chosen[i].q_generator, g["q"].get<double>(),
                g["refinement"].value("q_before", g["q"].get<double>()),
                ok ? "" : " not feasible or not enveloping");
          }
        }
      }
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
                t.kept.size(), t.refused, n > 0 ? 100.0 * good / n : 0.0, percentile(t.kept, 0.1),
                n > 0 ? mean / n : 0.0, t.objects > 0 ? t.chosen_q / t.objects : 0.0);
  }
  return 0;
}
