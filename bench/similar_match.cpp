// similar_match: how well the similar-part key tells parts apart on MPEG-7 (docs/method.md,
// "Similar parts"; bench/README.md).
//
//   similar_match [DIR] [--every K] [--captures N]
//
// DIR defaults to ../shared/data/mpeg7 (run from the repository root); absent, the program says
// so and exits 0. Every silhouette is padded for turns and traced at 60 mm (fit_mm); its
// canonical contour and signature (api/similar.h) are what a cache would hold.
//  * Same part: for every K-th silhouette (default 7), a first camera-like capture and N more
//    (default 4; tests/support/camera_capture.h: blur sigma 0.7 px, a turn drawn from [0, 360)
//    degrees, a shift drawn from [-0.5, 0.5] px each way, re-threshold), traced at the picture's
//    scale, each compared with the first:
//    the share that is a candidate (signature_distance <= kSimilarSignatureBound) and aligns as
//    the same part (same_part), and the 50th/95th/max of the alignment's RMS and max distance.
//  * Different parts: every pair of distinct silhouettes (both orders count once), split by
//    whether they share a class: candidates, and same_part among them (false matches).
// Prints one table; with --list, each false match.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "bench_support.h"
#include "camera_capture.h"  // tests/support
#include "grasp/api/response.h"
#include "grasp/api/similar.h"
#include "grasp/vision/image.h"

namespace {

namespace fs = std::filesystem;
using grasp::Polygon;

struct Part {
  std::string name;
  std::string cls;
  cv::Mat padded;
  double ppmm = 0;
  Polygon contour;  ///< canonical
  grasp::ShapeSignature signature;
};

std::optional<Polygon> trace(const cv::Mat& picture, const grasp::vision::ImageOptions& options,
                             double* ppmm) {
  auto obj =
      grasp::vision::extract_object(grasp::testing::png_bytes(picture), "image/png", options);
  if (!obj) return std::nullopt;
  if (ppmm) *ppmm = obj->pixels_per_mm;
  auto c = grasp::api::canonical_contour(obj->polygon_mm);
  if (!c) return std::nullopt;
  return std::move(c).value();
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(p * static_cast<double>(v.size() - 1)))];
}

/// Every silhouette of files traced at 60 mm, with its class, padded picture and signature.
std::vector<Part> trace_parts(const std::vector<fs::path>& files) {
  std::vector<Part> parts;
  for (const fs::path& f : files) {
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) continue;
    Part p;
    p.name = f.stem().string();
    p.cls = p.name.substr(0, p.name.rfind('-'));
    p.padded = grasp::testing::pad_for_turns(img);
    grasp::vision::ImageOptions o;
    o.fit_mm = 60;
    auto c = trace(p.padded, o, &p.ppmm);
    if (!c) continue;
    p.contour = std::move(*c);
    p.signature = grasp::shape_signature(p.contour);
    parts.push_back(std::move(p));
  }
  return parts;
}

/// The same part seen again: every `every`-th part captured anew `captures` times and compared
/// with its first capture.
struct SeenAgain {
  int tried = 0, candidates = 0, same = 0, refused = 0;
  std::vector<double> rms, mx, sig;
};
SeenAgain seen_again(const std::vector<Part>& parts, std::size_t every, int captures) {
  SeenAgain out;
  auto& [tried, candidates, same, refused, rms, mx, sig] = out;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> turn(0, 360), shift(-0.5, 0.5);
  for (std::size_t i = 0; i < parts.size(); i += every) {
    const Part& p = parts[i];
    grasp::vision::ImageOptions o;
    o.pixels_per_mm = p.ppmm;
    const auto seen_at = [&] {
      const grasp::testing::CaptureMotion m{turn(rng), shift(rng), shift(rng)};
      return trace(grasp::testing::capture(p.padded, m, {0.7, true}), o, nullptr);
    };
    const auto first = seen_at();  // what the cache holds: the first capture
    if (!first) {
      ++refused;
      continue;
    }
    const grasp::ShapeSignature first_signature = grasp::shape_signature(*first);
    for (int c = 0; c < captures; ++c) {
      auto contour = seen_at();
      if (!contour) {
        ++refused;
        continue;
      }
      ++tried;
      const double d = grasp::signature_distance(grasp::shape_signature(*contour), first_signature);
      sig.push_back(d);
      if (d > grasp::api::kSimilarSignatureBound) continue;
      ++candidates;
      auto al = grasp::align_outlines(*first, *contour);
      if (!al) continue;
      rms.push_back(al->rms_mm);
      mx.push_back(al->max_mm);
      if (grasp::api::same_part(*al)) ++same;
    }
  }

  return out;
}

