#pragma once
// A check in a process of its own: rotorlab-preflight, whose malloc and lock definitions count
// what a plugin's update does and which a plugin may take down. `rotorlab controller check` and
// the daemon's swap preflight both run it so; this is how either reads the way it ended.
// Not realtime-safe.

#include <string>
#include <vector>

namespace rotorlab::preflight {

/// The program, beside the running one (rotorlab, rotorlabd are installed next to it), else on PATH.
std::string PreflightProgram();

/// The time a check of `seconds` of closed loop may take before it is a hang [s]: the loop runs
/// faster than real time, the certificate adds some seconds per output.
double ProcessLimitS(double seconds) noexcept;

struct ProcessEnd {
  enum class Kind : unsigned char { kExited, kCrash, kHang };
  Kind kind = Kind::kExited;
  int exit_code = 0;   ///< kExited: 0 passed, 1 failed, 2 usage
  std::string detail;  ///< kCrash, kHang: the failure's detail, as the report would name it
};

/// Run PreflightProgram() with `args`; its report goes to stdout_path ("" = this process's
/// stdout), its errors to stderr_path (""= this process's). A process still running after
/// limit_s is killed. @throws std::runtime_error if the program cannot be run.
ProcessEnd RunProcess(const std::vector<std::string>& args, const std::string& stdout_path, const std::string& stderr_path, double limit_s);

}  // namespace rotorlab::preflight
