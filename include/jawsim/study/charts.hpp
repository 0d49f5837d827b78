#pragma once
/// \file charts.hpp
/// The study's charts are drawn by tools/plot_study.py (matplotlib) from the CSVs, so
/// that users can restyle them; this finds an interpreter that has matplotlib and runs
/// the script.

#include <filesystem>
#include <optional>
#include <string>

namespace jawsim {

/// The plotting script (the source tree's tools/plot_study.py, or $JAWSIM_PLOT_SCRIPT).
std::filesystem::path plot_script();

/// The first of `preferred` (if not empty), $JAWSIM_PYTHON, python3 on PATH and
/// /usr/bin/python3 that can `import matplotlib`; none when none can.
std::optional<std::string> find_python_with_matplotlib(const std::string& preferred);

/// Runs `python plot_study.py dir`; returns its exit status (-1 when it could not start).
int run_plot_script(const std::string& python, const std::filesystem::path& dir);

}  // namespace jawsim
