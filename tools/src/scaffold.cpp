#include "scaffold.hpp"

#include <map>
#include <stdexcept>

namespace rotorlab::tools {
namespace {

// What the scaffold's law needs to know of each rig: its signals, which outputs drive which inputs
// (u = u_trim + mix · pid(e)), and default gains that the preflight passes on the rig's model
// (tests/sdk/sdk_test.sh checks the scaffold of each plant with `rotorlab controller check`).
struct PlantData {
  int ny, nu;
  std::string outputs, inputs;     // comma-separated names, for comments and docs
  std::string mix;                 // C initializer rows, one per input
  std::string mix_doc;
  std::string kp, ki, kd, trim;    // C initializer lists
  std::string tau;
  std::string lead, lag;           // per input: a lead (T_lead s + 1)/(T_lag s + 1) for the motors' lags
  std::string deployment;          // the shipped deployment to try it with
};

const std::map<std::string, PlantData>& Plants() {
  static const std::map<std::string, PlantData> plants{
      {"trms",
       {2, 2, "az, el", "main, tail", "{0.0, 1.0}, {1.0, 0.0}", "the elevation drives the main rotor, the azimuth the tail rotor", "1.5, 1.0",
        "0.6, 0.4", "1.5, 1.5", "0.0, 0.0", "0.05", "1.432, 0.3842", "0.1, 0.05", "trms-sim.toml"}},
      {"ce150",
       {2, 2, "el, az", "main, tail", "{1.0, 0.0}, {0.0, 1.0}", "the elevation drives the main rotor, the azimuth the tail rotor", "3.0, 1.0",
        "0.02, 0.005", "60.0, 60.0", "0.0, 0.0", "0.1", "0.1, 0.25", "0.02, 0.05", "ce150-lmn.toml"}},
      {"quadrotor",
       {6, 4, "x, y, z, roll, pitch, yaw", "w1, w2, w3, w4",
        "{0.0, 0.0, 1.0, 0.0, -1.0, 1.0}, {0.0, 0.0, 1.0, 1.0, 0.0, -1.0}, {0.0, 0.0, 1.0, 0.0, 1.0, 1.0}, {0.0, 0.0, 1.0, -1.0, 0.0, -1.0}",
        "collective thrust from z, roll from w2 - w4, pitch from w3 - w1, yaw from (w1 + w3) - (w2 + w4); x and y are not controlled",
        "0.0, 0.0, 100.0, 40.0, 40.0, 60.0", "0.0, 0.0, 20.0, 5.0, 5.0, 5.0", "0.0, 0.0, 70.0, 10.0, 10.0, 40.0", "491.4, 491.4, 491.4, 491.4", "0.02",
        "0.0, 0.0, 0.0, 0.0", "0.01, 0.01, 0.01, 0.01", "quad-pid.toml"}},
  };
  return plants;
}

std::string Fill(std::string text, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) {
    const std::string token = "@" + key + "@";
    for (size_t at = text.find(token); at != std::string::npos; at = text.find(token, at + value.size())) text.replace(at, token.size(), value);
  }
  return text;
}

constexpr const char* kCMakeCpp = R"TPL(# @NAME@: a rotorlab controller plugin, built against the installed SDK (rotorlab-dev).
#   cmake -S . -B build && cmake --build build && ctest --test-dir build
cmake_minimum_required(VERSION 3.22)
project(@NAME@ LANGUAGES CXX)

find_package(rotorlab 0.4 REQUIRED)

# librotorlab_@NAME@.so: what a deployment's `plugin = "@NAME@"` loads.
rotorlab_add_controller(@NAME@ SOURCES src/@NAME@.cpp)

# The law on its own, and the plugin's table through the C ABI.
enable_testing()
add_executable(@NAME@_test tests/@NAME@_test.cpp)
target_link_libraries(@NAME@_test PRIVATE rotorlab::plugin_api ${CMAKE_DL_LIBS})
target_include_directories(@NAME@_test PRIVATE src)
set_target_properties(@NAME@_test PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
target_compile_definitions(@NAME@_test PRIVATE PLUGIN_FILE="$<TARGET_FILE:@NAME@>")
add_dependencies(@NAME@_test @NAME@)
add_test(NAME @NAME@_test COMMAND @NAME@_test)
)TPL";

constexpr const char* kCMakeC = R"TPL(# @NAME@: a rotorlab controller plugin in C, built against the installed SDK (rotorlab-dev).
#   cmake -S . -B build && cmake --build build && ctest --test-dir build
# (Without CMake: cc -std=c11 -O2 -fPIC -shared $(pkg-config --cflags rotorlab-plugin) -o librotorlab_@NAME@.so src/@NAME@.c -lm)
cmake_minimum_required(VERSION 3.22)
project(@NAME@ LANGUAGES C)

find_package(rotorlab 0.4 REQUIRED)

# librotorlab_@NAME@.so: what a deployment's `plugin = "@NAME@"` loads.
rotorlab_add_controller(@NAME@ SOURCES src/@NAME@.c LINK m)

enable_testing()
add_executable(@NAME@_test tests/@NAME@_test.c)
target_link_libraries(@NAME@_test PRIVATE rotorlab::plugin_abi ${CMAKE_DL_LIBS} m)
target_compile_definitions(@NAME@_test PRIVATE PLUGIN_FILE="$<TARGET_FILE:@NAME@>")
add_dependencies(@NAME@_test @NAME@)
add_test(NAME @NAME@_test COMMAND @NAME@_test)
)TPL";

