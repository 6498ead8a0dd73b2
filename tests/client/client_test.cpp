// grasp::Client against the real graspd (tests/client/graspd_process.h).

#include "grasp/client/client.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <future>

#include "graspd_process.h"

namespace grasp {
namespace {

using nlohmann::json;
using testing::GraspdProcess;

json rectangle_request(double x0 = 0) {
  return {{"object", {{"polygon", {{x0, 0}, {x0 + 70, 0}, {x0 + 70, 50}, {x0, 50}}}}},
          {"search", {{"step_deg", 10}}}};
}

json disc_request(double diameter, int n, double step, int deadline_ms) {
  json poly = json::array();
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    poly.push_back({diameter / 2 * std::cos(a), diameter / 2 * std::sin(a)});
  }
  return {{"object", {{"polygon", poly}}},
          {"search", {{"step_deg", step}}},
          {"deadline_ms", deadline_ms}};
}

Client client_for(const GraspdProcess& p, std::string token = {}) {
  ClientOptions o;
  o.base_url = p.url();
  o.api_token = std::move(token);
  return Client(o);
}

class ClientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new GraspdProcess({"--workers", "2"});
    ASSERT_GT(server_->port(), 0);
    ASSERT_TRUE(server_->wait_ready());
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  static GraspdProcess* server_;
};
GraspdProcess* ClientTest::server_ = nullptr;

TEST_F(ClientTest, PlanThenHitThenFetchByHash) {
  const Client c = client_for(*server_);
  const auto miss = c.plan(rectangle_request(1000));
  ASSERT_TRUE(miss) << miss.error().message();
  EXPECT_EQ(miss->cache(), "miss");
  EXPECT_GT(miss->best_q(), 0.0);
  EXPECT_TRUE(miss->best_feasible());
  EXPECT_EQ(miss->contour_hash().rfind("sha256:", 0), 0u);

  const auto hit = c.plan(rectangle_request(2000));  // the same shape moved
  ASSERT_TRUE(hit) << hit.error().message();
  EXPECT_EQ(hit->cache(), "hit");
  EXPECT_EQ(hit->contour_hash(), miss->contour_hash());
  EXPECT_DOUBLE_EQ(hit->best_q(), miss->best_q());

  const auto fetched = c.fetch(miss->contour_hash());
  ASSERT_TRUE(fetched) << fetched.error().message();
  EXPECT_EQ(fetched->contour_hash(), miss->contour_hash());
  EXPECT_DOUBLE_EQ(fetched->best_q(), miss->best_q());
}

TEST_F(ClientTest, FetchUnknownHashIs404) {
  const auto r = client_for(*server_).fetch("sha256:" + std::string(64, '0'));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().status(), 404);
}

TEST_F(ClientTest, HandAndHealth) {
  const Client c = client_for(*server_);
  const auto hand = c.hand();
  ASSERT_TRUE(hand) << hand.error().message();
  EXPECT_TRUE(hand->is_object());
  const auto live = c.livez();
  ASSERT_TRUE(live) << live.error().message();
  EXPECT_EQ(live->value("status", ""), "alive");
  const auto ready = c.readyz();
  ASSERT_TRUE(ready) << ready.error().message();
  EXPECT_EQ(ready->value("status", ""), "ready");
}

TEST_F(ClientTest, InvalidArgumentIsAnErrorValueWithTheProblem) {
  json request = rectangle_request();
  request["search"]["step_deg"] = -1;
  const auto r = client_for(*server_).plan(request);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().status(), 422);
  EXPECT_EQ(r.error().problem.type, "/problems/invalid-argument");
  EXPECT_FALSE(r.error().problem.title.empty());
  EXPECT_FALSE(r.error().problem.detail.empty());
  EXPECT_FALSE(r.error().request_id.empty());
  EXPECT_EQ(r.error().attempts, 1);  // 4xx other than 429: never retried
}

namespace {

/// A binary PGM (P5) of side x side pixels, background 255, with a dark rectangle
/// [x0, x0 + w) x [y0, y0 + h).
std::string pgm_with_rectangle(int side, int x0, int y0, int w, int h) {
  std::string pixels(static_cast<std::size_t>(side) * side, '\xff');
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) pixels[static_cast<std::size_t>(y) * side + x] = '\0';
  }
  return "P5\n" + std::to_string(side) + " " + std::to_string(side) + "\n255\n" + pixels;
}

}  // namespace

