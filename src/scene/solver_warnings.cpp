// Warnings about the solver a scene (after overrides) asks for; see scene.hpp.

#include "jawsim/lattice/stability_estimate.hpp"
#include "jawsim/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace jawsim {

namespace {

// What identifies this file's warnings, so that a second call replaces them.
bool is_solver_warning(const std::string& s) {
  return s.find("exceeds its estimated stability limit") != std::string::npos ||
         s.find("integrates every node; sleeping") != std::string::npos ||
         s.find("the Bullet skin steps explicitly") != std::string::npos;
}

// x rounded down to two significant digits, as printed by %g.
double round_down_2(double x) {
  const double scale = std::pow(10.0, std::floor(std::log10(x)) - 1.0);
  return std::floor(x / scale) * scale;
}

}  // namespace

void add_solver_warnings(Scene& scene) {
  std::vector<std::string>& w = scene.warnings;
  w.erase(std::remove_if(w.begin(), w.end(), is_solver_warning), w.end());
  if (!scene.has_skin()) return;
  const IntegratorConfig& c = scene.integrator;
  char buf[400];
  // The Bullet skin replaces the scene's method by its own explicit scheme at the same
  // fixed dt_s: a step chosen for an L-stable method (chew.json's 1/60 s) is far past
  // what it can take. A --dt on the command line is the user's choice for it.
  if (scene.skin_backend == SkinBackend::kBullet) {
    if (method_is_implicit(c.method) && !c.adaptive && !scene.dt_from_command_line) {
      std::snprintf(buf, sizeof buf,
                    "%s: integrator.dt_s: the Bullet skin steps explicitly at the scene's dt "
                    "%.3g ms, which was chosen for %s; give it a step it can take with --dt "
                    "(chew.json: 0.0005)",
                    scene.file.c_str(), 1e3 * c.dt_s, method_name(c.method));
      w.emplace_back(buf);
    }
    return;
  }
  if (method_is_implicit(c.method) && c.activity.enabled) {
    std::snprintf(buf, sizeof buf,
                  "%s: integrator.sleeping: %s integrates every node; sleeping applies to the "
                  "explicit methods only",
                  scene.file.c_str(), method_name(c.method));
    w.emplace_back(buf);
  }
  if (method_is_implicit(c.method) || c.adaptive) return;
  const StabilityEstimate e = estimate_explicit_stability(*scene.skin, scene.initial, c.method);
  if (!(c.dt_s > e.dt_limit_s)) return;
  std::snprintf(buf, sizeof buf,
                "%s: integrator.dt_s: %s at dt %.3g ms exceeds its estimated stability limit of "
                "%.2g ms on this skin; use --method bdf2, or --dt %.2g (omega_max %.0f rad/s, "
                "largest damping rate %.3g 1/s)",
                scene.file.c_str(), method_name(c.method), 1e3 * c.dt_s, 1e3 * e.dt_limit_s,
                round_down_2(0.9 * e.dt_limit_s), e.omega_max_rad_s, e.damping_rate_max_1_s);
  w.emplace_back(buf);
}

}  // namespace jawsim
