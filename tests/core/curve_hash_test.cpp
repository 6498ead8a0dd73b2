// Obstacle-free plans stay bit-identical: the fitted starts and the free-space search for parts
// in clutter (docs/method.md, "Obstacles") change nothing where no obstacle is near. The hash
// below was computed from the core fixtures' answers before either existed, with the exhaustive
// search (every approach; the default then); any bit of any curve point, best grasp or
// alternative that moves changes it.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "grasp/core/search.h"
#include "shapes.h"

namespace grasp {
namespace {

/// FNV-1a, 64 bits, over the bytes of the values fed to it.
class Fnv {
 public:
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h_ ^= p[k];
      h_ *= 1099511628211ull;
    }
  }
  void add(double v) { add(&v, sizeof v); }
  void add(int v) { add(&v, sizeof v); }
  void add(bool v) { add(v ? 1 : 0); }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

void add_grasp(Fnv& f, const Grasp& g) {
  f.add(g.approach_deg);
  f.add(g.pose.palm.x);
  f.add(g.pose.palm.y);
  f.add(g.pose.palm_angle_deg);
  for (double j : g.pose.joint_deg) f.add(j);
  f.add(g.quality.q);
  f.add(g.q_robust);
  f.add(g.feasible);
  f.add(g.enveloping);
  f.add(g.iterations);
  f.add(g.from_replan);
  f.add(g.refinement.evaluations);
}

std::uint64_t answers_hash(std::string& summary) {
  const std::vector<Polygon> fixtures = {
      testing::disc(60),        testing::half_disc(65), testing::rectangle(80, 70),
      testing::ellipse(70, 60), testing::triangle(70),  testing::rounded_square(50, 15)};
  Fnv f;
  for (const Polygon& poly : fixtures) {
    PlanParams params;  // the default of the commit the hash was taken at: every approach
    params.search.mode = SearchMode::kExhaustive;
    auto r = plan_grasp(poly, params, testing::thread_executor(2));
    EXPECT_TRUE(r.ok());
    if (!r.ok()) continue;
    Fnv one;
    for (const CurvePoint& c : r->curve) {
      for (Fnv* h : {&f, &one}) {
        h->add(c.approach_deg);
        h->add(c.q);
        h->add(c.q_robust);
        h->add(c.feasible);
        h->add(c.enveloping);
        h->add(c.iterations);
      }
    }
    add_grasp(f, r->best);
    for (const Grasp& g : r->alternatives) add_grasp(f, g);
    char buf[64];
    std::snprintf(buf, sizeof buf, " %016llx", static_cast<unsigned long long>(one.value()));
    summary += buf;
  }
  return f.value();
}

TEST(CurveHash, ObstacleFreeFixturesAreBitIdenticalToBefore) {
  std::string curves;
  const std::uint64_t h = answers_hash(curves);
  char got[32];
  std::snprintf(got, sizeof got, "%016llx", static_cast<unsigned long long>(h));
  EXPECT_STREQ(got, "073dce01c978ca14") << "per-fixture curve hashes:" << curves;
}

}  // namespace
}  // namespace grasp
