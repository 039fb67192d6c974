// Test plugins for the hot-swap and loading tests, one source built several times with a
// different TEST_PLUGIN_KIND each (tests/CMakeLists.txt). Each misbehaves in one way, or is a
// well-behaved probe whose version string tells which build of the file was loaded.
//   probe       holds the last command (u = u_last of its seed); version TEST_PLUGIN_VERSION
//   bad_abi     declares ABI version 99
//   bad_dims    wants 3 outputs
//   bad_config  throws from Configure
//   bad_nan     NaN output after `after` cycles (parameter, default 20)
//   bad_slow    busy-waits 5 ms per update after `after` cycles
//   bad_throw   throws from update after `after` cycles (the SDK turns it into an error status)
//   bad_abort   throws from a noexcept update after `after` cycles: std::terminate, abort
//   bad_segv    writes through a null pointer after `after` cycles
//   bad_hang    never returns from update after `after` cycles
//   no_symbol   exports no entry point at all
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rotorlab/plugin.hpp"

#ifndef TEST_PLUGIN_VERSION
#define TEST_PLUGIN_VERSION "1"
#endif

namespace {

constexpr rl_param_schema kSchema[] = {
    {"after", RL_PARAM_NUMBER, "cycles", 0, 1e9, 20, nullptr, nullptr, "cycles of good behaviour before misbehaving"},
};

[[gnu::noinline, maybe_unused]] void Throw() { throw std::runtime_error("a controller that throws"); }

class TestPlugin final : public rotorlab::plugin::Controller {
 public:
  using Controller::Controller;
  void Configure(rotorlab::plugin::ParamSet& p) override {
    after_ = static_cast<uint64_t>(p.Number("after", 20, 0, 1e9));
#if TEST_PLUGIN_KIND_bad_config
    throw std::runtime_error("this plugin always refuses its configuration");
#endif
  }
  rl_status Activate(const rl_seed& seed) noexcept override {
    for (uint32_t i = 0; i < rig().n_u; ++i) hold_[i] = seed.u_last[i];
    updates_ = 0;
    return RL_OK;
  }
#if TEST_PLUGIN_KIND_bad_throw
  rl_status Update(const rl_update_in&, rl_update_out& out) override {
#else
  rl_status Update(const rl_update_in&, rl_update_out& out) noexcept override {
#endif
    ++updates_;
    for (uint32_t i = 0; i < rig().n_u; ++i) out.u[i] = hold_[i];
#if TEST_PLUGIN_KIND_bad_nan
    if (updates_ > after_) out.u[0] = std::numeric_limits<double>::quiet_NaN();
#endif
#if TEST_PLUGIN_KIND_bad_throw || TEST_PLUGIN_KIND_bad_abort
    if (updates_ > after_) Throw();  // from a noexcept update (bad_abort): std::terminate
#endif
#if TEST_PLUGIN_KIND_bad_segv
    if (updates_ > after_) {
      volatile double* nowhere = nullptr;
      *nowhere = out.u[0];
    }
#endif
#if TEST_PLUGIN_KIND_bad_hang
    if (updates_ > after_) {
      volatile bool forever = true;
      while (forever) {
      }
    }
#endif
#if TEST_PLUGIN_KIND_bad_slow
    if (updates_ > after_) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(5);
      while (std::chrono::steady_clock::now() < until) {
      }
    }
#endif
    return RL_OK;
  }

 private:
  double hold_[RL_MAX_SIGNALS] = {};
  uint64_t after_ = 20;
  uint64_t updates_ = 0;
};

}  // namespace

#if TEST_PLUGIN_KIND_no_symbol
extern "C" __attribute__((visibility("default"))) int not_a_rotorlab_plugin(void) { return 42; }
#elif TEST_PLUGIN_KIND_bad_abi
extern "C" __attribute__((visibility("default"))) const rl_plugin* rotorlab_plugin_entry(void) {
  using T = ::rotorlab::plugin::detail::Trampolines<TestPlugin>;
  static const rl_plugin table{99, sizeof(rl_plugin), "bad_abi", "1", 0, 0, 0, kSchema, 1, &T::Create, &T::Configure, &T::Activate,
                               &T::Update, &T::Deactivate, &T::Destroy, nullptr, nullptr, nullptr, nullptr};
  return &table;
}
#elif TEST_PLUGIN_KIND_bad_dims
ROTORLAB_EXPORT_CONTROLLER(TestPlugin, "bad_dims", TEST_PLUGIN_VERSION, 3, 3, 3, kSchema)
#else
ROTORLAB_EXPORT_CONTROLLER(TestPlugin, "test_plugin", TEST_PLUGIN_VERSION, 0, 0, 0, kSchema)
#endif
