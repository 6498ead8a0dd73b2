// The shared second cache level against a real redis-server on a free loopback port (no mocks):
// sharing between two caches, key and TTL, the size limit, outages (killed, paused) with one log
// line each way, no reconnect per request while down, and recovery.

#include "redis_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "grasp/server/result_cache.h"
#include "live_server.h"  // tests/support
#include "redis_server.h"

namespace grasp::server {
namespace {

using nlohmann::json;
using Source = ResultCache::Source;
using std::chrono::milliseconds;
using testing::RedisServer;

auto far_future() {
  return ResultCache::Clock::now() + std::chrono::hours(1);
}

/// Every state change RedisCache reports.
struct StateLog {
  std::mutex mutex;
  std::vector<bool> changes;
  RedisCache::StateLog make() {
    return [this](bool up, const std::string&) {
      const std::lock_guard<std::mutex> lock(mutex);
      changes.push_back(up);
    };
  }
  std::vector<bool> get() {
    const std::lock_guard<std::mutex> lock(mutex);
    return changes;
  }
};

RedisOptions options_for(const RedisServer& redis) {
  std::string error;
  RedisOptions o;
  o.address = *parse_redis_url(redis.url(), &error);
  o.backoff_min = milliseconds(20);
  o.backoff_max = milliseconds(200);
  return o;
}

std::unique_ptr<ResultCache> cache_on(const RedisServer& redis, StateLog* log = nullptr,
                                      RedisOptions o = {}) {
  if (o.address.host.empty()) o = options_for(redis);
  auto level = std::make_unique<RedisCache>(o, log ? log->make() : RedisCache::StateLog{});
  return std::make_unique<ResultCache>(100, 1 << 20, std::move(level));
}

using grasp::testing::eventually;

ResultCache::Compute result_of(int v, std::atomic<int>* calls = nullptr, std::size_t pad = 0) {
  return [v, calls, pad]() -> api::ApiResult<json> {
    if (calls) calls->fetch_add(1);
    return json{{"best", {{"q", v}}}, {"pad", std::string(pad, 'x')}};
  };
}

#define REQUIRE_REDIS(redis)                                                        \
  if (!(redis).available()) GTEST_SKIP() << testing::kRedisServer << " is missing"; \
  ASSERT_TRUE((redis).running()) << "redis-server did not answer PING"

TEST(RedisUrl, ParsesHostPortAndDatabase) {
  std::string error;
  auto a = parse_redis_url("redis://cache.local:6380/3", &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->host, "cache.local");
  EXPECT_EQ(a->port, 6380);
  EXPECT_EQ(a->db, 3);
  a = parse_redis_url("redis://redis", &error);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->port, 6379);
  EXPECT_EQ(a->db, 0);
  a = parse_redis_url("redis://[::1]:7000/", &error);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "::1");
  EXPECT_EQ(a->port, 7000);
  for (const char* bad : {"http://x:1", "redis://", "redis://h:0", "redis://h:99999", "redis://h/x",
                          "redis://user:pw@h:1", "redis://[::1"}) {
    EXPECT_FALSE(parse_redis_url(bad, &error)) << bad;
    EXPECT_NE(error.find("redis://host"), std::string::npos) << error;
  }
}

TEST(RedisCache, AResultComputedOnOneCacheIsAHitOnAnother) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  auto a = cache_on(redis);
  auto b = cache_on(redis);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up && b->stats().redis.up; }));
  std::atomic<int> calls{0};
  auto first = a->get_or_compute("sha256:abc", result_of(7, &calls), far_future());
  ASSERT_TRUE(first.value);
  EXPECT_EQ(first.source, Source::kMiss);
  ASSERT_TRUE(a->wait_redis_written(milliseconds(5000)));
  EXPECT_EQ(a->stats().redis.writes, 1u);
  auto second = b->get_or_compute("sha256:abc", result_of(8, &calls), far_future());
  ASSERT_TRUE(second.value);
  EXPECT_EQ(second.source, Source::kHit);
  EXPECT_EQ(calls.load(), 1) << "b computed although Redis had the result";
  EXPECT_EQ(second.value->result(), first.value->result());
  EXPECT_EQ(*second.value->text, *first.value->text);
  const CacheStats sb = b->stats();
  EXPECT_EQ(sb.redis.hits, 1u);
  EXPECT_EQ(sb.misses, 0u);
  EXPECT_EQ(sb.entries, 1u);  // now local on b too
  auto third = b->get_or_compute("sha256:abc", result_of(9, &calls), far_future());
  EXPECT_EQ(third.source, Source::kHit);
  EXPECT_EQ(b->stats().redis.hits, 1u) << "the second hit on b is local";
  // find() (GET /v1/grasps/{hash}) looks in Redis too.
  auto c = cache_on(redis);
  ASSERT_TRUE(eventually([&] { return c->stats().redis.up; }));
  EXPECT_TRUE(c->find("sha256:abc"));
  EXPECT_FALSE(c->find("sha256:none"));
  EXPECT_EQ(c->stats().redis.misses, 1u);
}

TEST(RedisCache, KeysCarryTheFormatVersionAndValuesATtl) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  RedisOptions o = options_for(redis);
  o.ttl = std::chrono::seconds(123);
  auto a = cache_on(redis, nullptr, o);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  a->get_or_compute("sha256:k1", result_of(1), far_future());
  ASSERT_TRUE(a->wait_redis_written(milliseconds(5000)));
  const std::string key = "graspd:v" + std::to_string(kRedisFormat) + ":sha256:k1";
  const long ttl = std::stol(testing::redis_command(redis.port(), {"TTL", key}));
  EXPECT_GT(ttl, 100);
  EXPECT_LE(ttl, 123);
  EXPECT_EQ(json::parse(testing::redis_command(redis.port(), {"GET", key})),
            (json{{"best", {{"q", 1}}}, {"pad", ""}}));
}

