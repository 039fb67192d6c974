#pragma once
// What the fault-injection tests share: a rig of real processes (rotorlabd, rotorlab-sim) on a
// variant of config/trms-sim.toml with the test plugins available, the CLI as a client, and JSON
// fields picked from its answers. Every test prints its figures as "[ figure ] ...".
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/ipc/dds.hpp"
#include "rotorlab/config/variant.hpp"
#include "rotorlab/stack/stack.hpp"

namespace rotorlab::fault {

using rotorlab::testing::ChildProcess;
inline const std::string kBin = ROTORLAB_BIN_DIR;

/// The number after "key": in a flat JSON text (nullopt if absent).
inline std::optional<double> Number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}
/// The string after "key": (empty if absent).
inline std::string Text(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":\"");
  if (at == std::string::npos) return "";
  const auto start = at + key.size() + 4;
  return json.substr(start, json.find('"', start) - start);
}

inline bool WaitUntil(const std::function<bool()>& ok, double timeout_s, double poll_s = 0.02) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
  return ok();
}

class Rig {
 public:
  /// A timer-mode TRMS rig named after the test, on its own DDS domain, with the test plugins in
  /// its plugin directory and `extra` appended to the deployment (controllers, faults).
  Rig(const std::string& tag, int domain, const std::string& extra = "", const std::vector<std::pair<std::string, std::string>>& edits = {})
      : dir_(rotorlab::testing::MakeScratchDir("fault-" + tag)), name_("ft-" + tag + "-" + std::to_string(getpid())) {
    namespace fs = std::filesystem;
    const std::string plugins = dir_ + "/plugins";
    fs::create_directories(plugins);
    for (const auto& src : {kBin + "/../lib/rotorlab/plugins", std::string(ROTORLAB_TEST_PLUGIN_DIR)}) {
      for (const auto& e : fs::directory_iterator(src)) fs::copy_file(e.path(), plugins + "/" + e.path().filename().string());
    }
    std::vector<std::pair<std::string, std::string>> all{
        {"rig.name", "\"" + name_ + "\""},
        {"dds.domain", std::to_string(domain)},
        {"executive.plugin_dir", "\"" + plugins + "\""},
        {"executive.rollback_window_ms", "300"},
        // The faults here are the run-time guards behind a swap's preflight: the candidates must
        // reach the RT thread (the preflight's own refusals: tests/sdk/sdk_test.sh).
        {"swap.preflight", "false"}};
    all.insert(all.end(), edits.begin(), edits.end());
    config_ = rotorlab::config::WriteDeploymentVariant(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml", dir_ + "/rig.toml", all, extra);
    stack_ = std::make_unique<stack::Stack>(kBin, config_, dir_);
  }
  // The stack (stack::Stack) stops the simulator and the daemon when the rig goes.

  /// Each start logs to its own files: daemonN.{out,err}, simN.{out,err,csv}.
  void StartDaemon() {
    ++daemon_runs_;
    (void)stack_->StartDaemon({}, dir_ + "/daemon" + std::to_string(daemon_runs_));
  }
  /// `log_path`: the simulator's --log (default simN.csv in the rig's directory).
  void StartSim(const std::vector<std::string>& args = {}, const std::string& log_path = "") {
    ++sim_runs_;
    const std::string tag = dir_ + "/sim" + std::to_string(sim_runs_);
    sim_log_ = log_path.empty() ? tag + ".csv" : log_path;
    std::vector<std::string> argv{"--log", sim_log_};
    argv.insert(argv.end(), args.begin(), args.end());
    (void)stack_->StartSim(argv, tag);
  }
  void Start() {
    StartDaemon();
    StartSim();
    ASSERT_TRUE(WaitUntil([&] { return Safety() == "ok"; }, 30.0)) << DaemonLog();
  }

  /// `rotorlab VERB ARGS -c CONFIG --json`: {exit code, stdout}.
  std::pair<int, std::string> Cli(std::vector<std::string> args, double timeout_s = 30.0) {
    ++cli_runs_;
    std::vector<std::string> argv{kBin + "/rotorlab"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"-c", config_, "--json"});
    return rotorlab::testing::RunCapture(argv, dir_ + "/cli" + std::to_string(cli_runs_), timeout_s);
  }
  std::string Status() { return Cli({"status", "--timeout", "3"}).second; }
  std::string Safety() { return Text(Status(), "safety"); }
  std::string Latched() { return Text(Status(), "latched_fault"); }

  [[nodiscard]] std::string DaemonLog() { return stack_->daemon() != nullptr ? stack_->daemon()->Stderr() : ""; }
  ChildProcess& daemon() { return *stack_->daemon(); }
  ChildProcess& sim() { return *stack_->sim(); }
  /// SIGTERM to the simulator and wait for it (a test that stops it on purpose).
  std::optional<int> StopSim(double timeout_s = 5.0) { return stack_->StopSim(timeout_s); }
  [[nodiscard]] const std::string& config() const { return config_; }
  /// The deployment as the processes read it: the limits a test asserts against.
  [[nodiscard]] rotorlab::config::Deployment deployment() const { return rotorlab::config::LoadDeployment(config_); }
  [[nodiscard]] const std::string& dir() const { return dir_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& sim_log() const { return sim_log_; }

 private:
  std::string dir_, name_, config_, sim_log_;
  std::unique_ptr<stack::Stack> stack_;  // the rig's processes, once its deployment is written
  int daemon_runs_ = 0, sim_runs_ = 0, cli_runs_ = 0;
};

/// A Command as a raw DDS writer of a test sends it (floods, replays, stale stamps: what the CLI
/// never would). The values sequence points at `values`, which must outlive the write.
inline rotorlab_msg_Command RawCommand(const std::string& rig, const char* client, uint64_t id, const char* verb, const char* target,
                                       double* values = nullptr, uint32_t n_values = 0, int64_t issued_unix_ns = rotorlab::RealtimeNowNs()) {
  rotorlab_msg_Command cmd{};
  rotorlab::ipc::CopyString(cmd.rig, rig);
  rotorlab::ipc::CopyString(cmd.client, std::string(client));
  cmd.id = id;
  rotorlab::ipc::CopyString(cmd.verb, std::string(verb));
  rotorlab::ipc::CopyString(cmd.target, std::string(target));
  if (n_values > 0) rotorlab::ipc::BindSequence(cmd.values, values, n_values);
  cmd.issued_unix_ns = issued_unix_ns;
  return cmd;
}

/// The lines of the daemon's log (its Event messages) that contain `what`.
inline std::vector<std::string> LogLines(const std::string& log, const std::string& what) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < log.size()) {
    size_t nl = log.find('\n', start);
    if (nl == std::string::npos) nl = log.size();
    const std::string line = log.substr(start, nl - start);
    if (line.find(what) != std::string::npos) out.push_back(line);
    start = nl + 1;
  }
  return out;
}
/// "cycle N: ..." → N (0 if none).
inline uint64_t CycleOf(const std::string& line) {
  const auto at = line.find("cycle ");
  return at == std::string::npos ? 0 : std::stoull(line.substr(at + 6));
}

}  // namespace rotorlab::fault
