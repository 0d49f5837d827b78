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

// eat.json's skin.face before it became the closed head (issue 15, eighth pass): face.glb
// with the harmonic field, the keys chew.json still uses (less its lip seal). Kept for
// the tests that put eat.json's motion on the open face meshes (face*.glb), which were
// measured with it and which the head's keys (bone contact, neck frames) do not fit.
inline nlohmann::json former_eat_face() {
  return {{"mesh", "../meshes/face.glb"},
          {"thickness_m", 0.008},
          {"density_kg_m3", 1050},
          {"edge_ks", 60},
          {"edge_kd", 0.002},
          {"bend_ks", 6},
          {"anchor_ks", 4.5},
          {"anchor_kd", 0.0},
          {"blend_width_m", 0.025},
          {"blend_field", "harmonic"},
          {"harmonic_upper_m", 0.05},
          {"harmonic_lower_m", 0.055},
          {"harmonic_lower_w", 0.6},
          {"lip_weights", {0.1, 0.4, 0.6}},
          {"corner_radius_m", 0.03},
          {"modiolus_radius_m", 0.03},
          {"modiolus_edge_scale", 6},
          {"node_damping", 0.02}};
}

}  // namespace jawsim::testing
