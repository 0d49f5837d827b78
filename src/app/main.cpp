// jawsim: the command-line front end (shared/contract.md, "Command line").
//   jawsim run SCENE.json --out DIR [overrides]
//   jawsim compare SCENE.json --out DIR
//   jawsim study SCENE.json --out DIR
//   jawsim export DIR            (animation.glb + viewer.html for an earlier run)
//   jawsim                      (the bundled default scene into ./out)
// Exit status: 0 finished, 2 invalid input, 3 diverged, 1 any other failure,
// 128 + N stopped by signal N (SIGINT 130, SIGTERM 143) with --out left as it was.

#include "jawsim/base/errors.hpp"
#include "jawsim/base/huge_page_heap.hpp"
#include "jawsim/base/install_paths.hpp"
#include "jawsim/base/run_limits.hpp"
#include "jawsim/export/run_folder.hpp"
#include "jawsim/run/compare.hpp"
#include "jawsim/run/runner.hpp"
#include "jawsim/scene/scene.hpp"
#include "jawsim/study/study.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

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
  double dt = 0.0, rtol = 0.0, atol = 0.0, duration = 0.0, bullet_dt = 0.0, max_wall = 0.0;
  int fps = 0;
  bool adaptive = false, fixed = false, trace = false, no_render = false, no_sleep = false;
  bool render = false, video = false, gltf = false;
};

void add_scene_options(CLI::App& cmd, CommandLine& cl, bool with_overrides) {
  cmd.add_option("scene", cl.scene, "Scene file (JSON)")->required();
  cmd.add_option("--out", cl.out, "Output folder, replaced whole when the run completes")
      ->required();
  if (!with_overrides) return;
  cmd.add_option("--method", cl.method, "Integrator: euler, midpoint, rk4, backward_euler or bdf2");
  cmd.add_option("--dt", cl.dt, "Fixed step (or first trial step when adaptive), s");
  auto* adaptive = cmd.add_flag("--adaptive", cl.adaptive, "Adaptive step control");
  auto* fixed = cmd.add_flag("--fixed", cl.fixed, "Fixed steps");
  adaptive->excludes(fixed);
  cmd.add_option("--rtol", cl.rtol, "Relative tolerance (adaptive)");
  cmd.add_option("--atol", cl.atol, "Absolute position tolerance, m (adaptive)");
  cmd.add_option("--skin", cl.skin, "Skin backend: lattice or bullet");
  cmd.add_option("--duration", cl.duration, "Simulated duration, s");
  cmd.add_option("--fps", cl.fps, "Output frames per second");
  cmd.add_option("--max-wall-s", cl.max_wall,
                 "Stop the run (status diverged, exit 3) after this much wall time, s");
  cmd.add_flag("--trace", cl.trace, "Write trace.csv");
  cmd.add_flag("--gltf", cl.gltf, "Write animation.glb (glTF 2.0) and viewer.html");
  cmd.add_flag("--no-sleep", cl.no_sleep,
               "Integrate every node: turn integrator.sleeping off (needed by --skin bullet)");
  auto* no_render = cmd.add_flag("--no-render", cl.no_render, "Do not render frames");
  cmd.add_flag("--render", cl.render, "Render frames/frame_%05d.png and initial_final.png")
      ->excludes(no_render);
  cmd.add_flag("--video", cl.video, "Also write animation.mp4 (needs ffmpeg; implies --render)")
      ->excludes(no_render);
}

