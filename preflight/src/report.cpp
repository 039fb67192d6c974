#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rotorlab/common/json.hpp"
#include "rotorlab/preflight/preflight.hpp"
#include "rotorlab/protocol/command.hpp"

namespace rotorlab::preflight {
namespace {

std::string Fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void Margin(json::Writer& w, const char* key, bool infinite, double value) {
  w.Key(key);
  if (infinite) w.Null();
  else w.Number(value);
}

}  // namespace

std::string ReportJson(const Report& r) {
  json::Writer w;
  w.BeginObject().Key("passed").Bool(r.passed).Key("failures").BeginArray();
  for (const Failure& f : r.failures) w.BeginObject().Key("kind").String(KindName(f.kind)).Key("detail").String(f.detail).EndObject();
  w.EndArray();
  w.Key("plugin").BeginObject().Key("name").String(r.name).Key("version").String(r.version).Key("abi_version").Unsigned(r.abi_version);
  w.Key("struct_size").Unsigned(r.struct_size).Key("n_y").Unsigned(r.n_y).Key("n_r").Unsigned(r.n_r).Key("n_u").Unsigned(r.n_u);
  w.Key("schema_entries").Unsigned(r.schema_entries).EndObject();
  w.Key("updates").Unsigned(r.updates).Key("period_us").Number(r.period_us);
  w.Key("update_time_us").BeginObject().Key("p50").Number(r.update_p50_us).Key("p99").Number(r.update_p99_us).Key("max").Number(r.update_max_us).EndObject();
  w.Key("rt_path").BeginObject().Key("checked").Bool(r.guard_active).Key("allocations").Unsigned(r.counts.allocations);
  w.Key("frees").Unsigned(r.counts.frees).Key("locks").Unsigned(r.counts.locks).EndObject();
  w.Key("closed_loop").BeginObject().Key("certified").Bool(r.certified);
  w.Key("spectral_radius");
  if (r.certified) w.Number(r.spectral_radius);
  else w.Null();
  w.Key("controller_order").Unsigned(r.controller_order).Key("margins").BeginArray();
  for (const LoopMargins& m : r.margins) {
    w.BeginObject().Key("input").String(m.input);
    Margin(w, "gain_margin_db", m.gain_margin_infinite, m.gain_margin_db);
    Margin(w, "phase_margin_deg", m.phase_margin_infinite, m.phase_margin_deg);
    w.EndObject();
  }
  w.EndArray().Key("note").String(r.certificate_note).EndObject();
  w.Key("step").BeginObject().Key("reference").Numbers(r.reference).Key("outputs").BeginObject();
  for (const AxisStep& s : r.step) {
    w.Key(s.output).BeginObject().Key("rise_s").Number(s.rise_s).Key("settling_s").Number(s.settling_s).Key("overshoot").Number(s.overshoot);
    w.Key("sse").Number(s.sse).Key("iae").Number(s.iae).EndObject();
  }
  w.EndObject().EndObject().EndObject();
  return w.str();
}

std::string ReportText(const Report& r) {
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };
  if (!r.name.empty()) line("plugin       " + r.name + " " + r.version + ", ABI " + std::to_string(r.abi_version) + ", " + std::to_string(r.schema_entries) + " parameters");
  if (r.ran) {
    line("closed loop  " + std::to_string(r.updates) + " updates, period " + Fixed(r.period_us, 1) + " us");
    line("update time  p50 " + Fixed(r.update_p50_us, 2) + " us, p99 " + Fixed(r.update_p99_us, 2) + " us, max " + Fixed(r.update_max_us, 2) + " us");
    line(r.guard_active ? "RT path      " + std::to_string(r.counts.allocations) + " allocations, " + std::to_string(r.counts.frees) + " frees, " +
                              std::to_string(r.counts.locks) + " locks"
                        : "RT path      not checked (no guard in this process)");
    for (const AxisStep& s : r.step) {
      line("step " + s.output + std::string(std::max<size_t>(1, 8 - s.output.size()), ' ') + "rise " + Fixed(s.rise_s, 2) + " s, settling " + Fixed(s.settling_s, 2) +
           " s, overshoot " + Fixed(100.0 * s.overshoot, 1) + " %, sse " + Fixed(s.sse, 4));
    }
  }
  if (r.certified) {
    line("linear       spectral radius " + Fixed(r.spectral_radius, 6) + ", controller order " + std::to_string(r.controller_order));
    for (const LoopMargins& m : r.margins) {
      line("margins " + m.input + std::string(std::max<size_t>(1, 5 - m.input.size()), ' ') + "gain " +
           (m.gain_margin_infinite ? std::string("inf") : Fixed(m.gain_margin_db, 1) + " dB") + ", phase " +
           (m.phase_margin_infinite ? std::string("inf") : Fixed(m.phase_margin_deg, 1) + " deg"));
    }
  }
  if (!r.certificate_note.empty()) line("certificate  " + r.certificate_note);
  if (r.passed) {
    line("PASSED");
  } else {
    line("FAILED");
    for (const Failure& f : r.failures) line("  " + std::string(KindName(f.kind)) + ": " + f.detail);
  }
  return out;
}

std::vector<Setting> ParseParams(const std::string& text) {
  // The command line's syntax onto the one parser of parameter settings (protocol::ParseSets, as
  // `rotorlab params --set` and the daemon use): top-level commas separate entries, brackets hold
  // an array's commas (and stay: "[0.5]" is an array of one).
  std::string sets;
  int depth = 0;
  for (char c : text) {
    if (c == '[') {
      ++depth;
      sets += c;
    } else if (c == ']') {
      --depth;
      sets += c;
    } else if (c == ',' && depth == 0) {
      sets += ';';
    } else if (c != ' ' || depth == 0) {
      sets += c;
    }
  }
  if (depth != 0) throw std::invalid_argument("--params: unbalanced brackets in '" + text + "'");
  try {
    return protocol::ParseSets(sets);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--params: ") + e.what());
  }
}

}  // namespace rotorlab::preflight
