#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (CI, after
# tools/test.sh). Builds into build-asan (JAWSIM_ASAN_BUILD_DIR overrides) with
# JAWSIM_SANITIZE=ON at -O2 with line tables (-g1), keeps going on nothing: the first ASan, LSan or UBSan
# report ends the test process with an error and fails its test. Leaks inside
# third-party libraries only are suppressed by tools/lsan.supp.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${JAWSIM_ASAN_BUILD_DIR:-$root/build-asan}"
jobs="$(nproc)"
"$root/tools/install_deps.sh"

# Also in force while building: gtest_discover_tests runs every test binary to list it.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/tools/lsan.supp:print_suppressions=0"

start=$SECONDS
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DJAWSIM_SANITIZE=ON \
  -DJAWSIM_BUILD_BENCHMARKS=OFF ${JAWSIM_CMAKE_ARGS:-}
cmake --build "$build" -j"$jobs"
built=$SECONDS
ctest --test-dir "$build" -j"$jobs" --output-on-failure
echo "jawsim: sanitizers: build $((built - start)) s, tests $((SECONDS - built)) s"
