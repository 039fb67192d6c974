#include "rotorlab/daemon/command_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <thread>

#include "rotorlab/common/json.hpp"
#include "rotorlab/plants/deployment_plant.hpp"

namespace rotorlab::daemon {
namespace {

using protocol::CommandResult;
using protocol::Verb;

void SettingJson(json::Writer& w, const Setting& s) {
  w.Key(s.key);
  if (const auto* d = std::get_if<double>(&s.value)) w.Number(*d);
  else if (const auto* b = std::get_if<bool>(&s.value)) w.Bool(*b);
  else if (const auto* t = std::get_if<std::string>(&s.value)) w.String(*t);
  else if (const auto* v = std::get_if<std::vector<double>>(&s.value)) w.Numbers(*v);
}

// The params query's answer: the effective parameters and the plugin's schema.
std::string ParamsJson(const host::ControllerInstance& c, uint64_t version, bool active) {
  json::Writer w;
  const rl_plugin& t = c.table();
  w.BeginObject().Key("controller").String(c.name()).Key("plugin").String(c.plugin()).Key("version").String(t.version);
  w.Key("active").Bool(active).Key("param_version").Unsigned(version).Key("live").Bool(t.prepare_params != nullptr);
  w.Key("params").BeginObject();
  for (const auto& s : c.params()) SettingJson(w, s);
  w.EndObject().Key("schema").BeginArray();
  for (size_t i = 0; i < t.n_schema; ++i) {
    const rl_param_schema& e = t.schema[i];
    w.BeginObject().Key("key").String(e.key);
    w.Key("type").String(e.kind == RL_PARAM_NUMBER ? "number" : e.kind == RL_PARAM_BOOL ? "bool" : e.kind == RL_PARAM_STRING ? "string" : "numbers");
    if (e.kind == RL_PARAM_NUMBER) w.Key("unit").String(e.unit != nullptr ? e.unit : "").Key("min").Number(e.min).Key("max").Number(e.max).Key("default").Number(e.default_number);
    if (e.kind == RL_PARAM_BOOL) w.Key("default").Bool(e.default_number != 0.0);
    if (e.kind == RL_PARAM_STRING) {
      w.Key("default").String(e.default_text != nullptr ? e.default_text : "");
      if (e.choices != nullptr) w.Key("choices").String(e.choices);
    }
    w.Key("doc").String(e.doc != nullptr ? e.doc : "").EndObject();
  }
  w.EndArray().EndObject();
  return w.str();
}

// Two parameter sets with the same keys and values, in any order.
bool SameParams(const std::vector<Setting>& a, const std::vector<Setting>& b) {
  if (a.size() != b.size()) return false;
  for (const auto& s : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const Setting& t) { return t.key == s.key; });
    if (it == b.end() || it->value != s.value) return false;
  }
  return true;
}

protocol::CommandOutcome Refused(CommandResult code, std::string why) { return {code, std::move(why), 0, ""}; }

// A swap reply's "preflight" member (docs/cli.md): the verdict, its time and the check's report
// (left out if the reply would not fit the wire's 8 KiB text).
void PreflightMembers(json::Writer& w, const PreflightVerdict& v) {
  w.Key("preflight").BeginObject().Key("passed").Bool(v.passed).Key("ms").Number(v.took_ms).Key("from").String(v.from_rig ? "rig" : "initial");
  w.Key("reason").String(v.reason);
  if (!v.report_json.empty() && v.report_json.size() < 6000) w.Key("report").Raw(v.report_json);
  w.EndObject();
}
std::string PreflightJson(const PreflightVerdict& v) {
  json::Writer w;
  w.BeginObject();
  PreflightMembers(w, v);
  return w.EndObject().str();
}

}  // namespace

CommandService::CommandService(const config::Deployment& deployment, ControllerStore& store, ControllerNames& names, RtMailbox& mailbox,
                               RtEventQueue& events, EventLog& log, const LoopStats& stats, const std::atomic<bool>& stopping, const LatestState& latest)
    : config_(deployment), store_(store), names_(names), mailbox_(mailbox), events_(events), log_(log), stats_(stats), stopping_(stopping), latest_(latest),
      deployment_path_(std::filesystem::absolute(deployment.path).string()) {
  for (auto name : plants::MakeDeploymentPlant(deployment)->input_names()) input_names_.emplace_back(name);
}

