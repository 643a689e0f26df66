#!/usr/bin/env bash
# DSMC cost against a soft-sphere reference at the same collision statistics.
# A periodic box of n^3 bubbles (4 mm, theta = 1e-4 m^2/s^2) at solid fractions 0.1 and 0.3 on
# 1 and 2 ranks: fix dsmc/bubble (cases/kinetic-box, f dt = FDT) over MEASURE collision times
# and LAMMPS's gran/hooke + fix nve/sphere (bench/in.granular-box, stiffness for <= 1% overlap,
# dt = t_c / 50) over SOFT_MEASURE. Prints core-us per bubble per step, simulated seconds per
# wall second, both collision frequencies over Enskog's, and the ratio of simulated time per
# wall second (DSMC over soft spheres).
# The DSMC's window must hold several of its scope rebuilds (one every ~60 steps at f dt 0.02,
# each costing ~60 steps' worth): over 2 collision times (100 steps) a run holds none, one or
# two by chance, which moved the ratio by a third. The two runs of a pair follow each other and
# the ratio is taken per pair: the host's speed drifts by +-30 % over minutes, which a ratio of
# the fastest of each (taken at different times) does not cancel.
# Usage: bench/dsmc.sh [n] [ranks...]        e.g. bench/dsmc.sh 46 1 2   (46^3 = 97 336)
#   env: FDT (default 0.1), MEASURE (default 6), SOFT_MEASURE (default 2), PHIS (default
#   "0.1 0.3"), SKIN (the Verlet shell in diameters, default 1); DTB=5e-5 runs DSMC at that
#   bubble step (the seed's Table 6) for STEPS steps (default 500) instead of f dt = FDT over
#   MEASURE collision times; PLUGIN=path runs another bubblyplugin.so (an earlier build, for a
#   comparison in one sitting); REPEAT=n runs n pairs (default 1) and prints the median ratio
#   with its range, and the fastest run's per-step figures
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
n="${1:-46}"
shift || true
ranks=("$@")
[ "${#ranks[@]}" -gt 0 ] || ranks=(1 2)
fdt="${FDT:-0.1}"
measure="${MEASURE:-6}"
soft_measure="${SOFT_MEASURE:-2}"
phis="${PHIS:-0.1 0.3}"
skin="${SKIN:-1}"
dtb="${DTB:-0}"
repeat="${REPEAT:-1}"
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "bench/dsmc.sh: REPEAT must be a whole number >= 1, not '$repeat'" >&2; exit 2; }
lmp="$(cat "$root/build/lammps-executable")"
plugin="${PLUGIN:-$root/build/bubblyplugin.so}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
N=$((n * n * n))
if [ "$dtb" != 0 ]; then
  echo "bench/dsmc.sh: $N bubbles, DSMC bubble step $dtb s for ${STEPS:-500} steps, skin $skin d; soft spheres over $soft_measure collision times; $repeat pairs; $(nproc) cores"
else
  echo "bench/dsmc.sh: $N bubbles, f dt = $fdt for DSMC over $measure collision times, skin $skin d; soft spheres over $soft_measure; $repeat pairs; $(nproc) cores"
fi
printf "%-5s %5s | %9s %7s %10s %10s | %9s %7s %10s %10s | %8s\n" phi ranks "DSMC dt" "f/fE" "us/b/step" "sim s/s" \
  "soft dt" "f/fE" "us/p/step" "sim s/s" "speed-up"
for phi in $phis; do
  for p in "${ranks[@]}"; do
    steps=$(python3 -c "import math; print(max(10, int(math.ceil($measure / $fdt))))")
    [ "$dtb" = 0 ] || steps="${STEPS:-500}"
    : >pairs
    for _ in $(seq "$repeat"); do
      # (set -e does not reach into a command substitution: a failed run stops the script here)
      out=$(mpirun --oversubscribe -np "$p" "$lmp" -in "$root/cases/kinetic-box/in.kinetic-box" -log none \
        -var plugin "$plugin" -var N "$N" -var phi "$phi" -var fdt "$fdt" -var steps "$steps" \
        -var skin "$skin" -var dtb "$dtb") || { printf '%s\n' "$out" >&2; exit 1; }
      read -r d_wall d_steps d_atoms < <(echo "$out" | awk '/^Loop time of/ {print $4, $9, $12}')
      d_dt=$(echo "$out" | awk '/^kinetic-box: phi/ {print $NF}')
      d_ratio=$(echo "$out" | sed -n 's/.*kinetic-box result: .* ratio \([^ ]*\) .*/\1/p')
      out=$(mpirun --oversubscribe -np "$p" "$lmp" -in "$root/bench/in.granular-box" -log none \
        -var n "$n" -var phi "$phi" -var measure "$soft_measure") || { printf '%s\n' "$out" >&2; exit 1; }
      read -r s_wall s_steps s_atoms < <(echo "$out" | awk '/^Loop time of/ {w=$4; s=$9; a=$12} END {print w, s, a}')
      s_dt=$(echo "$out" | sed -n 's/.*granular-box result: .* dt \([^ ]*\) tc.*/\1/p')
      s_ratio=$(echo "$out" | awk '/granular-box result/ {for (i=1;i<=NF;i++) {if ($i=="frequency") f=$(i+1); if ($i=="Enskog") e=$(i+1)}; print f/e}')
      for v in "$d_wall" "$d_dt" "$d_ratio" "$s_wall" "$s_dt" "$s_ratio"; do
        [ -n "$v" ] || { echo "bench/dsmc.sh: a run printed no loop time or result" >&2; exit 1; }
      done
      echo "$d_wall $d_steps $d_atoms $d_dt $d_ratio $s_wall $s_steps $s_atoms $s_dt $s_ratio" >>pairs
    done
    python3 - "$phi" "$p" pairs <<'PY'
import statistics, sys
phi, p, path = sys.argv[1], int(sys.argv[2]), sys.argv[3]
runs = [list(map(float, line.split())) for line in open(path)]
ratios = []
for dw, ds, da, ddt, dr, sw, ss, sa, sdt, sr in runs:
    ratios.append((ds * ddt / dw) / (ss * sdt / sw))
d = min(runs, key=lambda r: r[0] / r[1])   # the fastest DSMC run
s = min(runs, key=lambda r: r[5] / r[6])   # and soft-sphere run
d_us = d[0] * p / (d[1] * d[2]) * 1e6
s_us = s[5] * p / (s[6] * s[7]) * 1e6
spread = " (%.1f-%.1f)" % (min(ratios), max(ratios)) if len(ratios) > 1 else ""
print("%-5s %5d | %9.3g %7.4f %10.3f %10.4g | %9.3g %7.4f %10.4f %10.4g | %8.1f%s" % (
    phi, p, d[3], d[4], d_us, d[1] * d[3] / d[0], s[8], s[9], s_us, s[6] * s[8] / s[5],
    statistics.median(ratios), spread))
PY
  done
done
echo "us/b/step: core-microseconds per bubble per DSMC step; sim s/s: simulated seconds per wall second"
echo "(per-step figures of the fastest run of each kind; speed-up: the median over the pairs, its range in brackets)"
