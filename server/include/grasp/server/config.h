#pragma once
/// graspd's configuration: command-line flags and GRASPD_* environment variables, one validation
/// point. A flag wins over its variable (--queue-depth 8 over GRASPD_QUEUE_DEPTH=4).

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace grasp::server {

enum class LogFormat { kText, kJson };

struct Config {
  std::string host = "127.0.0.1";
  int port = 8080;             ///< 0: any free port (logged, and printed on stdout)
  unsigned workers = 0;        ///< sweep threads; 0: hardware concurrency
  unsigned queue_depth = 0;    ///< sweeps queued + running; 0: 2 x workers
  unsigned client_sweeps = 0;  ///< sweeps one client address may hold; 0: no limit (429 past it)
  unsigned http_threads = 0;   ///< connection threads; 0: max(64, 2 x queue_depth + 8)
  unsigned http_queue = 256;   ///< accepted connections waiting for a thread
  unsigned client_connections = 0;  ///< open connections per client address; 0: no limit
  std::size_t cache_entries = 1024;
  std::size_t cache_bytes = 64u << 20;
  bool similar_cache = true;  ///< answer a part seen again from its similar cached grasps
  std::size_t max_body_bytes = 8u << 20;
  long deadline_ms = 10000;      ///< per request, unless it asks for another
  long max_deadline_ms = 60000;  ///< the most a request may ask for ("deadline_ms")
  std::size_t max_poses = 1000;  ///< poses of one evaluate request
  std::size_t max_vertices = 100000;
  std::int64_t max_image_pixels = 16'000'000;  ///< width x height of an image input (413 above)
  std::string api_token;                       ///< bearer token for /v1/*; empty: no auth
  LogFormat log_format = LogFormat::kText;
  std::string redis;  ///< redis://host[:port][/db]: the shared second cache level; empty: none
  long redis_ttl_s = 86400;                      ///< lifetime of a result in Redis (SET ... EX)
  std::size_t redis_max_value_bytes = 1u << 20;  ///< larger results are not written to Redis
  long redis_timeout_ms = 50;                    ///< every Redis connect and command
  /// Effective values after defaults that depend on others (workers, queue_depth, http_threads).
  Config resolved() const;
};

/// What parse_config found: a configuration, or --help / --version text, or an error message.
struct ParsedConfig {
  std::optional<Config> config;
  std::string output;  ///< help or version text (exit 0) when config is empty and error is empty
  std::string error;   ///< what is wrong and how to fix it (exit 2)
};

/// args: argv[1..]; env: the environment (only GRASPD_* names are read).
ParsedConfig parse_config(const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env);

/// The --help text, listing every flag, its variable and its default.
std::string help_text();

/// The process environment as a map (GRASPD_* only).
std::map<std::string, std::string> graspd_environment();

}  // namespace grasp::server