jawsim::Overrides to_overrides(const CLI::App& cmd, const CommandLine& cl) {
  jawsim::Overrides o;
  if (cmd.count("--method") > 0) {
    o.method = jawsim::method_from_name(cl.method);
    if (!o.method) {
      throw jawsim::InputError("command line", "--method",
                               "unknown method '" + cl.method + "' (expected " +
                                   std::string(jawsim::method_names_list()) + ")");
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
  if (cmd.count("--max-wall-s") > 0) o.max_wall_s = cl.max_wall;
  if (cl.adaptive) o.adaptive = true;
  if (cl.fixed) o.adaptive = false;
  o.trace = cl.trace;
  o.gltf = cl.gltf;
  o.no_sleep = cl.no_sleep;
  o.no_render = cl.no_render;
  o.render = cl.render;
  o.video = cl.video;
  return o;
}

const char* signal_name(int signal_number) {
  switch (signal_number) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "signal";
  }
}

void print_warnings(const jawsim::Scene& scene) {
  for (const std::string& w : scene.warnings)
    std::fprintf(stderr, "jawsim: warning: %s\n", w.c_str());
}

void print_notes(const jawsim::RenderReport& render) {
  for (const std::string& note : render.notes) std::printf("jawsim: %s\n", note.c_str());
}

int report(const jawsim::Scene& scene, const jawsim::SimulationResult& r,
           const jawsim::RenderReport& render, const std::string& out) {
  if (!r.outcome.ok()) {
    print_notes(render);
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
  if (render.renders > 0) {
    std::printf("; rendered %d frames at %dx%d, %.0f ms each%s", render.frames, render.width,
                render.height, render.ms_per_render(), render.video ? ", animation.mp4" : "");
  }
  std::printf(" -> %s\n", out.c_str());
  print_notes(render);
  if (r.rest_not_converged > 0) {
    std::printf("jawsim: rest mode did not converge in %d frames (see rest.csv)\n",
                r.rest_not_converged);
  }
  return kExitOk;
}

/// `jawsim study` options (jawsim/study.hpp); unset ones take the mode's defaults.
struct StudyCommandLine {
  bool quick = false, no_charts = false;
  int repeats = 0;
  double duration = 0.0, max_run_s = 0.0;
  std::string mesh, python;
  std::vector<std::string> skip;
};

void add_study_options(CLI::App& cmd, StudyCommandLine& sl) {
  cmd.add_flag("--quick", sl.quick,
               "A few-minute run: coarse mesh, 1 repeat, every other decade of rtol");
  cmd.add_option("--repeats", sl.repeats, "Up to N timed runs per setting, median (default 3)");
  cmd.add_option("--mesh", sl.mesh,
                 "Face mesh: scene (the scene's own, default), coarse, default or fine");
  cmd.add_option("--duration", sl.duration,
                 "Work-precision simulated time, s (default: the scene's duration; --quick: 0.6)");
  cmd.add_option("--max-run-s", sl.max_run_s,
                 "Skip runs predicted to take longer, s (default 40; quick 20)");
  cmd.add_flag("--no-charts", sl.no_charts, "Write the CSVs only");
  cmd.add_option("--python", sl.python, "Python with matplotlib for the charts");
  cmd.add_option("--skip", sl.skip, "Parts to leave out: work-precision, stability, scaling");
}

int study_command(const CLI::App& cmd, const CommandLine& cl, const StudyCommandLine& sl) {
  jawsim::StudyOptions o;
  o.quick = sl.quick;
  if (cmd.count("--repeats") > 0) o.repeats = sl.repeats;
  if (cmd.count("--duration") > 0) o.duration_s = sl.duration;
  if (cmd.count("--max-run-s") > 0) o.max_run_s = sl.max_run_s;
  if (cmd.count("--mesh") > 0) {
    o.mesh = jawsim::study_mesh_from_name(sl.mesh);
    if (!o.mesh) {
      throw jawsim::InputError(
          "command line", "--mesh",
          "unknown mesh '" + sl.mesh + "' (expected scene, coarse, default or fine)");
    }
  }
  for (const std::string& part : sl.skip) {
    if (part == "work-precision")
      o.work_precision = false;
    else if (part == "stability")
      o.stability = false;
    else if (part == "scaling")
      o.scaling = false;
    else
      throw jawsim::InputError(
          "command line", "--skip",
          "unknown part '" + part + "' (expected work-precision, stability or scaling)");
  }
  o.charts = !sl.no_charts;
  o.python = sl.python;
  jawsim::run_study(cl.scene, cl.out, o);
  return kExitOk;
}

// `jawsim compare`: the run overrides apply to the scene first (the lattice side runs
// it as overridden; --skin does not apply: both skins run).
int compare_command(const CLI::App& cmd, const CommandLine& cl) {
  const jawsim::Overrides overrides = to_overrides(cmd, cl);
  if (overrides.skin) {
    throw jawsim::InputError("command line", "--skin", "compare runs both skins; drop --skin");
  }
  jawsim::Scene scene = jawsim::load_scene(cl.scene);
  jawsim::apply_overrides(scene, overrides);
  print_warnings(scene);
  jawsim::CompareOptions options;
  if (cmd.count("--bullet-dt") > 0) options.bullet_dt_s = cl.bullet_dt;
  const jawsim::CompareResult r = jawsim::compare_scene(scene, options, cl.out);
  std::fputs(jawsim::compare_report(r, cl.out).c_str(), stdout);
  return r.diverged() ? kExitDiverged : kExitOk;
}

// `jawsim export DIR`: animation.glb and viewer.html from an earlier run's files.
int export_command(const std::string& dir) {
  const size_t bytes = jawsim::export_run_folder(dir);
  std::printf("jawsim: %s: wrote %s (%.1f MB) and %s\n", dir.c_str(), jawsim::kAnimationGlb,
              double(bytes) / 1e6, jawsim::kViewerHtml);
  return kExitOk;
}

int run_command(const std::string& scene_file, const std::string& out,
                const jawsim::Overrides& overrides) {
  jawsim::Scene scene = jawsim::load_scene(scene_file);
  jawsim::apply_overrides(scene, overrides);
  print_warnings(scene);
  jawsim::RenderReport render;
  const jawsim::SimulationResult r = jawsim::run_scene(scene, out, &render);
  return report(scene, r, render, out);
}

// Bare `jawsim`: the bundled default scene into ./out (it renders small frames; its
// output keys say so), `jawsim --no-render` without them.
int run_default(bool no_render) {
  jawsim::Overrides overrides;
  overrides.no_render = no_render;
  return run_command((jawsim::asset_dir() / "scenes" / "chew.json").string(), "out", overrides);
}

}  // namespace

int main(int argc, char** argv) {
  // A run touches its memory once, phase after phase: on huge pages and reused, not
  // faulted in 4 KB at a time (chew.json: 6000 faults to 1400, about 5 % of its CPU).
  jawsim::put_heap_on_huge_pages();
  CLI::App app{"jawsim: a movable jaw with a two-layer face skin"};
  app.require_subcommand(0, 1);
  CommandLine cl;
  bool bare_no_render = false;
  app.add_flag("--no-render", bare_no_render, "Bare jawsim: do not render the default scene");
  CLI::App* run = app.add_subcommand("run", "Simulate a scene and write its outputs");
  CLI::App* compare = app.add_subcommand("compare", "Custom lattice vs Bullet soft body");
  CLI::App* study = app.add_subcommand("study", "Speed-vs-accuracy and stability sweeps");
  add_scene_options(*run, cl, true);
  add_scene_options(*compare, cl, true);
  compare->add_option("--bullet-dt", cl.bullet_dt,
                      "Bullet's fixed step, s (default: the scene's dt_s, or for an adaptive "
                      "scene min(dt_max_s, 1 / omega_max))");
  add_scene_options(*study, cl, false);
  std::string export_dir;
  CLI::App* exporter =
      app.add_subcommand("export", "animation.glb and viewer.html for an earlier run's folder");
  exporter->add_option("dir", export_dir, "Output folder of an earlier jawsim run")->required();
  StudyCommandLine sl;
  add_study_options(*study, sl);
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
  jawsim::install_stop_signal_handlers();
  try {
    if (run->parsed()) return run_command(cl.scene, cl.out, to_overrides(*run, cl));
    if (compare->parsed()) return compare_command(*compare, cl);
    if (study->parsed()) return study_command(*study, cl, sl);
    if (exporter->parsed()) return export_command(export_dir);
    return run_default(bare_no_render);
  } catch (const jawsim::InputError& e) {
    std::fprintf(stderr, "jawsim: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const jawsim::Interrupted& e) {
    // The staged output was removed on the way out; --out holds what it held before.
    std::fprintf(stderr, "jawsim: %s: stopped, nothing written to %s\n",
                 signal_name(e.signal_number()), cl.out.c_str());
    return 128 + e.signal_number();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jawsim: error: %s\n", e.what());
    return kExitFailure;
  }
}
