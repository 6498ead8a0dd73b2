// scene_bench: what a scene costs against its parts planned alone (bench/README.md). A tray of 8
// MPEG-7 silhouettes (each fit into a 60 mm box, a 2 x 4 grid with 15 mm between boxes, 4 px/mm)
// is planned (a) part by part, each picture holding one part, (b) as one scene ("objects": "all",
// order q) and (c) in the clearing order, all through vision::plan_image with the default search
// on a 2-thread executor. Prints the medians of REPEATS runs and the ratios; --svg FILE writes the
// clearing order's scene picture (docs/scene.svg), --json FILE its answer.
//
//   scene_bench [--repeats N] [--gap MM] [--svg FILE] [--json FILE] [DIR]   DIR defaults to
//   ../shared/data/mpeg7
//
// Also prints each part's sweep alone and in the scene (timing_ms.sweep, the last run), matched by
// centroid: what the neighbours as obstacles cost the planner itself.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "grasp/render/render.h"
#include "grasp/vision/image.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr double kPpm = 4, kBoxMm = 60;
double gap_mm = 15;  ///< between the parts' boxes (--gap)
constexpr int kColumns = 4, kRows = 2;
const char* const kNames[] = {"apple-1.png",   "bat-1.png",  "Bone-1.png",   "bell-1.png",
                              "device0-1.png", "fork-1.png", "hammer-1.png", "key-1.png"};

grasp::Executor threads_executor(int threads) {
  return [threads](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&] {
        for (std::size_t k = next++; k < n; k = next++) body(k);
      });
    }
    for (std::thread& t : pool) t.join();
  };
}

/// The tray: light parts on black; `only` >= 0 keeps that part alone.
cv::Mat tray(const std::vector<cv::Mat>& parts, int only) {
  const double cell = (kBoxMm + gap_mm) * kPpm;
  cv::Mat out(static_cast<int>(kRows * cell), static_cast<int>(kColumns * cell), CV_8UC1,
              cv::Scalar(0));
  for (int k = 0; k < static_cast<int>(parts.size()); ++k) {
    if (only >= 0 && k != only) continue;
    const cv::Mat& p = parts[static_cast<std::size_t>(k)];
    const int column = k % kColumns, row = k / kColumns;  // the part's cell in the grid
    const int x = static_cast<int>((column + 0.5) * cell) - p.cols / 2;
    const int y = static_cast<int>((row + 0.5) * cell) - p.rows / 2;
    p.copyTo(out(cv::Rect(x, y, p.cols, p.rows)));
  }
  return out;
}

std::string png(const cv::Mat& m) {
  std::vector<unsigned char> buf;
  cv::imencode(".png", m, buf);
  return {buf.begin(), buf.end()};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

/// Seconds of one plan_image call; the answer in *out.
double timed(const std::string& bytes, const json& options, json* out) {
  const auto t0 = Clock::now();
  auto r = grasp::vision::plan_image(bytes, "image/png", options, threads_executor(2));
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!r) {
    std::cerr << "plan failed: " << grasp::api::to_json(r.error()).dump() << "\n";
    std::exit(1);
  }
  *out = std::move(r).value();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7", svg, json_path;
  int repeats = 3;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--repeats" && k + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++k]));
    } else if (a == "--gap" && k + 1 < argc) {
      gap_mm = std::atof(argv[++k]);
    } else if (a == "--json" && k + 1 < argc) {
      json_path = argv[++k];
    } else if (a == "--svg" && k + 1 < argc) {
      svg = argv[++k];
    } else {
      dir = a;
    }
  }
  std::vector<cv::Mat> parts;
  for (const char* name : kNames) {
    const cv::Mat img = cv::imread((std::filesystem::path(dir) / name).string(), 0);
    if (img.empty()) {
      std::cerr << "scene_bench: " << name << " not found under " << dir << "\n";
      return 77;
    }
    cv::Mat bw;
    cv::threshold(img, bw, 127, 255, cv::THRESH_BINARY);
    const cv::Rect r = cv::boundingRect(bw);
    const double s = kBoxMm * kPpm / std::max(r.width, r.height);
    cv::Mat small;
    cv::resize(bw(r), small, cv::Size(), s, s, cv::INTER_AREA);
    parts.push_back(small);
  }
  const json single = {{"image", {{"pixels_per_mm", kPpm}}}};
  json scene_q = {{"image", {{"pixels_per_mm", kPpm}, {"objects", "all"}}}};
  json clearing = scene_q;
  clearing["image"]["order"] = "clearing";
  const std::string whole = png(tray(parts, -1));
  std::vector<std::string> alone;
  alone.reserve(parts.size());
  for (int k = 0; k < static_cast<int>(parts.size()); ++k) alone.push_back(png(tray(parts, k)));

  std::vector<double> singles, sums, scenes, clears;
  json out, cleared;
  std::vector<json> alone_results(alone.size());
  for (int rep = 0; rep < repeats; ++rep) {
    double sum = 0;
    for (std::size_t k = 0; k < alone.size(); ++k) {
      const double s = timed(alone[k], single, &alone_results[k]);
      singles.push_back(s);
      sum += s;
    }
    sums.push_back(sum);
    scenes.push_back(timed(whole, scene_q, &out));
    clears.push_back(timed(whole, clearing, &cleared));
  }
  int picked = 0, enveloping = 0;
  for (const json& r : cleared["objects"]) {
    if (!r.contains("pick")) continue;
    ++picked;
    enveloping += r["best"]["enveloping"].get<bool>();
  }
  const double one = median(singles), sum = median(sums), scene = median(scenes),
               clear = median(clears);
  std::printf("8 MPEG-7 parts, 60 mm, %.0f mm gaps, 4 px/mm, default search, 2 threads, %d runs\n",
              gap_mm, repeats);
  std::printf("single plan (median)   %8.3f s\n", one);
  std::printf("8 parts alone (sum)    %8.3f s\n", sum);
  std::printf("scene, order q         %8.3f s   %.2f x the 8 alone, %.2f x 8 median singles\n",
              scene, scene / sum, scene / (8 * one));
  std::printf("scene, order clearing  %8.3f s   %.2f x the scene; %d of 8 picked, %d enveloping\n",
              clear, clear / scene, picked, enveloping);
  std::printf("part  sweep alone  in the scene (ms)  obstacles near\n");
  for (std::size_t k = 0; k < alone_results.size(); ++k) {
    const json& a = alone_results[k];
    const json c = a["object"]["centroid"];
    const json* match = nullptr;
    double best = 1e300;
    for (const json& r : out["objects"]) {
      const json d = r["object"]["centroid"];
      const double e = std::hypot(d[0].get<double>() - c[0].get<double>(),
                                  d[1].get<double>() - c[1].get<double>());
      if (e < best) best = e, match = &r;
    }
    std::printf("%-5s %11.1f  %17.1f  %14zu\n", kNames[k], a["timing_ms"]["sweep"].get<double>(),
                (*match)["timing_ms"]["sweep"].get<double>(),
                match->value("obstacles", json::array()).size());
  }
  if (!json_path.empty()) std::ofstream(json_path) << cleared.dump(1) << "\n";
  if (!svg.empty()) {
    grasp::render::RenderOptions ro;
    ro.width_px = 960;
    ro.title = "A tray of 8 MPEG-7 parts cleared, one pick after another";
    auto drawn = grasp::render::render_scene_svg(cleared, ro);
    if (!drawn) return 1;
    std::ofstream(svg) << *drawn;
  }
  return 0;
}
