// search_modes: what a warm-started search (search.warm_start) costs in grasp quality against the
// default cold search, on the six core fixtures and every 28th MPEG-7 silhouette (50, scaled to
// 60 mm). Per mode: generator iterations per approach angle (a machine-independent cost) and the
// best Q; per object, the warm best Q minus the cold best Q.
//
//   search_modes [MPEG7_DIR] [--chunk N] [--threads N] [--set NAME=VALUE ...] [--refine]
//
// Both searches run without the refinement stage (search.refine false), so they compare the
// generator alone. With --refine the variant is the default search with refinement against the
// same search without it: its best Q and rank score against the generator's, and the wall time
// of both (the cost of refinement per sweep).
//
// With --set, the variant is the cold search with those generator constants changed (NAME is a
// GeneratorParams field: alpha, beta, lambda, mu, gamma, max_step_fraction,
// contact_step_fraction, approach_fraction, free_speedup, stop_threshold, decay_rate,
// gain_recovery, start_clearance_mm, min_iterations, max_iterations, decay_after,
// feasibility_iterations) instead of the warm search: how a constant trades cost for quality.
//
// MPEG7_DIR defaults to ../shared/data/mpeg7; absent, only the fixtures are compared.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "camera_capture.h"  // tests/support
#include "grasp/vision/image.h"
#include "grasp/core/search.h"
#include "shapes.h"  // tests/core: fixtures, thread_executor

namespace fs = std::filesystem;

