// The similar-part cache over real HTTP (graspd on an ephemeral loopback port): camera-like
// captures of MPEG-7 silhouettes (tests/support/camera_capture.h) seen again at other turns and
// sub-pixel shifts are answered as similar hits whose scores are their own outline's, other parts
// of a class are not confused, the request field and the server flag turn it off, and the shared
// index in a real Redis serves the other replica. Skipped without ../shared/data/mpeg7.

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "camera_capture.h"  // tests/support
#include "live_server.h"     // tests/support
#include "redis_server.h"

namespace grasp::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using std::chrono::milliseconds;

fs::path mpeg7_dir() {
  return fs::path(GRASP_SOURCE_DIR) / ".." / "shared" / "data" / "mpeg7";
}

/// graspd --workers 2 and extra flags (tests/support/live_server.h).
class LiveServer : public grasp::testing::LiveServer {
 public:
  explicit LiveServer(std::vector<std::string> extra = {})
      : grasp::testing::LiveServer(flags(std::move(extra))) {}

 private:
  static std::vector<std::string> flags(std::vector<std::string> extra) {
    std::vector<std::string> a = {"--workers", "2"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

/// A counter's value in a /metrics text (-1 when absent).
double metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + name.size() + 2));
}

/// A silhouette, padded so that any turn keeps it inside the picture.
cv::Mat silhouette(const std::string& name) {
  const cv::Mat img = cv::imread((mpeg7_dir() / (name + ".png")).string(), cv::IMREAD_GRAYSCALE);
  return img.empty() ? img : grasp::testing::pad_for_turns(img);
}

/// The camera: blur sigma 0.7 px, the motion, re-threshold.
std::string capture_png(const cv::Mat& picture, const grasp::testing::CaptureMotion& motion) {
  return grasp::testing::png_bytes(grasp::testing::capture(picture, motion, {0.7, true}));
}

/// A plan REQUEST of an image: scale by fit_mm (the first capture) or pixels_per_mm.
json image_request(const std::string& png, const json& scale, bool similar = true) {
  json object = scale;
  object["image"] = grasp::testing::base64_encode(png);
  json r = {{"object", object}};
  if (!similar) r["cache"] = {{"similar", false}};
  return r;
}

json pose_of(const json& grasp) {
  return {{"palm", grasp["palm"]}, {"joints_deg", grasp["joints_deg"]}};
}

/// Every grasp of answer scored by POST /v1/grasps/evaluate on the same image: each Q and
/// feasibility equal to the answer's (its own outline's truth).
void expect_scores_are_its_own(const LiveServer& s, const json& answer, const std::string& png,
                               double ppmm) {
  json grasps = json::array({answer["best"]});
  for (const json& g : answer["alternatives"]) grasps.push_back(g);
  json poses = json::array();
  for (const json& g : grasps) poses.push_back(pose_of(g));
  json request = image_request(png, {{"pixels_per_mm", ppmm}});
  request["poses"] = poses;
  auto [status, scored] = s.post("/v1/grasps/evaluate", request);
  ASSERT_EQ(status, 200) << scored.dump();
  ASSERT_EQ(scored["grasps"].size(), grasps.size());
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    const json& e = scored["grasps"][k];
    EXPECT_NEAR(e["q"].get<double>(), grasps[k]["q"].get<double>(), 1e-9) << "grasp " << k;
    EXPECT_NEAR(e["q_robust"].get<double>(), grasps[k]["q_robust"].get<double>(), 1e-9);
    EXPECT_EQ(e["feasible"], grasps[k]["feasible"]);
    EXPECT_EQ(e["enveloping"], grasps[k]["enveloping"]);
    EXPECT_EQ(e["closure"]["form_closure"], grasps[k]["closure"]["form_closure"]);
  }
}

class SimilarCache : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(mpeg7_dir())) GTEST_SKIP() << mpeg7_dir() << " is absent";
  }
};

