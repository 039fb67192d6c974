#pragma once
// Logging of the rotorlab programs (issue 8): spdlog to stderr (which journald captures under
// systemd) or straight to journald, the level from the deployment's [log] table unless the command
// line overrides it, and a limiter for messages that repeat. Never used on the RT thread.
// Not realtime-safe.

#include <chrono>
#include <cstdint>
#include <map>
#include <string>

namespace rotorlab::logging {

struct Options {
  std::string level = "info";     ///< trace | debug | info | warn | error
  std::string target = "stderr";  ///< stderr (journald when stderr is the journal) | journald
};

/// True if stderr is the journal stream systemd gave this process (JOURNAL_STREAM names it).
bool StderrIsJournal();

/// Replace the default logger of `program`. Target "stderr" logs to journald instead when stderr
/// is the journal (StderrIsJournal), so that the journal keeps each message's priority. @throws std::invalid_argument for an unknown level or target.
void Configure(const std::string& program, const Options& options);

/// At most `burst` messages of one kind per `window`; the rest are counted and reported with the
/// next message of that kind that passes ("(N similar messages suppressed)").
class RepeatLimiter {
 public:
  RepeatLimiter(int burst, std::chrono::steady_clock::duration window) : burst_(burst), window_(window) {}

  /// True if a message of `kind` may be logged now; *suppressed is then how many were dropped since.
  bool Allow(const std::string& kind, uint64_t* suppressed);

 private:
  struct State {
    std::chrono::steady_clock::time_point window_start{};
    int sent = 0;
    uint64_t suppressed = 0;
  };
  int burst_;
  std::chrono::steady_clock::duration window_;
  std::map<std::string, State> states_;
};

}  // namespace rotorlab::logging
