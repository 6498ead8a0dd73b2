// EventLog: the flat-field path (the access line of every request) writes exactly the line the
// JSON-object path writes for the same fields, in both log formats.
#include "event_log.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <regex>
#include <sstream>
#include <string>

namespace grasp::server::detail {
namespace {

struct Captured {
  std::ostringstream out;
  EventLog log;
  explicit Captured(LogFormat format)
      : log(format, [this] {
          auto logger = std::make_shared<spdlog::logger>(
              "test", std::make_shared<spdlog::sinks::ostream_sink_st>(out));
          logger->set_pattern("%v");
          return logger;
        }()) {}
  std::string take() {
    std::string s = out.str();
    out.str("");
    return s;
  }
};

/// The line without its timestamp (the two paths run a moment apart).
std::string without_ts(const std::string& line) {
  return std::regex_replace(line, std::regex(R"("ts":"[^"]*")"), R"("ts":"")");
}

// Values that take every branch: bare and quoted strings (space, '=', quote, backslash, tab,
// newline, UTF-8, invalid UTF-8, empty), integers and doubles (whole, fractional, negative, tiny).
const std::string kStrings[] = {"hit",         "/v1/grasps",  "a b",       "k=v",
                                "say \"x\"",   "back\\slash", "tab\there", "line\nfeed",
                                "caf\xc3\xa9", "bad\xff",     "",          "-"};
const double kDoubles[] = {0.0, 1.0, 0.77, 12.5, -3.25, 1e-7, 123456.78};
const long long kInts[] = {0, 200, -1, 47322, 9007199254740993LL};

TEST(EventLog, FlatFieldsWriteTheSameLineAsAJsonObject) {
  for (const LogFormat format : {LogFormat::kText, LogFormat::kJson}) {
    Captured c(format);
    for (const std::string& s : kStrings) {
      for (const double d : kDoubles) {
        for (const long long i : kInts) {
          c.log.info("access", nlohmann::ordered_json{{"text", s}, {"ms", d}, {"n", i}});
          const std::string from_json = c.take();
          c.log.info_flat("access", {{"text", s}, {"ms", d}, {"n", i}});
          const std::string flat = c.take();
          ASSERT_FALSE(flat.empty());
          EXPECT_EQ(without_ts(flat), without_ts(from_json))
              << "format " << static_cast<int>(format) << ", string \"" << s << "\", " << d << ", "
              << i;
        }
      }
    }
  }
}

TEST(EventLog, JsonFlatLineIsOneJsonObjectWithTheFieldsInOrder) {
  Captured c(LogFormat::kJson);
  c.log.info_flat("access", {{"route", "/v1/grasps"}, {"status", 200LL}, {"ms", 0.5}});
  const std::string line = c.take();
  const auto parsed = nlohmann::ordered_json::parse(line);
  ASSERT_TRUE(parsed.is_object());
  std::string keys;
  for (auto it = parsed.begin(); it != parsed.end(); ++it) keys += it.key() + ",";
  EXPECT_EQ(keys, "ts,level,event,route,status,ms,");
  EXPECT_EQ(parsed["level"], "info");
  EXPECT_EQ(parsed["status"], 200);
  EXPECT_DOUBLE_EQ(parsed["ms"].get<double>(), 0.5);
}

TEST(EventLog, TextFlatLineQuotesOnlyWhatNeedsIt) {
  Captured c(LogFormat::kText);
  c.log.info_flat("access", {{"path", "/v1/grasps"}, {"agent", "curl 8"}, {"cache", ""}});
  EXPECT_EQ(c.take(), "access path=/v1/grasps agent=\"curl 8\" cache=\"\"\n");
}

}  // namespace
}  // namespace grasp::server::detail