FaultView CommandService::fault_view() const {
  std::lock_guard lock(fault_mutex_);
  return fault_;
}

void CommandService::DrainEvents() {
  const uint64_t dropped = events_.dropped();
  if (dropped != events_dropped_reported_) {
    log_.Report(Severity::kError, "events_dropped", stats_.cycle.load(),
                fmt::format("{} RT events lost: the RT-to-command queue and its spill were full ({} since start)", dropped - events_dropped_reported_, dropped));
    events_dropped_reported_ = dropped;
  }
  RtEvent e;
  while (events_.TryPop(e)) {
    switch (e.kind) {
      case RtEvent::Kind::kRetire:
        spdlog::debug("cycle {}: controller '{}' retired", e.cycle, e.instance->name());
        store_.Destroy(e.instance);
        break;
      case RtEvent::Kind::kReleaseBlock: e.instance->ReleaseParams(e.block); break;
      case RtEvent::Kind::kRolledBack:
        log_.Report(Severity::kWarning, "rollback", e.cycle,
                    fmt::format("controller '{}' rolled back ({}); '{}' drives the rig again", e.instance->name(), FaultName(e.reason), names_.active()));
        last_rollback_reason_.store(static_cast<uint8_t>(e.reason));
        break;
      case RtEvent::Kind::kParamsRolledBack: {
        log_.Report(Severity::kWarning, "params_rollback", e.cycle, fmt::format("new parameters of '{}' rolled back ({})", e.instance->name(), FaultName(e.reason)));
        auto& history = store_.history(e.instance->name());
        if (history.size() > 1) history.pop_back();
        e.instance->set_params(history.back());
        param_version_.store(param_version_.load() + 1);
        last_rollback_reason_.store(static_cast<uint8_t>(e.reason));
        break;
      }
      case RtEvent::Kind::kFault: {
        {
          std::lock_guard lock(fault_mutex_);
          fault_.latched = e.fault;
          ++fault_.total;
        }
        log_.Report(Severity::kError, "fault", e.cycle, Describe(e.fault, false) + "; safe output until `rotorlab reset`");
        break;
      }
      case RtEvent::Kind::kScheduled:
        if (!e.refused) log_.Report(Severity::kInfo, "schedule", e.cycle, fmt::format("scheduled action applied; '{}' active", names_.active()));
        else log_.Report(Severity::kWarning, "schedule", e.cycle, fmt::format("scheduled action refused ({})", FaultName(e.reason)));
        break;
    }
  }
}

