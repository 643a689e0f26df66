#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of bubbly into build-sanitize/ and its tests (unit, flow MPI, coupled); non-zero on any test failure or sanitizer report.
# The build is the CMake project of scripts/build.sh with -DBUBBLY_SANITIZE=ON (RelWithDebInfo,
# against the same LAMMPS prefix); build/ is not touched. LAMMPS's lmp is not instrumented: the
# tests start it through build-sanitize/lmp-sanitized, which preloads the compiler's libasan and
# libubsan for the sanitized bubblyplugin.so (CMakeLists.txt, BUBBLY_SANITIZE).
# Environment: BUBBLY_JOBS (default 2) for the build, BUBBLY_WERROR=ON as in scripts/build.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$("$root/scripts/setup.sh" | tail -n 1)"
build="$root/build-sanitize"
jobs="${BUBBLY_JOBS:-2}"

configured="$(sed -n 's/^LAMMPS_ROOT:[A-Z]*=//p' "$build/CMakeCache.txt" 2>/dev/null || true)"
if [ ! -f "$build/build.ninja" ] || [ "${BUBBLY_RECONFIGURE:-0}" = 1 ] || [ "$configured" != "$prefix" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUBBLY_SANITIZE=ON \
    -DLAMMPS_ROOT="$prefix" -DBUBBLY_WERROR="${BUBBLY_WERROR:-OFF}" >/dev/null
fi
cmake --build "$build" -j "$jobs"

# --- the sanitizers' settings ----------------------------------------------------------------
# Every report goes to a file in $logs as well as ending its process: a test that expects a
# failure (label unit includes some) could otherwise pass on a sanitizer's exit code, and the
# coupled tests keep only part of each program's output. Any file there fails this script.
logs="$build/sanitizer-logs"
rm -rf "$logs"
mkdir -p "$logs"
# halt_on_error=1: the first error ends the process with exit code 1 (the test fails);
# detect_leaks=0: LeakSanitizer is off in the tests, because Open MPI (its components are
#   unloaded before the check, their stacks unreadable), Trilinos and LAMMPS leave allocations
#   at exit that it reports as leaks (third-party code, not ours); it is on below for the unit
#   tests' own binary, which starts no MPI;
# check_initialization_order=1: our static initialisers must not read another unit's globals.
# No suppressions are needed (none of Open MPI, HDF5, Trilinos or LAMMPS reports).
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=0:check_initialization_order=1:log_path=$logs/asan"
# -fno-sanitize-recover=undefined already makes every UBSan check fatal
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# --- the tests ---------------------------------------------------------------------------------
# MPI tests beside label unit (all of which run):
#   flow_restart                   bubbly-flow alone on 2 and 3 ranks: checkpoints written, read, continued
#   flow_multigrid_3_ranks         the multigrid preconditioner's tests (GoogleTest) on 3 ranks
#   flow_manufactured_variable_porosity_3_ranks  the solver library on a manufactured solution, 3 ranks
#   coupling_selftest_brick_2_2    bubbly-flow + LAMMPS with the plugin, layout 2:2, LAMMPS bricks
#   coupling_selftest_tiled_2_3    the same, 2:3, comm_style tiled
#   coupling_checkpoint_bitwise    the coupled checkpoint pair (HDF5 + LAMMPS restart), continued bitwise
#   coupling_selftest_periodic_xyz_5_3  the coupler's periodic images, 5:3, every axis periodic
mpi_tests=(flow_restart flow_multigrid_3_ranks flow_manufactured_variable_porosity_3_ranks
           coupling_selftest_brick_2_2 coupling_selftest_tiled_2_3 coupling_checkpoint_bitwise
           coupling_selftest_periodic_xyz_5_3)
regex="^($(IFS='|'; echo "${mpi_tests[*]}"))\$"

status=0
echo "=== bubbly_unit_tests with LeakSanitizer ==="
(cd "$build/tests" && ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=0/detect_leaks=1}" \
   ./bubbly_unit_tests --gtest_brief=1) || status=1
echo "=== ctest -L unit (sanitized) ==="
ctest --test-dir "$build" --output-on-failure -L unit || status=1
echo "=== ctest -R ${regex} (sanitized) ==="
ctest --test-dir "$build" --output-on-failure -R "$regex" || status=1
# the selection above must not silently shrink when a test is renamed
found="$(ctest --test-dir "$build" -N -R "$regex" | sed -n 's/^Total Tests: //p')"
if [ "$found" != "${#mpi_tests[@]}" ]; then
  echo "sanitize: ${#mpi_tests[@]} MPI tests listed, ctest finds ${found:-none}" >&2
  status=1
fi

reports=("$logs"/*)
if [ -e "${reports[0]}" ]; then
  for r in "${reports[@]}"; do
    echo "=== sanitizer report $r ==="
    cat "$r"
  done
  echo "sanitize: ${#reports[@]} sanitizer report(s) in $logs" >&2
  status=1
fi
if [ "$status" = 0 ]; then
  echo "sanitize: all tests passed, no sanitizer reports"
else
  echo "sanitize: FAILED" >&2
fi
exit "$status"
