#pragma once
// eat.json's integrator before BDF2 became its method: RK4 at a fixed 0.5 ms with
// sleeping. Kept for the tests whose figures were measured with it and for those about
// what only an explicit skin does (sleeping, the Bullet skin at an explicit step).

#include <nlohmann/json.hpp>

namespace jawsim::testing {

inline nlohmann::json former_eat_integrator() {
  return {{"method", "rk4"},
          {"adaptive", false},
          {"dt_s", 5e-4},
          {"dt_max_s", 0.002},
          {"sleeping",
           {{"enabled", true}, {"speed_mps", 1e-4}, {"force_N", 1e-4}, {"anchor_motion_m", 1e-6}}}};
}

}  // namespace jawsim::testing
