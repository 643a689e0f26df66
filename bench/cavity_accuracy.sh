#!/usr/bin/env bash
# Accuracy beside bench/flow.sh's speed: the 2D lid-driven cavity at Re = 1000 on the same N x N
# grid, run to steady state by bubbly-flow (projection, the test suite's flow_cavity_re1000_ghia
# set-up) and by OpenFOAM's icoFoam (PISO, GAMG, bench/icofoam_case.sh, to t = T), each compared
# with Ghia et al. (1982) along both centrelines by cases/cavity/centrelines.py. Prints the
# largest deviation of each.
# Usage: bench/cavity_accuracy.sh [N] [T]   (defaults 64, 120 s; bubbly-flow reaches |du/dt| < 1e-6
# at t = 110 s on 64 x 64)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
n="${1:-64}" end="${2:-120}"
py=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
ghia="$root/tests/data/ghia1982"

echo "bubbly-flow (projection, ${n}x${n}, to steady state):"
"$py" "$root/tests/flow/flow_checks.py" --flow "$root/build/flow/bubbly-flow" --root "$root" \
  cavity --re 1000 --cells "$n" --tolerance 1 | grep -E "Ghia|^grid|steady"

if ! command -v icoFoam >/dev/null; then
  echo "icoFoam: not installed (bench/flow.sh installs Debian's openfoam)"
  exit 0
fi
dt=$("$py" -c "print(0.4 / $n)")
steps=$("$py" -c "print(int(round($end / $dt)))")
case="$work/foam"
"$root/bench/icofoam_case.sh" "$case" "$n" "$dt" "$steps" 1 1
(cd "$case" && blockMesh >log.blockMesh 2>&1 && icoFoam >log.icoFoam 2>&1)
last=$(cd "$case" && ls -d [0-9]* | sort -g | tail -1)
"$py" "$root/bench/foam_fields.py" "$case/$last/U" "$n" 1 "$last" "$work/foam-out/fields_000001.h5"
echo "icoFoam (PISO 2 correctors, GAMG, ${n}x${n}, dt $dt, to t = $last s):"
"$py" "$root/cases/cavity/centrelines.py" "$work/foam-out" --compare "$ghia" --re 1000 | grep Ghia
