#include "event_log.h"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/sink.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>

namespace grasp::server::detail {

namespace {

/// A value as text for the text format: strings bare unless they hold spaces or quotes.
std::string text_value(const nlohmann::ordered_json& v) {
  std::string quoted = v.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  if (!v.is_string()) return quoted;
  const std::string& s = v.get_ref<const std::string&>();
  const bool bare = !s.empty() && s.find_first_of(" \t\"=\\") == std::string::npos &&
                    quoted.size() == s.size() + 2;  // nothing escaped or replaced
  return bare ? s : quoted;
}

/// Printable ASCII with nothing JSON escapes: quoting it is adding two quotes.
bool plain_ascii(std::string_view s) {
  for (const char c : s) {
    if (c < 0x20 || c > 0x7e || c == '"' || c == '\\') return false;
  }
  return true;
}

/// A value as in a JSON document (compact, invalid UTF-8 replaced), appended to out.
void append_json(std::string& out, const LogField& f) {
  if (const auto* s = std::get_if<std::string_view>(&f.value)) {
    if (plain_ascii(*s)) {
      out += '"';
      out += *s;
      out += '"';
    } else {
      out += nlohmann::ordered_json(std::string(*s))
                 .dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    }
  } else if (const auto* i = std::get_if<long long>(&f.value)) {
    out += std::to_string(*i);
  } else {
    out += nlohmann::ordered_json(std::get<double>(f.value)).dump();
  }
}

/// A value as text_value() writes it, appended to out.
void append_text(std::string& out, const LogField& f) {
  if (const auto* s = std::get_if<std::string_view>(&f.value)) {
    if (!s->empty() && plain_ascii(*s) && s->find_first_of(" =") == std::string_view::npos) {
      out += *s;
    } else {
      out += text_value(nlohmann::ordered_json(std::string(*s)));
    }
    return;
  }
  append_json(out, f);
}

}  // namespace

void EventLog::emit_flat(spdlog::level::level_enum level, std::string_view event,
                         std::initializer_list<LogField> fields) const {
  if (!logger_ || !logger_->should_log(level)) return;
  std::string text;
  text.reserve(256);
  if (format_ == LogFormat::kJson) {
    text += "{\"ts\":\"";
    text += utc_timestamp();
    text += "\",\"level\":\"";
    text += spdlog::level::to_string_view(level).data();
    text += "\",\"event\":";
    append_json(text, {"event", event});
    for (const LogField& f : fields) {
      text += ",\"";
      text += f.key;  // keys are identifiers written here, never input
      text += "\":";
      append_json(text, f);
    }
    text += '}';
  } else {
    text += event;
    for (const LogField& f : fields) {
      text += ' ';
      text += f.key;
      text += '=';
      append_text(text, f);
    }
  }
  logger_->log(level, "{}", text);
}

void EventLog::emit(spdlog::level::level_enum level, std::string_view event,
                    const nlohmann::ordered_json& fields) const {
  if (!logger_ || !logger_->should_log(level)) return;
  if (format_ == LogFormat::kJson) {
    nlohmann::ordered_json line = {{"ts", utc_timestamp()},
                                   {"level", spdlog::level::to_string_view(level).data()},
                                   {"event", event}};
    for (auto it = fields.begin(); it != fields.end(); ++it) line[it.key()] = it.value();
    logger_->log(level, "{}",
                 line.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    return;
  }
  std::string text(event);
  for (auto it = fields.begin(); it != fields.end(); ++it) {
    text += ' ';
    text += it.key();
    text += '=';
    text += text_value(it.value());
  }
  logger_->log(level, "{}", text);
}

namespace {

/// stderr without a lock around the write: each thread formats a line with its own copy of the
/// pattern formatter (which caches the time and is not thread-safe) and hands it to the kernel
/// in one write(2), whole (a pipe keeps lines up to PIPE_BUF apart; a file's writes are
/// serialised by the kernel). spdlog's stderr_sink_mt holds one mutex for the format, the
/// write and a flush: with many connection threads the access line of every request queued
/// there (docs/operations.md).
class StderrLineSink final : public spdlog::sinks::sink {
 public:
  StderrLineSink() { set_formatter(std::make_unique<spdlog::pattern_formatter>()); }

  void log(const spdlog::details::log_msg& msg) override {
    struct Local {
      std::uint64_t generation = 0;
      std::unique_ptr<spdlog::formatter> formatter;
      spdlog::memory_buf_t buffer;
    };
    thread_local Local local;
    const std::uint64_t generation = generation_.load(std::memory_order_acquire);
    if (local.generation != generation || !local.formatter) {
      const std::lock_guard<std::mutex> lock(mutex_);
      local.formatter = prototype_->clone();
      local.generation = generation_.load(std::memory_order_relaxed);
    }
    local.buffer.clear();
    local.formatter->format(msg, local.buffer);
    const char* p = local.buffer.data();
    std::size_t left = local.buffer.size();
    while (left > 0) {
      const ssize_t n = ::write(STDERR_FILENO, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;  // nowhere to log to: the line is dropped, the request is not
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  void flush() override {}  // nothing is buffered
  void set_pattern(const std::string& pattern) override {
    set_formatter(std::make_unique<spdlog::pattern_formatter>(pattern));
  }
  void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    prototype_ = std::move(formatter);
    // Process-wide: a thread's copy is never mistaken for another sink's at the same address.
    generation_.store(next_generation_.fetch_add(1) + 1, std::memory_order_release);
  }

 private:
  static inline std::atomic<std::uint64_t> next_generation_{0};
  std::mutex mutex_;  ///< guards prototype_ (taken once per thread and pattern)
  std::unique_ptr<spdlog::formatter> prototype_;
  std::atomic<std::uint64_t> generation_{0};
};

}  // namespace

std::shared_ptr<spdlog::logger> make_stderr_logger(LogFormat format) {
  auto logger = std::make_shared<spdlog::logger>("graspd", std::make_shared<StderrLineSink>());
  logger->set_pattern(format == LogFormat::kJson ? "%v" : "[%Y-%m-%dT%H:%M:%S.%e] [%l] %v");
  // No flush_on: StderrLineSink buffers nothing, each line is written as it is logged.
  return logger;
}

std::string utc_timestamp() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%.*s.%03dZ", static_cast<int>(n), buf, static_cast<int>(ms));
  return out;
}

}  // namespace grasp::server::detail
