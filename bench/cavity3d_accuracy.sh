#!/usr/bin/env bash
# Accuracy per cost in 3D (issue 14): the lid-driven cube at Re = 1000 on N^3 cells, run to
# steady state by bubbly-flow and by OpenFOAM's icoFoam (PISO, GAMG, Gauss linear convection,
# bench/icofoam_case.sh), each compared with Albensoeder & Kuhlmann (2005, Tables 5 and 6;
# tests/data/albensoeder2005) on the two centrelines of the mid-span plane by
# cases/cavity/cube_centrelines.py. Prints the deviations and the wall time of each run.
# Usage: bench/cavity3d_accuracy.sh [N] [SECTION.KEY=VALUE ...]
#   N: cells per side (default 32); the rest go to every bubbly-flow run as --set options.
#   env: CONVECTIONS (default "barton central quick"), the schemes run in turn; FOAM_END,
#   icoFoam's end time (default: the longest time bubbly-flow needed to reach max |du/dt| <
#   1e-5); FLOW=path runs another bubbly-flow binary; BUBBLY_NO_FOAM=1 leaves icoFoam out.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
flow="${FLOW:-$root/build/flow/bubbly-flow}"
[ -n "${FLOW:-}" ] || "$root/scripts/build.sh" >/dev/null 2>&1
n="${1:-32}"
shift || true
end="${FOAM_END:-}"
py=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
ref="$root/tests/data/albensoeder2005"
dt=$("$py" -c "print(0.4 / $n)")
sets=()
for s in "$@"; do sets+=(--set "$s"); done

# the case: cases/cavity/cube.toml on N^3 cells at a lid CFL of 0.4
cube=(--set "grid.cells=[$n,$n,$n]" --set "time.dt=$dt" --set "output.directory=\"$work/bubbly\"")
longest=0
for conv in ${CONVECTIONS:-barton central quick}; do
  rm -rf "$work/bubbly"
  t0=$(date +%s.%N)
  log=$(mpirun --oversubscribe -np 1 "$flow" "$root/cases/cavity/cube.toml" "${cube[@]}" \
    --set "solver.convection=\"$conv\"" "${sets[@]}" 2>&1)
  t1=$(date +%s.%N)
  steps=$(echo "$log" | sed -n 's/.*after \([0-9]*\) steps.*/\1/p')
  [ -n "$steps" ] || { echo "$log" | tail -5; echo "bubbly-flow ($conv): no steady state"; exit 1; }
  longest=$("$py" -c "print(max($longest, $steps))")
  echo "bubbly-flow, $conv convection (${n}^3, dt $dt${*:+, $*}): steady after $steps steps (t = $("$py" -c "print('%g' % ($steps * $dt))") s), $("$py" -c "print('%.1f' % ($t1 - $t0))") s wall on 1 rank"
  "$py" "$root/cases/cavity/cube_centrelines.py" "$work/bubbly" --compare "$ref" | tail -2
done

[ "${BUBBLY_NO_FOAM:-0}" != 1 ] || exit 0
if ! command -v icoFoam >/dev/null; then
  echo "icoFoam: not installed (bench/flow.sh installs Debian's openfoam)"
  exit 0
fi
[ -n "$end" ] || end=$("$py" -c "print('%g' % ($longest * $dt))")
fsteps=$("$py" -c "print(int(round($end / $dt)))")
case="$work/foam"
"$root/bench/icofoam_case.sh" "$case" "$n" "$dt" "$fsteps" 1 "$n" ascii
t0=$(date +%s.%N)
(cd "$case" && blockMesh >log.blockMesh 2>&1 && icoFoam >log.icoFoam 2>&1)
t1=$(date +%s.%N)
last=$(cd "$case" && ls -d [0-9]* | sort -g | tail -1)
"$py" "$root/bench/foam_fields.py" "$case/$last/U" "$n" "$n" "$last" "$work/foam-out/fields_000001.h5"
echo "icoFoam (PISO 2 correctors, GAMG, ${n}^3, dt $dt, to t = $last s): $("$py" -c "print('%.1f' % ($t1 - $t0))") s wall on 1 rank"
"$py" "$root/cases/cavity/cube_centrelines.py" "$work/foam-out" --compare "$ref" | tail -2
