#pragma once
// CommandReply.result codes (docs/cli.md). Stable numbers: scripts compare against them.
#include <cstdint>

namespace rotorlab::daemon {

enum class CommandResult : int32_t {
  kOk = 0,
  kUnknownVerb = 1,  ///< the daemon does not know the verb
  kInvalid = 2,      ///< arguments out of range, wrong length, non-finite
  kRefused = 3,      ///< not allowed now (state) or by policy
  kTimeout = 4,      ///< the RT thread did not take it within 1 s
};

}  // namespace rotorlab::daemon
