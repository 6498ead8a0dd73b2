#include "grasp/server/result_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <latch>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "grasp/api/response.h"
#include "grasp/api/service.h"

namespace grasp::server {
namespace {

using nlohmann::json;
using Source = ResultCache::Source;

auto far_future() {
  return ResultCache::Clock::now() + std::chrono::hours(1);
}

/// A compute that answers {"v": v, "pad": <pad bytes>} and counts its calls.
struct Counted {
  std::atomic<int> calls{0};
  ResultCache::Compute make(int v, std::size_t pad = 0) {
    return [this, v, pad]() -> api::ApiResult<json> {
      calls.fetch_add(1);
      return json{{"v", v}, {"pad", std::string(pad, 'x')}};
    };
  }
};

TEST(ResultCache, MissThenHitReturnsTheStoredResult) {
  ResultCache cache(10, 1 << 20);
  Counted c;
  auto first = cache.get_or_compute("k", c.make(1), far_future());
  auto second = cache.get_or_compute("k", c.make(2), far_future());
  ASSERT_TRUE(first.value && second.value);
  EXPECT_EQ(first.source, Source::kMiss);
  EXPECT_EQ(second.source, Source::kHit);
  EXPECT_EQ(second.value->result()["v"], 1);
  EXPECT_EQ(c.calls.load(), 1);
  EXPECT_EQ(first.value.get(), second.value.get());
  const CacheStats s = cache.stats();
  EXPECT_EQ(s.hits, 1u);
  EXPECT_EQ(s.misses, 1u);
  EXPECT_EQ(s.entries, 1u);
  EXPECT_EQ(s.bytes, first.value->bytes);
  // The text twice (text, answer body), a quarter of it (the gzipped body) and the key.
  const std::size_t text = first.value->result().dump().size();
  EXPECT_EQ(first.value->bytes, 2 * text + text / 4 + 1);
}

TEST(ResultCache, EvictsTheLeastRecentlyUsedPastTheEntryBound) {
  ResultCache cache(2, 1 << 20);
  Counted c;
  cache.get_or_compute("a", c.make(1), far_future());
  cache.get_or_compute("b", c.make(2), far_future());
  EXPECT_TRUE(cache.find("a"));  // a is now more recent than b
  cache.get_or_compute("c", c.make(3), far_future());
  EXPECT_TRUE(cache.find("a"));
  EXPECT_FALSE(cache.find("b"));
  EXPECT_TRUE(cache.find("c"));
  const CacheStats s = cache.stats();
  EXPECT_EQ(s.entries, 2u);
  EXPECT_EQ(s.evictions, 1u);
}

TEST(ResultCache, EvictsPastTheByteBoundAndSkipsWhatCouldNeverFit) {
  Counted c;
  // An entry counts its text twice (the text and its answer body), a quarter of it (the gzipped
  // body) and the key.
  const std::size_t text = json{{"v", 1}, {"pad", std::string(1000, 'x')}}.dump().size();
  const std::size_t one = 2 * text + text / 4 + 1;
  ResultCache cache(100, 2 * one + one / 2);  // room for two
  cache.get_or_compute("a", c.make(1, 1000), far_future());
  cache.get_or_compute("b", c.make(2, 1000), far_future());
  EXPECT_EQ(cache.stats().entries, 2u);
  cache.get_or_compute("c", c.make(3, 1000), far_future());
  CacheStats s = cache.stats();
  EXPECT_EQ(s.entries, 2u);
  EXPECT_EQ(s.evictions, 1u);
  EXPECT_LE(s.bytes, 2 * one + one / 2);
  EXPECT_FALSE(cache.find("a"));
  // Larger than the whole bound: answered, not stored, nothing evicted for it.
  auto big = cache.get_or_compute("big", c.make(4, 10000), far_future());
  ASSERT_TRUE(big.value);
  EXPECT_EQ(big.value->result()["v"], 4);
  EXPECT_FALSE(cache.find("big"));
  s = cache.stats();
  EXPECT_EQ(s.entries, 2u);
  EXPECT_EQ(s.evictions, 1u);
}

TEST(ResultCache, ZeroEntriesStoresNothing) {
  ResultCache cache(0, 1 << 20);
  Counted c;
  cache.get_or_compute("a", c.make(1), far_future());
  auto again = cache.get_or_compute("a", c.make(1), far_future());
  EXPECT_EQ(again.source, Source::kMiss);
  EXPECT_EQ(c.calls.load(), 2);
}

TEST(ResultCache, FailuresAreNotCached) {
  ResultCache cache(10, 1 << 20);
  std::atomic<int> calls{0};
  auto failing = [&]() -> api::ApiResult<json> {
    calls.fetch_add(1);
    return api::make_problem(422, "object-too-large", "too large");
  };
  auto a = cache.get_or_compute("k", failing, far_future());
  auto b = cache.get_or_compute("k", failing, far_future());
  ASSERT_TRUE(a.problem && b.problem);
  EXPECT_EQ(a.problem->status, 422);
  EXPECT_EQ(calls.load(), 2);
  EXPECT_EQ(cache.stats().entries, 0u);
}

/// A compute that blocks until released, so followers pile up behind it.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  std::atomic<int> calls{0};
  std::latch started{1};
  ResultCache::Compute make(api::ApiResult<json> answer) {
    return [this, answer]() -> api::ApiResult<json> {
      if (calls.fetch_add(1) == 0) started.count_down();
      std::unique_lock<std::mutex> lock(m);
      cv.wait(lock, [this] { return open; });
      return answer;
    };
  }
  void release() {
    {
      const std::lock_guard<std::mutex> lock(m);
      open = true;
    }
    cv.notify_all();
  }
};

TEST(ResultCache, SingleFlightComputesIdenticalConcurrentRequestsOnce) {
  ResultCache cache(10, 1 << 20);
  Gate gate;
  const auto compute = gate.make(json{{"v", 7}});
  constexpr int kThreads = 8;
  std::vector<ResultCache::Outcome> out(kThreads);
  std::vector<std::thread> threads;
  threads.emplace_back([&] { out[0] = cache.get_or_compute("k", compute, far_future()); });
  gate.started.wait();  // the leader is computing
  for (int t = 1; t < kThreads; ++t) {
    threads.emplace_back([&, t] { out[t] = cache.get_or_compute("k", compute, far_future()); });
  }
  // Every follower has joined the flight before the leader finishes.
  while (cache.stats().shared < kThreads - 1) std::this_thread::yield();
  gate.release();
  for (auto& t : threads) t.join();
  EXPECT_EQ(gate.calls.load(), 1);
  EXPECT_EQ(out[0].source, Source::kMiss);
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_TRUE(out[t].value) << t;
    EXPECT_EQ(out[t].value->result()["v"], 7);
    if (t > 0) {
      EXPECT_EQ(out[t].source, Source::kShared) << t;
    }
  }
  const CacheStats s = cache.stats();
  EXPECT_EQ(s.misses, 1u);
  EXPECT_EQ(s.shared, static_cast<std::uint64_t>(kThreads - 1));
}

