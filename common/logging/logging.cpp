#include "rotorlab/common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <stdexcept>

namespace rotorlab::logging {

void Configure(const std::string& program, const Options& options) {
  const auto level = spdlog::level::from_str(options.level);
  if (level == spdlog::level::off && options.level != "off") throw std::invalid_argument("log level: expected trace, debug, info, warn or error");
  std::shared_ptr<spdlog::logger> logger;
  if (options.target == "journald") {
    // journald keeps its own time stamps and the identifier (SYSLOG_IDENTIFIER = program).
    logger = std::make_shared<spdlog::logger>(program, std::make_shared<spdlog::sinks::systemd_sink_mt>(program));
    logger->set_pattern("%v");
  } else if (options.target == "stderr") {
    logger = std::make_shared<spdlog::logger>(program, std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    logger->set_pattern("[%H:%M:%S.%e] [" + program + "] [%^%l%$] %v");
  } else {
    throw std::invalid_argument("log target: expected \"stderr\" or \"journald\", got \"" + options.target + "\"");
  }
  logger->set_level(level);
  spdlog::set_default_logger(logger);
}

bool RepeatLimiter::Allow(const std::string& kind, uint64_t* suppressed) {
  const auto now = std::chrono::steady_clock::now();
  State& s = states_[kind];
  if (s.sent == 0 || now - s.window_start >= window_) {
    s.window_start = now;
    s.sent = 0;
  }
  if (s.sent >= burst_) {
    ++s.suppressed;
    return false;
  }
  ++s.sent;
  *suppressed = s.suppressed;
  s.suppressed = 0;
  return true;
}

}  // namespace rotorlab::logging
