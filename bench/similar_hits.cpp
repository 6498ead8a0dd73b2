// similar_hits: what a part seen again costs graspd, against an exact hit and a cold plan
// (bench/README.md).
//
//   similar_hits [DIR] [--every K] [--captures N] [--workers W] [--polygons] [--max-similar-ms T]
//                [--only FILE]
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. Starts a fresh graspd (--workers W, default 2) on a loopback port and, for every
// K-th silhouette (default 70), sends over one keep-alive connection: a first camera-like
// capture (tests/support/camera_capture.h: blur sigma 0.7 px, re-threshold; fit_mm 60) as a JSON
// image request -- a cold plan --, the same bytes again -- an exact hit --, and N more captures
// (default 5) at other turns and sub-pixel shifts at the first one's scale -- similar hits, or
// full plans when rejected. With --polygons the repeats are sent as the outline the client
// traces from each capture (vision::extract_object at the same scale), as a cell whose vision finds
// the outline itself would send them, instead of the picture. Every repeat's body is made
// before the first is sent, and this process runs OpenCV on one thread, so that its own work
// does not take the cores from graspd between requests.
//
// Prints the similar hits' share of the repeats; per kind, the count, the latency over loopback
// (p50, p90, max) and graspd's CPU time per request (utime + stime of the process over the
// phase, from /proc, divided by the requests of the phase); and the similar hits' time inside
// graspd (the answers' timing_ms: in all, and the re-verification). Exits 1 when a similar hit
// over loopback took more than T ms (default 15: the similar-hit target of docs/method.md,
// "Similar parts"), and lists those hits. --only FILE sends the requests of that silhouette alone
// (its captures are the ones of a whole run: every part's are still drawn, in order).

#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "camera_capture.h"  // tests/support
#include "grasp/vision/image.h"
#include "graspd_process.h"  // tests/client

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (const char c : bytes) {
    v = (v << 8) | static_cast<unsigned char>(c);
    bits += 8;
    while (bits >= 6) {
      bits -= 6;
      out += kAlphabet[(v >> bits) & 63];
    }
  }
  if (bits > 0) out += kAlphabet[(v << (6 - bits)) & 63];
  while (out.size() % 4 != 0) out += '=';
  return out;
}