namespace {

bool apply_sets(const std::vector<std::pair<std::string, double>>& sets,
                grasp::GeneratorParams& g) {
  const std::pair<const char*, double*> reals[] = {
      {"alpha", &g.alpha},
      {"beta", &g.beta},
      {"lambda", &g.lambda},
      {"mu", &g.mu},
      {"gamma", &g.gamma},
      {"max_step_fraction", &g.max_step_fraction},
      {"contact_step_fraction", &g.contact_step_fraction},
      {"approach_fraction", &g.approach_fraction},
      {"free_speedup", &g.free_speedup},
      {"stop_threshold", &g.stop_threshold},
      {"decay_rate", &g.decay_rate},
      {"gain_recovery", &g.gain_recovery},
      {"start_clearance_mm", &g.start_clearance_mm}};
  const std::pair<const char*, int*> ints[] = {
      {"min_iterations", &g.min_iterations},
      {"max_iterations", &g.max_iterations},
      {"decay_after", &g.decay_after},
      {"feasibility_iterations", &g.feasibility_iterations}};
  for (const auto& [name, value] : sets) {
    bool found = false;
    for (const auto& [n, ptr] : reals) {
      if (name == n) *ptr = value, found = true;
    }
    for (const auto& [n, ptr] : ints) {
      if (name == n) *ptr = static_cast<int>(value), found = true;
    }
    if (!found) {
      std::fprintf(stderr, "search_modes: no generator constant %s\n", name.c_str());
      return false;
    }
  }
  if (const auto bad = g.validate()) {
    std::fprintf(stderr, "search_modes: %s\n", bad->message.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7";
  int chunk = 15, threads = 2;
  std::vector<std::pair<std::string, double>> sets;
  bool refine = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--refine") {
      refine = true;
    } else if (a == "--set" && k + 1 < argc) {
      const std::string kv = argv[++k];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        std::fprintf(stderr, "search_modes: --set wants NAME=VALUE, got %s\n", kv.c_str());
        return 2;
      }
      sets.emplace_back(kv.substr(0, eq), std::atof(kv.c_str() + eq + 1));
    } else if (a == "--chunk" && k + 1 < argc) {
      chunk = std::atoi(argv[++k]);
    } else if (a == "--threads" && k + 1 < argc) {
      threads = std::atoi(argv[++k]);
    } else {
      dir = a;
    }
  }
  using grasp::Polygon;
  namespace t = grasp::testing;
  std::vector<std::pair<std::string, Polygon>> shapes = {
      {"disc_60", t::disc(60)},           {"rectangle_70x50", t::rectangle(70, 50)},
      {"half_disc_70", t::half_disc(70)}, {"ellipse_80x50", t::ellipse(80, 50)},
      {"triangle_70", t::triangle(70)},   {"rounded_square_70", t::rounded_square(70, 10)}};
  const std::vector<fs::path> files = grasp::testing::list_silhouettes(dir);
  if (!fs::is_directory(dir))
    std::printf("search_modes: %s not found: fixtures only\n", dir.c_str());
  for (std::size_t k = 0; k < files.size(); k += 28) {
    std::ifstream in(files[k], std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    grasp::vision::ImageOptions o;
    o.fit_mm = 60;
    auto obj = grasp::vision::extract_object(bytes, "image/png", o);
    if (obj.ok()) shapes.emplace_back(files[k].filename().string(), obj->polygon_mm);
  }
  const grasp::Executor exec = t::thread_executor(threads);
  const char* base_name = "cold";
  const char* variant_name = refine ? "refined" : sets.empty() ? "warm" : "variant";
  if (refine) base_name = "generator";
  double it_cold = 0, it_warm = 0, s_cold = 0, s_warm = 0, r_cold = 0, r_warm = 0;
  double q_cold = 0, q_warm = 0, sum_abs = 0, worst = 0;
  int worse = 0, better = 0, n = 0;
  for (const auto& [name, poly] : shapes) {
    grasp::PlanParams cold;
    cold.search.refine.enabled = false;
    grasp::PlanParams warm = cold;
    if (refine) {
      warm.search.refine.enabled = true;
    } else if (sets.empty()) {
      warm.search.warm_start = true;
      warm.search.warm_chunk = chunk;
    } else if (!apply_sets(sets, warm.generator)) {
      return 2;
    }
    auto pc = grasp::Planner::create(poly, cold);
    auto pw = grasp::Planner::create(poly, warm);
    if (!pc || !pw) {
      std::printf("%s: %s\n", name.c_str(), (pc ? pw : pc).error().message.c_str());
      continue;
    }
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    auto rc = pc->search(exec);
    const auto t1 = Clock::now();
    auto rw = pw->search(exec);
    const auto t2 = Clock::now();
    if (!rc || !rw) return 1;
    s_cold += std::chrono::duration<double>(t1 - t0).count();
    s_warm += std::chrono::duration<double>(t2 - t1).count();
    r_cold += rc->best.q_robust;
    r_warm += rw->best.q_robust;
    for (const auto& c : rc->curve) it_cold += c.iterations;
    for (const auto& c : rw->curve) it_warm += c.iterations;
    const double d = rw->best.quality.q - rc->best.quality.q;
    q_cold += rc->best.quality.q;
    q_warm += rw->best.quality.q;
    sum_abs += std::abs(d);
    worst = std::min(worst, d);
    worse += d < -0.02;
    better += d > 0.02;
    ++n;
    std::printf("%-22s %s Q %.3f  %s Q %.3f  (%+.3f)  q_robust %.3f %.3f  s %.2f %.2f\n",
                name.c_str(), base_name, rc->best.quality.q, variant_name, rw->best.quality.q, d,
                rc->best.q_robust, rw->best.q_robust,
                std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(t2 - t1).count());
  }
  const double angles = static_cast<double>(n) * grasp::SearchParams{}.angle_count();
  std::string label = refine         ? "refine"
                      : sets.empty() ? "warm_chunk " + std::to_string(chunk)
                                     : "variant";
  for (const auto& [name, value] : sets) label += " " + name + "=" + std::to_string(value);
  std::printf(
      "\n%d objects, %s: iterations per angle %s %.1f, %s %.1f (%.2fx fewer); mean "
      "best Q %s %.4f, %s %.4f; mean |%s - %s| %.4f, worst %+.3f; %s worse by > 0.02 "
      "on %d, better by > 0.02 on %d\n",
      n, label.c_str(), base_name, it_cold / angles, variant_name, it_warm / angles,
      it_cold / it_warm, base_name, q_cold / n, variant_name, q_warm / n, variant_name, base_name,
      sum_abs / n, worst, variant_name, worse, better);
  std::printf(
      "mean best q_robust %s %.4f, %s %.4f; wall time per search %s %.3f s, %s %.3f s "
      "(%.2fx)\n",
      base_name, r_cold / n, variant_name, r_warm / n, base_name, s_cold / n, variant_name,
      s_warm / n, s_warm / std::max(s_cold, 1e-12));
  return 0;
}