constexpr const char* kLawHpp = R"TPL(#pragma once
// @NAME@'s control law, apart from the plugin shell (src/@NAME@.cpp) so that the test drives it
// directly. A PID per output on the error r - y, its derivative on the measurement (no kick on a
// reference step) through a first-order low-pass, mixed into the inputs, each through a lead
// (T_lead s + 1)/(T_lag s + 1) that cancels its motor's lag (T_lead = 0: none, Tustin-discretized):
//   u = u_trim + lead(mix * pid(e)) + offset,  clipped to the rig's limits,
// with conditional integration (an output's integrator holds while an input it drives is at a
// limit) and a bumpless start: an output that alone drives an input seeds its integrator with the
// last command; for the other inputs an offset makes the first output the last command and decays
// over bumpless_tau_s. Rig: @PLANT@ (outputs @OUTPUTS@; inputs @INPUTS@).
// Realtime-safe: Activate and Update touch fixed arrays only.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace @NAME@ {

inline constexpr std::size_t kOutputs = @NY@, kInputs = @NU@;
/// mix[input][output]: @MIX_DOC@.
inline constexpr double kMix[kInputs][kOutputs] = {@MIX@};

struct Gains {
  std::array<double, kOutputs> kp{@KP@};
  std::array<double, kOutputs> ki{@KI@};
  std::array<double, kOutputs> kd{@KD@};
  double derivative_tau_s = @TAU@;
  std::array<double, kInputs> u_trim{@TRIM@};
  std::array<double, kInputs> lead_s{@LEAD@};
  std::array<double, kInputs> lag_s{@LAG@};
  double bumpless_tau_s = 1.0;
};

class Law {
 public:
  Law(const Gains& gains, const double* u_min, const double* u_max) noexcept : g_(gains) {
    std::copy(u_min, u_min + kInputs, u_min_.begin());
    std::copy(u_max, u_max + kInputs, u_max_.begin());
  }

  /// A bumpless start from the last command.
  void Activate(const double* u_last) noexcept {
    std::copy(u_last, u_last + kInputs, offset_.begin());
    integral_ = {};
    rate_ = {};
    primed_ = false;
  }

  /// One update of dt_s [s].
  void Update(const double* y, const double* r, double dt_s, double* u) noexcept {
    const double a = dt_s / (g_.derivative_tau_s + dt_s);
    std::array<double, kOutputs> v{}, e{};
    for (std::size_t j = 0; j < kOutputs; ++j) {
      e[j] = r[j] - y[j];
      const double raw_rate = primed_ && dt_s > 0.0 ? (y[j] - last_y_[j]) / dt_s : 0.0;
      rate_[j] += a * (raw_rate - rate_[j]);
      last_y_[j] = y[j];
      v[j] = g_.kp[j] * e[j] + g_.ki[j] * integral_[j] - g_.kd[j] * rate_[j];
    }
    if (!primed_) {
      // Bumpless: an output that alone drives one input (and only it) takes the last command into
      // its integrator, so that nothing decays away; the offset covers the other inputs.
      for (std::size_t i = 0; i < kInputs; ++i) {
        std::size_t driver = kOutputs, drivers = 0, driven = 0;
        for (std::size_t j = 0; j < kOutputs; ++j) {
          if (kMix[i][j] != 0.0) {
            driver = j;
            ++drivers;
          }
        }
        if (drivers != 1 || g_.ki[driver] == 0.0) continue;
        for (std::size_t k = 0; k < kInputs; ++k) driven += kMix[k][driver] != 0.0 ? 1 : 0;
        if (driven != 1) continue;
        const double wanted = (offset_[i] - g_.u_trim[i]) / kMix[i][driver];  // offset_ holds u_last until now
        integral_[driver] = (wanted - (v[driver] - g_.ki[driver] * integral_[driver])) / g_.ki[driver];
        v[driver] = wanted;
      }
    }
    std::array<bool, kInputs> at_limit{};
    for (std::size_t i = 0; i < kInputs; ++i) {
      double mixed = 0.0;
      for (std::size_t j = 0; j < kOutputs; ++j) mixed += kMix[i][j] * v[j];
      if (g_.lead_s[i] > 0.0) {
        const double a2 = 2.0 * g_.lead_s[i], b2 = 2.0 * g_.lag_s[i];
        const double led = primed_ ? ((b2 - dt_s) * lead_out_[i] + (a2 + dt_s) * mixed - (a2 - dt_s) * lead_in_[i]) / (b2 + dt_s) : mixed;
        lead_in_[i] = mixed;
        lead_out_[i] = led;
        mixed = led;
      }
      const double raw = g_.u_trim[i] + mixed;
      if (!primed_) offset_[i] -= raw;  // the last command minus this output: no bump
      else offset_[i] *= std::exp(-dt_s / g_.bumpless_tau_s);
      const double wanted = raw + offset_[i];
      u[i] = std::clamp(wanted, u_min_[i], u_max_[i]);
      at_limit[i] = wanted != u[i];
    }
    for (std::size_t j = 0; j < kOutputs; ++j) {
      bool hold = false;
      for (std::size_t i = 0; i < kInputs; ++i) hold = hold || (kMix[i][j] != 0.0 && at_limit[i]);
      if (!hold) integral_[j] += e[j] * dt_s;
    }
    primed_ = true;
  }

