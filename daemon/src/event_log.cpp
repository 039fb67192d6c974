#include "rotorlab/daemon/event_log.hpp"

#include <spdlog/spdlog.h>

#include "rotorlab/common/time.hpp"

namespace rotorlab::daemon {

const char* SeverityName(Severity s) noexcept {
  switch (s) {
    case Severity::kInfo: return "info";
    case Severity::kWarning: return "warning";
    case Severity::kError: return "error";
  }
  return "info";
}

EventLog::EventLog(std::string rig, ipc::DdsWriter* writer) : rig_(std::move(rig)), writer_(writer), start_ns_(MonotonicNowNs()) {}

void EventLog::Report(Severity severity, std::string_view kind, uint64_t cycle, const std::string& message, std::string_view source) {
  const spdlog::level::level_enum level = severity == Severity::kError ? spdlog::level::err
                                          : severity == Severity::kWarning ? spdlog::level::warn
                                                                           : spdlog::level::info;
  if (cycle > 0) spdlog::log(level, "cycle {}: {}", cycle, message);
  else spdlog::log(level, "{}", message);
  rotorlab_msg_Event e{};
  ipc::CopyString(e.rig, rig_);
  e.cycle = cycle;
  e.t = NsToSeconds(MonotonicNowNs() - start_ns_.load());
  ipc::CopyString(e.severity, SeverityName(severity));
  ipc::CopyString(e.kind, std::string(kind));
  ipc::CopyString(e.source, std::string(source));
  ipc::CopyString(e.message, message);
  // Numbered and written under one lock, so that readers see the sequence in order.
  std::lock_guard lock(mutex_);
  e.seq = ++seq_;
  if (writer_ != nullptr) (void)writer_->Write(&e);
}

uint64_t EventLog::count() const {
  std::lock_guard lock(mutex_);
  return seq_;
}

}  // namespace rotorlab::daemon
