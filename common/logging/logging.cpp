#include "rotorlab/common/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace rotorlab::logging {

bool StderrIsJournal() {
  // systemd sets JOURNAL_STREAM=<st_dev>:<st_ino> of the stream it connected stdout/stderr to;
  // a stderr that was redirected since is another file.
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(stream, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

void Configure(const std::string& program, const Options& options) {
  const auto level = spdlog::level::from_str(options.level);
  if (level == spdlog::level::off && options.level != "off") throw std::invalid_argument("log level: expected trace, debug, info, warn or error");
  std::shared_ptr<spdlog::logger> logger;
  // Under systemd, stderr is a journal stream: log to journald directly, so that each message keeps
  // its priority (journalctl -p warning) instead of all arriving at "info".
  const bool journald = options.target == "journald" || (options.target == "stderr" && StderrIsJournal());
  if (options.target != "journald" && options.target != "stderr") {
    throw std::invalid_argument("log target: expected \"stderr\" or \"journald\", got \"" + options.target + "\"");
  }
  if (journald) {
    // journald keeps its own time stamps and the identifier (SYSLOG_IDENTIFIER = program).
    logger = std::make_shared<spdlog::logger>(program, std::make_shared<spdlog::sinks::systemd_sink_mt>(program));
    logger->set_pattern("%v");
  } else {
    logger = std::make_shared<spdlog::logger>(program, std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
    logger->set_pattern("[%H:%M:%S.%e] [" + program + "] [%^%l%$] %v");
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
