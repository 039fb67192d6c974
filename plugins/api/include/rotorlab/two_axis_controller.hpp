#pragma once
// The plugin shell of every two-output, two-input controller law: the TRMS (y = [az, el],
// u = [main, tail]: TrmsPidLaw, LqgLaw, FlcLaw) and the CE-150 (y = [el, az], u = [main, tail]:
// LmnLaw). The law offers Activate(y, r, u_last) and Update(y, r, dt) → u on std::arrays of 2. The
// derived plugin reads its Config (LawController: live parameters come with it).
// Realtime-safe: Activate and Update, as far as the law's are.

#include <array>
#include <cmath>
#include <optional>

#include "rotorlab/law_controller.hpp"

namespace rotorlab::plugin {

template <typename Law, typename Config>
class TwoAxisController : public LawController<Law, Config> {
 public:
  using LawController<Law, Config>::LawController;

  rl_status Activate(const rl_seed& seed) noexcept override {
    this->law_->Activate({seed.y[0], seed.y[1]}, {seed.r[0], seed.r[1]}, {seed.u_last[0], seed.u_last[1]});
    return RL_OK;
  }
  rl_status Update(const rl_update_in& in, rl_update_out& out) noexcept override {
    const std::array<double, 2> u = this->law_->Update({in.y[0], in.y[1]}, {in.r[0], in.r[1]}, in.dt_s);
    out.u[0] = u[0];
    out.u[1] = u[1];
    return std::isfinite(u[0]) && std::isfinite(u[1]) ? RL_OK : RL_ERR_NUMERIC;
  }
};

}  // namespace rotorlab::plugin
