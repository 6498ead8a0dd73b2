// Plan answers over real HTTP (graspd on an ephemeral loopback port): a cache hit,
// answered from stored bytes, says exactly what the miss said (the same JSON once timing_ms,
// cache and request_id are removed), also for a moved copy of the contour, and a result shared
// through a real Redis answers the same on the replica that did not plan it.

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "graspd_process.h"  // tests/client
#include "redis_server.h"

namespace grasp::server {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

/// The real graspd (GRASPD_PATH) as a child process (tests/client/graspd_process.h) on
/// 127.0.0.1:<free port>, --workers 1. A process of its own: graspd's connection watchdog scans
/// its own sockets, which in-process would include this test's client sockets.
class LiveServer {
 public:
  explicit LiveServer(const std::string& redis_url = "") : process_(args(redis_url)) {}
  int port() const { return process_.port(); }

  /// Polls /readyz (bounded).
  bool wait_ready(milliseconds timeout = milliseconds(30000)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    httplib::Client client("127.0.0.1", port());
    while (std::chrono::steady_clock::now() < deadline) {
      if (auto r = client.Get("/readyz"); r && r->status == 200) return true;
      std::this_thread::sleep_for(milliseconds(10));  // readiness poll interval
    }
    return false;
  }

  json plan(const json& request) const {
    httplib::Client client("127.0.0.1", port());
    client.set_read_timeout(60, 0);
    auto r = client.Post("/v1/grasps", request.dump(), "application/json");
    if (!r || r->status != 200) {
      ADD_FAILURE() << "POST /v1/grasps: "
                    << (r ? std::to_string(r->status) + " " + r->body : "no answer");
      return json::object();
    }
    return json::parse(r->body);
  }

  json readyz() const {
    httplib::Client client("127.0.0.1", port());
    auto r = client.Get("/readyz");
    return r ? json::parse(r->body) : json();
  }

 private:
  static std::vector<std::string> args(const std::string& redis_url) {
    std::vector<std::string> a = {"--workers", "1"};
    if (!redis_url.empty()) a.insert(a.end(), {"--redis", redis_url});
    return a;
  }
  grasp::testing::GraspdProcess process_;
};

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
  LiveServer s;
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
  LiveServer warm, fresh;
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
  LiveServer a(redis.url()), b(redis.url());
  ASSERT_TRUE(a.wait_ready() && b.wait_ready());
  EXPECT_EQ(a.readyz()["redis"], (json{{"enabled", true}, {"up", true}, {"url", redis.url()}}));
  const json planned = a.plan(rectangle(10, 20));
  ASSERT_EQ(planned.value("cache", ""), "miss");
  // The write is in the background: poll b (bounded) until the result is there.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    if (testing::redis_command(redis.port(), {"DBSIZE"}) != "0") break;
    std::this_thread::sleep_for(milliseconds(5));  // polling interval
  }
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
  json r = b.readyz();
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (r["redis"].value("up", true) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(milliseconds(10));  // polling interval
    r = b.readyz();
  }
  EXPECT_EQ(r.value("status", ""), "ready");
  EXPECT_EQ(r["redis"].value("up", true), false);
}

}  // namespace
}  // namespace grasp::server