TEST_F(ClientTest, ImageBodyIsPlannedInTheImageFrame) {
  ImageRequest image;
  // 2 px/mm: a 60 x 40 mm part whose top-left corner is at (20, 30) mm.
  image.bytes = pgm_with_rectangle(200, 40, 60, 120, 80);
  image.content_type = "image/x-portable-graymap";
  image.options = {{"pixels_per_mm", 2}, {"step_deg", 30}};
  for (const bool multipart : {false, true}) {
    SCOPED_TRACE(multipart ? "multipart" : "raw body");
    image.multipart = multipart;
    const auto r = client_for(*server_).plan_image(image);
    ASSERT_TRUE(r) << r.error().message();
    EXPECT_TRUE(r->best_feasible());
    EXPECT_GT(r->best_q(), 0.0);
    EXPECT_EQ(r->contour_hash().rfind("sha256:", 0), 0u);
    const auto& polygon = r->json.at("image").at("polygon");
    ASSERT_GE(polygon.size(), 4u);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (const auto& v : polygon) {
      min_x = std::min(min_x, v.at(0).get<double>());
      max_x = std::max(max_x, v.at(0).get<double>());
      min_y = std::min(min_y, v.at(1).get<double>());
      max_y = std::max(max_y, v.at(1).get<double>());
    }
    // The outline found is the rectangle drawn, in mm of the image frame, within a pixel.
    EXPECT_NEAR(min_x, 20.0, 0.5);
    EXPECT_NEAR(max_x, 80.0, 0.5);
    EXPECT_NEAR(min_y, 30.0, 0.5);
    EXPECT_NEAR(max_y, 70.0, 0.5);
    EXPECT_TRUE(r->json.at("best").contains("palm_px"));
  }
}

TEST_F(ClientTest, BlankImageIsANoObjectProblem) {
  ImageRequest image;
  image.bytes = "P5\n4 4\n255\n" + std::string(16, '\0');
  image.content_type = "image/x-portable-graymap";
  image.options = {{"pixels_per_mm", 0.1}};
  for (const bool multipart : {false, true}) {
    SCOPED_TRACE(multipart ? "multipart" : "raw body");
    image.multipart = multipart;
    const auto r = client_for(*server_).plan_image(image);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().status(), 422) << r.error().message();
    EXPECT_EQ(r.error().problem.type, "/problems/no-object") << r.error().message();
  }
}

TEST_F(ClientTest, ConnectionRefusedIsStatusZero) {
  ClientOptions o;
  o.base_url = "http://127.0.0.1:1";
  const auto r = Client(o).livez();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().status(), 0);
  EXPECT_FALSE(r.error().transport.empty());
}

TEST(ClientAuth, BearerToken) {
  GraspdProcess server({"--workers", "1", "--api-token", "s3cret"});
  ASSERT_TRUE(server.wait_ready());
  const auto denied = client_for(server).hand();
  ASSERT_FALSE(denied);
  EXPECT_EQ(denied.error().status(), 401);
  const auto wrong = client_for(server, "nope").hand();
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().status(), 401);
  const auto ok = client_for(server, "s3cret").hand();
  EXPECT_TRUE(ok) << ok.error().message();
  EXPECT_TRUE(client_for(server).livez());  // health stays open
}

/// One worker, one sweep slot: a long sweep holds it, so /readyz and new plans get 503.
class ClientRetry : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(server_.port(), 0);
    ASSERT_TRUE(server_.wait_ready());
  }
  /// Starts a sweep that holds the only slot for about `ms` and waits until it is admitted.
  std::future<ClientResult<PlanResult>> occupy(int ms) {
    auto busy = std::async(std::launch::async, [this, ms] {
      ClientOptions o;
      o.base_url = server_.url();
      o.retry.max_attempts = 1;
      return Client(o).plan(disc_request(150, 128, 0.01, ms));
    });
    const Client c = client_for(server_);
    for (int k = 0; k < 500 && c.readyz(); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_FALSE(c.readyz()) << "the long sweep should hold the only slot";
    return busy;
  }
  GraspdProcess server_{{"--workers", "1", "--queue-depth", "1"}};
};

TEST_F(ClientRetry, OverloadedWithoutRetryIs503WithRetryAfter) {
  auto busy = occupy(3000);
  ClientOptions o;
  o.base_url = server_.url();
  o.retry.max_attempts = 1;
  const auto r = Client(o).plan(rectangle_request());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().status(), 503);
  EXPECT_EQ(r.error().problem.type, "/problems/overloaded");
  ASSERT_TRUE(r.error().retry_after_s.has_value());
  EXPECT_GE(*r.error().retry_after_s, 1);
  busy.wait();
}

TEST_F(ClientRetry, RetriesUntilTheSlotIsFree) {
  auto busy = occupy(2500);
  ClientOptions o;
  o.base_url = server_.url();
  o.retry.max_attempts = 20;
  o.retry.max_total_wait = std::chrono::milliseconds(30000);
  const auto start = std::chrono::steady_clock::now();
  const auto r = Client(o).plan(rectangle_request());
  ASSERT_TRUE(r) << r.error().message();
  EXPECT_GT(r->attempts, 1);
  // Retry-After: 1 was honoured between attempts.
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(900));
  busy.wait();
}

TEST_F(ClientRetry, BudgetBoundsTheWait) {
  auto busy = occupy(4000);
  ClientOptions o;
  o.base_url = server_.url();
  o.retry.max_attempts = 50;
  o.retry.max_total_wait = std::chrono::milliseconds(500);  // below Retry-After: 1
  const auto start = std::chrono::steady_clock::now();
  const auto r = Client(o).plan(rectangle_request());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().status(), 503);
  EXPECT_EQ(r.error().attempts, 1);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(900));
  busy.wait();
}

}  // namespace
}  // namespace grasp
