#pragma once
// A command to a rig as the daemon's command service receives it, its outcome and the result
// codes, and what a command must be before the daemon acts on it (issue 10): the checks that need
// only the deployment, not the running rig: a controller name that is a configured
// controller (never a path), values of the right count, finite and inside the envelope, a
// bounded ramp and shadow, parseable parameters; and freshness: a command older than
// commands.max_age_s (or from that far in the future), or one seen before, is refused.
//
// Not realtime-safe (strings); the command thread's. Depends on config/ and common/ only, so that
// the fuzz targets (tests/fuzz/) build it alone, and the CLI and the web bridge use it without the
// daemon.

#include <cstdint>
#include <deque>
#include <optional>
#include <set>
#include <string_view>
#include <string>
#include <utility>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/protocol/verbs.hpp"

namespace rotorlab::protocol {

/// CommandReply.result codes (docs/cli.md). Stable numbers: scripts compare against them.
enum class CommandResult : int32_t {
  kOk = 0,
  kUnknownVerb = 1,  ///< the daemon does not know the verb
  kInvalid = 2,      ///< arguments out of range, wrong length, non-finite
  kRefused = 3,      ///< not allowed now (state) or by policy
  kTimeout = 4,      ///< the RT thread did not take it within 1 s
};

/// A command as it arrives (a DDS Command's fields, a local socket's line), its verb still a name.
struct WireCommand {
  std::string verb;
  std::string target;
  std::vector<double> values;
  double ramp_s = 0.0;
  std::string text;
};

/// A command with a known verb, as the daemon's command service takes it (decoded from a
/// WireCommand, or built in-process by SIGHUP's reload and by tests).
struct CommandRequest {
  Verb verb = Verb::kStop;
  std::string target;  ///< controller name (Info(verb).target)
  std::vector<double> values;
  double ramp_s = 0.0;
  std::string text;    ///< params: "key=value" lines
  /// params: the whole parameter set, replacing the current one (SIGHUP's reload) instead of text.
  std::optional<std::vector<Setting>> replace_params;
};

struct CommandOutcome {
  CommandResult result = CommandResult::kOk;
  std::string message;
  uint64_t effective_cycle = 0;  ///< the cycle at which it took effect (0: not applied)
  std::string text;              ///< JSON payload (params, shadow statistics)
};

/// The request of a wire command; nullopt and *refusal (kUnknownVerb) if its verb is not one.
std::optional<CommandRequest> Decode(const WireCommand& wire, CommandOutcome* refusal);

/// The refusal of a command whose verb is not in kVerbTable (`name` as it arrived).
CommandOutcome UnknownVerb(std::string_view name);
/// "swap, shadow, …": the verbs, for messages.
std::string KnownVerbs();

/// nullopt if the command may go on; else the refusal (kInvalid) with its reason.
/// `n_outputs`: the plant's.
std::optional<CommandOutcome> ValidateCommand(const CommandRequest& request, const config::Deployment& deployment, size_t n_outputs);

/// A swap's or shadow's phase in cycles: its value, or the verb's default.
double ShadowCycles(const CommandRequest& request) noexcept;

/// "key=value" lines (or ';'-separated) into settings: true/false, numbers, "a,b,c" or "[a,b,c]"
/// arrays (brackets write an array of one: "[0.5]"), text.
/// @throws std::invalid_argument with the reason.
std::vector<Setting> ParseSets(const std::string& text);

/// Refuses a command whose (client, id) it has seen within max_age_s, and one stamped more than
/// max_age_s from the receiver's clock (either way: a replay, or a clock too far off to trust).
/// Remembers at most `capacity` commands; beyond that it refuses until old ones age out (a flood).
class ReplayGuard {
 public:
  explicit ReplayGuard(double max_age_s, size_t capacity = 65536) : max_age_ns_(static_cast<int64_t>(max_age_s * 1e9)), capacity_(capacity) {}
  /// issued_unix_ns: the sender's CLOCK_REALTIME stamp (0: none); now_unix_ns: the receiver's.
  std::optional<CommandOutcome> Check(const std::string& client, uint64_t id, int64_t issued_unix_ns, int64_t now_unix_ns);
  [[nodiscard]] size_t remembered() const noexcept { return seen_.size(); }

 private:
  int64_t max_age_ns_;
  size_t capacity_;
  std::set<std::pair<std::string, uint64_t>> seen_;
  std::deque<std::pair<int64_t, std::pair<std::string, uint64_t>>> by_time_;  // (received, key), oldest first
};

}  // namespace rotorlab::protocol
