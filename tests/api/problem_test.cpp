// The problem catalogue (api/src/problem.cpp): one entry per slug graspd answers with, the home
// of each title and status, and the type URIs that point at graspd's /problems pages.
#include "grasp/api/problem.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace grasp::api {
namespace {

TEST(ProblemCatalogue, SlugsAreUniqueAndEveryEntryIsComplete) {
  std::set<std::string_view> seen;
  for (const ProblemType& t : problem_types()) {
    SCOPED_TRACE(std::string(t.slug));
    EXPECT_TRUE(seen.insert(t.slug).second) << "slug listed twice";
    EXPECT_GE(t.status, 400);
    EXPECT_LE(t.status, 599);
    EXPECT_FALSE(t.title.empty());
    EXPECT_GT(t.description.size(), 40u) << "the page says when and what to do";
    EXPECT_EQ(t.slug.find_first_not_of("abcdefghijklmnopqrstuvwxyz-"), std::string_view::npos);
    EXPECT_EQ(find_problem_type(t.slug), &t);
  }
  EXPECT_EQ(find_problem_type("no-such-problem"), nullptr);
}

TEST(ProblemCatalogue, MakeProblemTakesTheTitleAndARelativeTypeUri) {
  for (const ProblemType& t : problem_types()) {
    const Problem p = make_problem(t.status, t.slug, "what to fix");
    EXPECT_EQ(p.type, "/problems/" + std::string(t.slug));
    EXPECT_EQ(p.title, t.title);
    EXPECT_EQ(problem_slug(p), t.slug);
    EXPECT_EQ(to_json(p)["type"], p.type);
  }
}

TEST(ProblemCatalogue, EveryCoreErrorCodeHasItsEntryAndStatus) {
  for (const ErrorCode code :
       {ErrorCode::kInvalidArgument, ErrorCode::kDegenerateObject, ErrorCode::kObjectTooLarge,
        ErrorCode::kObjectTooSmall, ErrorCode::kCancelled}) {
    const std::string slug = problem_slug(code);
    const ProblemType* t = find_problem_type(slug);
    ASSERT_NE(t, nullptr) << slug;
    EXPECT_EQ(t->status, http_status(code)) << slug;
  }
}

}  // namespace
}  // namespace grasp::api
