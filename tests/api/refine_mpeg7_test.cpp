// The refinement against an independent random local search (tests/core/local_search.h) on a
// sample of MPEG-7 silhouettes read from ../shared/data/mpeg7 (skipped when absent): the outline
// the API plans from a picture, then the core search with its defaults but a 10 degree step.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "camera_capture.h"  // tests/support
#include "grasp/core/search.h"
#include "grasp/vision/image.h"
#include "local_search.h"
#include "shapes.h"

namespace grasp {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> sample(const fs::path& dir, std::size_t count) {
  const std::vector<fs::path> files = testing::list_silhouettes(dir);
  std::vector<fs::path> out;
  for (std::size_t k = 0; k < count && !files.empty(); ++k)
    out.push_back(files[std::min(files.size() - 1, k * files.size() / count + 7)]);
  return out;
}

TEST(RefineMpeg7, ARandomLocalSearchFindsLittleAboveTheRefinedAnswers) {
  const fs::path dir = GRASP_MPEG7_DIR;
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  std::vector<double> gains;
  double before = 0, after = 0;
  for (const fs::path& file : sample(dir, 8)) {
    SCOPED_TRACE(file.filename().string());
    std::ifstream in(file, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    vision::ImageOptions options;
    options.fit_mm = 60;
    auto object = vision::extract_object(bytes, "image/png", options);
    ASSERT_TRUE(object.ok());
    PlanParams pp;
    pp.search.step_deg = 10;
    auto planner = Planner::create(object->polygon_mm, pp);
    ASSERT_TRUE(planner.ok()) << planner.error().message;
    auto r = planner->search(testing::thread_executor(2));
    ASSERT_TRUE(r.ok());
    const Grasp& b = r->best;
    if (!b.refinement.refined) continue;  // no feasible, enveloping grasp to refine
    // A robust score pinned at 0 by the replans (docs/method.md) leaves nothing to compare: no
    // move of the pose changes the replans' term.
    if (b.q_robust <= 0) continue;
    before += b.refinement.q_robust_before;
    after += b.q_robust;
    // The replans cap q_robust and no move of this pose changes them (when the cap is not
    // visible, none is assumed: the local search may then find more, never less).
    const double own = planner->evaluate(b.pose).q_robust;
    const double cap = own > b.q_robust + 1e-12 ? b.q_robust : 1e9;
    const auto ls = testing::random_local_search(*planner, object->polygon_mm, b, cap, 400, 3);
    gains.push_back(ls.found / std::max(ls.start, 1e-9) - 1.0);
  }
  ASSERT_GE(gains.size(), 6u);
  std::sort(gains.begin(), gains.end());
  EXPECT_LE(gains[gains.size() / 2], 0.01);
  EXPECT_LE(gains.back(), 0.05);
  EXPECT_GT(after, before);  // and refinement raised the robust score of the sample
}

}  // namespace
}  // namespace grasp
