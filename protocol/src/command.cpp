#include "rotorlab/protocol/command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace rotorlab::protocol {
namespace {

CommandOutcome Refuse(CommandResult code, std::string why) { return CommandOutcome{code, std::move(why), 0, ""}; }

// A controller name as the deployment allows them: [a-z0-9_-], 1..48 characters. Anything else
// (a path, "..", a NUL, spaces) is not looked up at all.
bool IsName(const std::string& s) {
  if (s.empty() || s.size() > 48) return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string Configured(const config::Deployment& d) {
  std::string known;
  for (const auto& c : d.controllers) known += (known.empty() ? "" : ", ") + c.name;
  return known;
}

}  // namespace

std::vector<Setting> ParseSets(const std::string& text) {
  std::vector<Setting> out;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line, '\n')) {
    std::istringstream parts(line);
    std::string item;
    while (std::getline(parts, item, ';')) {
      if (item.empty()) continue;
      const auto eq = item.find('=');
      if (eq == std::string::npos || eq == 0) throw std::invalid_argument("expected key=value, got \"" + item + "\"");
      Setting s;
      s.key = item.substr(0, eq);
      const std::string v = item.substr(eq + 1);
      char* end = nullptr;
      const double number = std::strtod(v.c_str(), &end);
      if (v == "true" || v == "false") {
        s.value = v == "true";
      } else if (!v.empty() && end == v.c_str() + v.size()) {
        if (!std::isfinite(number)) throw std::invalid_argument("parameter '" + s.key + "': not a finite number");
        s.value = number;
      } else if (v.find(',') != std::string::npos || (v.size() >= 2 && v.front() == '[' && v.back() == ']')) {
        // "a,b,c", or in brackets, which also writes an array of one: "[0.5]".
        const bool bracketed = v.front() == '[' && v.back() == ']';
        std::vector<double> numbers;
        std::istringstream list(bracketed ? v.substr(1, v.size() - 2) : v);
        for (std::string cell; std::getline(list, cell, ',');) {
          char* e = nullptr;
          const double x = std::strtod(cell.c_str(), &e);
          if (cell.empty() || e != cell.c_str() + cell.size() || !std::isfinite(x)) throw std::invalid_argument("parameter '" + s.key + "': bad number list");
          numbers.push_back(x);
        }
        if (numbers.empty()) throw std::invalid_argument("parameter '" + s.key + "': an empty number list");
        s.value = numbers;
      } else {
        s.value = v;
      }
      out.push_back(std::move(s));
    }
  }
  return out;
}

std::optional<CommandRequest> Decode(const WireCommand& wire, CommandOutcome* refusal) {
  const auto verb = ParseVerb(wire.verb);
  if (!verb) {
    *refusal = UnknownVerb(wire.verb);
    return std::nullopt;
  }
  CommandRequest r;
  r.verb = *verb;
  r.target = wire.target;
  r.values = wire.values;
  r.ramp_s = wire.ramp_s;
  r.text = wire.text;
  return r;
}

CommandOutcome UnknownVerb(std::string_view name) {
  return Refuse(CommandResult::kUnknownVerb, "unknown verb \"" + std::string(name.substr(0, 32)) + "\" (known: " + KnownVerbs() + ")");
}

std::string KnownVerbs() {
  std::string out;
  for (const auto& v : kVerbTable) out += (out.empty() ? "" : ", ") + std::string(v.name);
  return out;
}

