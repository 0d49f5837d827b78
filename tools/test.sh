#!/usr/bin/env bash
# README quick start, command 2: install what is missing, build Release with the
# tests and benchmarks, run the whole test suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${JAWSIM_BUILD_DIR:-$root/build}"
"$root/tools/install_deps.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release ${JAWSIM_CMAKE_ARGS:-}
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" -j"$(nproc)" --output-on-failure
