#include "excitation_tables.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace rotorlab::config::detail {

std::vector<ExcitationConfig> ReadExcitationEntries(Section& top) {
  std::vector<ExcitationConfig> out;
  static const std::vector<std::string> kSignals{"prbs", "chirp", "multisine", "steps"};  // control::ExcitationKind's order
  for (Section& t : top.TableArray("excitation")) {
    ExcitationConfig e;
    e.line = t.line();
    e.channel = t.Identifier("channel", std::nullopt);
    const std::string signal = t.String("signal", std::nullopt, kSignals);
    e.signal.kind = static_cast<control::ExcitationKind>(std::find(kSignals.begin(), kSignals.end(), signal) - kSignals.begin());
    e.signal.amplitude = t.Number("amplitude", std::nullopt, 1e-12, 1e12, "input units");
    e.t_s = t.Number("t", 0.0, 0.0, 1e9, "s");
    e.signal.duration_s = t.Number("duration_s", std::nullopt, 1e-6, 1e9, "s");
    const bool chirp = e.signal.kind == control::ExcitationKind::kChirp;
    if (chirp) {
      if (t.has("band_hz")) t.Fail("band_hz", "a chirp sweeps from f0_hz to f1_hz; band_hz is for prbs, multisine and steps");
      e.signal.f0_hz = t.Number("f0_hz", std::nullopt, 0.0, 1e6, "Hz");
      e.signal.f1_hz = t.Number("f1_hz", std::nullopt, 1e-9, 1e6, "Hz");
    } else {
      for (const char* key : {"f0_hz", "f1_hz"}) {
        if (t.has(key)) t.Fail(key, "only a chirp has f0_hz and f1_hz; " + signal + " takes band_hz");
      }
      if (t.is_array("band_hz")) {
        const auto band = t.Numbers("band_hz", std::nullopt, 2, 2);
        if (!(band[0] >= 0.0 && band[0] < band[1])) t.Fail("band_hz", "expected [low, high] with 0 <= low < high [Hz]");
        e.signal.band_lo_hz = band[0];
        e.signal.band_hi_hz = band[1];
      } else {
        e.signal.band_hi_hz = t.Number("band_hz", std::nullopt, 1e-9, 1e6, "Hz");
      }
    }
    e.signal.seed = static_cast<uint64_t>(t.Number("seed", 1.0, 0.0, 9007199254740992.0, ""));
    e.open_loop = t.Bool("open_loop", false);
    if (t.has("trim")) {
      if (!e.open_loop) t.Fail("trim", "a trim is the input an open-loop excitation is around; with open_loop = false the signal is added to the controller's output");
      e.trim = t.Number("trim", std::nullopt, -1e12, 1e12, "input units");
    }
    t.Finish();
    out.push_back(e);
  }
  return out;
}

void CheckExcitationAtRate(const std::vector<ExcitationConfig>& entries, double rate_hz, const std::string& path) {
  for (size_t i = 0; i < entries.size(); ++i) {
    const ExcitationConfig& e = entries[i];
    // The signal itself: what it cannot generate at this rate (a band above half the rate, no
    // harmonic in a multisine's band) is refused here, by the entry's line.
    try {
      (void)control::ExcitationSignal(e.signal, 1.0 / rate_hz);
    } catch (const std::invalid_argument& err) {
      char rate[32];
      std::snprintf(rate, sizeof rate, "%g", rate_hz);
      throw ConfigError(path, e.line, "excitation", std::string(err.what()).substr(std::string("excitation: ").size()) + " (at executive.rate_hz = " + rate + ")");
    }
    for (size_t j = 0; j < i; ++j) {
      const ExcitationConfig& other = entries[j];
      if (other.channel == e.channel && e.t_s < other.t_s + other.signal.duration_s && other.t_s < e.t_s + e.signal.duration_s) {
        throw ConfigError(path, e.line, "excitation", "overlaps the excitation of '" + e.channel + "' at line " + std::to_string(other.line) +
                                                          ": one signal per input at a time");
      }
    }
  }
}

toml::table ExcitationTable(const ExcitationConfig& e) {
  toml::table t{{"channel", e.channel}, {"signal", control::ExcitationKindName(e.signal.kind)}, {"amplitude", e.signal.amplitude},
                {"t", e.t_s}, {"duration_s", e.signal.duration_s}, {"seed", static_cast<int64_t>(e.signal.seed)}, {"open_loop", e.open_loop}};
  if (e.signal.kind == control::ExcitationKind::kChirp) {
    t.insert_or_assign("f0_hz", e.signal.f0_hz);
    t.insert_or_assign("f1_hz", e.signal.f1_hz);
  } else if (e.signal.band_lo_hz > 0.0) {
    t.insert_or_assign("band_hz", toml::array{e.signal.band_lo_hz, e.signal.band_hi_hz});
  } else {
    t.insert_or_assign("band_hz", e.signal.band_hi_hz);
  }
  if (e.trim) t.insert_or_assign("trim", *e.trim);
  return t;
}

}  // namespace rotorlab::config::detail