TEST_F(SimilarCache, RepeatCapturesOfAPartAreSimilarHitsWithTheirOwnScores) {
  LiveServer s;
  ASSERT_TRUE(s.wait_ready());
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> any_turn(0, 360), sub_px(-0.5, 0.5);
  int repeats = 0, similar = 0;
  for (const char* name : {"apple-1", "Bone-3", "key-5", "hammer-2"}) {
    SCOPED_TRACE(name);
    const cv::Mat picture = silhouette(name);
    ASSERT_FALSE(picture.empty());
    const json first =
        s.plan(image_request(capture_png(picture, {any_turn(rng), 0.2, -0.3}), {{"fit_mm", 60}}));
    ASSERT_EQ(first.value("cache", ""), "miss");
    ASSERT_TRUE(first["best"]["feasible"].get<bool>());
    const double ppmm = first["image"]["pixels_per_mm"].get<double>();
    // The best Q of every capture planned in full, by hash: what a similar hit must keep.
    std::map<std::string, double> planned = {
        {first["contour_hash"].get<std::string>(), first["best"]["q"].get<double>()}};
    // Turned by 90 and 37 degrees, then anyhow; each shifted by a fraction of a pixel.
    for (const double turn : {90.0, 37.0, any_turn(rng), any_turn(rng), any_turn(rng)}) {
      const std::string png = capture_png(picture, {turn, sub_px(rng), sub_px(rng)});
      const json again = s.plan(image_request(png, {{"pixels_per_mm", ppmm}}));
      ++repeats;
      const std::string cache = again.value("cache", "");
      EXPECT_TRUE(cache == "similar" || cache == "miss") << cache;
      if (cache != "similar") {
        // Held now: later captures may match it.
        planned[again.value("contour_hash", "")] = again["best"]["q"].get<double>();
        continue;
      }
      ++similar;
      const auto source = planned.find(again["similar"].value("source_hash", ""));
      ASSERT_NE(source, planned.end()) << "came from an earlier capture of this part";
      EXPECT_NE(again["contour_hash"], first["contour_hash"]) << "its own outline's hash";
      EXPECT_GE(again["similar"]["grasps"].get<int>(), 1);
      EXPECT_TRUE(again["best"]["feasible"].get<bool>());
      EXPECT_GE(again["best"]["q"].get<double>(), 0.97 * source->second) << "turn " << turn;
      expect_scores_are_its_own(s, again, png, ppmm);
    }
  }
  // At least 80 % of the repeats (docs/method.md, "Similar parts").
  RecordProperty("similar_hits", similar);
  EXPECT_GE(similar, (repeats * 16 + 19) / 20) << similar << " of " << repeats << " repeats";
  const std::string m = s.metrics();
  EXPECT_EQ(metric(m, "graspd_cache_similar_hits_total"), similar);
  EXPECT_EQ(metric(m, "graspd_cache_similar_rejections_total") +
                metric(m, "graspd_cache_similar_unmatched_total"),
            4 + repeats - similar)
      << "every plan that was not held exactly looked for a similar part";
}

TEST_F(SimilarCache, OtherPartsOfAClassAreNotConfused) {
  LiveServer s;
  ASSERT_TRUE(s.wait_ready());
  // Classes whose pictures are near-copies of each other (the hardest case) and ordinary ones.
  int similar = 0;
  for (const char* cls : {"HCircle", "children", "jar", "Glas", "spoon", "bat", "apple", "key"}) {
    SCOPED_TRACE(cls);
    const cv::Mat a = silhouette(std::string(cls) + "-1");
    const cv::Mat b = silhouette(std::string(cls) + "-2");
    ASSERT_FALSE(a.empty() || b.empty());
    const json first = s.plan(image_request(capture_png(a, {0, 0, 0}), {{"fit_mm", 60}}));
    ASSERT_EQ(first.value("cache", ""), "miss");
    const double ppmm = first["image"]["pixels_per_mm"].get<double>();
    const std::string png = capture_png(b, {25, 0.3, 0.1});
    const json other = s.plan(image_request(png, {{"pixels_per_mm", ppmm}}));
    if (other.value("cache", "") != "similar") continue;
    ++similar;
    const json fresh = s.plan(image_request(png, {{"pixels_per_mm", ppmm}}, false));
    ASSERT_EQ(fresh.value("cache", ""), "miss");
    EXPECT_GE(other["best"]["q"].get<double>(), 0.97 * fresh["best"]["q"].get<double>())
        << "a similar hit no worse than a fresh plan by more than 3 %";
  }
  RecordProperty("similar_hits_of_other_parts", similar);
}