TEST(RedisCache, ValuesOverTheLimitAreNotWritten) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  RedisOptions o = options_for(redis);
  o.max_value_bytes = 2000;
  auto a = cache_on(redis, nullptr, o);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  a->get_or_compute("sha256:big", result_of(1, nullptr, 5000), far_future());
  a->get_or_compute("sha256:small", result_of(1, nullptr, 100), far_future());
  ASSERT_TRUE(a->wait_redis_written(milliseconds(5000)));
  const RedisStats s = a->stats().redis;
  EXPECT_EQ(s.too_large, 1u);
  EXPECT_EQ(s.writes, 1u);
  EXPECT_EQ(testing::redis_command(redis.port(), {"EXISTS", "graspd:v1:sha256:big"}), "0");
  EXPECT_EQ(testing::redis_command(redis.port(), {"EXISTS", "graspd:v1:sha256:small"}), "1");
}

TEST(RedisCache, AValueThatIsNoResultIsComputedAgain) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  testing::redis_command(redis.port(), {"SET", "graspd:v1:sha256:bad", "not json"});
  auto a = cache_on(redis);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  std::atomic<int> calls{0};
  auto r = a->get_or_compute("sha256:bad", result_of(3, &calls), far_future());
  ASSERT_TRUE(r.value);
  EXPECT_EQ(r.source, Source::kMiss);
  EXPECT_EQ(calls.load(), 1);
  EXPECT_EQ(a->stats().redis.errors, 1u);
}

TEST(RedisCache, AKilledRedisFailsNoRequestIsLoggedOnceAndIsUsedAgainOnceBack) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  StateLog log;
  auto a = cache_on(redis, &log);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  redis.kill_now();
  std::atomic<int> calls{0};
  for (int k = 0; k < 50; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = a->get_or_compute("sha256:o" + std::to_string(k), result_of(k, &calls), far_future());
    EXPECT_TRUE(r.value) << k;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(250)) << k;
  }
  EXPECT_EQ(calls.load(), 50);
  RedisStats s = a->stats().redis;
  EXPECT_FALSE(s.up);
  EXPECT_EQ(s.outages, 1u);
  EXPECT_GE(s.skipped, 45u) << "requests while down must not try Redis";
  // Reconnects back off: far fewer failed attempts than requests (20 ms doubling to 200 ms).
  EXPECT_LT(s.errors, 20u);
  EXPECT_EQ(log.get(), (std::vector<bool>{true, false}));

  ASSERT_TRUE(redis.start());  // the same port
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  EXPECT_EQ(log.get(), (std::vector<bool>{true, false, true}));
  a->get_or_compute("sha256:after", result_of(1, &calls), far_future());
  ASSERT_TRUE(a->wait_redis_written(milliseconds(5000)));
  EXPECT_EQ(testing::redis_command(redis.port(), {"EXISTS", "graspd:v1:sha256:after"}), "1");
}

TEST(RedisCache, APausedRedisCostsARequestAtMostTheTimeout) {
  RedisServer redis;
  REQUIRE_REDIS(redis);
  StateLog log;
  RedisOptions o = options_for(redis);
  o.timeout = milliseconds(50);
  auto a = cache_on(redis, &log, o);
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  redis.pause();  // accepts connections (the kernel does), answers nothing
  std::atomic<int> calls{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto r = a->get_or_compute("sha256:slow", result_of(1, &calls), far_future());
  const auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_TRUE(r.value);
  EXPECT_EQ(r.source, Source::kMiss);
  EXPECT_LT(took, milliseconds(200)) << "one GET timed out at 50 ms, then computed";
  EXPECT_FALSE(a->stats().redis.up);
  const auto t1 = std::chrono::steady_clock::now();
  for (int k = 0; k < 20; ++k) {
    a->get_or_compute("sha256:s" + std::to_string(k), result_of(k, &calls), far_future());
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t1, milliseconds(200))
      << "while down, requests skip Redis";
  redis.resume();
  ASSERT_TRUE(eventually([&] { return a->stats().redis.up; }));
  EXPECT_EQ(log.get(), (std::vector<bool>{true, false, true}));
}

TEST(RedisCache, WithoutRedisAtStartItServesAndConnectsWhenItAppears) {
  const int port = testing::free_loopback_port();
  RedisServer probe(port);  // started only to learn that redis-server exists
  REQUIRE_REDIS(probe);
  probe.kill_now();
  StateLog log;
  RedisOptions o;
  o.address = {"127.0.0.1", port, 0};
  o.backoff_min = milliseconds(20);
  o.backoff_max = milliseconds(100);
  auto level = std::make_unique<RedisCache>(o, log.make());
  ResultCache cache(10, 1 << 20, std::move(level));
  EXPECT_TRUE(eventually([&] { return cache.stats().redis.outages == 1; }));
  auto r = cache.get_or_compute("sha256:x", result_of(1), far_future());
  EXPECT_TRUE(r.value);
  EXPECT_EQ(log.get(), (std::vector<bool>{false}));
  RedisServer redis(port);
  ASSERT_TRUE(redis.running());
  ASSERT_TRUE(eventually([&] { return cache.stats().redis.up; }));
  EXPECT_EQ(log.get(), (std::vector<bool>{false, true}));
}

}  // namespace
}  // namespace grasp::server
