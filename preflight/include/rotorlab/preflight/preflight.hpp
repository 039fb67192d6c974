#pragma once
// The offline preflight of a controller plugin (`rotorlab controller check`, docs/sdk.md): before a
// controller drives a rig, check its file (ABI, symbols, schema), configure it with the
// deployment's rig and the given parameters, run it in closed loop against the deployment's plant
// model (the simulator, in lockstep, in this process) from a reference step inside the envelope,
// counting what its update does on the loop's thread (allocations, frees, locks), timing every
// update against the period, guarding every call against crashes and hangs, and judge the linear
// closed loop at the operating point (the linear certificate, certificate.hpp).
// Not realtime-safe: configuration-time code that runs a plugin's real-time path to judge it.

#include <cstdint>
#include <string>
#include <vector>

#include "rotorlab/common/setting.hpp"

namespace rotorlab::preflight {

/// Failure kinds (the `kind` of each `--json` failure; docs/sdk.md lists what each means).
enum class FailureKind : uint8_t {
  kAbi,         ///< not loadable, no entry symbol, wrong ABI version or table size, null entries
  kSchema,      ///< the parameter schema is inconsistent (duplicate keys, defaults out of range, …)
  kConfigure,   ///< create or configure refused (dimensions, parameters, synthesis)
  kActivate,    ///< activate returned an error
  kError,       ///< update returned an error status
  kAllocation,  ///< heap allocations or frees on the update path
  kLock,        ///< mutex, rwlock, semaphore or condition calls on the update path
  kTime,        ///< update time beyond the period
  kNonFinite,   ///< a non-finite output
  kLimits,      ///< an output beyond the rig's input limits
  kEnvelope,    ///< the plant left the deployment's envelope
  kCrash,       ///< a call raised a fatal signal
  kHang,        ///< a call did not return within the hang limit
  kUnstable,    ///< the linear closed loop has a pole outside the unit circle (or the run diverged)
};
const char* KindName(FailureKind kind) noexcept;

struct Failure {
  FailureKind kind;
  std::string detail;
};

/// What the RT-path counters saw between arming and disarming on the calling thread. The
/// counting itself lives in the executable that runs the check (rotorlab-preflight interposes
/// malloc and the locks); a library cannot, so it takes these hooks.
struct GuardCounts {
  uint64_t allocations = 0, frees = 0, locks = 0;
};
struct GuardHooks {
  bool active = false;  ///< false: nothing counts (the check then says so instead of passing)
  void (*arm)() = nullptr;
  GuardCounts (*disarm)() = nullptr;
};

struct Options {
  std::string library;     ///< the plugin file
  std::string deployment;  ///< the deployment file (rig, plant, envelope, rates)
  std::string controller;       ///< non-empty: start from this [controllers.NAME]'s parameters
  std::vector<Setting> params;  ///< the controller's parameters (key=value from --params; over the controller's)
  double seconds = 20.0;        ///< closed-loop duration [s]
  std::vector<double> reference;  ///< the step's reference; empty: chosen (docs/sdk.md)
  std::vector<double> from_outputs;  ///< start at rest at these outputs (the rig's current state); empty: the deployment's initial state
  double hang_ms = 100.0;         ///< a call longer than this is a hang
  std::string csv_path;           ///< non-empty: the closed loop's t, y (true), r, u per update
};

struct LoopMargins {
  std::string input;  ///< the loop broken at this input
  double gain_margin_db = 0.0, phase_margin_deg = 0.0;
  bool gain_margin_infinite = false, phase_margin_infinite = false;
};

struct AxisStep {
  std::string output;
  double rise_s = -1, settling_s = 0, overshoot = 0, sse = 0, iae = 0;
};

struct Report {
  bool passed = false;
  std::vector<Failure> failures;
  // The file.
  uint32_t abi_version = 0, struct_size = 0;
  std::string name, version;
  uint32_t n_y = 0, n_r = 0, n_u = 0;
  size_t schema_entries = 0;
  // The closed loop.
  bool ran = false;
  uint64_t updates = 0;
  double period_us = 0.0;
  double update_p50_us = 0.0, update_p99_us = 0.0, update_max_us = 0.0;
  bool guard_active = false;
  GuardCounts counts;
  std::vector<double> reference;
  std::vector<AxisStep> step;
  // The linear certificate.
  bool certified = false;          ///< the certificate was computed
  std::string certificate_note;    ///< why not, or how
  double spectral_radius = 0.0;
  uint32_t controller_order = 0;   ///< states of the identified controller
  std::vector<LoopMargins> margins;
};

/// Run the whole check. Never throws: every problem is a failure in the report.
Report Run(const Options& options, const GuardHooks& hooks);

/// `--json`: {"passed", "failures": [{"kind", "detail"}], "plugin": {...}, "update_time_us":
/// {"p50","p99","max"}, "period_us", "rt_path": {...}, "closed_loop": {"spectral_radius",
/// "controller_order", "margins": [...], "note"}, "step": {...}} (docs/sdk.md).
std::string ReportJson(const Report& report);
/// The same for a person: one line per finding, then PASSED or FAILED with each failure.
std::string ReportText(const Report& report);

/// "k=v,k=v" into settings: numbers, true/false, [a;b;c] arrays (';' inside brackets), text.
/// @throws std::invalid_argument naming the bad entry.
std::vector<Setting> ParseParams(const std::string& text);

}  // namespace rotorlab::preflight
