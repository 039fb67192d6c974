#include "rotorlab/preflight/process.hpp"

#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "rotorlab/common/child_process.hpp"

namespace rotorlab::preflight {

std::string PreflightProgram() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path() / "rotorlab-preflight";
    if (std::filesystem::exists(beside, ec)) return beside.string();
  }
  return "rotorlab-preflight";
}

double ProcessLimitS(double seconds) noexcept { return 120.0 + 5.0 * seconds; }

ProcessEnd RunProcess(const std::vector<std::string>& args, const std::string& stdout_path, const std::string& stderr_path, double limit_s) {
  std::vector<std::string> argv{PreflightProgram()};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildProcess check(argv, stdout_path, stderr_path);
  const std::optional<int> status = check.WaitFor(limit_s);  // the destructor kills one still running
  ProcessEnd end;
  if (!status) {
    end.kind = ProcessEnd::Kind::kHang;
    end.detail = "the check did not finish within " + std::to_string(static_cast<int>(limit_s)) + " s";
  } else if (*status == 127) {
    throw std::runtime_error("cannot run " + argv[0]);
  } else if (*status > 128) {  // rotorlab-preflight itself exits 0, 1 or 2: above 128 is a signal
    const int signal = *status - 128;
    end.kind = ProcessEnd::Kind::kCrash;
    end.detail = "the plugin took the check process down (signal " + std::to_string(signal) + ", " + strsignal(signal) + ")";
  } else {
    end.exit_code = *status;
  }
  return end;
}

}  // namespace rotorlab::preflight
