#include "grasp/server/config.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <thread>

#include "redis_cache.h"

extern char** environ;

namespace grasp::server {
namespace {

using Setter = std::function<std::string(Config&, const std::string&)>;  // "" when ok

struct Option {
  const char* flag;  ///< without "--"
  const char* meaning;
  const char* fallback;  ///< default, as shown by --help
  Setter set;
};

std::string env_name(const char* flag) {
  std::string out = "GRASPD_";
  for (const char* c = flag; *c; ++c) out += *c == '-' ? '_' : static_cast<char>(std::toupper(*c));
  return out;
}

/// Whole-string unsigned integer in [lo, hi].
template <typename T>
std::string parse_uint(const std::string& text, T lo, T hi, T& out) {
  unsigned long long v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    return "expects a whole number, got \"" + text + "\"";
  if (v < static_cast<unsigned long long>(lo) || v > static_cast<unsigned long long>(hi)) {
    return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + text;
  }
  out = static_cast<T>(v);
  return {};
}

/// A size in bytes with an optional K, M or G suffix (powers of 1024).
std::string parse_bytes(const std::string& text, std::size_t lo, std::size_t hi, std::size_t& out) {
  std::string digits = text;
  unsigned long long scale = 1;
  if (!digits.empty()) {
    switch (std::toupper(static_cast<unsigned char>(digits.back()))) {
      case 'K':
        scale = 1ull << 10;
        break;
      case 'M':
        scale = 1ull << 20;
        break;
      case 'G':
        scale = 1ull << 30;
        break;
      default:
        break;
    }
    if (scale != 1) digits.pop_back();
  }
  unsigned long long v = 0;
  const char* end = digits.data() + digits.size();
  const auto r = std::from_chars(digits.data(), end, v);
  if (digits.empty() || r.ec != std::errc() || r.ptr != end) {
    return "expects bytes (a whole number, optionally with K, M or G), got \"" + text + "\"";
  }
  if (v > std::numeric_limits<unsigned long long>::max() / scale) return "is too large: " + text;
  v *= scale;
  if (v < lo || v > hi) {
    return "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] bytes, got " + text;
  }
  out = static_cast<std::size_t>(v);
  return {};
}

/// Where graspd listens and how many threads and sweeps it runs.
std::vector<Option> listen_options() {
  return {
      {"host", "address to listen on (IPv4 or IPv6 literal, or a host name)", "127.0.0.1",
       [](Config& c, const std::string& v) -> std::string {
         if (v.empty()) return "must not be empty";
         c.host = v;
         return {};
       }},
      {"port",
       "TCP port; 0 picks a free one (printed as \"graspd listening on HOST:PORT\"; then \"graspd "
       "ready\" once it is)",
       "8080", [](Config& c, const std::string& v) { return parse_uint(v, 0, 65535, c.port); }},
      {"workers", "sweep worker threads (one request's approach angles are spread over them)",
       "hardware concurrency",
       [](Config& c, const std::string& v) { return parse_uint(v, 1u, 256u, c.workers); }},
      {"queue-depth", "sweeps queued + running; past it 503 + Retry-After at once", "2 x workers",
       [](Config& c, const std::string& v) { return parse_uint(v, 1u, 100000u, c.queue_depth); }},
      {"client-sweeps",
       "sweeps one client address may hold queued + running, past it 429; 0: no limit", "0",
       [](Config& c, const std::string& v) { return parse_uint(v, 0u, 100000u, c.client_sweeps); }},
      {"http-threads",
       "HTTP connection threads (a connection holds one while it is served; an idle keep-alive "
       "one gives it back when they run short)",
       "max(64, 2 x queue-depth + 8)",
       [](Config& c, const std::string& v) { return parse_uint(v, 2u, 4096u, c.http_threads); }},
      {"http-queue", "connections waiting for an HTTP thread (then accepting pauses)", "256",
       [](Config& c, const std::string& v) { return parse_uint(v, 1u, 1000000u, c.http_queue); }},
      {"client-connections",
       "open connections one client address may hold; one past it gets 429 and is closed; 0: no "
       "limit (behind a proxy every connection comes from the proxy's address)",
       "0",
       [](Config& c, const std::string& v) {
         return parse_uint(v, 0u, 1000000u, c.client_connections);
       }},
  };
}

/// The results cache.
std::vector<Option> cache_options() {
  return {
      {"cache-entries", "results kept in the cache (LRU)", "1024",
       [](Config& c, const std::string& v) {
         return parse_uint<std::size_t>(v, 0, std::size_t{1} << 32, c.cache_entries);
       }},
      {"cache-bytes",
       "bytes of results kept in the cache, 2.25 x each text: text, answer body, gzipped body (K, "
       "M, G suffixes)",
       "64M",
       [](Config& c, const std::string& v) {
         return parse_bytes(v, 0, std::size_t{1} << 40, c.cache_bytes);
       }},
      {"similar-cache",
       "on: a part seen again (moved, turned, a slightly different edge) is answered from its "
       "cached grasps re-verified on the new outline; off: exact hits only",
       "on",
       [](Config& c, const std::string& v) -> std::string {
         if (v == "on") {
           c.similar_cache = true;
         } else if (v == "off") {
           c.similar_cache = false;
         } else {
           return "must be on or off, got \"" + v + "\"";
         }
         return {};
       }},
  };
}

/// Limits of one request, authentication and logs.
std::vector<Option> limit_options() {
  return {
      {"max-body-bytes", "largest request body; larger ones get 413 before they are read", "8M",
       [](Config& c, const std::string& v) {
         return parse_bytes(v, 1024, std::size_t{1} << 31, c.max_body_bytes);
       }},
      {"deadline-ms", "deadline of a request that names none (ms); past it 503", "10000",
       [](Config& c, const std::string& v) { return parse_uint(v, 1L, 3600000L, c.deadline_ms); }},
      {"max-deadline-ms", "the largest \"deadline_ms\" a request may ask for", "60000",
       [](Config& c, const std::string& v) {
         return parse_uint(v, 1L, 3600000L, c.max_deadline_ms);
       }},
      {"max-poses", "poses of one evaluate request", "1000",
       [](Config& c, const std::string& v) {
         return parse_uint<std::size_t>(v, 1, 1000000, c.max_poses);
       }},
      {"max-vertices", "vertices of one object polygon", "100000",
       [](Config& c, const std::string& v) {
         return parse_uint<std::size_t>(v, 3, 10000000, c.max_vertices);
       }},
      {"max-image-pixels", "width x height of an image input; larger ones get 413 before decoding",
       "16000000",
       [](Config& c, const std::string& v) {
         return parse_uint<std::int64_t>(v, 1, 2147483647, c.max_image_pixels);
       }},
      {"api-token", "bearer token required on /v1/* (Authorization: Bearer TOKEN)", "none: no auth",
       [](Config& c, const std::string& v) -> std::string {
         if (v.find_first_of(" \t\r\n") != std::string::npos) return "must not contain white space";
         c.api_token = v;
         return {};
       }},
      {"log-format", "access and server log format: text or json", "text",
       [](Config& c, const std::string& v) -> std::string {
         if (v == "text") {
           c.log_format = LogFormat::kText;
         } else if (v == "json") {
           c.log_format = LogFormat::kJson;
         } else {
           return "must be text or json, got \"" + v + "\"";
         }
         return {};
       }},
  };
}

/// The shared second cache level.
std::vector<Option> redis_options() {
  return {
      {"redis",
       "redis://host[:port][/db]: share results with other replicas through Redis, a second "
       "level behind the local cache",
       "none: local cache only",
       [](Config& c, const std::string& v) -> std::string {
         std::string error;
         if (!v.empty() && !parse_redis_url(v, &error)) return error;
         c.redis = v;
         return {};
       }},
      {"redis-ttl", "seconds a result lives in Redis", "86400 (1 day)",
       [](Config& c, const std::string& v) {
         return parse_uint(v, 1L, 365L * 86400, c.redis_ttl_s);
       }},
      {"redis-max-value-bytes", "largest result written to Redis (K, M, G suffixes)", "1M",
       [](Config& c, const std::string& v) {
         return parse_bytes(v, 1024, std::size_t{512} << 20, c.redis_max_value_bytes);
       }},
      {"redis-timeout-ms",
       "timeout of every Redis connect and command (ms); past it the request goes on without "
       "Redis",
       "50",
       [](Config& c, const std::string& v) { return parse_uint(v, 1L, 50L, c.redis_timeout_ms); }},
  };
}

const std::vector<Option>& options() {
  static const std::vector<Option> table = [] {
    std::vector<Option> all;
    for (auto group : {listen_options, cache_options, limit_options, redis_options}) {
      std::vector<Option> some = group();
      all.insert(all.end(), std::make_move_iterator(some.begin()),
                 std::make_move_iterator(some.end()));
    }
    return all;
  }();
  return table;
}

/// graspd's command line, read by CLI11: the flag names, "--flag VALUE" and "--flag=VALUE", a
/// missing value, an unknown flag or a stray argument, --help and --version. CLI11 hands each
/// value over as text; the table's setter converts and checks it, not a CLI11 validator, because
/// the same setter serves the GRASPD_* variable, which parse_config takes as a map (the tests
/// inject it; CLI11 2.1's `envname` reads getenv), and its message names the flag or the variable
/// with the rule ("--port must be in [0, 65535]", "GRASPD_WORKERS expects a whole number").
/// CLI11's own size parser (AsSizeValue) would also take "64MB" or "64 kb", which graspd never did.
struct CommandLine {
  CLI::App app{"plans enveloping grasps of planar objects over HTTP", "graspd"};
  std::vector<std::string> values;  ///< per options() entry, when given
  std::vector<CLI::Option*> flags;  ///< per options() entry

