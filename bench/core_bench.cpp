// Timings of the core: rasterisation, one overlap count, one generator run, full searches.
// Benchmarks are registered in main() so that GRASP_BENCH_SMOKE=1 (the ctest bench_smoke) can
// run each of them once and swap the slow 360-angle literal sweep for a 12-angle one.
// See bench/README.md for what each benchmark measures and the measured table.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "grasp/api/similar.h"
#include "grasp/core/generator.h"
#include "grasp/core/hand.h"
#include "grasp/core/raster.h"
#include "grasp/core/search.h"
#include "grasp/vision/image.h"
#include "shapes.h"  // tests/core: disc, half_disc, thread_executor

namespace {

using grasp::Implementation;
using Clock = std::chrono::steady_clock;

constexpr double kDiscMm = 60.0;
constexpr double kHalfDiscMm = 70.0;
constexpr double kCountAngleDeg = 30.0;  ///< approach angle of BM_Count and BM_GeneratorRun

bool g_smoke = false;

// ---- timings seen in this process, for the speed-up line --------------------------------------

/// Per benchmark name, one (iterations, seconds of real time) per call of the benchmark body.
/// The runner calls a body several times while it sizes the iteration count; only the calls with
/// the final (largest) count are the measured repetitions.
std::map<std::string, std::vector<std::pair<int64_t, double>>> g_timings;

/// Times the state loop around body() and records it under name.
template <typename F>
void timed_loop(benchmark::State& state, const std::string& name, F&& body) {
  const auto t0 = Clock::now();
  for (auto _ : state) body();
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  g_timings[name].emplace_back(static_cast<int64_t>(state.iterations()), s);
}

/// Median real seconds per iteration of name's measured repetitions; nullopt if it did not run.
std::optional<double> median_seconds(const std::string& name) {
  const auto it = g_timings.find(name);
  if (it == g_timings.end() || it->second.empty()) return std::nullopt;
  int64_t most = 0;
  for (const auto& [iters, s] : it->second) most = std::max(most, iters);
  if (most <= 0) return std::nullopt;
  std::vector<double> per_iter;
  for (const auto& [iters, s] : it->second) {
    if (iters == most) per_iter.push_back(s / static_cast<double>(iters));
  }
  std::sort(per_iter.begin(), per_iter.end());
  const size_t n = per_iter.size();
  return n % 2 == 1 ? per_iter[n / 2] : 0.5 * (per_iter[n / 2 - 1] + per_iter[n / 2]);
}

// ---- fixtures -----------------------------------------------------------------------------------

/// Every approach (search.mode "exhaustive"): the sweeps here compare counters and constants per
/// angle; BM_Sweep/default and BM_Sweep/mpeg7_median/default run the default search.
grasp::PlanParams params_for(Implementation impl) {
  grasp::PlanParams p;
  p.generator.implementation = impl;
  p.search.mode = grasp::SearchMode::kExhaustive;
  return p;
}

/// Aborts the run with a message: a benchmark fixture that does not plan is a broken build.
grasp::Planner make_planner(const grasp::Polygon& shape, const grasp::PlanParams& params) {
  auto planner = grasp::Planner::create(shape, params);
  if (!planner) {
    std::fprintf(stderr, "grasp_bench: Planner::create failed: %s\n",
                 planner.error().message.c_str());
    std::exit(2);
  }
  return std::move(planner).value();
}

const char* impl_tag(Implementation impl) {
  return impl == Implementation::kFast ? "fast" : "literal";
}

/// The MPEG-7 silhouette with the median plan time of an mpeg7_validate run (docs/validation.md,
/// bench/README.md), scaled to 60 mm like every object of that run. Read from GRASP_MPEG7_DIR, else
/// ../shared/data/mpeg7 beside the source tree; nullopt (its benchmarks are not registered) when
/// absent.
constexpr const char* kMpeg7Median = "fly-10.png";
std::optional<grasp::Polygon> mpeg7_median() {
  namespace fs = std::filesystem;
  const char* env = std::getenv("GRASP_MPEG7_DIR");
  const fs::path dir = env != nullptr
                           ? fs::path(env)
                           : fs::path(GRASP_SOURCE_DIR) / ".." / "shared" / "data" / "mpeg7";
  std::ifstream in(dir / kMpeg7Median, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "grasp_bench: %s not found in %s: MPEG-7 benchmarks skipped\n",
                 kMpeg7Median, dir.string().c_str());
    return std::nullopt;
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  grasp::vision::ImageOptions options;
  options.fit_mm = kDiscMm;
  auto object = grasp::vision::extract_object(bytes, "image/png", options);
  if (!object.ok()) {
    std::fprintf(stderr, "grasp_bench: %s: %s\n", kMpeg7Median, object.error().detail.c_str());
    std::exit(2);
  }
  return object->polygon_mm;
}

// ---- benchmarks ---------------------------------------------------------------------------------

/// rasterize(): the 60 mm disc (256 vertices) at 0.5 mm/px, area coverage (16x16 supersampling).
void BM_Rasterize(benchmark::State& state, const std::string& name) {
  const grasp::Polygon shape = grasp::testing::disc(kDiscMm, 256);
  const grasp::RasterParams rp;  // 0.5 mm/px, Coverage::kArea
  int64_t pixels = 0;
  timed_loop(state, name, [&] {
    auto img = grasp::rasterize(shape, rp);
    benchmark::DoNotOptimize(img);
    pixels = img ? static_cast<int64_t>(img->window.width) * img->window.height : 0;
  });
  state.counters["pixels"] = static_cast<double>(pixels);
}

/// One OverlapCounter::count at the pose Planner::generate(30) finds on the 60 mm disc.
void BM_Count(benchmark::State& state, const std::string& name, Implementation impl) {
  const grasp::Planner planner = make_planner(grasp::testing::disc(kDiscMm), params_for(impl));
  grasp::HandPose pose = planner.generate(kCountAngleDeg).pose;
  pose.palm = pose.palm - planner.object().centroid;  // caller frame -> object frame
  const auto links = grasp::place_links(planner.params().hand, pose);
  const auto counter =
      grasp::make_counter(impl, planner.image(), planner.generator().canvas_half_mm());
  grasp::Histogram h{};
  timed_loop(state, name, [&] {
    counter->count(links, h);
    benchmark::DoNotOptimize(h.data());
    benchmark::ClobberMemory();
  });
  int64_t overlap = 0;  // kFull units
  for (int n = 0; n < grasp::kLinkCount; ++n) {
    overlap += h[static_cast<size_t>(grasp::label_inner(n) + 1)] +
               h[static_cast<size_t>(grasp::label_outer(n) + 1)];
  }
  state.counters["overlap_px"] = static_cast<double>(overlap) / grasp::kFull;
}

/// One GraspGenerator::run (Algorithm 1) at θp = 30 degrees on the 60 mm disc.
void BM_GeneratorRun(benchmark::State& state, const std::string& name, Implementation impl) {
  const grasp::Planner planner = make_planner(grasp::testing::disc(kDiscMm), params_for(impl));
  const grasp::GraspGenerator& gen = planner.generator();
  grasp::Grasp g;
  timed_loop(state, name, [&] {
    g = gen.run(kCountAngleDeg);
    benchmark::DoNotOptimize(g);
  });
  state.counters["iterations"] = g.iterations;
  state.counters["q"] = g.quality.q;
  state.counters["feasible"] = g.feasible ? 1 : 0;
}

/// GraspGenerator::evaluate: contacts (eqs 1-3) and Q (eqs 4-8) of the grasp run(30) finds on the
/// 60 mm disc (or shape), the hand unmoved; with counted false, GraspGenerator::score (no raster
/// counts: what the refinement pays for most poses it tries).
void BM_Quality(benchmark::State& state, const std::string& name,
                const grasp::Polygon& shape = grasp::testing::disc(kDiscMm), bool counted = true) {
  const grasp::Planner planner = make_planner(shape, params_for(Implementation::kFast));
  const grasp::GraspGenerator& gen = planner.generator();
  const grasp::HandPose pose = gen.run(kCountAngleDeg).pose;
  grasp::Grasp g;
  timed_loop(state, name, [&] {
    g = counted ? gen.evaluate(pose) : gen.score(pose);
    benchmark::DoNotOptimize(g);
  });
  state.counters["q"] = g.quality.q;
}

/// Planner::refine of the grasp the generator finds at 30 degrees with a similar hit's short
/// refinement (its first step and budget: api/similar.h).
void BM_Refine(benchmark::State& state, const std::string& name, const grasp::Polygon& shape) {
  const grasp::Planner planner = make_planner(shape, params_for(Implementation::kFast));
  const grasp::Grasp start = planner.evaluate(planner.generate(kCountAngleDeg).pose);
  grasp::RefineParams rp = planner.params().search.refine;
  rp.step_mm = grasp::api::kSimilarRefineStepMm;
  rp.max_evaluations = grasp::api::kSimilarRefineEvaluations;
  grasp::Grasp g;
  timed_loop(state, name, [&] {
    g = planner.refine(start, rp).value();
    benchmark::DoNotOptimize(g);
  });
  state.counters["q_before"] = start.quality.q;
  state.counters["q"] = g.quality.q;
  state.counters["evaluations"] = g.refinement.evaluations;
}

/// Planner::search (Algorithm 2) over params.search with `threads` std::threads.
void BM_Sweep(benchmark::State& state, const std::string& name, const grasp::Polygon& shape,
              const grasp::PlanParams& params, int threads) {
  const grasp::Planner planner = make_planner(shape, params);
  const grasp::Executor exec = grasp::testing::thread_executor(threads);
  double best_q = 0, generator_q = 0;
  int64_t iterations = 0, refine_evaluations = 0;
  std::size_t ran = 0;
  bool ok = true;
  timed_loop(state, name, [&] {
    auto r = planner.search(exec);
    benchmark::DoNotOptimize(r);
    ok = r.ok();
    if (ok) {
      best_q = r->best.quality.q;
      generator_q = r->best.refinement.refined ? r->best.refinement.q_before : best_q;
      iterations = 0;
      ran = r->curve.size();  // the approaches run (fewer than the grid's in fast mode)
      for (const auto& c : r->curve) iterations += c.iterations;
      refine_evaluations = r->best.refinement.evaluations;
      for (const auto& a : r->alternatives) refine_evaluations += a.refinement.evaluations;
    }
  });
  if (!ok) state.SkipWithError("search failed");
  const auto angles = static_cast<double>(ran);
  state.counters["angles"] = angles;
  state.counters["angles/s"] = benchmark::Counter(angles, benchmark::Counter::kIsRate);
  state.counters["best_q"] = best_q;
  state.counters["best_q_before"] = generator_q;  // the refined best's start (the curve's Q)
  state.counters["iterations"] = static_cast<double>(iterations);
  // Poses the refinement scored for the answer's grasps (the others it refined are not counted).
  state.counters["refine_evals"] = static_cast<double>(refine_evaluations);
  state.counters["pixels"] = static_cast<double>(planner.image().window.width) *
                             static_cast<double>(planner.image().window.height);
}

// ---- registration -------------------------------------------------------------------------------

/// Registers fn under name; in smoke mode with a single iteration.
template <typename F>
benchmark::internal::Benchmark* add(const std::string& name, F fn) {
  auto* b = benchmark::RegisterBenchmark(name.c_str(),
                                         [name, fn](benchmark::State& st) { fn(st, name); });
  if (g_smoke) b->Iterations(1);
  return b;
}

struct SweepNames {
  std::string fast;     ///< fast, 2 threads
  std::string literal;  ///< literal, 2 threads
  int literal_angles = 0;
  std::string median_fast, median_literal;  ///< the MPEG-7 median object's, when present
  std::string fast_plain, median_plain;     ///< the same sweeps without refinement
};

SweepNames register_all() {
  add("BM_Rasterize", BM_Rasterize)->Unit(benchmark::kMillisecond);
  for (Implementation impl : {Implementation::kFast, Implementation::kLiteral}) {
    add(std::string("BM_Count/") + impl_tag(impl), [impl](benchmark::State& st,
                                                          const std::string& n) {
      BM_Count(st, n, impl);
    })->Unit(benchmark::kMicrosecond);
  }
  for (Implementation impl : {Implementation::kFast, Implementation::kLiteral}) {
    add(std::string("BM_GeneratorRun/") + impl_tag(impl), [impl](benchmark::State& st,
                                                                 const std::string& n) {
      BM_GeneratorRun(st, n, impl);
    })->Unit(benchmark::kMillisecond);
  }

  add("BM_Quality", [](benchmark::State& st, const std::string& n) {
    BM_Quality(st, n);
  })->Unit(benchmark::kMicrosecond);

  const grasp::Polygon disc = grasp::testing::disc(kDiscMm);
  const grasp::PlanParams fast = params_for(Implementation::kFast);  // 0..359 step 1
  SweepNames names;
  for (int threads : {1, 2}) {
    const std::string n = "BM_Sweep/fast/threads:" + std::to_string(threads);
    add(n,
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, fast, threads); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    if (threads == 2) names.fast = n;
  }

  grasp::PlanParams literal = params_for(Implementation::kLiteral);
  if (g_smoke) {
    literal.search.step_deg = 30;  // 0, 30, ..., 330: 12 angles
    names.literal = "BM_Sweep/literal12/threads:2";
  } else {
    names.literal = "BM_Sweep/literal/threads:2";
  }
  names.literal_angles = literal.search.angle_count();
  add(names.literal,
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, literal, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(1)
      ->Repetitions(1);  // ~30-60 s: one run even under --benchmark_repetitions

  // The generator alone: search.refine false (every other sweep here refines, the default).
  grasp::PlanParams plain = fast;
  plain.search.refine.enabled = false;
  names.fast_plain = "BM_Sweep/fast_norefine/threads:2";
  add(names.fast_plain,
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, plain, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  grasp::PlanParams warm = fast;
  warm.search.warm_start = true;
  add("BM_Sweep/fast_warm/threads:2",
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, warm, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  const grasp::PlanParams defaults;  // search.mode "fast"
  add("BM_Sweep/default/threads:2",
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, defaults, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  const grasp::Polygon half = grasp::testing::half_disc(kHalfDiscMm);
  add("BM_Sweep/half_disc70/fast/threads:2",
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, half, fast, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  add("BM_Sweep/half_disc70/fast_norefine/threads:2",
      [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, half, plain, 2); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();

  if (const auto median = mpeg7_median()) {
    const grasp::Polygon& shape = *median;
    add("BM_Quality/mpeg7_median", [=](benchmark::State& st, const std::string& nm) {
      BM_Quality(st, nm, shape);
    })->Unit(benchmark::kMicrosecond);
    add("BM_Score/mpeg7_median", [=](benchmark::State& st, const std::string& nm) {
      BM_Quality(st, nm, shape, false);
    })->Unit(benchmark::kMicrosecond);
    add("BM_Refine/mpeg7_median", [=](benchmark::State& st, const std::string& nm) {
      BM_Refine(st, nm, shape);
    })->Unit(benchmark::kMillisecond);
    add("BM_Sweep/mpeg7_median/fast/threads:2",
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, shape, fast, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    add("BM_Sweep/mpeg7_median/default/threads:2",
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, shape, defaults, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    names.median_plain = "BM_Sweep/mpeg7_median/fast_norefine/threads:2";
    add(names.median_plain,
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, shape, plain, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    add("BM_Sweep/mpeg7_median/fast_warm/threads:2",
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, shape, warm, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    names.median_fast = "BM_Sweep/mpeg7_median/fast/threads:2";
    names.median_literal = g_smoke ? "BM_Sweep/mpeg7_median/literal12/threads:2"
                                   : "BM_Sweep/mpeg7_median/literal/threads:2";
    add(names.median_literal,
        [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, shape, literal, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1)
        ->Repetitions(1);
  }

  // How cost grows: resolution (pixels) at 1 degree, and angle step at 0.5 mm/px; the 60 mm disc,
  // 2 threads. The smoke run sweeps 0..35 degrees only.
  auto growth = [&](double res, double step) {
    grasp::PlanParams p = fast;
    p.raster.resolution_mm = res;
    p.search.step_deg = step;
    if (g_smoke) p.search.to_deg = 35;
    char name[96];
    std::snprintf(name, sizeof name, "BM_SweepGrowth/res:%g/step:%g", res, step);
    add(name, [=](benchmark::State& st, const std::string& nm) { BM_Sweep(st, nm, disc, p, 2); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  };
  for (double res : {1.0, 0.5, 0.25}) growth(res, 1.0);
  for (double step : {0.5, 0.1}) growth(0.5, step);
  return names;
}

std::string ratio(std::optional<double> slow, std::optional<double> fast) {
  if (!slow || !fast || *fast <= 0) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1fx", *slow / *fast);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const char* smoke = std::getenv("GRASP_BENCH_SMOKE");
  g_smoke = smoke != nullptr && std::strcmp(smoke, "1") == 0;
  const SweepNames sweeps = register_all();

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  // Sweeps are compared per approach angle, so the smoke run's 12-angle literal sweep still
  // gives a (rougher) figure.
  const auto per_angle = [](std::optional<double> s, int angles) -> std::optional<double> {
    if (!s || angles <= 0) return std::nullopt;
    return *s / angles;
  };
  const int fast_angles = params_for(Implementation::kFast).search.angle_count();
  std::printf(
      "fast/literal speed-up: one generator run %s, full sweep %s%s\n",
      ratio(median_seconds("BM_GeneratorRun/literal"), median_seconds("BM_GeneratorRun/fast"))
          .c_str(),
      ratio(per_angle(median_seconds(sweeps.literal), sweeps.literal_angles),
            per_angle(median_seconds(sweeps.fast), fast_angles))
          .c_str(),
      g_smoke ? " (smoke: literal sweep of 12 angles, per angle)" : "");
  std::printf("refinement: full sweep with / without %s (disc)\n",
              ratio(median_seconds(sweeps.fast), median_seconds(sweeps.fast_plain)).c_str());
  if (!sweeps.median_fast.empty()) {
    std::printf(
        "refinement on %s: full sweep with / without %s\n", kMpeg7Median,
        ratio(median_seconds(sweeps.median_fast), median_seconds(sweeps.median_plain)).c_str());
    std::printf("fast/literal speed-up on %s: full sweep %s\n", kMpeg7Median,
                ratio(per_angle(median_seconds(sweeps.median_literal), sweeps.literal_angles),
                      per_angle(median_seconds(sweeps.median_fast), fast_angles))
                    .c_str());
  }
  return 0;
}
