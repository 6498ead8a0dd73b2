#pragma once
// Structured log lines through spdlog: text ("event key=value ...") or one JSON object a line.

#include <spdlog/spdlog.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string_view>

#include "grasp/server/config.h"

namespace grasp::server::detail {

class EventLog {
 public:
  EventLog(LogFormat format, std::shared_ptr<spdlog::logger> logger)
      : format_(format), logger_(std::move(logger)) {}
  void info(std::string_view event, const nlohmann::ordered_json& fields) const {
    emit(spdlog::level::info, event, fields);
  }
  void warn(std::string_view event, const nlohmann::ordered_json& fields) const {
    emit(spdlog::level::warn, event, fields);
  }
  void error(std::string_view event, const nlohmann::ordered_json& fields) const {
    emit(spdlog::level::err, event, fields);
  }
  void emit(spdlog::level::level_enum level, std::string_view event,
            const nlohmann::ordered_json& fields) const;

 private:
  LogFormat format_;
  std::shared_ptr<spdlog::logger> logger_;
};

/// The process logger: stderr, pattern by format (JSON lines carry their own timestamp).
std::shared_ptr<spdlog::logger> make_stderr_logger(LogFormat format);

}  // namespace grasp::server::detail