TEST_F(SimilarCache, TheRequestFieldAndTheServerFlagTurnItOff) {
  const cv::Mat picture = silhouette("apple-1");
  ASSERT_FALSE(picture.empty());
  const std::string first = capture_png(picture, {0, 0, 0});
  const std::string turned = capture_png(picture, {90, 0.25, 0.25});
  LiveServer on;
  ASSERT_TRUE(on.wait_ready());
  const json planned = on.plan(image_request(first, {{"fit_mm", 60}}));
  const double ppmm = planned["image"]["pixels_per_mm"].get<double>();
  EXPECT_EQ(on.plan(image_request(turned, {{"pixels_per_mm", ppmm}}, false)).value("cache", ""),
            "miss");
  EXPECT_EQ(on.plan(image_request(turned, {{"pixels_per_mm", ppmm}}, false)).value("cache", ""),
            "hit")
      << "exact hits stay on";
  EXPECT_EQ(metric(on.metrics(), "graspd_cache_similar_hits_total"), 0);
  for (const json& bad : {json{{"similar", "no"}}, json(5), json{{"similiar", false}}}) {
    json request = image_request(turned, {{"pixels_per_mm", ppmm}});
    request["cache"] = bad;
    auto [status, problem] = on.post("/v1/grasps", request);
    EXPECT_EQ(status, 400) << bad.dump();
    EXPECT_NE(problem.value("detail", "").find("cache"), std::string::npos) << problem.dump();
  }
  LiveServer off({"--similar-cache", "off"});
  ASSERT_TRUE(off.wait_ready());
  off.plan(image_request(first, {{"fit_mm", 60}}));
  EXPECT_EQ(off.plan(image_request(turned, {{"pixels_per_mm", ppmm}})).value("cache", ""), "miss");
  EXPECT_EQ(metric(off.metrics(), "graspd_cache_similar_unmatched_total"), 0);
}

TEST_F(SimilarCache, TheSharedIndexInRedisServesTheOtherReplica) {
  testing::RedisServer redis;
  if (!redis.available()) GTEST_SKIP() << testing::kRedisServer << " is missing";
  ASSERT_TRUE(redis.running());
  LiveServer a({"--redis", redis.url()}), b({"--redis", redis.url()});
  ASSERT_TRUE(a.wait_ready() && b.wait_ready());
  const cv::Mat picture = silhouette("Bone-3");
  ASSERT_FALSE(picture.empty());
  const json planned = a.plan(image_request(capture_png(picture, {10, 0, 0}), {{"fit_mm", 60}}));
  ASSERT_EQ(planned.value("cache", ""), "miss");
  // The writes are in the background: wait (bounded) until the result and its index entry are in.
  grasp::testing::eventually(
      [&] { return testing::redis_command(redis.port(), {"DBSIZE"}) == "2"; });
  ASSERT_EQ(testing::redis_command(redis.port(), {"DBSIZE"}), "2");
  const double ppmm = planned["image"]["pixels_per_mm"].get<double>();
  const std::string png = capture_png(picture, {137, 0.3, -0.2});
  const json seen = b.plan(image_request(png, {{"pixels_per_mm", ppmm}}));
  EXPECT_EQ(seen.value("cache", ""), "similar");
  EXPECT_EQ(seen["similar"]["source_hash"], planned["contour_hash"]);
  expect_scores_are_its_own(b, seen, png, ppmm);
}

}  // namespace
}  // namespace grasp::server
