#pragma once
// One rig's stack as processes (docs/architecture.md §1): iox-roudi if none runs, rotorlabd and a
// driver (rotorlab-sim), started with their output in log files, stopped in order — the driver,
// then the daemon with SIGTERM (so that it leaves the rig at its safe output), then a RouDi this
// stack started. `rotorlab experiment`, the integration and fault tests and the benchmarks run
// the stack through this one class.
//
// Not realtime-safe.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rotorlab/common/child_process.hpp"

namespace rotorlab::stack {

/// Is a process named `comm` (as /proc/PID/comm shows it) running on this host?
bool ProcessRunning(const std::string& comm);

/// The lock files by which the stacks on a host share a RouDi (Stack::EnsureRoudi): held shared
/// by each stack that uses it, and exclusively while one looks for (or starts, or stops) it.
inline constexpr const char* kRoudiLockPath = "/tmp/rotorlab-iox-roudi.lock";
inline constexpr const char* kRoudiStartLockPath = "/tmp/rotorlab-iox-roudi-start.lock";

class Stack {
 public:
  /// `bin_dir`: where rotorlabd and rotorlab-sim are (empty: on PATH); `config`: the deployment both read; logs go
  /// to `log_dir`/`tag`daemon.out and `tag`daemon`stderr_suffix` (and sim.*): stdout, stderr.
  Stack(std::string bin_dir, std::string config, std::string log_dir, std::string tag = "", std::string stderr_suffix = ".err");
  /// Stops whatever still runs, in order (5 s each, then SIGKILL).
  ~Stack();
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;

  /// Start iox-roudi unless one runs; this stack then stops it last. False if it could not start.
  /// A RouDi one stack started is shared by every stack on the host that finds it running, and
  /// iceoryx's RouDi sends SIGTERM to the processes registered with it when it stops: so each
  /// stack that called this holds kRoudiLockPath shared until StopRoudi, and the stack that started
  /// the RouDi takes it exclusively, waiting for the others to finish, before it stops it (holding
  /// kRoudiStartLockPath meanwhile, so that no stack starts to use it then). Stacks that find a
  /// RouDi running do not wait for each other.
  bool EnsureRoudi();
  /// Start rotorlabd `--config CONFIG` with `args` (a previous one must have stopped); `log` overrides
  /// the log files' prefix.
  ChildProcess& StartDaemon(const std::vector<std::string>& args = {}, const std::string& log = "");
  /// Start rotorlab-sim `--config CONFIG` with `args`.
  ChildProcess& StartSim(const std::vector<std::string>& args = {}, const std::string& log = "");
  /// SIGTERM, then wait: the exit code, nullopt if it did not exit within `timeout_s` (or never ran).
  std::optional<int> StopDaemon(double timeout_s = 10.0);
  std::optional<int> StopSim(double timeout_s = 10.0);
  /// Stops the RouDi this stack started, once no other stack uses it (see EnsureRoudi); releases
  /// this stack's hold on a RouDi it found running.
  void StopRoudi();

  [[nodiscard]] ChildProcess* daemon() noexcept { return daemon_.get(); }
  [[nodiscard]] ChildProcess* sim() noexcept { return sim_.get(); }
  [[nodiscard]] const std::string& config() const noexcept { return config_; }
  /// The path of `program` in bin_dir (bin_dir empty: the name alone, found on PATH).
  [[nodiscard]] std::string Program(const std::string& program) const { return bin_dir_.empty() ? program : bin_dir_ + "/" + program; }

 private:
  static std::optional<int> Stop(std::unique_ptr<ChildProcess>& p, double timeout_s);
  /// `program` --config CONFIG ARGS, logging to `log` (or log_dir/tag+name).
  std::unique_ptr<ChildProcess> Launch(const std::string& program, const std::vector<std::string>& args, const std::string& log, const std::string& name) const;
  std::string bin_dir_, config_, log_dir_, tag_, stderr_suffix_;
  std::unique_ptr<ChildProcess> roudi_, daemon_, sim_;
  int roudi_lock_ = -1;  // kRoudiLockPath's descriptor while this stack uses a RouDi
};

}  // namespace rotorlab::stack
