// robust_carry: what the robust ranking buys when the part is seen again a little moved
// (docs/validation.md, "Robust choice of the approach").
//
//   robust_carry [DIR] [--every K] [--threads N]
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. For every K-th silhouette (sorted by name, default 70) it plans the picture at
// 60 mm with search.rank "q" and with "q_robust" (0-359 deg, 1 deg), then makes four captures
// of the same part: the picture shifted by 0.3 mm along x and along y, and turned by +1 and -1
// deg about its centre (bilinear resampling, so the outline moves by a sub-pixel amount and is
// traced again). Each rank's chosen approach is carried over by the known motion (a turn by a
// adds a to it) and planned there alone on the capture; the kept share is that Q over the
// chosen grasp's Q (0 when it is infeasible or does not envelop there; a capture whose outline
// is refused makes no pair and is counted apart). Prints, per rank, the share of pairs that keep >=
// 90 %, the 10th percentile and the mean of the kept share, and the mean chosen Q.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera_capture.h"  // tests/support
#include "grasp/api/image.h"
#include "grasp/client/executor.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kFitMm = 60;
constexpr double kShiftMm = 0.3;
constexpr double kTurnDeg = 1.0;

struct Capture {
  std::string name;
  grasp::testing::CaptureMotion motion;
  double turn_deg;  ///< what the motion adds to an approach angle
};

std::optional<json> plan(const std::string& bytes, const json& options, const grasp::Executor& ex) {
  auto r = grasp::api::plan_image(bytes, "image/png", options, ex);
  if (!r) {
    std::fprintf(stderr, "  problem: %s\n", r.problem().detail.c_str());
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
  std::size_t every = 70;
  unsigned threads = 2;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--every" && k + 1 < argc) {
      every = std::max(1ul, std::stoul(argv[++k]));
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
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  const grasp::Executor ex = grasp::client::thread_executor(threads);
  const char* ranks[] = {"q", "q_robust"};
  Tally tally[2];
  for (std::size_t f = 0; f < files.size(); f += every) {
    const cv::Mat img = cv::imread(files[f].string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) continue;
    const std::string bytes = grasp::testing::png_bytes(img);
    std::optional<json> first;
    double ppmm = 0;
    std::vector<Capture> captures;
    for (int r = 0; r < 2; ++r) {
      auto res =
          plan(bytes, {{"image", {{"fit_mm", kFitMm}}}, {"search", {{"rank", ranks[r]}}}}, ex);
      if (!res) break;
      const json& best = (*res)["best"];
      if (!best["feasible"].get<bool>() || !best["enveloping"].get<bool>()) break;
      if (r == 0) {
        ppmm = (*res)["image"]["pixels_per_mm"].get<double>();
        const double px = kShiftMm * ppmm;
        captures = {{"shift x", {0, px, 0}, 0},
                    {"shift y", {0, 0, px}, 0},
                    {"turn +1", {kTurnDeg, 0, 0}, kTurnDeg},
                    {"turn -1", {-kTurnDeg, 0, 0}, -kTurnDeg}};
      }
      const double q0 = best["q"].get<double>(), a0 = best["approach_deg"].get<double>();
      std::vector<double> shown;
      tally[r].chosen_q += q0;
      ++tally[r].objects;
      for (const Capture& cap : captures) {
        const cv::Mat moved = grasp::testing::capture(img, cap.motion);  // resampled only
        double a = std::fmod(a0 + cap.turn_deg + 360.0, 360.0);
        const json options = {
            {"image", {{"pixels_per_mm", ppmm}}},
            {"search", {{"from_deg", a}, {"to_deg", a}, {"step_deg", 1}, {"rank", ranks[r]}}}};
        auto there = plan(grasp::testing::png_bytes(moved), options, ex);
        if (!there) {  // the capture's outline was refused: no pair, counted apart
          ++tally[r].refused;
          continue;
        }
        const json& g = (*there)["best"];
        const bool ok = g["feasible"].get<bool>() && g["enveloping"].get<bool>();
        tally[r].kept.push_back(ok && q0 > 0 ? g["q"].get<double>() / q0 : 0.0);
        shown.push_back(tally[r].kept.back());
      }
      std::printf("%-22s rank %-8s approach %5.1f  Q %.3f  kept", files[f].filename().c_str(),
                  ranks[r], a0, q0);
      for (double k : shown) std::printf(" %.2f", k);
      std::printf("\n");
    }
  }
  std::printf(
      "\n| rank | objects | pairs | refused | kept >= 90 %% | kept p10 | kept mean | mean chosen Q "
      "|\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int r = 0; r < 2; ++r) {
    const Tally& t = tally[r];
    const auto n = static_cast<double>(t.kept.size());
    const double good = static_cast<double>(
        std::count_if(t.kept.begin(), t.kept.end(), [](double k) { return k >= 0.9; }));
    double mean = 0;
    for (double k : t.kept) mean += k;
    std::printf("| %s | %d | %zu | %d | %.0f %% | %.2f | %.3f | %.3f |\n", ranks[r], t.objects,
                t.kept.size(), t.refused, n > 0 ? 100.0 * good / n : 0.0, percentile(t.kept, 0.1),
                n > 0 ? mean / n : 0.0, t.objects > 0 ? t.chosen_q / t.objects : 0.0);
  }
  return 0;
}