/// Different parts, every pair: how many the key takes for the same part, by kinship.
struct Different {
  long pairs[2] = {0, 0}, cand[2] = {0, 0}, wrong[2] = {0, 0};
};
Different different_parts(const std::vector<Part>& parts, bool list) {
  Different out;
  auto& [pairs, cand, wrong] = out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    for (std::size_t j = i + 1; j < parts.size(); ++j) {
      const int kin = parts[i].cls == parts[j].cls ? 1 : 0;
      ++pairs[kin];
      if (grasp::signature_distance(parts[i].signature, parts[j].signature) >
          grasp::api::kSimilarSignatureBound) {
        continue;
      }
      ++cand[kin];
      auto al = grasp::align_outlines(parts[i].contour, parts[j].contour);
      if (al && grasp::api::same_part(*al)) {
        ++wrong[kin];
        if (list) {
          std::printf("  false match %s ~ %s: rms %.3f max %.3f mm\n", parts[i].name.c_str(),
                      parts[j].name.c_str(), al->rms_mm, al->max_mm);
        }
      }
    }
  }
  return out;
}

void report(const SeenAgain& seen, const Different& other) {
  const auto& [tried, candidates, same, refused, rms, mx, sig] = seen;
  const auto& [pairs, cand, wrong] = other;
  std::printf("\n| | pairs | candidates | same part | rate |\n|---|---:|---:|---:|---:|\n");
  std::printf("| same part, seen again | %d | %d | %d | %.1f %% |\n", tried, candidates, same,
              tried > 0 ? 100.0 * same / tried : 0.0);
  const char* kind[2] = {"other class", "same class, other part"};
  for (int k = 1; k >= 0; --k) {
    std::printf(
        "| %s | %ld | %ld | %ld | %.4f %% |\n", kind[k], pairs[k], cand[k], wrong[k],
        pairs[k] > 0 ? 100.0 * static_cast<double>(wrong[k]) / static_cast<double>(pairs[k]) : 0.0);
  }
  std::printf(
      "\nseen again: signature distance p50 %.4f p95 %.4f max %.4f; alignment rms p50 %.3f p95 "
      "%.3f max %.3f mm, max distance p50 %.3f p95 %.3f max %.3f mm; %d captures refused\n",
      pct(sig, 0.5), pct(sig, 0.95), pct(sig, 1), pct(rms, 0.5), pct(rms, 0.95), pct(rms, 1),
      pct(mx, 0.5), pct(mx, 0.95), pct(mx, 1), refused);
}

bool parse(int argc, char** argv, std::string* dir, std::size_t* every, int* captures, bool* list) {
  std::vector<std::string> dirs;
  const bool ok = grasp::bench::Flags("similar_match")
                      .option("--every", "every K-th part seen again (default 7)", every)
                      .option("--captures", "new captures of each (default 4)", captures)
                      .flag("--list", "print every false match", list)
                      .positional("[DIR]")
                      .parse(argc, argv, &dirs);
  if (!dirs.empty()) *dir = dirs.back();
  *every = std::max<std::size_t>(1, *every);
  *captures = std::max(1, *captures);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7";
  std::size_t every = 7;
  int captures = 4;
  bool list = false;
  if (!parse(argc, argv, &dir, &every, &captures, &list)) return 2;
  if (!fs::is_directory(dir)) {
    std::printf("similar_match: %s not found; nothing to measure\n", dir.c_str());
    return 0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Part> parts = trace_parts(grasp::testing::list_silhouettes(dir));
  std::printf("similar_match: %zu silhouettes traced in %.1f s\n", parts.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  report(seen_again(parts, every, captures), different_parts(parts, list));
  return 0;
}
