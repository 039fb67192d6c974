#pragma once
// rotorlab's messages in an MCAP file (docs/monitoring.md "Recordings"): a channel per rig and kind,
// /<rig>/state, /<rig>/status, /<rig>/event, /<rig>/command, /<rig>/command_reply and (an
// experiment's) /<rig>/true_output, JSON with a JSON Schema each: the topics and messages that
// `rotorlab web` serves live to Foxglove, so that a layout works on both. Not realtime-safe.

#include <map>
#include <string>
#include <utility>

#include "rotorlab/mcap/mcap.hpp"

namespace rotorlab::tools {

enum class RecordedKind : uint8_t { kState, kStatus, kEvent, kCommand, kCommandReply, kTrueOutput };

class McapRecording {
 public:
  /// @throws std::runtime_error naming the file.
  McapRecording(const std::string& path, mcap::Compression compression);
  /// The State channel's metadata, written when it is created: "outputs" and "inputs" as
  /// "az[rad],el[rad]" (what rotorlab plot and identify name the columns by).
  void SetLabels(const std::string& rig, const std::string& outputs, const std::string& inputs);
  /// One message; log and publish times in ns.
  void Write(const std::string& rig, RecordedKind kind, uint64_t log_time_ns, uint64_t publish_time_ns, const std::string& json);
  void Close() { writer_.Close(); }
  [[nodiscard]] uint64_t messages() const noexcept { return writer_.messages(); }

 private:
  mcap::Writer writer_;
  std::map<RecordedKind, uint16_t> schemas_;
  std::map<std::pair<std::string, RecordedKind>, uint16_t> channels_;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<std::string, std::pair<std::string, std::string>> labels_;
};

/// A Command and a CommandReply as the JSON the recording keeps (every field of the IDL's).
std::string CommandJson(const std::string& rig, const std::string& client, uint64_t id, const std::string& verb, const std::string& target,
                        const double* values, uint32_t n_values, double ramp_s, const std::string& text, int64_t issued_unix_ns, const std::string& topic);
std::string CommandReplyJson(const std::string& rig, const std::string& client, uint64_t id, int32_t result, const std::string& message,
                             uint64_t effective_cycle, const std::string& text);

}  // namespace rotorlab::tools