 private:
  Gains g_;
  std::array<double, kInputs> u_min_{}, u_max_{}, offset_{}, lead_in_{}, lead_out_{};
  std::array<double, kOutputs> integral_{}, rate_{}, last_y_{};
  bool primed_ = false;
};

}  // namespace @NAME@
)TPL";

constexpr const char* kPluginCpp = R"TPL(// @NAME@: the plugin shell around src/@NAME@_law.hpp. Its parameters are declared once, in
// kSchema: `rotorlab params` shows them, configure reads them by name, and a deployment's typo is
// refused. Configure runs off the real-time thread; Activate and Update run on it.
#include <rotorlab/plugin.hpp>

#include <optional>

#include "@NAME@_law.hpp"

namespace {

using rotorlab::plugin::ParamSet;

constexpr rl_param_schema kSchema[] = {
    {"kp", RL_PARAM_NUMBERS, "input units per output unit", -1e4, 1e4, 0, nullptr, nullptr, "proportional gains, one per output (@OUTPUTS@)"},
    {"ki", RL_PARAM_NUMBERS, "input units per output unit s", -1e4, 1e4, 0, nullptr, nullptr, "integral gains, one per output"},
    {"kd", RL_PARAM_NUMBERS, "input units s per output unit", -1e4, 1e4, 0, nullptr, nullptr, "derivative gains (on the measurement), one per output"},
    {"derivative_tau", RL_PARAM_NUMBER, "s", 1e-4, 10, @TAU@, nullptr, nullptr, "the derivative's low-pass time constant"},
    {"u_trim", RL_PARAM_NUMBERS, "input units", -1e4, 1e4, 0, nullptr, nullptr, "input offsets, one per input (@INPUTS@)"},
    {"lead", RL_PARAM_NUMBERS, "s", 0, 100, 0, nullptr, nullptr, "lead zero per input, its motor's lag (0: no lead)"},
    {"lag", RL_PARAM_NUMBERS, "s", 1e-3, 100, 0, nullptr, nullptr, "lead pole per input"},
};

class Controller final : public rotorlab::plugin::Controller {
 public:
  using rotorlab::plugin::Controller::Controller;

  void Configure(ParamSet& p) override {
    @NAME@::Gains g;  // the defaults; each array read must have their length
    p.Numbers("kp", g.kp);
    p.Numbers("ki", g.ki);
    p.Numbers("kd", g.kd);
    p.Numbers("u_trim", g.u_trim);
    p.Numbers("lead", g.lead_s);
    p.Numbers("lag", g.lag_s);
    g.derivative_tau_s = p.Number("derivative_tau");
    law_.emplace(g, rig().u_min, rig().u_max);
  }
  rl_status Activate(const rl_seed& seed) noexcept override {
    law_->Activate(seed.u_last);
    return RL_OK;
  }
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept override {
    law_->Update(in.y, in.r, in.dt_s, out.u);
    for (std::size_t i = 0; i < @NAME@::kInputs; ++i) {
      if (!std::isfinite(out.u[i])) return RL_ERR_NUMERIC;
    }
    return RL_OK;
  }

 private:
  std::optional<@NAME@::Law> law_;  // built in Configure
};

}  // namespace

