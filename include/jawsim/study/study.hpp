#pragma once
/// \file study.hpp
/// `jawsim study SCENE --out DIR`: speed against accuracy, where each method fails, and
/// how the cost grows with resolution (issue 7). Writes into DIR (staged, moved into
/// place whole):
///  - work_precision.csv / .png  every method at fixed steps and adaptive over rtol
///    1e-2..1e-8, and the Bullet skin over its steps: error against a reference, cost;
///  - stability.csv / .png       fixed-step runs across each method's failure step, with
///    the step linear theory predicts from omega_max;
///  - scaling.csv / .png         wall time per simulated second on the coarse, default and
///    fine face meshes, with the fitted exponent;
///  - study_summary.json         the headline figures (see README, "Study").
/// Charts come from tools/plot_study.py (matplotlib), run when a Python with matplotlib
/// is found; the CSVs are written either way.

#include "jawsim/study/scene_variants.hpp"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

namespace jawsim {

struct StudyOptions {
  /// A few-minute run: the coarse mesh (unless --mesh), one repeat, every other decade of
  /// rtol, shorter sweeps.
  bool quick = false;
  std::optional<int> repeats;  ///< up to this many runs per setting (default 3)
  /// Work-precision simulated time, s (default: the scene's duration; quick: 0.6 s).
  std::optional<double> duration_s;
  std::optional<StudyMesh> mesh;    ///< default: the scene's own (quick: coarse)
  std::optional<double> max_run_s;  ///< skip runs predicted longer (default 40 s)
  bool charts = true;               ///< run tools/plot_study.py
  std::string python;               ///< interpreter for the charts (default: search)
  bool work_precision = true;
  bool stability = true;
  bool scaling = true;
  std::FILE* log = stdout;  ///< progress lines
};

/// Runs the study. Throws InputError for a bad scene, mesh or output folder (nothing is
/// written then), std::exception for anything else.
void run_study(const std::filesystem::path& scene_file, const std::filesystem::path& out_dir,
               const StudyOptions& options);

}  // namespace jawsim
