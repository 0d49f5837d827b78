// jawsim: the command-line front end (shared/contract.md, "Command line").
//   jawsim run SCENE.json --out DIR [overrides]
//   jawsim compare SCENE.json --out DIR
//   jawsim study SCENE.json --out DIR
//   jawsim                      (the bundled default scene into ./out)
// Exit status: 0 finished, 2 invalid input, 3 diverged, 1 any other failure.

#include "jawsim/errors.hpp"
#include "jawsim/runner.hpp"
#include "jawsim/scene.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitInvalidInput = 2;
constexpr int kExitDiverged = 3;

/// Raw command-line values; converted and validated into jawsim::Overrides.
struct CommandLine {
  std::string scene;
  std::string out = "out";
  std::string method;
  std::string skin;
  double dt = 0.0, rtol = 0.0, atol = 0.0, duration = 0.0;
  int fps = 0;
  bool adaptive = false, fixed = false, trace = false, no_render = false;
};

void add_scene_options(CLI::App& cmd, CommandLine& cl, bool with_overrides) {
  cmd.add_option("scene", cl.scene, "Scene file (JSON)")->required();
  cmd.add_option("--out", cl.out, "Output folder, replaced whole when the run completes")
      ->required();
  if (!with_overrides) return;
  cmd.add_option("--method", cl.method, "Integrator: euler, midpoint or rk4");
  cmd.add_option("--dt", cl.dt, "Fixed step (or first trial step when adaptive), s");
  auto* adaptive = cmd.add_flag("--adaptive", cl.adaptive, "Adaptive step control");
  auto* fixed = cmd.add_flag("--fixed", cl.fixed, "Fixed steps");
  adaptive->excludes(fixed);
  cmd.add_option("--rtol", cl.rtol, "Relative tolerance (adaptive)");
  cmd.add_option("--atol", cl.atol, "Absolute position tolerance, m (adaptive)");
  cmd.add_option("--skin", cl.skin, "Skin backend: lattice or bullet");
  cmd.add_option("--duration", cl.duration, "Simulated duration, s");
  cmd.add_option("--fps", cl.fps, "Output frames per second");
  cmd.add_flag("--trace", cl.trace, "Write trace.csv");
  cmd.add_flag("--no-render", cl.no_render, "Do not render frames");
}

jawsim::Overrides to_overrides(const CLI::App& cmd, const CommandLine& cl) {
  jawsim::Overrides o;
  if (cmd.count("--method") > 0) {
    o.method = jawsim::method_from_name(cl.method);
    if (!o.method) {
      throw jawsim::InputError(
          "command line", "--method",
          "unknown method '" + cl.method + "' (expected euler, midpoint or rk4)");
    }
  }
  if (cmd.count("--skin") > 0) {
    if (cl.skin == "lattice")
      o.skin = jawsim::SkinBackend::kLattice;
    else if (cl.skin == "bullet")
      o.skin = jawsim::SkinBackend::kBullet;
    else
      throw jawsim::InputError("command line", "--skin",
                               "unknown skin '" + cl.skin + "' (expected lattice or bullet)");
  }
  if (cmd.count("--dt") > 0) o.dt_s = cl.dt;
  if (cmd.count("--rtol") > 0) o.rtol = cl.rtol;
  if (cmd.count("--atol") > 0) o.atol_m = cl.atol;
  if (cmd.count("--duration") > 0) o.duration_s = cl.duration;
  if (cmd.count("--fps") > 0) o.fps = cl.fps;
  if (cl.adaptive) o.adaptive = true;
  if (cl.fixed) o.adaptive = false;
  o.trace = cl.trace;
  o.no_render = cl.no_render;
  return o;
}

int report(const jawsim::Scene& scene, const jawsim::SimulationResult& r, const std::string& out) {
  if (!r.outcome.ok()) {
    std::fprintf(stderr, "jawsim: %s: diverged at t = %.6g s: %s (summary in %s)\n",
                 scene.file.c_str(), r.outcome.t_s, r.outcome.reason.c_str(), out.c_str());
    return kExitDiverged;
  }
  std::printf("jawsim: %s: ok: %d frames, %.6g s simulated in %.3f s wall", scene.file.c_str(),
              r.frames, r.sim_time_s, r.wall_time_s);
  if (scene.has_skin()) {
    std::printf("; skin: %d nodes, %lld steps (%lld rejected), %lld force evaluations",
                scene.skin->node_count(), r.stats.steps_accepted, r.stats.steps_rejected,
                r.stats.force_evals);
    if (r.stats.node_steps_full > r.stats.node_steps) {
      std::printf(", %.0f%% of node-steps slept",
                  100.0 * (1.0 - static_cast<double>(r.stats.node_steps) /
                                     static_cast<double>(r.stats.node_steps_full)));
    }
  }
  if (r.jaw) {
    std::printf("; jaw: %lld Bullet steps, opening up to %.1f deg, smallest teeth gap %.3f mm",
                r.jaw->bullet_steps, r.jaw->max_opening_rad * 180.0 / M_PI,
                r.jaw->min_teeth_gap_m * 1e3);
  }
  std::printf(" -> %s\n", out.c_str());
  if (r.rest_not_converged > 0) {
    std::printf("jawsim: rest mode did not converge in %d frames (see rest.csv)\n",
                r.rest_not_converged);
  }
  return kExitOk;
}

int run_command(const std::string& scene_file, const std::string& out,
                const jawsim::Overrides& overrides) {
  jawsim::Scene scene = jawsim::load_scene(scene_file);
  jawsim::apply_overrides(scene, overrides);
  const jawsim::SimulationResult r = jawsim::run_scene(scene, out);
  return report(scene, r, out);
}

// Bare `jawsim`: the bundled default scene into ./out.
int run_default() {
  return run_command((jawsim::asset_dir() / "scenes" / "chew.json").string(), "out", {});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"jawsim: a movable jaw with a two-layer face skin"};
  app.require_subcommand(0, 1);
  CommandLine cl;
  CLI::App* run = app.add_subcommand("run", "Simulate a scene and write its outputs");
  CLI::App* compare = app.add_subcommand("compare", "Custom lattice vs Bullet soft body");
  CLI::App* study = app.add_subcommand("study", "Speed-vs-accuracy and stability sweeps");
  add_scene_options(*run, cl, true);
  add_scene_options(*compare, cl, false);
  add_scene_options(*study, cl, false);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "jawsim: command line: %s\n", e.what());
    return kExitInvalidInput;
  }
  try {
    if (run->parsed()) return run_command(cl.scene, cl.out, to_overrides(*run, cl));
    if (compare->parsed() || study->parsed()) {
      std::fprintf(stderr, "jawsim: %s: not built yet in this version\n",
                   compare->parsed() ? "compare" : "study");
      return kExitFailure;
    }
    return run_default();
  } catch (const jawsim::InputError& e) {
    std::fprintf(stderr, "jawsim: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jawsim: error: %s\n", e.what());
    return kExitFailure;
  }
}