ROTORLAB_EXPORT_CONTROLLER(Controller, "@NAME@", "0.1.0", @NAME@::kOutputs, @NAME@::kOutputs, @NAME@::kInputs, kSchema)
)TPL";

constexpr const char* kTestCpp = R"TPL(// @NAME@'s unit test, without a test framework: the law's promises (bumpless, within limits,
// integral action), then the built plugin through the C ABI as rotorlabd loads it.
#include <dlfcn.h>
#include <rotorlab/plugin_api.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "@NAME@_law.hpp"

namespace {
int failures = 0;
void Check(bool ok, const char* what) {
  std::printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) ++failures;
}
}  // namespace

int main() {
  using namespace @NAME@;
  double u_min[kInputs], u_max[kInputs], u_last[kInputs], u[kInputs], y[kOutputs] = {}, r[kOutputs] = {};
  for (std::size_t i = 0; i < kInputs; ++i) {
    u_min[i] = Gains{}.u_trim[i] - 2.0;
    u_max[i] = Gains{}.u_trim[i] + 2.0;
    u_last[i] = Gains{}.u_trim[i] + 0.25;
  }
  Law law(Gains{}, u_min, u_max);
  law.Activate(u_last);
  for (std::size_t j = 0; j < kOutputs; ++j) r[j] = y[j] = 0.1 * static_cast<double>(j);
  law.Update(y, r, 0.001, u);
  bool bumpless = true;
  for (std::size_t i = 0; i < kInputs; ++i) bumpless = bumpless && std::abs(u[i] - u_last[i]) < 1e-12;
  Check(bumpless, "the first update after Activate repeats the last command");

  std::mt19937 rng(1);
  std::uniform_real_distribution<double> any(-5.0, 5.0);
  bool inside = true;
  for (int k = 0; k < 10000; ++k) {
    for (std::size_t j = 0; j < kOutputs; ++j) {
      y[j] = any(rng);
      r[j] = any(rng);
    }
    law.Update(y, r, 0.001, u);
    for (std::size_t i = 0; i < kInputs; ++i) inside = inside && u[i] >= u_min[i] && u[i] <= u_max[i];
  }
  Check(inside, "every output within the limits");

  // A steady error on an output with integral action moves an input it drives, and keeps moving it.
  for (std::size_t j = 0; j < kOutputs; ++j) {
    if (Gains{}.ki[j] == 0.0) continue;
    std::size_t driven = 0;
    while (driven < kInputs && kMix[driven][j] == 0.0) ++driven;
    Law l(Gains{}, u_min, u_max);
    l.Activate(Gains{}.u_trim.data());
    double yy[kOutputs] = {}, rr[kOutputs] = {}, first[kInputs], later[kInputs];
    rr[j] = 0.01;
    l.Update(yy, rr, 0.001, first);
    for (int k = 0; k < 2000; ++k) l.Update(yy, rr, 0.001, later);
    Check(kMix[driven][j] * (later[driven] - first[driven]) > 0.0, "integral action on an output with ki != 0");
    break;
  }

  void* handle = dlopen(PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL);
  Check(handle != nullptr, "the plugin loads");
  if (handle == nullptr) {
    std::printf("%s\n", dlerror());
    return 1;
  }
  const auto entry = reinterpret_cast<rl_plugin_entry_fn>(dlsym(handle, RL_PLUGIN_ENTRY_SYMBOL));
  Check(entry != nullptr, "it exports the entry symbol");
  if (entry == nullptr) return 1;
  const rl_plugin* t = entry();
  Check(t->abi_version == RL_PLUGIN_ABI_VERSION && t->struct_size == sizeof(rl_plugin), "ABI version and table size");
  Check(std::strcmp(t->name, "@NAME@") == 0, "its name");
  Check(t->n_schema == 7 && std::strcmp(t->schema[0].key, "kp") == 0, "its parameter schema");
  const rl_rig_info rig{"test", "@PLANT@", kOutputs, kOutputs, kInputs, 0.001, u_min, u_max};
  char err[256] = {};
  rl_instance* inst = t->create(&rig, err, sizeof err);
  Check(inst != nullptr && t->configure(inst, nullptr, 0, err, sizeof err) == RL_OK, "create and configure with the defaults");
  const rl_param typo{"kq", RL_PARAM_NUMBER, 1.0, 0, nullptr, nullptr, 0};
  Check(t->configure(inst, &typo, 1, err, sizeof err) == RL_ERR_INVALID_PARAM, "an unknown parameter is refused");
  Check(t->configure(inst, nullptr, 0, err, sizeof err) == RL_OK, "configured again");
  const rl_seed seed{y, r, u_last};
  Check(t->activate(inst, &seed) == RL_OK, "activate");
  const rl_update_in in{1, 0.0, 0.001, 0.001, y, r};
  rl_update_out out{u};
  Check(t->update(inst, &in, &out) == RL_OK, "update");
  t->destroy(inst);
  dlclose(handle);
  std::printf("%s\n", failures == 0 ? "PASSED" : "FAILED");
  return failures == 0 ? 0 : 1;
}
)TPL";

