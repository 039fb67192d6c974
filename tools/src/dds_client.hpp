#pragma once
// What every `rotorlab` DDS verb shares: where to connect (from --config or flags) and the
// decoded forms of the topics. Not realtime-safe (a command-line tool).

#include <memory>
#include <string>
#include <vector>

#include "rotorlab/ipc/dds.hpp"

namespace rotorlab::tools {

struct ConnectOptions {
  std::string config_path;  ///< deployment file: rig name, DDS domain and loopback from it
  int domain = -1;          ///< overrides; −1 = config or 0
  bool loopback = false;    ///< force the loopback-only DDS configuration
  std::string rig;          ///< only this rig; empty = the config's, or any
  double timeout_s = 5.0;   ///< how long to wait for a first sample
};

struct Connection {
  std::unique_ptr<ipc::DdsParticipant> participant;
  std::string rig_filter;
  int domain = 0;
};

/// @throws std::runtime_error / config::ConfigError.
Connection Connect(const ConnectOptions& options);

struct StateSample {
  std::string rig;
  uint64_t cycle = 0;
  double t = 0;
  std::vector<double> y, r, u;
  std::string controller;
};
StateSample Decode(const rotorlab_msg_State& s);
/// The documented JSON line of `rotorlab monitor --json` (docs/cli.md).
std::string ToJson(const StateSample& s);

/// "no State from rig 'x' on DDS domain N within T s — is rotorlabd running?"
std::string NoAnswerMessage(const char* what, const Connection& c, double timeout_s);

}  // namespace rotorlab::tools
