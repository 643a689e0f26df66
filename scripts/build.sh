#!/usr/bin/env bash
# Set-up (once per machine) and build of bubbly into build/. Safe to re-run; fast when done.
# Environment: BUBBLY_WERROR=ON turns warnings into errors (CI does), BUBBLY_JOBS (default 2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$("$root/scripts/setup.sh" | tail -n 1)"
jobs="${BUBBLY_JOBS:-2}"
# configure again when LAMMPS moved (a changed patch builds a new prefix)
configured="$(sed -n 's/^LAMMPS_ROOT:[A-Z]*=//p' "$root/build/CMakeCache.txt" 2>/dev/null || true)"
if [ ! -f "$root/build/build.ninja" ] || [ "${BUBBLY_RECONFIGURE:-0}" = 1 ] || [ "$configured" != "$prefix" ]; then
  cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DLAMMPS_ROOT="$prefix" -DBUBBLY_WERROR="${BUBBLY_WERROR:-OFF}" >/dev/null
fi
cmake --build "$root/build" -j "$jobs"
echo "$prefix/bin/lmp" >"$root/build/lammps-executable"