constexpr const char* kPluginC = R"TPL(/* @NAME@: a rotorlab controller plugin in C against the plugin ABI alone (rotorlab/plugin_api.h).
 * A PID per output on the error r - y, its derivative on the measurement through a first-order
 * low-pass, mixed into the inputs, each through a lead (T_lead s + 1)/(T_lag s + 1) that cancels
 * its motor's lag (T_lead = 0: none): u = u_trim + lead(mix * pid(e)) + offset, clipped to the
 * rig's limits; conditional integration; a bumpless start (integrators seeded with the last
 * command, or an offset that makes the first output the last command and decays over 1 s).
 * Rig: @PLANT@ (outputs @OUTPUTS@; inputs @INPUTS@).
 * Realtime-safe: activate and update touch the instance only; create and configure allocate. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <rotorlab/plugin_api.h>

#define NY @NY@
#define NU @NU@

/* mix[input][output]: @MIX_DOC@. */
static const double kMix[NU][NY] = {@MIX@};
static const double kDefaultKp[NY] = {@KP@}, kDefaultKi[NY] = {@KI@}, kDefaultKd[NY] = {@KD@}, kDefaultTrim[NU] = {@TRIM@};
static const double kDefaultLead[NU] = {@LEAD@}, kDefaultLag[NU] = {@LAG@};

static const rl_param_schema kSchema[] = {
    {"kp", RL_PARAM_NUMBERS, "input units per output unit", -1e4, 1e4, 0, NULL, NULL, "proportional gains, one per output (@OUTPUTS@)"},
    {"ki", RL_PARAM_NUMBERS, "input units per output unit s", -1e4, 1e4, 0, NULL, NULL, "integral gains, one per output"},
    {"kd", RL_PARAM_NUMBERS, "input units s per output unit", -1e4, 1e4, 0, NULL, NULL, "derivative gains (on the measurement), one per output"},
    {"derivative_tau", RL_PARAM_NUMBER, "s", 1e-4, 10, @TAU@, NULL, NULL, "the derivative's low-pass time constant"},
    {"u_trim", RL_PARAM_NUMBERS, "input units", -1e4, 1e4, 0, NULL, NULL, "input offsets, one per input (@INPUTS@)"},
    {"lead", RL_PARAM_NUMBERS, "s", 0, 100, 0, NULL, NULL, "lead zero per input, its motor's lag (0: no lead)"},
    {"lag", RL_PARAM_NUMBERS, "s", 1e-3, 100, 0, NULL, NULL, "lead pole per input"},
};
#define N_SCHEMA (sizeof kSchema / sizeof kSchema[0])

struct rl_instance {
  double u_min[NU], u_max[NU];
  double kp[NY], ki[NY], kd[NY], tau, trim[NU], lead[NU], lag[NU];
  double integral[NY], rate[NY], last_y[NY], offset[NU], lead_in[NU], lead_out[NU];
  int primed;
};

static rl_instance* create(const rl_rig_info* rig, char* err, size_t len) {
  if (rig->n_y != NY || rig->n_u != NU) {
    snprintf(err, len, "@NAME@ is for %u outputs and %u inputs", NY, NU);
    return NULL;
  }
  rl_instance* s = calloc(1, sizeof *s);
  if (s == NULL) {
    snprintf(err, len, "out of memory");
    return NULL;
  }
  memcpy(s->u_min, rig->u_min, sizeof s->u_min);
  memcpy(s->u_max, rig->u_max, sizeof s->u_max);
  return s;
}

/* One array parameter of the right length with values in [lo, hi], or an error naming it. */
static int read_array(const rl_param* p, size_t n, double lo, double hi, double* dst, char* err, size_t len) {
  if (p->kind != RL_PARAM_NUMBERS || p->count != n) {
    snprintf(err, len, "'%s': expected an array of %zu numbers", p->key, n);
    return 0;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(p->numbers[i] >= lo && p->numbers[i] <= hi)) {
      snprintf(err, len, "'%s': expected values in [%g, %g]", p->key, lo, hi);
      return 0;
    }
    dst[i] = p->numbers[i];
  }
  return 1;
}