protocol::CommandOutcome CommandService::PostAndWait(const RtRequest& request, double extra_wait_s, RtReply* reply) {
  // A reply to a request we gave up on frees the slot first.
  RtReply stale;
  (void)mailbox_.TryTakeReply(stale);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(1.0 + extra_wait_s);
  while (!mailbox_.TryPost(request)) {
    if (std::chrono::steady_clock::now() > deadline || stopping_.load()) return Refused(CommandResult::kTimeout, "busy: an earlier request is still pending");
    (void)mailbox_.TryTakeReply(stale);
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  while (!mailbox_.TryTakeReply(*reply)) {
    if (std::chrono::steady_clock::now() > deadline || stopping_.load()) {
      return Refused(CommandResult::kTimeout, "not applied within the wait: the RT loop did not reach a cycle boundary where it could (no fresh samples?)");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    DrainEvents();
  }
  DrainEvents();
  return {reply->result, "", reply->effective_cycle, ""};
}

protocol::CommandOutcome CommandService::Submit(const Request& req) {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  DrainEvents();
  if (auto refusal = protocol::ValidateCommand(req, config_, store_.rig().n_r)) return *refusal;
  // The handler column of the verb table (protocol/verbs.hpp): -Wswitch names a verb left out.
  switch (req.verb) {
    case Verb::kTimingReset: return TimingReset(req);
    case Verb::kReset: return Reset(req);
    case Verb::kStop: return Stop(req);
    case Verb::kReference: return Reference(req);
    case Verb::kSwap:
    case Verb::kShadow: return SwapOrShadow(req);
    case Verb::kParams:
    case Verb::kParamsRollback: return Params(req);
    case Verb::kExcite: return Excite(req);
  }
  return protocol::UnknownVerb("?");  // not reached: every Verb has its case
}

protocol::CommandOutcome CommandService::Excite(const Request& req) {
  std::vector<config::ExcitationConfig> entries;
  std::unique_ptr<ExcitationSchedule> schedule;
  try {
    entries = config::ParseExcitation(req.text, "the excite command", config_.executive.rate_hz);
    std::vector<std::string_view> inputs(input_names_.begin(), input_names_.end());
    for (const auto& e : entries) {
      if (std::find(inputs.begin(), inputs.end(), e.channel) == inputs.end()) {
        std::string known;
        for (auto n : inputs) known += (known.empty() ? "" : ", ") + std::string(n);
        return {CommandResult::kInvalid, "excitation channel '" + e.channel + "' is not an input of " + config_.rig.plant + " (" + known + ")", 0, ""};
      }
    }
    schedule = std::make_unique<ExcitationSchedule>(entries, inputs, config_.executive.rate_hz);
  } catch (const std::exception& e) {
    return {CommandResult::kInvalid, e.what(), 0, ""};
  }
  RtRequest msg;
  msg.kind = RtRequest::Kind::kExcite;
  msg.excitation = schedule.get();
  RtReply reply;
  auto out = PostAndWait(msg, 0.0, &reply);
  if (out.result != CommandResult::kOk) return out;  // not applied: the RT thread never saw it
  // The RT thread runs `schedule` from now on: the one it ran before is unreachable, and goes.
  excitation_ = std::move(schedule);
  std::string what;
  for (const auto& e : entries) {
    char line[160];
    std::snprintf(line, sizeof line, "%s%s on '%s' from %g s for %g s (amplitude %g%s)", what.empty() ? "" : "; ", control::ExcitationKindName(e.signal.kind),
                  e.channel.c_str(), e.t_s, e.signal.duration_s, e.signal.amplitude, e.open_loop ? ", open loop" : "");
    what += line;
  }
  out.message = entries.empty() ? "excitation cancelled" : "excitation from cycle " + std::to_string(out.effective_cycle) + ": " + what;
  log_.Report(Severity::kInfo, "excite", out.effective_cycle, out.message);
  return out;
}

protocol::CommandOutcome CommandService::TimingReset(const Request&) {
  RtRequest msg;
  msg.kind = RtRequest::Kind::kTimingReset;
  RtReply reply;
  auto out = PostAndWait(msg, 0.0, &reply);
  if (out.result == CommandResult::kOk) out.message = "timing histograms reset";
  return out;
}

protocol::CommandOutcome CommandService::Reset(const Request&) {
  RtRequest msg;
  msg.kind = RtRequest::Kind::kReset;
  RtReply reply;
  DrainEvents();  // a fault latched just now is known before it is cleared
  const std::string was = FaultName(fault_view().latched.fault);
  auto out = PostAndWait(msg, 0.0, &reply);
  if (out.result == CommandResult::kOk) {
    {
      std::lock_guard fault_lock(fault_mutex_);
      fault_.latched = FaultRecord{};
    }
    out.message = was.empty() ? "no fault latched; nothing to clear" : "fault " + was + " cleared; the controller restarts bumplessly";
  } else if (reply.persists != Fault::kNone) {
    out.message = std::string("refused: ") + FaultName(reply.persists) + " still holds; the rig stays at its safe output";
  }
  return out;
}

protocol::CommandOutcome CommandService::Stop(const Request&) {
  stop_requested_.store(true);
  return {CommandResult::kOk, "stopping: the rig goes to its safe output", stats_.cycle.load() + 1, ""};
}

protocol::CommandOutcome CommandService::Reference(const Request& req) {
  // Count, finiteness, envelope and ramp checked by ValidateCommand.
  RtRequest msg;
  msg.kind = RtRequest::Kind::kReference;
  msg.n_values = static_cast<uint32_t>(req.values.size());
  std::copy(req.values.begin(), req.values.end(), msg.values);
  msg.ramp_s = req.ramp_s;
  RtReply reply;
  auto out = PostAndWait(msg, 0.0, &reply);
  if (out.result == CommandResult::kOk) out.message = req.ramp_s > 0 ? "reference ramp started" : "reference set";
  return out;
}

protocol::CommandOutcome CommandService::SwapOrShadow(const Request& req) {
  const std::string active = names_.active();
  const bool shadow_only = req.verb == Verb::kShadow;
  const config::ControllerConfig* cfg = config_.FindController(req.target);  // exists: ValidateCommand
  if (req.target == active) return Refused(CommandResult::kRefused, "'" + req.target + "' is already active");
  const double shadow = protocol::ShadowCycles(req);
  // The preflight first, in a process of its own: a candidate that would crash, hang or destabilise
  // the rig is refused before the daemon loads it.
  std::optional<PreflightVerdict> preflight;
  if (config_.swap.preflight) {
    try {
      preflight = Preflight(*cfg);
    } catch (const std::exception& e) {  // no such plugin file
      return Refused(CommandResult::kRefused, e.what());
    }
    if (!preflight->passed) {
      auto out = Refused(CommandResult::kRefused, fmt::format("'{}' refused by its preflight ({:.0f} ms): {}; '{}' keeps running", req.target,
                                                              preflight->took_ms, preflight->reason, active));
      out.text = PreflightJson(*preflight);
      return out;
    }
  }
  RtRequest msg;
  // Off the RT thread: load (a rebuilt file is a new library), create, configure, check.
  try {
    msg.candidate = store_.Create(*cfg);
  } catch (const std::exception& e) {
    return Refused(CommandResult::kRefused, e.what());
  }
  msg.kind = shadow_only ? RtRequest::Kind::kShadow : RtRequest::Kind::kSwap;
  msg.candidate_slot = names_.Assign(cfg->name);
  msg.shadow_cycles = static_cast<uint64_t>(shadow);
  RtReply reply;
  auto out = PostAndWait(msg, shadow / config_.executive.rate_hz, &reply);
  if (out.result == CommandResult::kTimeout) return out;  // the RT thread still owns the candidate
  const uint32_t n_u = store_.rig().n_u;
  if (msg.shadow_cycles > 0 || preflight) {
    json::Writer w;
    w.BeginObject();
    if (msg.shadow_cycles > 0) {
      w.Key("shadow_cycles").Unsigned(reply.shadow_cycles);
      w.Key("max_abs_diff").Numbers(std::span<const double>(reply.max_abs_diff, n_u));
      w.Key("rms_diff").Numbers(std::span<const double>(reply.rms_diff, n_u));
    }
    if (preflight) PreflightMembers(w, *preflight);
    out.text = w.EndObject().str();
  }
  if (out.result != CommandResult::kOk) {
    out.message = "candidate '" + req.target + "' refused during its shadow phase (" + FaultName(reply.reason) + "); '" + active + "' keeps running";
    return out;
  }
  if (shadow_only) {
    out.message = "shadowed '" + req.target + "' for " + std::to_string(reply.shadow_cycles) + " cycles";
  } else {
    out.message = "'" + req.target + "' active (was '" + active + "')";
    param_version_.store(store_.history(req.target).size());
  }
  return out;
}

PreflightVerdict CommandService::Preflight(const config::ControllerConfig& cfg) {
  PreflightRequest q;
  q.deployment_path = deployment_path_;
  q.controller = cfg.name;
  q.params = store_.history(cfg.name).back();
  q.library = store_.PluginFile(cfg);
  q.from = latest_.Get();
  q.seconds = config_.swap.preflight_s;
  PreflightVerdict v = RunSwapPreflight(q);
  log_.Report(v.passed ? Severity::kInfo : Severity::kWarning, "preflight", stats_.cycle.load(),
              fmt::format("'{}' ({}) {} its preflight in {:.0f} ms{}", cfg.name, q.library, v.passed ? "passed" : "failed", v.took_ms,
                          v.passed ? "" : ": " + v.reason));
  return v;
}

protocol::CommandOutcome CommandService::Params(const Request& req) {
  const std::string active = names_.active();
  const bool rollback = req.verb == Verb::kParamsRollback;
  const std::string name = req.target.empty() ? active : req.target;
  const config::ControllerConfig* cfg = config_.FindController(name);
  if (cfg == nullptr) return Refused(CommandResult::kInvalid, "no controller '" + name + "' in the deployment");
  auto& history = store_.history(name);
  const bool is_active = name == active;
  // The active controller's live instance (retired ones were drained, so it is the only one of
  // that name).
  host::ControllerInstance* instance = is_active ? store_.Find(name) : nullptr;
  std::vector<Setting> next;
  if (rollback) {
    if (history.size() < 2) return Refused(CommandResult::kRefused, "'" + name + "' has no earlier parameters to roll back to");
    next = history[history.size() - 2];
  } else if (req.replace_params) {
    if (SameParams(*req.replace_params, history.back())) return {CommandResult::kOk, "parameters of '" + name + "' unchanged", 0, ""};
    next = *req.replace_params;
  } else {
    std::vector<Setting> sets;
    try {
      sets = protocol::ParseSets(req.text);
    } catch (const std::exception& e) {
      return Refused(CommandResult::kInvalid, e.what());
    }
    if (sets.empty()) {
      // A query: the effective parameters and the schema.
      std::unique_ptr<host::ControllerInstance> probe;
      const host::ControllerInstance* shown = instance;
      if (shown == nullptr) {
        try {
          probe = store_.Probe(*cfg, history.back());
        } catch (const std::exception& e) {
          return Refused(CommandResult::kRefused, e.what());
        }
        shown = probe.get();
      }
      return {CommandResult::kOk, "parameters of '" + name + "'", 0, ParamsJson(*shown, history.size(), is_active)};
    }
    next = history.back();
    for (auto& s : sets) {
      const auto it = std::find_if(next.begin(), next.end(), [&](const Setting& e) { return e.key == s.key; });
      if (it != next.end()) it->value = s.value;
      else next.push_back(s);
    }
  }
  auto record = [&] {
    if (rollback) history.pop_back();
    else history.push_back(next);
  };
  if (instance == nullptr) {
    // Validate by configuring a throwaway instance; the next swap to it uses them.
    try {
      (void)store_.Probe(*cfg, next);
    } catch (const std::exception& e) {
      return Refused(CommandResult::kInvalid, e.what());
    }
    record();
    return {CommandResult::kOk, "parameters of '" + name + "' stored (version " + std::to_string(history.size()) + "); they apply at its next swap", 0, ""};
  }
  RtRequest msg;
  try {
    msg.block = instance->PrepareParams(next);
  } catch (const std::exception& e) {
    return Refused(CommandResult::kInvalid, e.what());
  }
  msg.kind = RtRequest::Kind::kParams;
  RtReply reply;
  auto out = PostAndWait(msg, 0.0, &reply);
  if (out.result != CommandResult::kOk) return out;  // the RT thread hands the block back
  record();
  instance->set_params(history.back());
  param_version_.store(history.size());
  out.message = "parameters of '" + name + "' version " + std::to_string(history.size()) + " in effect";
  return out;
}

void CommandService::ReloadParameters() {
  config::Deployment fresh;
  try {
    fresh = config::LoadDeployment(config_.path);
  } catch (const config::ConfigError& e) {
    log_.Report(Severity::kError, "reload", stats_.cycle.load(), fmt::format("SIGHUP: {} refused, parameters unchanged: {}", config_.path, e.what()));
    return;
  }
  for (const auto& c : fresh.controllers) {
    const config::ControllerConfig* old = config_.FindController(c.name);
    if (old == nullptr || old->plugin != c.plugin) {
      log_.Report(Severity::kWarning, "reload", stats_.cycle.load(), fmt::format("SIGHUP: controller '{}' is new or has another plugin: that needs a restart", c.name));
      continue;
    }
    Request req;
    req.verb = Verb::kParams;
    req.target = c.name;
    req.replace_params = c.params;
    const Outcome out = Submit(req);
    if (out.result == CommandResult::kOk) log_.Report(Severity::kInfo, "params", out.effective_cycle, "SIGHUP: " + out.message);
    else log_.Report(Severity::kError, "reload", stats_.cycle.load(), fmt::format("SIGHUP: parameters of '{}' refused, the previous ones stay: {}", c.name, out.message));
  }
  log_.Report(Severity::kInfo, "reload", stats_.cycle.load(), fmt::format("SIGHUP: controller parameters reloaded from {}; other changes to the file need a restart", config_.path));
}

}  // namespace rotorlab::daemon
