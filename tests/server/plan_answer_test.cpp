// Plan answers over real HTTP (graspd on an ephemeral loopback port): a cache hit,
// answered from stored bytes, says exactly what the miss said (the same JSON once timing_ms,
// cache and request_id are removed), also for a moved copy of the contour, and a result shared
// through a real Redis answers the same on the replica that did not plan it.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "live_server.h"  // tests/support
#include "redis_server.h"

namespace grasp::server {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

/// graspd --workers 1 (with --redis url when given), tests/support/live_server.h.
grasp::testing::LiveServer live_server(const std::string& redis_url = "") {
  std::vector<std::string> flags = {"--workers", "1"};
  if (!redis_url.empty()) flags.insert(flags.end(), {"--redis", redis_url});
  return grasp::testing::LiveServer(std::move(flags));
}

json rectangle(double dx, double dy) {
  const json poly =
      json::array({{0 + dx, 0 + dy}, {70 + dx, 0 + dy}, {70 + dx, 50 + dy}, {0 + dx, 50 + dy}});
  return {{"object", {{"polygon", poly}}},
          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}},
          {"alternatives", 2}};
}

/// The answer without what differs between two answers of one result.
json stable_part(json answer) {
  for (const char* k : {"timing_ms", "cache", "request_id"}) answer.erase(k);
  return answer;
}

TEST(PlanAnswer, AHitFromStoredBytesIsTheMissAnswer) {
  auto s = live_server();
  ASSERT_GT(s.port(), 0);
  ASSERT_TRUE(s.wait_ready());
  const json miss = s.plan(rectangle(0, 0));
  const json hit = s.plan(rectangle(0, 0));
  ASSERT_EQ(miss.value("cache", ""), "miss");
  ASSERT_EQ(hit.value("cache", ""), "hit");
  EXPECT_EQ(stable_part(hit), stable_part(miss));
  EXPECT_GT(miss["timing_ms"]["sweep"].get<double>(), 0.0);
  EXPECT_EQ(hit["timing_ms"]["sweep"].get<double>(), 0.0);
  EXPECT_GE(hit["timing_ms"]["total"].get<double>(), 0.0);
  EXPECT_NE(hit["request_id"], miss["request_id"]);
  EXPECT_FALSE(hit["object"].contains("polygon")) << "the canonical contour is never answered";
  const json again = s.plan(rectangle(0, 0));
  EXPECT_EQ(stable_part(again), stable_part(miss));
}

TEST(PlanAnswer, AHitOfAMovedCopyIsWhatAFreshPlanOfThatCopySays) {
  auto warm = live_server();
  auto fresh = live_server();
  ASSERT_TRUE(warm.wait_ready() && fresh.wait_ready());
  ASSERT_EQ(warm.plan(rectangle(0, 0)).value("cache", ""), "miss");
  // Alternating offsets: each answer is built for its own offset, never a stale one.
  for (int round = 0; round < 2; ++round) {
    const json moved_hit = warm.plan(rectangle(250.25, -40.5));
    ASSERT_EQ(moved_hit.value("cache", ""), "hit");
    const json origin_hit = warm.plan(rectangle(0, 0));
    ASSERT_EQ(origin_hit.value("cache", ""), "hit");
    const json moved_miss = fresh.plan(rectangle(250.25, -40.5));
    EXPECT_EQ(stable_part(moved_hit), stable_part(moved_miss)) << "round " << round;
    EXPECT_NE(stable_part(moved_hit), stable_part(origin_hit));
  }
}

TEST(PlanAnswer, AResultSharedThroughRedisAnswersTheSameOnTheOtherReplica) {
  testing::RedisServer redis;
  if (!redis.available()) GTEST_SKIP() << testing::kRedisServer << " is missing";
  ASSERT_TRUE(redis.running());
  auto a = live_server(redis.url());
  auto b = live_server(redis.url());
  ASSERT_TRUE(a.wait_ready() && b.wait_ready());
  EXPECT_EQ(a.readyz()["redis"], (json{{"enabled", true}, {"up", true}, {"url", redis.url()}}));
  const json planned = a.plan(rectangle(10, 20));
  ASSERT_EQ(planned.value("cache", ""), "miss");
  // The write is in the background: wait (bounded) until the result is there.
  ASSERT_TRUE(grasp::testing::eventually(
      [&] { return testing::redis_command(redis.port(), {"DBSIZE"}) != "0"; }));
  const json shared = b.plan(rectangle(10, 20));
  EXPECT_EQ(shared.value("cache", ""), "hit");
  EXPECT_EQ(stable_part(shared), stable_part(planned));
  redis.kill_now();
  const json local = b.plan(rectangle(10, 20));  // b's own cache now
  EXPECT_EQ(local.value("cache", ""), "hit");
  json other = rectangle(10, 20);
  other["alternatives"] = 1;  // other parameters: another hash, planned with Redis gone
  const json computed = b.plan(other);
  EXPECT_EQ(computed.value("cache", ""), "miss");
  EXPECT_TRUE(computed.contains("best"));
  // Still ready (200), with the outage in the body.
  json r;
  EXPECT_TRUE(grasp::testing::eventually([&] {
    r = b.readyz();
    return !r["redis"].value("up", true);
  }));
  EXPECT_EQ(r.value("status", ""), "ready");
  EXPECT_EQ(r["redis"].value("up", true), false);
}

}  // namespace
}  // namespace grasp::server