static rl_status configure(rl_instance* s, const rl_param* params, size_t n, char* err, size_t len) {
  memcpy(s->kp, kDefaultKp, sizeof s->kp);
  memcpy(s->ki, kDefaultKi, sizeof s->ki);
  memcpy(s->kd, kDefaultKd, sizeof s->kd);
  memcpy(s->trim, kDefaultTrim, sizeof s->trim);
  memcpy(s->lead, kDefaultLead, sizeof s->lead);
  memcpy(s->lag, kDefaultLag, sizeof s->lag);
  s->tau = @TAU@;
  for (size_t k = 0; k < n; ++k) {
    const rl_param* p = &params[k];
    int ok = 1;
    if (strcmp(p->key, "kp") == 0) ok = read_array(p, NY, -1e4, 1e4, s->kp, err, len);
    else if (strcmp(p->key, "ki") == 0) ok = read_array(p, NY, -1e4, 1e4, s->ki, err, len);
    else if (strcmp(p->key, "kd") == 0) ok = read_array(p, NY, -1e4, 1e4, s->kd, err, len);
    else if (strcmp(p->key, "u_trim") == 0) ok = read_array(p, NU, -1e4, 1e4, s->trim, err, len);
    else if (strcmp(p->key, "lead") == 0) ok = read_array(p, NU, 0, 100, s->lead, err, len);
    else if (strcmp(p->key, "lag") == 0) ok = read_array(p, NU, 1e-3, 100, s->lag, err, len);
    else if (strcmp(p->key, "derivative_tau") == 0) {
      ok = p->kind == RL_PARAM_NUMBER && p->number >= 1e-4 && p->number <= 10;
      if (ok) s->tau = p->number;
      else snprintf(err, len, "'derivative_tau': expected a number in [1e-4, 10] s");
    } else {
      snprintf(err, len, "unknown parameter '%s'", p->key);
      ok = 0;
    }
    if (!ok) return RL_ERR_INVALID_PARAM;
  }
  return RL_OK;
}

static rl_status activate(rl_instance* s, const rl_seed* seed) {
  memcpy(s->offset, seed->u_last, sizeof s->offset);
  memset(s->integral, 0, sizeof s->integral);
  memset(s->rate, 0, sizeof s->rate);
  s->primed = 0;
  return RL_OK;
}

static rl_status update(rl_instance* s, const rl_update_in* in, rl_update_out* out) {
  const double dt = in->dt_s, a = dt / (s->tau + dt);
  double v[NY], e[NY];
  int at_limit[NU];
  for (int j = 0; j < NY; ++j) {
    e[j] = in->r[j] - in->y[j];
    const double raw_rate = s->primed && dt > 0.0 ? (in->y[j] - s->last_y[j]) / dt : 0.0;
    s->rate[j] += a * (raw_rate - s->rate[j]);
    s->last_y[j] = in->y[j];
    v[j] = s->kp[j] * e[j] + s->ki[j] * s->integral[j] - s->kd[j] * s->rate[j];
  }
  if (!s->primed) {
    /* Bumpless: an output that alone drives one input (and only it) takes the last command into
     * its integrator, so that nothing decays away; the offset covers the other inputs. */
    for (int i = 0; i < NU; ++i) {
      int driver = -1, drivers = 0, driven = 0;
      for (int j = 0; j < NY; ++j) {
        if (kMix[i][j] != 0.0) {
          driver = j;
          ++drivers;
        }
      }
      if (drivers != 1 || s->ki[driver] == 0.0) continue;
      for (int k = 0; k < NU; ++k) driven += kMix[k][driver] != 0.0;
      if (driven != 1) continue;
      const double wanted = (s->offset[i] - s->trim[i]) / kMix[i][driver]; /* offset holds u_last until now */
      s->integral[driver] = (wanted - (v[driver] - s->ki[driver] * s->integral[driver])) / s->ki[driver];
      v[driver] = wanted;
    }
  }
  for (int i = 0; i < NU; ++i) {
    double mixed = 0.0;
    for (int j = 0; j < NY; ++j) mixed += kMix[i][j] * v[j];
    if (s->lead[i] > 0.0) { /* Tustin: (2a + T) x - (2a - T) x_prev + (2b - T) y_prev, over (2b + T) */
      const double a2 = 2.0 * s->lead[i], b2 = 2.0 * s->lag[i];
      const double led = s->primed ? ((b2 - dt) * s->lead_out[i] + (a2 + dt) * mixed - (a2 - dt) * s->lead_in[i]) / (b2 + dt) : mixed;
      s->lead_in[i] = mixed;
      s->lead_out[i] = led;
      mixed = led;
    }
    const double raw = s->trim[i] + mixed;
    if (!s->primed) s->offset[i] -= raw; /* the last command minus this output: no bump */
    else s->offset[i] *= exp(-dt / 1.0);
    const double wanted = raw + s->offset[i];
    out->u[i] = wanted < s->u_min[i] ? s->u_min[i] : wanted > s->u_max[i] ? s->u_max[i] : wanted;
    at_limit[i] = wanted != out->u[i];
    if (!isfinite(out->u[i])) return RL_ERR_NUMERIC;
  }
  for (int j = 0; j < NY; ++j) {
    int hold = 0;
    for (int i = 0; i < NU; ++i) hold = hold || (kMix[i][j] != 0.0 && at_limit[i]);
    if (!hold) s->integral[j] += e[j] * dt;
  }
  s->primed = 1;
  return RL_OK;
}