std::optional<CommandOutcome> ValidateCommand(const CommandRequest& req, const config::Deployment& d, size_t n_outputs) {
  const VerbInfo& verb = Info(req.verb);
  if (req.values.size() > 16) return Refuse(CommandResult::kInvalid, "at most 16 values");
  if (req.text.size() > 1024) return Refuse(CommandResult::kInvalid, "text longer than 1024 bytes");
  if (verb.values == ValuesKind::kPerReference) {
    if (req.values.size() != n_outputs) {
      return Refuse(CommandResult::kInvalid, "expected " + std::to_string(n_outputs) + " reference values, got " + std::to_string(req.values.size()));
    }
    for (size_t i = 0; i < req.values.size(); ++i) {
      if (!std::isfinite(req.values[i])) return Refuse(CommandResult::kInvalid, "reference " + std::to_string(i) + " is not finite");
    }
    if (auto why = config::OutsideEnvelope(d.rig, req.values)) return Refuse(CommandResult::kInvalid, *why);
    if (!std::isfinite(req.ramp_s) || req.ramp_s < 0.0 || req.ramp_s > 3600.0) return Refuse(CommandResult::kInvalid, "ramp must be 0..3600 s");
  }
  const bool needs_controller = verb.target == TargetKind::kController;
  const bool may_name_controller = verb.target == TargetKind::kControllerOrActive;
  if (needs_controller || (may_name_controller && !req.target.empty())) {
    if (!IsName(req.target)) return Refuse(CommandResult::kInvalid, "not a controller name (expected [a-z0-9_-], 1..48 characters; configured: " + Configured(d) + ")");
    if (d.FindController(req.target) == nullptr) {
      return Refuse(CommandResult::kInvalid, "no controller '" + req.target + "' in the deployment (configured: " + Configured(d) + ")");
    }
  }
  if (verb.values == ValuesKind::kShadowCycles) {
    const double shadow = ShadowCycles(req);
    const bool must_shadow = verb.default_shadow_cycles > 0;  // shadow: at least one cycle; swap: 0 = none
    if (!std::isfinite(shadow) || shadow < 0 || shadow > 600.0 * d.executive.rate_hz || (must_shadow && shadow < 1)) {
      return Refuse(CommandResult::kInvalid, "shadow cycles must be 1..600 s worth of cycles (0 for a swap without shadow)");
    }
  }
  if (verb.text == TextKind::kKeyValues && !req.replace_params) {
    try {
      (void)ParseSets(req.text);
    } catch (const std::exception& e) {
      return Refuse(CommandResult::kInvalid, e.what());
    }
  }
  if (verb.text == TextKind::kExcitation) {
    try {
      (void)config::ParseExcitation(req.text, "the excite command", d.executive.rate_hz);
    } catch (const std::exception& e) {
      return Refuse(CommandResult::kInvalid, e.what());
    }
  }
  return std::nullopt;
}

double ShadowCycles(const CommandRequest& req) noexcept { return req.values.empty() ? Info(req.verb).default_shadow_cycles : req.values[0]; }

std::optional<CommandOutcome> ReplayGuard::Check(const std::string& client, uint64_t id, int64_t issued_unix_ns, int64_t now_unix_ns) {
  // Forget what has aged out: a replay older than max_age is refused as expired anyway.
  while (!by_time_.empty() && static_cast<long double>(now_unix_ns) - static_cast<long double>(by_time_.front().first) > static_cast<long double>(max_age_ns_)) {
    seen_.erase(by_time_.front().second);
    by_time_.pop_front();
  }
  if (issued_unix_ns == 0) return Refuse(CommandResult::kRefused, "refused: the command carries no issue time");
  // The stamp is the sender's: any 64-bit value. The age in long double, so that a stamp near
  // INT64_MIN or MAX cannot overflow the subtraction (the fuzzer found that one).
  const long double age_ns = static_cast<long double>(now_unix_ns) - static_cast<long double>(issued_unix_ns);
  const auto ms = [](long double ns) { return std::to_string(static_cast<long long>(std::min<long double>(ns / 1e6L, 9.2e15L))); };
  if (age_ns > static_cast<long double>(max_age_ns_)) return Refuse(CommandResult::kRefused, "refused: expired (issued " + ms(age_ns) + " ms ago)");
  if (-age_ns > static_cast<long double>(max_age_ns_)) return Refuse(CommandResult::kRefused, "refused: issued " + ms(-age_ns) + " ms in the future (clocks apart?)");
  auto key = std::make_pair(client, id);
  if (seen_.count(key) != 0) return Refuse(CommandResult::kRefused, "refused: replayed (this client's id " + std::to_string(id) + " was already received)");
  if (seen_.size() >= capacity_) return Refuse(CommandResult::kRefused, "refused: too many commands (" + std::to_string(capacity_) + " within the age limit)");
  seen_.insert(key);
  by_time_.emplace_back(now_unix_ns, std::move(key));
  return std::nullopt;
}

}  // namespace rotorlab::protocol