  CommandLine() : values(options().size()) {
    app.set_help_flag("-h,--help", "this text");
    app.set_version_flag("--version", "graspd " GRASPD_VERSION, "the version");
    app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    for (std::size_t k = 0; k < options().size(); ++k) {
      const Option& o = options()[k];
      flags.push_back(app.add_option(std::string("--") + o.flag, values[k], o.meaning)
                          ->default_str(o.fallback)
                          ->type_name("VALUE"));
    }
  }

  /// Reads args (argv[1..]): "" when they are well formed; --help and --version set `output`.
  std::string parse(const std::vector<std::string>& args, std::string& output) {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 pops from the back
    try {
      app.parse(reversed);
    } catch (const CLI::CallForHelp&) {
      output = help_text();
    } catch (const CLI::CallForVersion& e) {
      output = std::string(e.what()) + "\n";
    } catch (const CLI::ExtrasError&) {
      return stray(app.remaining().empty() ? std::string() : app.remaining().front());
    } catch (const CLI::ArgumentMismatch& e) {
      // CLI11's text is "--port: 1 required VALUE missing": name the flag and its default.
      std::string what = e.what();
      const std::string name = what.substr(0, what.find(':'));
      for (std::size_t k = 0; k < flags.size(); ++k) {
        if (flags[k]->get_name() == name)
          return name + " needs a value (default: " + options()[k].fallback + ")";
      }
      return what;
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    return {};
  }

  /// The message for the first argument CLI11 did not take.
  static std::string stray(const std::string& arg) {
    if (arg.rfind("--", 0) != 0)
      return "unexpected argument \"" + arg + "\": graspd takes only --flags (see --help)";
    return "unknown flag " + arg.substr(0, arg.find('=')) + " (see --help for the list)";
  }
};

std::string validate(const Config& c) {
  if (c.deadline_ms > c.max_deadline_ms) {
    return "--deadline-ms (" + std::to_string(c.deadline_ms) +
           ") must not exceed --max-deadline-ms (" + std::to_string(c.max_deadline_ms) + ")";
  }
  return {};
}

}  // namespace

Config Config::resolved() const {
  Config c = *this;
  if (c.workers == 0) c.workers = std::max(1u, std::thread::hardware_concurrency());
  if (c.queue_depth == 0) c.queue_depth = 2 * c.workers;
  if (c.http_threads == 0) c.http_threads = std::max(64u, 2 * c.queue_depth + 8);
  return c;
}

ParsedConfig parse_config(const std::vector<std::string>& args,
                          const std::map<std::string, std::string>& env) {
  ParsedConfig out;
  Config c;
  // Environment first, so flags override it.
  for (const Option& o : options()) {
    const auto it = env.find(env_name(o.flag));
    if (it == env.end()) continue;
    if (std::string e = o.set(c, it->second); !e.empty()) {
      out.error = env_name(o.flag) + " " + e;
      return out;
    }
  }
  CommandLine cli;
  if (std::string e = cli.parse(args, out.output); !e.empty() || !out.output.empty()) {
    out.error = e;
    return out;
  }
  for (std::size_t k = 0; k < options().size(); ++k) {
    if (cli.flags[k]->count() == 0) continue;
    const Option& o = options()[k];
    if (std::string e = o.set(c, cli.values[k]); !e.empty()) {
      out.error = std::string("--") + o.flag + " " + e;
      return out;
    }
  }
  if (std::string e = validate(c); !e.empty()) {
    out.error = e;
    return out;
  }
  out.config = c;
  return out;
}

std::string help_text() {
  const CommandLine cli;
  std::ostringstream s;
  s << "graspd " GRASPD_VERSION " -- " << cli.app.get_description() << "\n\n"
    << "Usage: graspd [--flag VALUE | --flag=VALUE]...\n\n"
    << "Every flag may also be given as an environment variable (a flag wins):\n\n";
  for (std::size_t k = 0; k < options().size(); ++k) {
    const CLI::Option& flag = *cli.flags[k];
    s << "  " << flag.get_name() << "  (" << env_name(options()[k].flag) << ")\n"
      << "      " << flag.get_description() << "\n"
      << "      default: " << flag.get_default_str() << "\n";
  }
  s << "\n  --help     this text\n  --version  the version\n\n"
    << "Endpoints: GET / lists them; GET /openapi.json describes them. Docs: docs/api.md.\n"
    << "Exit status: 0 after SIGTERM/SIGINT (in-flight requests finish), 1 when the port cannot\n"
    << "be bound, 2 for a bad flag or variable.\n";
  return s.str();
}

std::map<std::string, std::string> graspd_environment() {
  std::map<std::string, std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    if (entry.rfind("GRASPD_", 0) != 0) continue;
    const auto eq = entry.find('=');
    if (eq == std::string::npos) continue;
    env[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  return env;
}

}  // namespace grasp::server
