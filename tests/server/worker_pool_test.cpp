#include "grasp/server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <latch>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "grasp/api/service.h"

namespace grasp::server {
namespace {

using nlohmann::json;

TEST(WorkerPool, ParallelForRunsEveryIndexExactlyOnce) {
  WorkerPool pool(4);
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{1000}}) {
    std::vector<std::atomic<int>> runs(n);
    pool.parallel_for(n, [&](std::size_t k) { runs[k].fetch_add(1); });
    for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(runs[k].load(), 1) << "n " << n << " index " << k;
  }
}

TEST(WorkerPool, SpreadsOneCallOverSeveralWorkers) {
  WorkerPool pool(3);
  std::mutex m;
  std::set<std::thread::id> seen;
  std::latch all_three(3);  // each of the first three indices waits until three workers run
  pool.parallel_for(3, [&](std::size_t) {
    {
      const std::lock_guard<std::mutex> lock(m);
      seen.insert(std::this_thread::get_id());
    }
    all_three.arrive_and_wait();
  });
  EXPECT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen.count(std::this_thread::get_id()), 0u);  // apart from the caller's thread
}

TEST(WorkerPool, ConcurrentCallsEachGetTheirOwnIndices) {
  WorkerPool pool(2);
  constexpr std::size_t kCallers = 6, kN = 200;
  std::vector<std::vector<std::atomic<int>>> runs(kCallers);
  for (auto& r : runs) r = std::vector<std::atomic<int>>(kN);
  std::vector<std::thread> callers;
  for (std::size_t c = 0; c < kCallers; ++c) {
    callers.emplace_back(
        [&, c] { pool.parallel_for(kN, [&](std::size_t k) { runs[c][k].fetch_add(1); }); });
  }
  for (auto& t : callers) t.join();
  for (std::size_t c = 0; c < kCallers; ++c) {
    for (std::size_t k = 0; k < kN; ++k) ASSERT_EQ(runs[c][k].load(), 1) << c << " " << k;
  }
  EXPECT_EQ(pool.running_batches(), 0u);
}

TEST(WorkerPool, AnExceptionReachesTheCallerAndSkipsTheRest) {
  // One worker takes the indices in order: after the throw at 3 nothing else runs.
  WorkerPool one(1);
  std::atomic<int> ran{0};
  EXPECT_THROW(one.parallel_for(1000,
                                [&](std::size_t k) {
                                  ran.fetch_add(1);
                                  if (k == 3) throw std::runtime_error("boom");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 4);
  // Several workers: the exception still reaches the caller, and the pool works afterwards.
  WorkerPool pool(3);
  EXPECT_THROW(pool.parallel_for(100,
                                 [&](std::size_t k) {
                                   if (k == 50) throw std::logic_error("boom");
                                 }),
               std::logic_error);
  std::atomic<int> after{0};
  pool.parallel_for(50, [&](std::size_t) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 50);
  EXPECT_EQ(pool.running_batches(), 0u);
}

/// A REQUEST over 36 approach angles of an ellipse (asymmetric enough that the order of the
/// angles would show in the alternatives if it mattered).
json ellipse_request() {
  json poly = json::array();
  for (int k = 0; k < 72; ++k) {
    const double a = 2 * 3.14159265358979 * k / 72;
    poly.push_back({35 * std::cos(a) + 3, 24 * std::sin(a) - 1});
  }
  return {{"object", {{"polygon", poly}}},
          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
}

TEST(WorkerPool, ResultsAreBitIdenticalForOneAndManyWorkers) {
  const json request = ellipse_request();
  auto strip = [](json j) {
    j.erase("timing_ms");
    return j.dump();
  };
  WorkerPool one(1), three(3), eight(8);
  auto a = api::run_plan(request, one.executor());
  auto b = api::run_plan(request, three.executor());
  auto c = api::run_plan(request, eight.executor());
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(strip(*a), strip(*b));
  EXPECT_EQ(strip(*a), strip(*c));
  auto serial = api::run_plan(request, serial_executor());
  ASSERT_TRUE(serial.ok());
  EXPECT_EQ(strip(*a), strip(*serial));
}

TEST(Admission, RefusesAtOncePastItsCapacityAndFreesOnRelease) {
  Admission admission(2, 0);
  auto a = admission.try_admit("10.0.0.1");
  auto b = admission.try_admit("10.0.0.2");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(admission.admitted(), 2u);
  auto c = admission.try_admit("10.0.0.3");
  EXPECT_FALSE(c);
  EXPECT_EQ(c.refusal(), Admission::Refusal::kFull);
  a = Admission::Ticket();  // releases
  EXPECT_EQ(admission.admitted(), 1u);
  auto d = admission.try_admit("10.0.0.3");
  EXPECT_TRUE(d);
  EXPECT_FALSE(admission.wait_idle(std::chrono::milliseconds(0)));
}

TEST(Admission, LimitsOneClientToItsShare) {
  Admission admission(10, 2);
  auto a = admission.try_admit("c");
  auto b = admission.try_admit("c");
  auto c = admission.try_admit("c");
  EXPECT_TRUE(a && b);
  EXPECT_FALSE(c);
  EXPECT_EQ(c.refusal(), Admission::Refusal::kClientLimit);
  EXPECT_TRUE(admission.try_admit("other"));  // another client is not affected
  {
    auto moved = std::move(a);  // a moved ticket is released once, by its new owner
    EXPECT_EQ(admission.admitted(), 2u);
  }
  EXPECT_EQ(admission.admitted(), 1u);
  EXPECT_TRUE(admission.try_admit("c"));
}

TEST(Admission, WaitIdleReturnsWhenTheLastTicketGoes) {
  Admission admission(1, 0);
  auto t = admission.try_admit("x");
  ASSERT_TRUE(t);
  std::thread releaser([&] { t = Admission::Ticket(); });
  EXPECT_TRUE(admission.wait_idle(std::chrono::seconds(10)));
  releaser.join();
  EXPECT_EQ(admission.admitted(), 0u);
}

}  // namespace
}  // namespace grasp::server
