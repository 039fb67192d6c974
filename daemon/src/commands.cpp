// The command side of the executive (non-RT): the DDS command thread, Submit (validation, plugin
// loading, candidate creation, parameter preparation) and the drain of the RT thread's events
// (destroying retired controllers and releasing parameter blocks off the RT thread).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cmath>
#include <sstream>
#include <string>
#include <thread>

#include "rotorlab/common/json.hpp"
#include "rotorlab/common/time.hpp"
#include "rotorlab/daemon/executive.hpp"

namespace rotorlab::daemon {
namespace {

void SettingJson(json::Writer& w, const Setting& s) {
  w.Key(s.key);
  if (const auto* d = std::get_if<double>(&s.value)) w.Number(*d);
  else if (const auto* b = std::get_if<bool>(&s.value)) w.Bool(*b);
  else if (const auto* t = std::get_if<std::string>(&s.value)) w.String(*t);
  else if (const auto* v = std::get_if<std::vector<double>>(&s.value)) w.Numbers(*v);
}

std::string ParamsJson(const ControllerInstance& c, uint64_t version, bool active) {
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

}  // namespace

void Executive::DrainEvents() {
  const uint64_t dropped = rt_events_dropped_.load(std::memory_order_relaxed);
  if (dropped != rt_events_dropped_reported_) {
    event_log_->Report(Severity::kError, "events_dropped", stats_.cycle.load(),
                       fmt::format("{} RT events lost: the RT-to-command queue and its spill were full ({} since start)", dropped - rt_events_dropped_reported_, dropped));
    rt_events_dropped_reported_ = dropped;
  }
  RtEvent e{};
  while (events_.try_pop(e)) {
    switch (e.kind) {
      case RtEvent::kRetire: {
        const auto it = std::find_if(instances_.begin(), instances_.end(), [&](const auto& p) { return p.get() == e.instance; });
        if (it != instances_.end()) {
          spdlog::debug("cycle {}: controller '{}' retired", e.cycle, (*it)->name());
          (*it)->Deactivate();
          instances_.erase(it);  // destroyed, and its library unloaded if it was the last user
        }
        break;
      }
      case RtEvent::kReleaseBlock: e.instance->ReleaseParams(e.block); break;
      case RtEvent::kRolledBack:
        event_log_->Report(Severity::kWarning, "rollback", e.cycle,
                           fmt::format("controller '{}' rolled back ({}); '{}' drives the rig again", e.instance->name(), FaultName(e.reason), active_controller()));
        last_reason_.store(static_cast<uint8_t>(e.reason));
        break;
      case RtEvent::kParamsRolledBack: {
        event_log_->Report(Severity::kWarning, "params_rollback", e.cycle, fmt::format("new parameters of '{}' rolled back ({})", e.instance->name(), FaultName(e.reason)));
        auto& history = param_history_[e.instance->name()];
        if (history.size() > 1) history.pop_back();
        e.instance->set_params(history.back());
        param_version_.store(param_version_.load() + 1);
        last_reason_.store(static_cast<uint8_t>(e.reason));
        break;
      }
      case RtEvent::kFault: {
        {
          std::lock_guard lock(fault_mutex_);
          latched_view_ = e.fault;
          ++faults_total_;
        }
        event_log_->Report(Severity::kError, "fault", e.cycle, Describe(e.fault, false) + "; safe output until `rotorlab reset`");
        break;
      }
      case RtEvent::kScheduled:
        if (e.reason == Fault::kNone) event_log_->Report(Severity::kInfo, "schedule", e.cycle, fmt::format("scheduled action applied; '{}' active", active_controller()));
        else event_log_->Report(Severity::kWarning, "schedule", e.cycle, fmt::format("scheduled action refused ({})", FaultName(e.reason)));
        break;
    }
  }
}

CommandOutcome Executive::PostAndWait(const RtRequestMessage& request, double extra_wait_s, RtReplyMessage* reply) {
  // A reply to a request we gave up on frees the slot first.
  RtReplyMessage stale{};
  (void)mailbox_.TryTakeReply(stale);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(1.0 + extra_wait_s);
  while (!mailbox_.TryPost(request)) {
    if (std::chrono::steady_clock::now() > deadline || stop_.load()) return {CommandResult::kTimeout, "busy: an earlier request is still pending", 0, ""};
    (void)mailbox_.TryTakeReply(stale);
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  while (!mailbox_.TryTakeReply(*reply)) {
    if (std::chrono::steady_clock::now() > deadline || stop_.load()) {
      return {CommandResult::kTimeout, "not applied within the wait: the RT loop did not reach a cycle boundary where it could (no fresh samples?)", 0, ""};
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    DrainEvents();
  }
  DrainEvents();
  return {reply->result, "", reply->effective_cycle, ""};
}

CommandOutcome Executive::Submit(const CommandRequest& req) {
  std::lock_guard<std::mutex> lock(submit_mutex_);
  DrainEvents();
  const double period_s = 1.0 / config_.executive.rate_hz;
  RtRequestMessage msg{};
  RtReplyMessage reply{};
  auto refused = [](CommandResult code, std::string why) { return CommandOutcome{code, std::move(why), 0, ""}; };
  const std::string active = active_controller();
  if (auto refusal = ValidateCommand(req, config_, rig_.n_r)) return *refusal;

  if (req.verb == "timing_reset") {
    msg.kind = RtRequestMessage::kTimingReset;
    auto out = PostAndWait(msg, 0.0, &reply);
    if (out.result == CommandResult::kOk) out.message = "timing histograms reset";
    return out;
  }
  if (req.verb == "reset") {
    msg.kind = RtRequestMessage::kReset;
    DrainEvents();  // a fault latched just now is known before it is cleared
    std::string was;
    {
      std::lock_guard fault_lock(fault_mutex_);
      was = FaultName(latched_view_.fault);
    }
    auto out = PostAndWait(msg, 0.0, &reply);
    if (out.result == CommandResult::kOk) {
      std::lock_guard fault_lock(fault_mutex_);
      latched_view_ = FaultRecord{};
      out.message = was.empty() ? "no fault latched; nothing to clear" : "fault " + was + " cleared; the controller restarts bumplessly";
    } else if (reply.persists != Fault::kNone) {
      out.message = std::string("refused: ") + FaultName(reply.persists) + " still holds; the rig stays at its safe output";
    }
    return out;
  }
  if (req.verb == "stop") {
    stop_requested_.store(true);
    return {CommandResult::kOk, "stopping: the rig goes to its safe output", stats_.cycle.load() + 1, ""};
  }
  if (req.verb == "reference") {  // count, finiteness, envelope and ramp checked by ValidateCommand
    msg.kind = RtRequestMessage::kReference;
    msg.n_values = static_cast<uint32_t>(req.values.size());
    std::copy(req.values.begin(), req.values.end(), msg.values);
    msg.ramp_s = req.ramp_s;
    auto out = PostAndWait(msg, 0.0, &reply);
    if (out.result == CommandResult::kOk) out.message = req.ramp_s > 0 ? "reference ramp started" : "reference set";
    return out;
  }
  if (req.verb == "swap" || req.verb == "shadow") {
    const config::ControllerConfig* cfg = config_.FindController(req.target);  // exists: ValidateCommand
    if (req.target == active) return refused(CommandResult::kRefused, "'" + req.target + "' is already active");
    const double shadow = req.values.empty() ? (req.verb == "shadow" ? 1000.0 : 0.0) : req.values[0];
    // Off the RT thread: load (a rebuilt file is a new library), create, configure, check.
    try {
      msg.candidate = NewInstance(*cfg);
    } catch (const std::exception& e) {
      return refused(CommandResult::kRefused, e.what());
    }
    msg.kind = req.verb == "swap" ? RtRequestMessage::kSwap : RtRequestMessage::kShadow;
    msg.candidate_slot = AssignSlot(cfg->name);
    msg.shadow_cycles = static_cast<uint64_t>(shadow);
    auto out = PostAndWait(msg, shadow * period_s, &reply);
    if (out.result == CommandResult::kTimeout) return out;  // the RT thread still owns the candidate
    if (msg.shadow_cycles > 0) {
      json::Writer w;
      w.BeginObject().Key("shadow_cycles").Unsigned(reply.shadow_cycles);
      w.Key("max_abs_diff").Numbers(std::span<const double>(reply.max_abs_diff, rig_.n_u));
      w.Key("rms_diff").Numbers(std::span<const double>(reply.rms_diff, rig_.n_u)).EndObject();
      out.text = w.str();
    }
    if (out.result != CommandResult::kOk) {
      out.message = "candidate '" + req.target + "' refused during its shadow phase (" + FaultName(reply.reason) + "); '" +
                    active + "' keeps running";
      return out;
    }
    if (req.verb == "shadow") {
      out.message = "shadowed '" + req.target + "' for " + std::to_string(reply.shadow_cycles) + " cycles";
    } else {
      out.message = "'" + req.target + "' active (was '" + active + "')";
      param_version_.store(param_history_[req.target].size());
    }
    return out;
  }
  if (req.verb == "params" || req.verb == "params_rollback") {
    const std::string name = req.target.empty() ? active : req.target;
    const config::ControllerConfig* cfg = config_.FindController(name);
    if (cfg == nullptr) return refused(CommandResult::kInvalid, "no controller '" + name + "' in the deployment");
    auto& history = param_history_[name];
    const bool is_active = name == active;
    // The active controller's live instance (retired ones were drained above, so it is the only
    // instance of that name).
    ControllerInstance* instance = nullptr;
    if (is_active) {
      const auto it = std::find_if(instances_.begin(), instances_.end(), [&](const auto& p) { return p->name() == name; });
      if (it != instances_.end()) instance = it->get();
    }
    std::vector<Setting> next;
    if (req.verb == "params_rollback") {
      if (history.size() < 2) return refused(CommandResult::kRefused, "'" + name + "' has no earlier parameters to roll back to");
      next = history[history.size() - 2];
    } else if (req.replace_params) {
      auto same = [](const std::vector<Setting>& a, const std::vector<Setting>& b) {
        if (a.size() != b.size()) return false;
        for (const auto& s : a) {
          const auto it = std::find_if(b.begin(), b.end(), [&](const Setting& t) { return t.key == s.key; });
          if (it == b.end() || it->value != s.value) return false;
        }
        return true;
      };
      if (same(*req.replace_params, history.back())) return {CommandResult::kOk, "parameters of '" + name + "' unchanged", 0, ""};
      next = *req.replace_params;
    } else {
      std::vector<Setting> sets;
      try {
        sets = ParseSets(req.text);
      } catch (const std::exception& e) {
        return refused(CommandResult::kInvalid, e.what());
      }
      if (sets.empty()) {
        // A query: the effective parameters and the schema.
        std::unique_ptr<ControllerInstance> probe;
        const ControllerInstance* shown = instance;
        if (shown == nullptr) {
          try {
            probe = std::make_unique<ControllerInstance>(loader_->Load(cfg->plugin), rig_, *cfg, &history.back());
          } catch (const std::exception& e) {
            return refused(CommandResult::kRefused, e.what());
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
    if (!is_active || instance == nullptr) {
      // Validate by configuring a throwaway instance; the next swap to it uses them.
      try {
        ControllerInstance probe(loader_->Load(cfg->plugin), rig_, *cfg, &next);
      } catch (const std::exception& e) {
        return refused(CommandResult::kInvalid, e.what());
      }
      if (req.verb == "params_rollback") history.pop_back();
      else history.push_back(next);
      return {CommandResult::kOk, "parameters of '" + name + "' stored (version " + std::to_string(history.size()) + "); they apply at its next swap", 0, ""};
    }
    rl_param_block* block = nullptr;
    try {
      block = instance->PrepareParams(next);
    } catch (const std::exception& e) {
      return refused(CommandResult::kInvalid, e.what());
    }
    msg.kind = RtRequestMessage::kParams;
    msg.block = block;
    auto out = PostAndWait(msg, 0.0, &reply);
    if (out.result != CommandResult::kOk) return out;  // the RT thread hands the block back
    if (req.verb == "params_rollback") history.pop_back();
    else history.push_back(next);
    instance->set_params(history.back());
    param_version_.store(history.size());
    out.message = "parameters of '" + name + "' version " + std::to_string(history.size()) + " in effect";
    return out;
  }
  return refused(CommandResult::kUnknownVerb, "unknown verb \"" + req.verb + "\"");  // not reached: ValidateCommand knows the verbs
}

void Executive::ReloadParameters() {
  config::Deployment fresh;
  try {
    fresh = config::LoadDeployment(config_.path);
  } catch (const config::ConfigError& e) {
    event_log_->Report(Severity::kError, "reload", stats_.cycle.load(), fmt::format("SIGHUP: {} refused, parameters unchanged: {}", config_.path, e.what()));
    return;
  }
  for (const auto& c : fresh.controllers) {
    const config::ControllerConfig* old = config_.FindController(c.name);
    if (old == nullptr || old->plugin != c.plugin) {
      event_log_->Report(Severity::kWarning, "reload", stats_.cycle.load(), fmt::format("SIGHUP: controller '{}' is new or has another plugin: that needs a restart", c.name));
      continue;
    }
    CommandRequest req;
    req.verb = "params";
    req.target = c.name;
    req.replace_params = c.params;
    const CommandOutcome out = Submit(req);
    if (out.result == CommandResult::kOk) event_log_->Report(Severity::kInfo, "params", out.effective_cycle, "SIGHUP: " + out.message);
    else event_log_->Report(Severity::kError, "reload", stats_.cycle.load(), fmt::format("SIGHUP: parameters of '{}' refused, the previous ones stay: {}", c.name, out.message));
  }
  event_log_->Report(Severity::kInfo, "reload", stats_.cycle.load(), fmt::format("SIGHUP: controller parameters reloaded from {}; other changes to the file need a restart", config_.path));
}

void Executive::RecordCommand(const std::string& who, const CommandRequest& req, const CommandOutcome& out) {
  const std::string what = req.target.empty() ? req.verb : req.verb + " " + req.target;
  if (out.result == CommandResult::kOk && out.effective_cycle == 0) {
    // A query (params without changes) or a no-op: nothing happened to the rig.
    spdlog::debug("command {} from {}: {}", what, who, out.message);
  } else if (out.result == CommandResult::kOk) {
    event_log_->Report(Severity::kInfo, req.verb, out.effective_cycle, fmt::format("{} from {}: {}", what, who, out.message), who);
  } else {
    event_log_->Report(Severity::kWarning, "refused", stats_.cycle.load(), fmt::format("{} from {} refused: {}", what, who, out.message), who);
  }
  if (audit_ == nullptr) return;
  // The audit trail: every command, carried out or refused, with who sent it and the cycle.
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&secs, &utc);
  char stamp[96];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03lldZ", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<long long>(ms));
  json::Writer w;
  w.BeginObject().Key("utc").String(stamp).Key("rig").String(config_.rig.name).Key("cycle").Unsigned(out.effective_cycle > 0 ? out.effective_cycle : stats_.cycle.load());
  w.Key("who").String(who).Key("verb").String(req.verb).Key("target").String(req.target).Key("values").Numbers(req.values).Key("ramp_s").Number(req.ramp_s);
  w.Key("text").String(req.text).Key("result").Integer(static_cast<int>(out.result)).Key("applied").Bool(out.result == CommandResult::kOk && out.effective_cycle > 0);
  w.Key("message").String(out.message).EndObject();
  std::fprintf(audit_, "%s\n", w.str().c_str());
  std::fflush(audit_);
}

void Executive::CommandThreadMain() {
  auto answer = [&](const rotorlab_msg_Command& cmd, const CommandRequest& req, const CommandOutcome& out) {
    rotorlab_msg_CommandReply r{};
    ipc::CopyString(r.rig, config_.rig.name);
    ipc::CopyString(r.client, cmd.client);
    r.id = cmd.id;
    r.result = static_cast<int32_t>(out.result);
    ipc::CopyString(r.message, out.message);
    r.effective_cycle = out.effective_cycle;
    ipc::CopyString(r.text, out.text);
    (void)reply_writer_->Write(&r);
    RecordCommand(cmd.client, req, out);
  };
  while (!stop_.load()) {
    DrainEvents();
    if (command_wait_) {
      (void)command_wait_->Wait(local_commands_ ? 0.02 : 0.05);  // any of the three command topics
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (size_t k = 0; k < command_readers_.size() && command_readers_[k]; ++k) {
      const char* topic = kCommandTopics[k];
      command_readers_[k]->TakeEach<rotorlab_msg_Command>([&](const rotorlab_msg_Command& cmd) {
        if (config_.rig.name != cmd.rig) return;  // another rig's command on the same domain
        CommandRequest req;
        req.verb = cmd.verb;
        req.target = cmd.target;
        req.values.assign(cmd.values._buffer, cmd.values._buffer + cmd.values._length);
        req.ramp_s = cmd.ramp_s;
        req.text = cmd.text;
        // Expired, from the future, or a replay: refused before anything else looks at it.
        if (auto stale = replay_guard_.Check(cmd.client, cmd.id, cmd.issued_unix_ns, RealtimeNowNs())) return answer(cmd, req, *stale);
        // The topic is the role (DDS Security grants per topic): a verb on a topic not its own is refused.
        if (!ipc::VerbAllowedOn(req.verb, topic)) {
          return answer(cmd, req, {CommandResult::kRefused, "refused: " + req.verb + " must come on " + ipc::CommandTopicFor(req.verb), 0, ""});
        }
        answer(cmd, req, Submit(req));
      });
    }
    if (local_commands_) {
      local_commands_->Poll([&](const CommandRequest& req, const std::string& who) {
        const CommandOutcome out = Submit(req);
        RecordCommand(who, req, out);
        return out;
      });
    }
  }
}

}  // namespace rotorlab::daemon
