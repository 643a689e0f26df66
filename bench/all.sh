#!/usr/bin/env bash
# Every headline figure of README.md and bench/README.md in one run, one benchmark after another
# (never two at once: they share the cores), each under a header with its command. The output
# also goes to out/bench/<commit>.txt, so a table in bench/README.md can name the commit and the
# load behind each figure.
# Usage: bench/all.sh [--list] [--only NAME ...]
#   --list: print the benchmarks and their commands, run nothing
#   --only NAME: run these only (names as --list prints them)
# Takes about two hours on the 2-core machine, most of it in dsmc, flow, balance and the cavities.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# name | command (from the repository root) | what README figure it makes
benches=(
  "default|scripts/run-default|README: the default case's wall time (20 s of the 10 mm T1, 2:2)"
  "column-full|bench/column.sh full 200 2:2|ms per flow step of the 5 mm T1 (flow, DSMC, forces)"
  "column-small|bench/column.sh small 400 2:2 1:1|ms per flow step of the 10 mm T1"
  "t1-5mm-20s|scripts/bubbly run cases/bubble-column-t1/case.toml --layout 2:2 --out out/bench-t1-5mm|the whole 5 mm T1, 20 s, wall time (about 15 min)"
  "flow|env REPEAT=3 bench/flow.sh 32 64|us per cell-step, projection and SIMPLE against icoFoam"
  "flow-quick|env REPEAT=3 CONVECTION=quick bench/flow.sh 32 64|the same with QUICK convection"
  "accuracy|bench/cavity_accuracy.sh 64|the 2D cavity's centreline deviations beside icoFoam"
  "accuracy-3d|bench/cavity3d_accuracy.sh 32|the lid-driven cube's centreline deviations (Barton, central, QUICK) beside icoFoam's"
  "steady-3d|bench/steady_state.py --dim 3 --cells 32 --set solver.pressure_tolerance=1e-3|time to steady state of the cube, bubbly-flow beside icoFoam"
  "steady-2d|bench/steady_state.py --dim 2 --cells 128 --every 400 --set solver.pressure_tolerance=1e-3 bubbly:projection:barton:0.4 bubbly:projection:quick:0.6 icofoam:0.4 icofoam:0.8|time to steady state of the 128^2 cavity, bubbly-flow beside icoFoam"
  "dsmc|env REPEAT=3 FDT=0.02 bench/dsmc.sh 46 1 2|DSMC against the soft spheres at phi = 0.1 and 0.3 (median of 3 pairs)"
  "dsmc-seed-step|env DTB=5e-5 STEPS=1000 PHIS=0.1 bench/dsmc.sh 46 1 2|DSMC us per bubble-step at the seed's step"
  "exchange|bench/exchange.sh 100|the coupler's exchange on a 64^3 grid"
  "pilot-p1|bench/pilot.sh p1 10|P1 at full size: memory and core-s per flow step"
  "pilot-p2|bench/pilot.sh p2 10|P2 at full size: memory and core-s per flow step"
  "scaling|bench/scaling.sh 10|the strong-scaling model: fit on 1:1, 2:2, check at 4:4, 8:8, P1 and P2 at the seed's core counts"
  "balance|bench/balance.sh 600 20 4 8 16|the plume's load balance: max/mean work per LAMMPS rank, brick, shift, rcb, rcb_scopes (about 35 min)"
  "t2-1cm|cases/bubble-column-t2/holdup_curve.py --case case-10mm.toml --vs 0.01|README: T2's hold-up at 1 cm/s (10 mm, 20 s, about 19 min)"
)

list=0
only=()
while [ $# -gt 0 ]; do
  case "$1" in
    --list) list=1; shift ;;
    --only)
      [ $# -ge 2 ] || { echo "$0: --only needs a name (see --list)" >&2; exit 2; }
      only+=("$2"); shift 2 ;;
    *) echo "$0: unknown argument '$1'; use --list or --only NAME" >&2; exit 2 ;;
  esac
done
names=()
for b in "${benches[@]}"; do names+=("${b%%|*}"); done
for o in "${only[@]}"; do
  [[ " ${names[*]} " == *" $o "* ]] || { echo "$0: no benchmark '$o'; valid: ${names[*]}" >&2; exit 2; }
done

if [ "$list" = 1 ]; then
  for b in "${benches[@]}"; do
    IFS='|' read -r name cmd what <<<"$b"
    printf "%-15s %-55s %s\n" "$name" "$cmd" "$what"
  done
  exit 0
fi

commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
dirty="$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | head -c1)"
mkdir -p "$root/out/bench"
log="$root/out/bench/$commit${dirty:+-modified}.txt"
: >"$log"
say() { echo "$@" | tee -a "$log"; }
say "bench/all.sh at $commit${dirty:+ (with uncommitted changes)}, $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores"
say "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
start_all=$(date +%s)
for b in "${benches[@]}"; do
  IFS='|' read -r name cmd what <<<"$b"
  if [ "${#only[@]}" -gt 0 ] && [[ " ${only[*]} " != *" $name "* ]]; then continue; fi
  say ""
  say "== $name: $what"
  say "== \$ $cmd    (load $(cut -d' ' -f1 /proc/loadavg))"
  t0=$(date +%s)
  # shellcheck disable=SC2086
  if ! $cmd 2>&1 | tee -a "$log"; then
    say "== $name FAILED"
  fi
  say "== $name: $(( $(date +%s) - t0 )) s"
done
say ""
say "bench/all.sh: $(( $(date +%s) - start_all )) s in all; output in $log"