/// CPU seconds (user + system) graspd has used so far.
double cpu_seconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  double ticks = 0;
  for (int k = 3; k <= 15 && rest >> field; ++k) {
    if (k == 14 || k == 15) ticks += std::stod(field);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

struct Phase {
  std::vector<double> ms;
  double cpu_s = 0;
  int requests = 0;
  std::vector<double> server_ms;  ///< the answer's timing_ms.total: graspd's own time
  std::vector<double> verify_ms;  ///< a similar hit's timing_ms.sweep: the re-verification
};

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7";
  std::size_t every = 70;
  int captures = 5;
  std::string workers = "2";
  bool polygons = false;
  double max_similar_ms = 15;
  std::string only;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--every" && k + 1 < argc) {
      every = std::max(1ul, std::stoul(argv[++k]));
    } else if (a == "--captures" && k + 1 < argc) {
      captures = std::max(1, std::stoi(argv[++k]));
    } else if (a == "--max-similar-ms" && k + 1 < argc) {
      max_similar_ms = std::stod(argv[++k]);
    } else if (a == "--only" && k + 1 < argc) {
      only = argv[++k];
    } else if (a == "--polygons") {
      polygons = true;
    } else if (a == "--workers" && k + 1 < argc) {
      workers = argv[++k];
    } else {
      dir = a;
    }
  }
  if (!fs::is_directory(dir)) {
    std::printf("similar_hits: %s not found; nothing to measure\n", dir.c_str());
    return 0;
  }
  // OpenCV's own worker threads keep spinning for a while after each parallel call: in this
  // process they would take CPU from graspd's workers on the same cores.
  cv::setNumThreads(1);
  const std::vector<fs::path> files = grasp::testing::list_silhouettes(dir);
  grasp::testing::GraspdProcess graspd({"--workers", workers});
  if (graspd.port() <= 0 || !graspd.wait_ready()) {
    std::fprintf(stderr, "similar_hits: graspd did not start\n");
    return 1;
  }
  httplib::Client client("127.0.0.1", graspd.port());
  client.set_keep_alive(true);
  client.set_tcp_nodelay(true);  // headers and body go out in two writes (as graspd's answers)
  client.set_read_timeout(60, 0);
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> turn(0, 360), sub_px(-0.5, 0.5);

  struct Part {
    std::string name;
    cv::Mat picture;
    std::string first_body;
    std::vector<std::string> repeat_bodies;
  };
  std::vector<Part> parts;
  for (std::size_t f = 0; f < files.size(); f += every) {
    const cv::Mat img = cv::imread(files[f].string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) continue;
    Part p;
    p.name = files[f].filename().string();
    p.picture = grasp::testing::pad_for_turns(img);
    const auto shot = [&] {
      return grasp::testing::png_bytes(
          grasp::testing::capture(p.picture, {turn(rng), sub_px(rng), sub_px(rng)}, {0.7, true}));
    };
    p.first_body = json{{"object", {{"image", base64(shot())}, {"fit_mm", 60}}}}.dump();
    for (int c = 0; c < captures; ++c) p.repeat_bodies.push_back(shot());
    if (only.empty() || p.name == only) parts.push_back(std::move(p));
  }
  const auto post = [&](const std::string& body, Phase& phase) -> json {
    const auto t0 = Clock::now();
    auto r = client.Post("/v1/grasps", body, "application/json");
    phase.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    ++phase.requests;
    if (!r || r->status != 200) return nullptr;
    return json::parse(r->body, nullptr, false);
  };
  Phase cold, exact, similar, rejected;
  std::vector<double> ppmm(parts.size(), 0);
  double c0 = cpu_seconds(graspd.pid());
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const json a = post(parts[k].first_body, cold);
    if (a.is_object() && a.contains("image")) ppmm[k] = a["image"]["pixels_per_mm"].get<double>();
  }
  double c1 = cpu_seconds(graspd.pid());
  cold.cpu_s = c1 - c0;
  for (const Part& p : parts) post(p.first_body, exact);
  c0 = cpu_seconds(graspd.pid());
  exact.cpu_s = c0 - c1;
  // The repeats' bodies, made before any is sent: the client's own tracing (--polygons) is a
  // cell's vision, which runs elsewhere, not between graspd's requests on its cores.
  std::vector<std::vector<std::string>> bodies(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (!(ppmm[k] > 0)) continue;
    for (const std::string& png : parts[k].repeat_bodies) {
      std::string body =
          json{{"object", {{"image", base64(png)}, {"pixels_per_mm", ppmm[k]}}}}.dump();
      if (polygons) {  // the cell's own vision traced the capture: its outline in mm
        grasp::vision::ImageOptions o;
        o.pixels_per_mm = ppmm[k];
        auto traced = grasp::vision::extract_object(png, "image/png", o);
        if (!traced) continue;
        json points = json::array();
        for (const grasp::Vec2& v : traced->polygon_mm) points.push_back({v.x, v.y});
        body = json{{"object", {{"polygon", points}}}}.dump();
      }
      bodies[k].push_back(std::move(body));
    }
  }
  // The repeats: similar hits and full plans interleave, so each request's CPU is read on its
  // own (clock ticks of 10 ms: exact only summed over many requests).
  int hits = 0, total = 0;
  std::vector<std::string> over;  // the similar hits over max_similar_ms, a line each
  for (std::size_t k = 0; k < parts.size(); ++k) {
    for (std::size_t c = 0; c < bodies[k].size(); ++c) {
      const std::string& body = bodies[k][c];
      Phase one;
      const double before = cpu_seconds(graspd.pid());
      const json a = post(body, one);
      const bool hit = a.is_object() && a.value("cache", "") == "similar";
      Phase& into = hit ? similar : rejected;
      into.ms.push_back(one.ms.front());
      if (hit) {
        into.server_ms.push_back(a["timing_ms"].value("total", 0.0));
        into.verify_ms.push_back(a["timing_ms"].value("sweep", 0.0));
        if (one.ms.front() > max_similar_ms) {
          char line[512];
          std::snprintf(line, sizeof line,
                        "  %s, repeat %zu: %.2f ms (inside graspd %.2f ms, re-verification "
                        "%.2f ms)",
                        parts[k].name.c_str(), c + 1, one.ms.front(), into.server_ms.back(),
                        into.verify_ms.back());
          over.emplace_back(line);
        }
      }
      ++into.requests;
      into.cpu_s += cpu_seconds(graspd.pid()) - before;
      hits += hit ? 1 : 0;
      ++total;
    }
  }
  std::printf("similar_hits: %zu parts, %d repeats, %d similar hits (%.0f %%)\n\n", parts.size(),
              total, hits, total > 0 ? 100.0 * hits / total : 0.0);
  std::printf("| request | count | p50 ms | p90 ms | max ms | graspd CPU ms per request |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  const auto row = [](const char* name, const Phase& p) {
    std::printf("| %s | %d | %.2f | %.2f | %.2f | %.2f |\n", name, p.requests, pct(p.ms, 0.5),
                pct(p.ms, 0.9), pct(p.ms, 1.0),
                p.requests > 0 ? 1000.0 * p.cpu_s / p.requests : 0.0);
  };
  row("cold plan (first capture)", cold);
  row("exact hit (same bytes again)", exact);
  row("similar hit (another capture)", similar);
  row("repeat planned fully (no similar hit)", rejected);
  std::printf(
      "\nsimilar hits inside graspd: p50 %.2f ms, p90 %.2f ms in all (timing_ms.total), "
      "of which the re-verification p50 %.2f ms, p90 %.2f ms (timing_ms.sweep)\n",
      pct(similar.server_ms, 0.5), pct(similar.server_ms, 0.9), pct(similar.verify_ms, 0.5),
      pct(similar.verify_ms, 0.9));
  // The target: every similar hit within max_similar_ms over loopback (exit status 1 when one is
  // not, so a run says whether it holds on its machine).
  const auto within = std::count_if(similar.ms.begin(), similar.ms.end(),
                                    [&](double ms) { return ms <= max_similar_ms; });
  const bool met = similar.requests > 0 && within == static_cast<long>(similar.ms.size());
  std::printf(
      "target: every similar hit <= %.0f ms over loopback: %s (%ld of %zu, slowest %.2f ms)\n",
      max_similar_ms, met ? "met" : "NOT met", static_cast<long>(within), similar.ms.size(),
      pct(similar.ms, 1.0));
  for (const std::string& line : over) std::printf("%s\n", line.c_str());
  return met ? 0 : 1;
}
