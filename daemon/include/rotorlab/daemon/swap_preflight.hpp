#pragma once
// A commanded swap's preflight ([swap] preflight, docs/sdk.md): before the daemon loads a
// candidate, rotorlab-preflight checks its file in a process of its own (a plugin that crashes or
// hangs takes that process down, not the daemon), in closed loop with the deployment's plant
// model from where the rig is now, faster than real time. The daemon refuses a candidate that
// fails, with the check's failures as the reason.
//
// Not realtime-safe: the command thread's.

#include <optional>
#include <string>
#include <vector>

#include "rotorlab/common/setting.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/daemon/telemetry.hpp"

namespace rotorlab::daemon {

struct PreflightVerdict {
  bool passed = false;
  std::string reason;       ///< failed: "kind: detail; kind: detail" (the check's failures)
  double took_ms = 0.0;     ///< wall-clock time of the whole check, process start to report
  bool from_rig = false;    ///< started at the rig's last measured outputs (else the deployment's initial state)
  std::string report_json;  ///< rotorlab-preflight's --json report (docs/sdk.md); empty if it wrote none
};

struct PreflightRequest {
  std::string deployment_path;  ///< the daemon's deployment file (rig, plant, envelope, rates)
  std::string controller;       ///< [controllers.NAME]
  std::vector<Setting> params;  ///< its current parameters (live changes included)
  std::string library;          ///< the plugin file the swap would load
  std::optional<TelemetryRecord> from;  ///< the rig's last record; nullopt: none yet
  double seconds = 5.0;         ///< simulated closed-loop time [s]
};

/// Run the check. Never throws: a check that cannot run is a failed verdict saying why, and so is
/// a library file replaced while it was checked (reason "changed: ...").
PreflightVerdict RunSwapPreflight(const PreflightRequest& request);

/// Settings as rotorlab-preflight's --params reads them: k=v,k=[a,b] (text values as they are).
std::string ParamsArgument(const std::vector<Setting>& params);

}  // namespace rotorlab::daemon
