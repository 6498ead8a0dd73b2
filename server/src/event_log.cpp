#include "event_log.h"

#include <spdlog/sinks/stdout_sinks.h>

#include "http_util.h"

namespace grasp::server::detail {

namespace {

/// A value as text for the text format: strings bare unless they hold spaces or quotes.
std::string text_value(const nlohmann::ordered_json& v) {
  const std::string quoted =
      v.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
  if (!v.is_string()) return quoted;
  const std::string& s = v.get_ref<const std::string&>();
  const bool bare = !s.empty() && s.find_first_of(" \t\"=\\") == std::string::npos &&
                    quoted.size() == s.size() + 2;  // nothing escaped or replaced
  return bare ? s : quoted;
}

}  // namespace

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

std::shared_ptr<spdlog::logger> make_stderr_logger(LogFormat format) {
  auto logger =
      std::make_shared<spdlog::logger>("graspd", std::make_shared<spdlog::sinks::stderr_sink_mt>());
  logger->set_pattern(format == LogFormat::kJson ? "%v" : "[%Y-%m-%dT%H:%M:%S.%e] [%l] %v");
  logger->flush_on(spdlog::level::info);
  return logger;
}

}  // namespace grasp::server::detail
