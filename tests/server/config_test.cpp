#include "grasp/server/config.h"

#include <gtest/gtest.h>

#include <thread>

namespace grasp::server {
namespace {

ParsedConfig parse(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
  return parse_config(args, env);
}

TEST(Config, DefaultsMatchTheHelpText) {
  const ParsedConfig p = parse({});
  ASSERT_TRUE(p.config) << p.error;
  const Config& c = *p.config;
  EXPECT_EQ(c.host, "127.0.0.1");
  EXPECT_EQ(c.port, 8080);
  EXPECT_EQ(c.deadline_ms, 10000);
  EXPECT_EQ(c.max_deadline_ms, 60000);
  EXPECT_EQ(c.cache_entries, 1024u);
  EXPECT_EQ(c.cache_bytes, 64u << 20);
  EXPECT_EQ(c.max_body_bytes, 8u << 20);
  EXPECT_TRUE(c.api_token.empty());
  EXPECT_EQ(c.log_format, LogFormat::kText);
  const Config r = c.resolved();
  EXPECT_EQ(r.workers, std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(r.queue_depth, 2 * r.workers);
  EXPECT_EQ(r.http_threads, std::max(64u, 2 * r.queue_depth + 8));
}

TEST(Config, HelpListsEveryFlagWithItsVariableAndDefault) {
  const ParsedConfig p = parse({"--help"});
  EXPECT_FALSE(p.config);
  EXPECT_TRUE(p.error.empty());
  for (const char* flag :
       {"--host", "--port", "--workers", "--queue-depth", "--client-sweeps", "--http-threads",
        "--http-queue", "--client-connections", "--cache-entries", "--cache-bytes",
        "--max-body-bytes", "--deadline-ms", "--max-deadline-ms", "--max-poses", "--max-vertices",
        "--max-image-pixels", "--api-token", "--log-format"}) {
    EXPECT_NE(p.output.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(p.output.find("GRASPD_QUEUE_DEPTH"), std::string::npos);
  EXPECT_NE(p.output.find("GRASPD_MAX_IMAGE_PIXELS"), std::string::npos);
  EXPECT_NE(p.output.find("default: 16000000"), std::string::npos);
  EXPECT_NE(p.output.find("default: 8080"), std::string::npos);
  EXPECT_NE(p.output.find("default: 10000"), std::string::npos);
}

TEST(Config, FlagsInBothFormsAndSizeSuffixes) {
  const ParsedConfig p = parse({"--port", "0", "--workers=3", "--cache-bytes", "64M",
                                "--max-body-bytes=2K", "--log-format", "json", "--api-token=abc"});
  ASSERT_TRUE(p.config) << p.error;
  EXPECT_EQ(p.config->port, 0);
  EXPECT_EQ(p.config->workers, 3u);
  EXPECT_EQ(p.config->cache_bytes, 64u << 20);
  EXPECT_EQ(p.config->max_body_bytes, 2048u);
  EXPECT_EQ(p.config->log_format, LogFormat::kJson);
  EXPECT_EQ(p.config->api_token, "abc");
  EXPECT_EQ(p.config->resolved().queue_depth, 6u);
}

TEST(Config, EnvironmentVariablesAndFlagsOverrideThem) {
  const std::map<std::string, std::string> env = {{"GRASPD_QUEUE_DEPTH", "4"},
                                                  {"GRASPD_API_TOKEN", "from-env"},
                                                  {"GRASPD_PORT", "9000"},
                                                  {"GRASPD_URL", "x"}};
  ParsedConfig p = parse({}, env);
  ASSERT_TRUE(p.config) << p.error;
  EXPECT_EQ(p.config->queue_depth, 4u);
  EXPECT_EQ(p.config->api_token, "from-env");
  EXPECT_EQ(p.config->port, 9000);
  p = parse({"--port", "9001"}, env);
  ASSERT_TRUE(p.config);
  EXPECT_EQ(p.config->port, 9001);
}

TEST(Config, BadValuesAreRejectedWithTheFlagAndTheRule) {
  struct Case {
    std::vector<std::string> args;
    std::map<std::string, std::string> env;
    const char* says;
  };
  const Case cases[] = {
      {{"--port", "70000"}, {}, "--port must be in [0, 65535]"},
      {{"--port", "80a"}, {}, "--port expects a whole number"},
      {{"--workers", "0"}, {}, "--workers must be in [1, 256]"},
      {{"--queue-depth", "-1"}, {}, "--queue-depth expects a whole number"},
      {{"--cache-bytes", "12Q"}, {}, "--cache-bytes expects bytes"},
      {{"--log-format", "xml"}, {}, "--log-format must be text or json"},
      {{"--deadline-ms", "70000"}, {}, "must not exceed --max-deadline-ms"},
      {{"--max-body-bytes", "10"}, {}, "--max-body-bytes must be in [1024"},
      {{"--prot", "1"}, {}, "unknown flag --prot"},
      {{"--port"}, {}, "--port needs a value"},
      {{"serve"}, {}, "unexpected argument \"serve\""},
      {{"--host", ""}, {}, "--host must not be empty"},
      {{"--api-token", "a b"}, {}, "--api-token must not contain white space"},
      {{}, {{"GRASPD_WORKERS", "lots"}}, "GRASPD_WORKERS expects a whole number"},
  };
  for (const Case& c : cases) {
    const ParsedConfig p = parse(c.args, c.env);
    EXPECT_FALSE(p.config) << c.says;
    EXPECT_NE(p.error.find(c.says), std::string::npos) << "got: " << p.error;
  }
}

TEST(Config, MaxImagePixelsFromFlagAndEnvironment) {
  EXPECT_EQ(parse({}).config->max_image_pixels, 16'000'000);
  const ParsedConfig f = parse({"--max-image-pixels=1000"});
  ASSERT_TRUE(f.config) << f.error;
  EXPECT_EQ(f.config->max_image_pixels, 1000);
  const ParsedConfig e = parse({}, {{"GRASPD_MAX_IMAGE_PIXELS", "2000"}});
  ASSERT_TRUE(e.config) << e.error;
  EXPECT_EQ(e.config->max_image_pixels, 2000);
  EXPECT_FALSE(parse({"--max-image-pixels", "0"}).config);
}

TEST(Config, ClientConnectionsFromFlagAndEnvironment) {
  EXPECT_EQ(parse({}).config->client_connections, 0u);  // no limit unless asked
  const ParsedConfig f = parse({"--client-connections=16"});
  ASSERT_TRUE(f.config) << f.error;
  EXPECT_EQ(f.config->client_connections, 16u);
  const ParsedConfig e = parse({}, {{"GRASPD_CLIENT_CONNECTIONS", "8"}});
  ASSERT_TRUE(e.config) << e.error;
  EXPECT_EQ(e.config->client_connections, 8u);
  const ParsedConfig bad = parse({"--client-connections", "some"});
  EXPECT_FALSE(bad.config);
  EXPECT_NE(bad.error.find("--client-connections expects a whole number"), std::string::npos);
}

}  // namespace
}  // namespace grasp::server