TEST(ResultCache, AFollowerStopsWaitingAtItsOwnDeadline) {
  ResultCache cache(10, 1 << 20);
  Gate gate;
  std::thread leader([&] { cache.get_or_compute("k", gate.make(json{{"v", 1}}), far_future()); });
  gate.started.wait();
  const auto t0 = ResultCache::Clock::now();
  auto follower =
      cache.get_or_compute("k", gate.make(json{{"v", 2}}), t0 + std::chrono::milliseconds(50));
  const auto waited = ResultCache::Clock::now() - t0;
  ASSERT_TRUE(follower.problem);
  EXPECT_EQ(follower.problem->status, 503);
  EXPECT_EQ(api::problem_slug(*follower.problem), "cancelled");
  EXPECT_GE(waited, std::chrono::milliseconds(50));
  EXPECT_LT(waited, std::chrono::seconds(5));
  gate.release();
  leader.join();
}

TEST(ResultCache, AFollowerOfACancelledLeaderComputesItself) {
  ResultCache cache(10, 1 << 20);
  Gate gate;
  std::atomic<int> follower_calls{0};
  std::thread leader([&] {
    cache.get_or_compute("k", gate.make(api::make_problem(503, "cancelled", "leader's deadline")),
                         far_future());
  });
  gate.started.wait();
  ResultCache::Outcome follower;
  std::thread t([&] {
    follower = cache.get_or_compute(
        "k",
        [&]() -> api::ApiResult<json> {
          follower_calls.fetch_add(1);
          return json{{"v", 3}};
        },
        far_future());
  });
  while (cache.stats().shared < 1) std::this_thread::yield();
  gate.release();
  leader.join();
  t.join();
  ASSERT_TRUE(follower.value);
  EXPECT_EQ(follower.value->result()["v"], 3);
  EXPECT_EQ(follower_calls.load(), 1);
}

