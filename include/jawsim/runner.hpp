#pragma once
/// \file runner.hpp
/// `jawsim run`: simulate a scene and write summary.json, trace.csv and rest.csv
/// (shared/contract.md) into an output folder that is replaced whole.

#include "jawsim/scene.hpp"
#include "jawsim/simulation.hpp"

#include <filesystem>

namespace jawsim {

/// Runs the scene and writes its outputs into out_dir. Throws InputError for an
/// unusable output path (nothing is touched then).
SimulationResult run_scene(const Scene& scene, const std::filesystem::path& out_dir);

}  // namespace jawsim