static rl_status deactivate(rl_instance* s) {
  (void)s;
  return RL_OK;
}

static void destroy(rl_instance* s) { free(s); }

__attribute__((visibility("default"))) const rl_plugin* rotorlab_plugin_entry(void) {
  static const rl_plugin table = {
      RL_PLUGIN_ABI_VERSION, sizeof(rl_plugin), "@NAME@", "0.1.0", NY, NY, NU, kSchema, N_SCHEMA,
      create, configure, activate, update, deactivate, destroy, NULL, NULL, NULL, NULL,
  };
  return &table;
}
)TPL";

constexpr const char* kTestC = R"TPL(/* @NAME@'s unit test: the built plugin through the C ABI, as rotorlabd loads it: its table, its
 * defaults, a refused parameter, a bumpless first update and every output within the limits. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <rotorlab/plugin_api.h>

#define NY @NY@
#define NU @NU@

static int failures = 0;
static void check(int ok, const char* what) {
  printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) ++failures;
}

int main(void) {
  static const double trim[NU] = {@TRIM@};
  double u_min[NU], u_max[NU], u_last[NU], u[NU], y[NY] = {0}, r[NY] = {0};
  for (int i = 0; i < NU; ++i) {
    u_min[i] = trim[i] - 2.0;
    u_max[i] = trim[i] + 2.0;
    u_last[i] = trim[i] + 0.25;
  }
  void* handle = dlopen(PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL);
  check(handle != NULL, "the plugin loads");
  if (handle == NULL) return 1;
  rl_plugin_entry_fn entry = (rl_plugin_entry_fn)dlsym(handle, RL_PLUGIN_ENTRY_SYMBOL);
  check(entry != NULL, "it exports the entry symbol");
  if (entry == NULL) return 1;
  const rl_plugin* t = entry();
  check(t->abi_version == RL_PLUGIN_ABI_VERSION && t->struct_size == sizeof(rl_plugin), "ABI version and table size");
  check(strcmp(t->name, "@NAME@") == 0, "its name");
  const rl_rig_info rig = {"test", "@PLANT@", NY, NY, NU, 0.001, u_min, u_max};
  char err[256] = {0};
  rl_instance* inst = t->create(&rig, err, sizeof err);
  check(inst != NULL && t->configure(inst, NULL, 0, err, sizeof err) == RL_OK, "create and configure with the defaults");
  const rl_param typo = {"kq", RL_PARAM_NUMBER, 1.0, 0, NULL, NULL, 0};
  check(t->configure(inst, &typo, 1, err, sizeof err) == RL_ERR_INVALID_PARAM, "an unknown parameter is refused");
  check(t->configure(inst, NULL, 0, err, sizeof err) == RL_OK, "configured again");
  const rl_seed seed = {y, r, u_last};
  check(t->activate(inst, &seed) == RL_OK, "activate");
  rl_update_in in = {1, 0.0, 0.001, 0.001, y, r};
  rl_update_out out = {u};
  check(t->update(inst, &in, &out) == RL_OK, "update");
  int bumpless = 1;
  for (int i = 0; i < NU; ++i) bumpless = bumpless && fabs(u[i] - u_last[i]) < 1e-12;
  check(bumpless, "the first update repeats the last command");
  int inside = 1;
  srand(1);
  for (int k = 0; k < 10000; ++k) {
    for (int j = 0; j < NY; ++j) {
      y[j] = 10.0 * rand() / RAND_MAX - 5.0;
      r[j] = 10.0 * rand() / RAND_MAX - 5.0;
    }
    in.cycle = (uint64_t)k + 2;
    inside = inside && t->update(inst, &in, &out) == RL_OK;
    for (int i = 0; i < NU; ++i) inside = inside && u[i] >= u_min[i] && u[i] <= u_max[i];
  }
  check(inside, "every output within the limits");
  t->destroy(inst);
  dlclose(handle);
  printf("%s\n", failures == 0 ? "PASSED" : "FAILED");
  return failures == 0 ? 0 : 1;
}
)TPL";

