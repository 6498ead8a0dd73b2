// search_modes: what a warm-started search (search.warm_start) costs in grasp quality against the
// default cold search, on the six core fixtures and every 28th MPEG-7 silhouette (50, scaled to
// 60 mm). Per mode: generator iterations per approach angle (a machine-independent cost) and the
// best Q; per object, the warm best Q minus the cold best Q.
//
//   search_modes [MPEG7_DIR] [--chunk N] [--threads N] [--every K] [--set NAME=VALUE ...]
//                [--refine | --modes]
//
// --every K takes every K-th MPEG-7 silhouette (default 28; 14 with --modes); --coarse DEG sets
// the fast search's search.coarse_step_deg (default 5).
//
// With --modes: search.mode "fast" (the default search) against "exhaustive", both with the
// default robust ranking, replans and refinement; per object the best q_robust and Q of both,
// then the quality rule's table (docs/method.md, "Search modes"). Exits 1 when the rule fails.
//
// Both searches run every approach (search.mode "exhaustive") without the refinement stage
// (search.refine false), so they compare the generator alone. With --refine the variant is the
// exhaustive search with refinement against the same search without it: its best Q and rank score
// against the generator's, and the wall time of both (the cost of refinement per sweep).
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
#include "grasp/core/search.h"
#include "grasp/vision/image.h"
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

/// --modes: search.mode "fast" (the default) against "exhaustive" on the same requests, default
/// search otherwise (robust ranking, replans, refinement). Prints each object's best q_robust and
/// Q in both modes and the quality rule (docs/method.md, "Search modes"); returns whether it holds.
bool compare_modes(const std::vector<std::pair<std::string, grasp::Polygon>>& shapes,
                   const grasp::Executor& exec, double coarse_deg) {
  using Clock = std::chrono::steady_clock;
  int n = 0, close_r = 0, close_q = 0;
  double worst_r = 0, worst_q = 0, sum_re = 0, sum_rf = 0, sum_qe = 0, sum_qf = 0;
  double s_ex = 0, s_fast = 0, it_ex = 0, it_fast = 0;
  std::vector<double> times_ex, times_fast;
  for (const auto& [name, poly] : shapes) {
    grasp::PlanParams ex, fast;
    ex.search.mode = grasp::SearchMode::kExhaustive;
    fast.search.mode = grasp::SearchMode::kFast;
    if (coarse_deg > 0) fast.search.coarse_step_deg = coarse_deg;
    auto pe = grasp::Planner::create(poly, ex);
    auto pf = grasp::Planner::create(poly, fast);
    if (!pe || !pf) {
      std::printf("%s: %s\n", name.c_str(), (pe ? pf : pe).error().message.c_str());
      continue;
    }
    const auto t0 = Clock::now();
    auto re = pe->search(exec);
    const auto t1 = Clock::now();
    auto rf = pf->search(exec);
    const auto t2 = Clock::now();
    if (!re || !rf) return false;
    const double te = std::chrono::duration<double>(t1 - t0).count();
    const double tf = std::chrono::duration<double>(t2 - t1).count();
    s_ex += te, s_fast += tf;
    for (const auto& c : re->curve) it_ex += c.iterations;
    for (const auto& c : rf->curve) it_fast += c.iterations;
    const double dr = rf->best.q_robust - re->best.q_robust;
    const double dq = rf->best.quality.q - re->best.quality.q;
    close_r += dr >= -0.02, close_q += dq >= -0.02;
    worst_r = std::min(worst_r, dr), worst_q = std::min(worst_q, dq);
    sum_re += re->best.q_robust, sum_rf += rf->best.q_robust;
    sum_qe += re->best.quality.q, sum_qf += rf->best.quality.q;
    ++n;
    std::printf(
        "%-22s q_robust %.4f -> %.4f (%+.4f)  Q %.4f -> %.4f (%+.4f)  approaches %zu  s %.3f "
        "%.3f\n",
        name.c_str(), re->best.q_robust, rf->best.q_robust, dr, re->best.quality.q,
        rf->best.quality.q, dq, rf->curve.size(), te, tf);
  }
  if (n == 0) return false;
  const double share_r = 100.0 * close_r / n, share_q = 100.0 * close_q / n;
  const double mean_dr = (sum_rf - sum_re) / n, mean_dq = (sum_qf - sum_qe) / n;
  const bool holds = share_r >= 97 && share_q >= 97 && worst_r >= -0.05 && worst_q >= -0.05 &&
                     mean_dr >= -0.005 && mean_dq >= -0.005;
  std::printf("\n| %d objects | exhaustive | fast | rule |\n|---|---:|---:|---|\n", n);
  std::printf("| mean best q_robust | %.4f | %.4f (%+.4f) | >= exhaustive - 0.005 |\n", sum_re / n,
              sum_rf / n, mean_dr);
  std::printf("| mean best Q | %.4f | %.4f (%+.4f) | >= exhaustive - 0.005 |\n", sum_qe / n,
              sum_qf / n, mean_dq);
  std::printf("| objects with best q_robust >= exhaustive - 0.02 | | %.1f %% | >= 97 %% |\n",
              share_r);
  std::printf("| objects with best Q >= exhaustive - 0.02 | | %.1f %% | >= 97 %% |\n", share_q);
  std::printf("| worst best q_robust / Q change | | %+.4f / %+.4f | >= -0.05 |\n", worst_r,
              worst_q);
  std::printf("| generator iterations per search | %.0f | %.0f (%.2fx fewer) | |\n", it_ex / n,
              it_fast / n, it_ex / std::max(it_fast, 1.0));
  std::printf("| wall time per search | %.1f ms | %.1f ms (%.2fx) | |\n", 1e3 * s_ex / n,
              1e3 * s_fast / n, s_fast / std::max(s_ex, 1e-12));
  std::printf("\nquality rule %s\n", holds ? "holds" : "FAILS");
  return holds;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "../shared/data/mpeg7";
  int chunk = 15, threads = 2;
  std::vector<std::pair<std::string, double>> sets;
  bool refine = false, modes = false;
  int every = 0;
  double coarse_deg = 0;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--refine") {
      refine = true;
    } else if (a == "--modes") {
      modes = true;
    } else if (a == "--coarse" && k + 1 < argc) {
      coarse_deg = std::atof(argv[++k]);
    } else if (a == "--every" && k + 1 < argc) {
      every = std::max(1, std::atoi(argv[++k]));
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
  if (every == 0) every = modes ? 14 : 28;
  for (std::size_t k = 0; k < files.size(); k += static_cast<std::size_t>(every)) {
    std::ifstream in(files[k], std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    grasp::vision::ImageOptions o;
    o.fit_mm = 60;
    auto obj = grasp::vision::extract_object(bytes, "image/png", o);
    if (obj.ok()) shapes.emplace_back(files[k].filename().string(), obj->polygon_mm);
  }
  const grasp::Executor exec = t::thread_executor(threads);
  if (modes) return compare_modes(shapes, exec, coarse_deg) ? 0 : 1;
  const char* base_name = "cold";
  const char* variant_name = refine ? "refined" : sets.empty() ? "warm" : "variant";
  if (refine) base_name = "generator";
  double it_cold = 0, it_warm = 0, s_cold = 0, s_warm = 0, r_cold = 0, r_warm = 0;
  double q_cold = 0, q_warm = 0, sum_abs = 0, worst = 0;
  int worse = 0, better = 0, n = 0;
  for (const auto& [name, poly] : shapes) {
    grasp::PlanParams cold;
    cold.search.mode =
        grasp::SearchMode::kExhaustive;  // every approach, as these compare per angle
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
