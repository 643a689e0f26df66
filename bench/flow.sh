#!/usr/bin/env bash
# Flow solver cost: 3D lid-driven cavity, Re = 1000, 20 steps at CFL ~ 0.5: bubbly-flow's
# projection and SIMPLE modes (SIMPLE: outer iterations to BUBBLY_SIMPLE_TOLERANCE, default
# 1e-4, relative velocity change and mass residual) beside OpenFOAM's icoFoam (PISO, GAMG pressure) on the same grid, 1 and 2
# ranks. Prints wall microseconds per cell per time step (mean of steps 2..20, so set-up is
# excluded) and the ratio icoFoam / bubbly (> 1: bubbly is faster). Each projection and
# icoFoam figure is the fastest of REPEAT runs (default 3): 20 steps of 32^3 last ~0.2 s, so a
# single run mostly measures what else the machine is doing.
# Installs Debian's openfoam package when icoFoam is missing (BUBBLY_NO_FOAM=1 skips it).
# Usage: bench/flow.sh [grids...] (default 32 64); CONVECTION=quick|central runs bubbly-flow with
# that convection scheme instead of Barton's (icoFoam keeps Gauss linear)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
grids=("$@")
[ "${#grids[@]}" -gt 0 ] || grids=(32 64)
repeat="${REPEAT:-3}"
convection="${CONVECTION:-barton}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ "${BUBBLY_NO_FOAM:-0}" != 1 ] && ! command -v icoFoam >/dev/null; then
  echo "installing Debian's openfoam for the icoFoam reference (once)" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends openfoam >/dev/null
fi
export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
foam_us() {  # grid, dt, ranks -> us per cell per step of icoFoam
  local n="$1" dt="$2" ranks="$3" case="$work/foam$1_$3"
  local k best=""
  for k in $(seq "$repeat"); do
    rm -rf "$case"
    "$root/bench/icofoam_case.sh" "$case" "$n" "$dt" 20 "$ranks"
    (cd "$case" && blockMesh >log.blockMesh 2>&1)
    if [ "$ranks" -gt 1 ]; then
      (cd "$case" && decomposePar >log.decompose 2>&1 &&
        mpirun --oversubscribe -np "$ranks" icoFoam -parallel >log.icoFoam 2>&1)
    else
      (cd "$case" && icoFoam >log.icoFoam 2>&1)
    fi
    best=$(python3 - "$case/log.icoFoam" "$n" "$best" <<'PY'
import re, sys
t = [float(x) for x in re.findall(r"ExecutionTime = ([0-9.e+-]+) s", open(sys.argv[1]).read())]
n = int(sys.argv[2])
us = (t[-1] - t[0]) / (len(t) - 1) * 1e6 / n**3
print("%.3f" % (min(us, float(sys.argv[3])) if sys.argv[3] else us))
PY
)
  done
  echo "$best"
}
printf '%-6s %-11s %-6s %12s %14s %14s %16s %8s\n' grid scheme ranks "ms/step" "us/cell/step" "its/step" "icoFoam us/c/s" "ratio"
for n in "${grids[@]}"; do
  dt=$(python3 -c "print(0.5 / $n)")
  cat >"$work/case.toml" <<TOML
[domain]
hi = [1.0, 1.0, 1.0]
[grid]
cells = [$n, $n, $n]
[time]
dt = $dt
steps = 20
[fluid]
density = 1.0
viscosity = 1.0e-3
[solver]
pressure_tolerance = 1.0e-8
[boundary]
y_hi_velocity = [1.0, 0.0, 0.0]
[output]
directory = "$work/out"
every = 1000000
TOML
  for ranks in 1 2; do
    foam="-"
    if command -v icoFoam >/dev/null; then foam=$(foam_us "$n" "$dt" "$ranks"); fi
    for scheme in projection simple; do
      runs="$repeat"
      [ "$scheme" = projection ] || runs=1
      ms="" its=""
      for k in $(seq "$runs"); do
        log=$(mpirun --oversubscribe -np "$ranks" "$root/build/flow/bubbly-flow" "$work/case.toml" \
          --set "solver.scheme=\"$scheme\"" --set "solver.convection=\"$convection\"" \
          --set "solver.simple_tolerance=${BUBBLY_SIMPLE_TOLERANCE:-1e-4}" 2>&1)
        # its: pressure CG iterations per step (projection); SIMPLE: outer iterations per step
        read -r ms its < <(python3 - "$log" "$ms" <<'PY'
import re, sys
rows = [l for l in sys.argv[1].splitlines() if l.startswith("step ")]
ms = [float(re.search(r"wall ([0-9.e+-]+) ms/step", l).group(1)) for l in rows[1:]]
pat = r"SIMPLE (\d+) it" if "SIMPLE" in rows[-1] else r"p: (\d+) it"
its = [int(re.search(pat, l).group(1)) for l in rows[1:]]
mean = sum(ms) / len(ms)
if sys.argv[2]:
    mean = min(mean, float(sys.argv[2]))
print("%.2f %.1f" % (mean, sum(its) / len(its)))
PY
)
      done
      us=$(python3 -c "print('%.3f' % ($ms * 1e3 / $n**3))")
      ratio="-"
      [ "$foam" = "-" ] || ratio=$(python3 -c "print('%.2f' % ($foam / $us))")
      label="$scheme"
      [ "$scheme" = projection ] || label="simple(outer)"
      printf '%-6s %-11s %-6s %12s %14s %14s %16s %8s\n' "${n}^3" "$label" "$ranks" "$ms" "$us" "$its" "$foam" "$ratio"
    done
  done
done
echo "(bubbly-flow with $convection convection; wall time per step, fastest of $repeat runs for projection and icoFoam; per-core figure ="
echo " us/cell/step x ranks; $(nproc) cores; its: pressure CG"
echo " iterations per step for projection, SIMPLE outer iterations per step for simple)"
