#pragma once
// The command protocol's one table (docs/cli.md): every verb a rig understands, its name on the
// wire, the role that may send it (which is the DDS topic it travels on: DDS Security grants
// per topic), what it names and what values it carries. The daemon's handlers, the CLI, the web
// bridge, the validator and the DDS command reader all read this table; nothing else compares
// verb strings.
//
// Realtime-safe: everything here (constexpr tables and lookups, no allocation).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace rotorlab::protocol {

enum class Verb : uint8_t { kSwap, kShadow, kReference, kParams, kParamsRollback, kReset, kStop, kTimingReset, kExcite };
inline constexpr size_t kVerbCount = 9;

/// Who may send a verb. Each role has its own command topic; the supervisor may also send the
/// operator's verbs (on its own topic), and everyone may send stop.
enum class Role : uint8_t { kOperator, kSupervisor, kAnyone };

/// What a verb names: a configured controller (required, optional: the active one) or nothing.
enum class TargetKind : uint8_t { kNone, kController, kControllerOrActive };

/// What the values of a command are.
enum class ValuesKind : uint8_t {
  kNone,          ///< no values
  kShadowCycles,  ///< at most one: the shadow phase in cycles (default: the verb's)
  kPerReference,  ///< exactly one per reference of the rig, inside its envelope
};

/// What the text of a command is.
enum class TextKind : uint8_t {
  kNone,
  kKeyValues,   ///< "key=value" lines (params)
  kExcitation,  ///< [[excitation]] tables in TOML (excite; docs/identification.md); empty: cancel
};

struct VerbInfo {
  Verb verb;
  std::string_view name;  ///< on the wire (DDS Command.verb, the local socket, the web bridge)
  Role role;
  TargetKind target;
  ValuesKind values;
  TextKind text;                    ///< what its text carries
  double default_shadow_cycles;     ///< kShadowCycles: without a value
};

/// In the order of Verb: kVerbTable[static_cast<size_t>(v)].verb == v (checked at compile time).
inline constexpr std::array<VerbInfo, kVerbCount> kVerbTable{{
    {Verb::kSwap, "swap", Role::kSupervisor, TargetKind::kController, ValuesKind::kShadowCycles, TextKind::kNone, 0.0},
    {Verb::kShadow, "shadow", Role::kSupervisor, TargetKind::kController, ValuesKind::kShadowCycles, TextKind::kNone, 1000.0},
    {Verb::kReference, "reference", Role::kOperator, TargetKind::kNone, ValuesKind::kPerReference, TextKind::kNone, 0.0},
    {Verb::kParams, "params", Role::kOperator, TargetKind::kControllerOrActive, ValuesKind::kNone, TextKind::kKeyValues, 0.0},
    {Verb::kParamsRollback, "params_rollback", Role::kOperator, TargetKind::kControllerOrActive, ValuesKind::kNone, TextKind::kNone, 0.0},
    {Verb::kReset, "reset", Role::kSupervisor, TargetKind::kNone, ValuesKind::kNone, TextKind::kNone, 0.0},
    {Verb::kStop, "stop", Role::kAnyone, TargetKind::kNone, ValuesKind::kNone, TextKind::kNone, 0.0},
    {Verb::kTimingReset, "timing_reset", Role::kOperator, TargetKind::kNone, ValuesKind::kNone, TextKind::kNone, 0.0},
    {Verb::kExcite, "excite", Role::kOperator, TargetKind::kNone, ValuesKind::kNone, TextKind::kExcitation, 0.0},
}};

constexpr bool TableInVerbOrder() {
  for (size_t i = 0; i < kVerbTable.size(); ++i) {
    if (static_cast<size_t>(kVerbTable[i].verb) != i) return false;
  }
  return true;
}
static_assert(TableInVerbOrder(), "kVerbTable must list the verbs in the order of enum Verb");

constexpr const VerbInfo& Info(Verb v) noexcept { return kVerbTable[static_cast<size_t>(v)]; }
constexpr std::string_view VerbName(Verb v) noexcept { return Info(v).name; }
/// The verb of a wire name; nullopt for anything else.
constexpr std::optional<Verb> ParseVerb(std::string_view name) noexcept {
  for (const auto& info : kVerbTable) {
    if (info.name == name) return info.verb;
  }
  return std::nullopt;
}

/// The command topics, one per role (docs/security.md).
inline constexpr const char* kOperatorCommandTopic = "rotorlab_Command";
inline constexpr const char* kSupervisorCommandTopic = "rotorlab_Command_supervisor";
inline constexpr const char* kStopCommandTopic = "rotorlab_Command_stop";
inline constexpr std::array<const char*, 3> kCommandTopics{kOperatorCommandTopic, kSupervisorCommandTopic, kStopCommandTopic};

constexpr const char* CommandTopic(Role role) noexcept {
  switch (role) {
    case Role::kOperator: return kOperatorCommandTopic;
    case Role::kSupervisor: return kSupervisorCommandTopic;
    case Role::kAnyone: return kStopCommandTopic;
  }
  return kOperatorCommandTopic;
}
/// The topic a verb is sent on.
constexpr const char* CommandTopicFor(Verb v) noexcept { return CommandTopic(Info(v).role); }
/// May `v` arrive on `topic`? Stop on any; the supervisor's topic carries every verb; the
/// operator's only the operator's.
constexpr bool AllowedOn(Verb v, std::string_view topic) noexcept {
  if (Info(v).role == Role::kAnyone) return true;
  if (topic == kSupervisorCommandTopic) return true;
  return topic == CommandTopicFor(v);
}

/// The USER_DATA of a daemon's command readers and its reply writer: "rotorlab.rig=NAME". A client
/// sends only once the endpoints of the rig it addresses are matched, not those of any rig: on a
/// domain with two rigs, the other rig's reader may be discovered first (a reliable, volatile
/// write reaches only the readers matched when it is written). Not realtime-safe (allocates).
inline std::string RigEndpointTag(std::string_view rig) { return "rotorlab.rig=" + std::string(rig); }
/// The USER_DATA of a client's reply reader: "rotorlab.client=HOST:PID:TOOL", the client name of
/// its commands up to any "/on-behalf-of" suffix. The daemon's reply writer learns of a new
/// client's reader on its own schedule (discovery is two independent halves): a reply written
/// before then would never reach it, so the daemon writes it again once that reader is matched.
/// Not realtime-safe (allocates).
inline std::string ClientEndpointTag(std::string_view client) {
  return "rotorlab.client=" + std::string(client.substr(0, client.find('/')));
}

}  // namespace rotorlab::protocol