constexpr const char* kSnippet = R"TPL(# Add this to a deployment (a copy of @DEPLOYMENT@, say), and put librotorlab_@NAME@.so where
# the deployment's [plugins] dirs look, by default /var/lib/rotorlab/plugins (docs/sdk.md).
# Before it drives the rig:
#   rotorlab controller check build/librotorlab_@NAME@.so --config YOUR_DEPLOYMENT.toml
[controllers.@NAME@]
plugin = "@NAME@"

[controllers.@NAME@.params]
kp = [@KP@]     # one per output: @OUTPUTS@
ki = [@KI@]
kd = [@KD@]
derivative_tau = @TAU@
u_trim = [@TRIM@]  # one per input: @INPUTS@
lead = [@LEAD@]    # per input [s]: the motors' lags (0: no lead)
lag = [@LAG@]
)TPL";

constexpr const char* kReadme = R"TPL(# @NAME@: a rotorlab controller

A PID per output of the @PLANT@ (outputs @OUTPUTS@; inputs @INPUTS@), mixed into its inputs
(@MIX_DOC@), written against rotorlab's controller SDK (the `rotorlab-dev` package, or
`cmake --install` of rotorlab with `--component dev`). Generated by
`rotorlab controller new @NAME@ --lang @LANG@ --plant @PLANT@`; change the law in @LAW_FILE@.

Build and test:

    cmake -S . -B build            # add -DCMAKE_PREFIX_PATH=PREFIX if rotorlab is not under /usr
    cmake --build build
    ctest --test-dir build --output-on-failure

Check it offline against a deployment (ABI, schema, a 20 s closed loop on the plant model with
the real-time path watched, the linear certificate):

    rotorlab controller check build/librotorlab_@NAME@.so --config /etc/rotorlab/@DEPLOYMENT@

Then copy `build/librotorlab_@NAME@.so` where your deployment's `[plugins] dirs` look (by
default `/var/lib/rotorlab/plugins`, writable by the `rotorlab-operators` group), add
`deployment-snippet.toml` to the deployment, restart its daemon once, and swap it in on the
running rig:

    rotorlab swap @NAME@ -c YOUR_DEPLOYMENT.toml

Parameters (`rotorlab params @NAME@` shows them live): `kp`, `ki`, `kd` (one per output),
`derivative_tau` [s], `u_trim`, `lead` and `lag` [s] (one per input).
)TPL";

}  // namespace

std::vector<ScaffoldFile> Scaffold(const std::string& name, ScaffoldLanguage language, const std::string& plant) {
  bool good = !name.empty() && name.size() <= 40 && name[0] >= 'a' && name[0] <= 'z';
  for (char c : name) good = good && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
  if (!good) throw std::invalid_argument("controller name '" + name + "': expected [a-z][a-z0-9_]*, at most 40 characters (it names a C++ namespace and a plugin)");
  const auto it = Plants().find(plant);
  if (it == Plants().end()) throw std::invalid_argument("--plant '" + plant + "': expected trms, ce150 or quadrotor");
  const PlantData& p = it->second;
  const bool cpp = language == ScaffoldLanguage::kCpp;
  const std::map<std::string, std::string> values{
      {"NAME", name}, {"PLANT", plant}, {"NY", std::to_string(p.ny)}, {"NU", std::to_string(p.nu)}, {"OUTPUTS", p.outputs},
      {"INPUTS", p.inputs}, {"MIX", p.mix}, {"MIX_DOC", p.mix_doc}, {"KP", p.kp}, {"KI", p.ki}, {"KD", p.kd}, {"TRIM", p.trim},
      {"TAU", p.tau}, {"LEAD", p.lead}, {"LAG", p.lag}, {"DEPLOYMENT", p.deployment}, {"LANG", cpp ? "cpp" : "c"},
      {"LAW_FILE", cpp ? "src/" + name + "_law.hpp" : "src/" + name + ".c"}};
  std::vector<ScaffoldFile> files;
  if (cpp) {
    files.push_back({"CMakeLists.txt", Fill(kCMakeCpp, values)});
    files.push_back({"src/" + name + "_law.hpp", Fill(kLawHpp, values)});
    files.push_back({"src/" + name + ".cpp", Fill(kPluginCpp, values)});
    files.push_back({"tests/" + name + "_test.cpp", Fill(kTestCpp, values)});
  } else {
    files.push_back({"CMakeLists.txt", Fill(kCMakeC, values)});
    files.push_back({"src/" + name + ".c", Fill(kPluginC, values)});
    files.push_back({"tests/" + name + "_test.c", Fill(kTestC, values)});
  }
  files.push_back({"deployment-snippet.toml", Fill(kSnippet, values)});
  files.push_back({"README.md", Fill(kReadme, values)});
  return files;
}

}  // namespace rotorlab::tools
