// clutter: what the fitted starts and the free-space search cost and buy on a tray of parts
// (docs/method.md, "Obstacles"). A 2 x 4 grid of MPEG-7 silhouettes (every 175th of the sorted
// set, from the 40th, fit to 60 mm) with 15 mm between bounding boxes; each part planned with the
// seven others as obstacles, under three settings: before (flat open-hand starts, no free-space
// search), starts (fitted starts only), after (the defaults: both). Per setting: the parts with a
// feasible enveloping grasp, their Q, and the wall time per part; and each part planned alone.
//
//   clutter [MPEG7_DIR] [--threads N] [--gap MM] [--fit MM]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_support.h"
#include "grasp/core/search.h"
#include "shapes.h"  // tests/core: thread_executor
#include "trays.h"   // tests/support

namespace {

struct Setting {
  const char* name;
  bool fit_starts;
  bool free_space;
  bool obstacles;
};

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = GRASP_SOURCE_DIR "/../shared/data/mpeg7";
  int threads = 2;
  double gap = 15, fit = 60;
  std::vector<std::string> dirs;
  if (!grasp::bench::Flags("clutter")
           .option("--threads", "planning threads (default 2)", &threads)
           .option("--gap", "mm between the parts' boxes (default 15)", &gap)
           .option("--fit", "the parts' size, mm (default 60)", &fit)
           .positional("[DIR]")
           .parse(argc, argv, &dirs)) {
    return 2;
  }
  if (!dirs.empty()) dir = dirs.back();
  const auto named = grasp::testing::silhouette_parts(dir, 40, 175, 8, fit);
  if (named.size() < 8) {
    std::printf("clutter: %s holds too few silhouettes: nothing measured\n", dir.c_str());
    return 0;
  }
  std::vector<grasp::Polygon> parts;
  parts.reserve(named.size());
  for (const auto& [name, p] : named) parts.push_back(p);
  const std::vector<grasp::Polygon> tray = grasp::testing::grid_tray(parts, 4, gap);
  const grasp::Executor exec = grasp::testing::thread_executor(threads);
  const Setting settings[] = {{"alone", false, false, false},
                              {"before", false, false, true},
                              {"starts", true, false, true},
                              {"after", true, true, true}};
  std::printf("%-16s", "part");
  for (const Setting& s : settings) std::printf(" %14s", s.name);
  std::printf("   (Q, * = enveloping; ms)\n");
  std::vector<double> ms_sum(4, 0), q_sum(4, 0), cpu_sum(4, 0);
  std::vector<std::vector<double>> ms_all(4);
  std::vector<int> env(4, 0);
  int fs_ran = 0;
  for (std::size_t k = 0; k < tray.size(); ++k) {
    std::printf("%-16s", named[k].first.c_str());
    for (std::size_t s = 0; s < 4; ++s) {
      grasp::PlanParams pp;
      pp.generator.fit_starts = settings[s].fit_starts;
      pp.search.free_space.enabled = settings[s].free_space;
      const auto obstacles =
          settings[s].obstacles ? grasp::testing::others(tray, k) : std::vector<grasp::Polygon>{};
      const std::clock_t c0 = std::clock();
      const auto t0 = std::chrono::steady_clock::now();
      auto r = grasp::plan_grasp(tray[k], pp, exec, {}, obstacles);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      cpu_sum[s] += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
      if (!r.ok()) {
        std::printf(" %14s", "error");
        continue;
      }
      const bool good = r->best.feasible && r->best.enveloping;
      env[s] += good;
      if (good) q_sum[s] += r->best.quality.q;
      ms_sum[s] += ms;
      ms_all[s].push_back(ms);
      std::printf(" %6.3f%c %6.0f", good ? r->best.quality.q : 0.0, good ? '*' : ' ', ms);
      if (r->free_space.ran) ++fs_ran;
    }
    std::printf("\n");
  }
  std::printf("%-16s", "enveloping");
  for (std::size_t s = 0; s < 4; ++s) std::printf(" %14d", env[s]);
  std::printf("\n%-16s", "mean Q (env.)");
  for (std::size_t s = 0; s < 4; ++s) std::printf(" %14.3f", env[s] ? q_sum[s] / env[s] : 0.0);
  std::printf("\n%-16s", "median ms/part");
  for (std::size_t s = 0; s < 4; ++s) {
    auto v = ms_all[s];
    std::sort(v.begin(), v.end());
    std::printf(" %14.0f", v.empty() ? 0.0 : 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]));
  }
  std::printf("\n%-16s", "total ms");
  for (std::size_t s = 0; s < 4; ++s) std::printf(" %14.0f", ms_sum[s]);
  std::printf("\n%-16s", "CPU ms/part");
  for (std::size_t s = 0; s < 4; ++s) std::printf(" %14.0f", cpu_sum[s] / 8.0);
  std::printf("\nfree-space search ran on %d of 8 parts (after)\n", fs_ran);
  return 0;
}
