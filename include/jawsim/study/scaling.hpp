#pragma once
/// \file scaling.hpp
/// Cost against resolution: wall time per simulated second of the face scene on the
/// coarse, default and fine face meshes, and the fitted exponent alpha of
/// cost ~ nodes^alpha (log-log least squares).
///
/// Two step rules, both RK4 fixed steps:
///  - "own": each mesh at step_fraction of its own theoretical RK4 limit (stable_step_s
///    over its extremal modes), halved until the run does not diverge, as a user would
///    run it: finer meshes have lighter nodes, a higher omega_max ~ 1 / edge length ~
///    nodes^(1/2) and a larger damping rate c / m, so alpha ~ 1.5 or more;
///  - "common": every mesh at the smallest of those steps: the cost of a step against
///    node count (the force loop is linear in springs: alpha ~ 1).
/// Each run simulates long enough for about target_run_s of wall time (at most `frames`
/// frame intervals, at least min_steps steps); the jaw rig (Bullet) costs the same on
/// every mesh, and its wall time over the same span, from a rig-only run, is subtracted
/// before fitting (skin_wall_s_per_sim_s).
///
/// A third rule for the implicit methods (implicit_methods, default bdf2): every mesh at
/// one common step implicit_dt_s (the study passes the scene's dt_s when its method is
/// implicit, else the frame interval), over implicit_duration_s, step_basis
/// "implicit_common". Their step is not bound by stability, so this is the cost a user
/// pays on each mesh at the same setting; the exponent is fitted per method, and also
/// given from the coarsest to the finest mesh alone.

#include "jawsim/study/loglog.hpp"
#include "jawsim/study/scene_variants.hpp"

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace jawsim {

struct ScalingConfig {
  std::vector<StudyMesh> meshes = {StudyMesh::kCoarse, StudyMesh::kDefault, StudyMesh::kFine};
  int frames = 3;              ///< simulated time: at most this many frame intervals
  double target_run_s = 4.0;   ///< wall time a run is sized for, s
  int min_steps = 20;          ///< and at least this many steps
  int max_halvings = 4;        ///< of a step whose run diverged
  double step_fraction = 0.8;  ///< of RK4's theoretical limit
  int repeats = 3;
  double repeat_budget_s = 15.0;
  std::vector<Method> implicit_methods = {Method::kBdf2};
  double implicit_dt_s = 0.0;  ///< common step, s (<= 0: the frame interval)
  /// Simulated time of the implicit runs, s (> 0; whole frames). The fine face costs
  /// about 1 s per factorization: 0.6 s there is about 30-50 s of wall time.
  double implicit_duration_s = 0.6;
};

struct ScalingRow {
  std::string mesh;            ///< study_mesh_name
  std::string step_basis;      ///< "common", "own" or "implicit_common"
  std::string method = "rk4";  ///< the integrator of the run
  int nodes = 0, springs = 0, anchors = 0;
  double omega_max_rad_s = 0.0;
  double dt_s = 0.0;
  double sim_time_s = 0.0;
  double wall_s = 0.0;      ///< median over repeats
  double rig_wall_s = 0.0;  ///< the rig alone over the same time
  double wall_s_per_sim_s = 0.0;
  double skin_wall_s_per_sim_s = 0.0;  ///< (wall - rig) / sim time
  long long force_evals = 0;
  long long newton_iterations = 0;  ///< implicit methods' work (0 for RK4)
  long long linear_solves = 0;
  long long factorizations = 0;
  std::string status;
};

/// The implicit rule's fit for one method.
struct ImplicitScalingFit {
  Method method = Method::kBdf2;
  double dt_s = 0.0;
  LogLogFit fit;                         ///< over every mesh
  double coarse_to_fine = std::nan("");  ///< two-point exponent, smallest to largest mesh
};

struct ScalingStudy {
  std::vector<ScalingRow> rows;
  LogLogFit common_fit;  ///< skin wall per simulated second against nodes, common step
  LogLogFit own_fit;     ///< the same, each mesh at its own step
  double common_dt_s = 0.0;
  std::vector<ImplicitScalingFit> implicit_fits;
  double implicit_duration_s = 0.0;  ///< simulated time of the implicit runs, s
};

using ScalingProgress = std::function<void(const ScalingRow&)>;

/// Needs a skin.face scene (InputError otherwise, from load_study_scene).
ScalingStudy run_scaling(const std::filesystem::path& scene_file, const ScalingConfig& config,
                         const ScalingProgress& progress = {});

/// scaling.csv: mesh,step_basis,nodes,springs,anchors,omega_max_rad_s,dt_s,sim_time_s,wall_s,
/// rig_wall_s,wall_s_per_sim_s,skin_wall_s_per_sim_s,force_evals,status, then (added at
/// the end) method,newton_iterations,linear_solves,factorizations.
void write_scaling_csv(const ScalingStudy& study, const std::string& path);

}  // namespace jawsim