TEST(ResultCache, ExceptionsBecome500ProblemsAndReleaseTheFlight) {
  ResultCache cache(10, 1 << 20);
  auto out = cache.get_or_compute(
      "k", []() -> api::ApiResult<json> { throw std::runtime_error("x"); }, far_future());
  ASSERT_TRUE(out.problem);
  EXPECT_EQ(out.problem->status, 500);
  Counted c;
  auto again = cache.get_or_compute("k", c.make(5), far_future());
  ASSERT_TRUE(again.value);
  EXPECT_EQ(c.calls.load(), 1);
}

TEST(ResultCache, ATranslatedCopyIsAHitAnsweredInItsOwnFrame) {
  // The key and the stored result are those of the canonical contour; the caller's offset moves
  // the answer.
  auto request = [](double dx, double dy) {
    json poly =
        json::array({{0 + dx, 0 + dy}, {70 + dx, 0 + dy}, {70 + dx, 50 + dy}, {0 + dx, 50 + dy}});
    return json{{"object", {{"polygon", poly}}},
                {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
  };
  auto a = api::prepare_plan(request(0, 0));
  auto b = api::prepare_plan(request(250.25, -40.5));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->contour_hash, b->contour_hash);
  ResultCache cache(10, 1 << 20);
  std::atomic<int> sweeps{0};
  auto compute = [&](const api::PreparedPlan& p) {
    return [&, p]() {
      sweeps.fetch_add(1);
      return api::plan_prepared(p, serial_executor());
    };
  };
  auto first = cache.get_or_compute(a->contour_hash, compute(*a), far_future());
  auto second = cache.get_or_compute(b->contour_hash, compute(*b), far_future());
  ASSERT_TRUE(first.value && second.value);
  EXPECT_EQ(second.source, Source::kHit);
  EXPECT_EQ(sweeps.load(), 1);
  const json ra = api::translate_result(first.value->result(), a->canonical.offset);
  const json rb = api::translate_result(second.value->result(), b->canonical.offset);
  EXPECT_NEAR(rb["best"]["palm"]["x"].get<double>() - ra["best"]["palm"]["x"].get<double>(), 250.25,
              1e-9);
  EXPECT_NEAR(rb["best"]["palm"]["y"].get<double>() - ra["best"]["palm"]["y"].get<double>(), -40.5,
              1e-9);
  EXPECT_NEAR(rb["object"]["centroid"][0].get<double>(), 35 + 250.25, 1e-9);
  EXPECT_NEAR(ra["object"]["centroid"][1].get<double>(), 25, 1e-9);
  // The same answer as planning the translated copy directly.
  auto direct = api::run_plan(request(250.25, -40.5), serial_executor());
  ASSERT_TRUE(direct.ok());
  EXPECT_EQ((*direct)["best"]["palm"], rb["best"]["palm"]);
  EXPECT_EQ((*direct)["curve"], rb["curve"]);
}

}  // namespace
}  // namespace grasp::server
