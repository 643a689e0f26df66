#!/usr/bin/env bash
# DSMC cost against a soft-sphere reference at the same collision statistics.
# A periodic box of n^3 bubbles (4 mm, theta = 1e-4 m^2/s^2) at solid fractions 0.1 and 0.3 on
# 1 and 2 ranks: fix dsmc/bubble (cases/kinetic-box, f dt = FDT) and LAMMPS's gran/hooke +
# fix nve/sphere (bench/in.granular-box, stiffness for <= 1% overlap, dt = t_c / 50), each
# over MEASURE collision times. Prints core-us per bubble per step, simulated seconds per wall
# second, both collision frequencies over Enskog's, and the ratio of simulated time per wall
# second (DSMC over soft spheres).
# Usage: bench/dsmc.sh [n] [ranks...]        e.g. bench/dsmc.sh 46 1 2   (46^3 = 97 336)
#   env: FDT (default 0.1), MEASURE (default 2), PHIS (default "0.1 0.3"), SKIN (the Verlet
#   shell in diameters, default 1); DTB=5e-5 runs DSMC at that bubble step (the seed's Table 6)
#   for STEPS steps (default 500) instead of f dt = FDT over MEASURE collision times; PLUGIN=path
#   runs another bubblyplugin.so (an earlier build, for a comparison in one sitting); REPEAT=n
#   runs each simulation n times and keeps the fastest (default 1; on a shared machine the
#   fastest of a few is the figure least disturbed by the other load)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
n="${1:-46}"
shift || true
ranks=("$@")
[ "${#ranks[@]}" -gt 0 ] || ranks=(1 2)
fdt="${FDT:-0.1}"
measure="${MEASURE:-2}"
phis="${PHIS:-0.1 0.3}"
skin="${SKIN:-1}"
dtb="${DTB:-0}"
repeat="${REPEAT:-1}"
[[ "$repeat" =~ ^[1-9][0-9]*$ ]] || { echo "bench/dsmc.sh: REPEAT must be a whole number >= 1, not '$repeat'" >&2; exit 2; }
best() {  # the output of the fastest of $repeat runs of "$@" (by its last loop time)
  local out wall best_out="" best_wall=""
  for _ in $(seq "$repeat"); do
    # (set -e does not reach into a command substitution: a failed run stops the script here)
    out=$("$@") || { printf '%s\n' "$out" >&2; return 1; }
    wall=$(echo "$out" | awk '/^Loop time of/ {w=$4} END {print w}')
    [ -n "$wall" ] || { printf '%s\n' "$out" >&2; echo "bench/dsmc.sh: no loop time in the run's output" >&2; return 1; }
    if [ -z "$best_wall" ] || python3 -c "import sys; sys.exit(not $wall < $best_wall)"; then
      best_out="$out"
      best_wall="$wall"
    fi
  done
  echo "$best_out"
}
lmp="$(cat "$root/build/lammps-executable")"
plugin="${PLUGIN:-$root/build/bubblyplugin.so}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
N=$((n * n * n))
if [ "$dtb" != 0 ]; then
  echo "bench/dsmc.sh: $N bubbles, DSMC bubble step $dtb s for ${STEPS:-500} steps, skin $skin d; soft spheres over $measure collision times; fastest of $repeat; $(nproc) cores"
else
  echo "bench/dsmc.sh: $N bubbles, f dt = $fdt for DSMC, skin $skin d, $measure collision times measured; fastest of $repeat; $(nproc) cores"
fi
printf "%-5s %5s | %9s %7s %10s %10s | %9s %7s %10s %10s | %8s\n" phi ranks "DSMC dt" "f/fE" "us/b/step" "sim s/s" \
  "soft dt" "f/fE" "us/p/step" "sim s/s" "speed-up"
for phi in $phis; do
  for p in "${ranks[@]}"; do
    steps=$(python3 -c "import math; print(max(10, int(math.ceil($measure / $fdt))))")
    [ "$dtb" = 0 ] || steps="${STEPS:-500}"
    out=$(best mpirun --oversubscribe -np "$p" "$lmp" -in "$root/cases/kinetic-box/in.kinetic-box" -log none \
      -var plugin "$plugin" -var N "$N" -var phi "$phi" -var fdt "$fdt" -var steps "$steps" \
      -var skin "$skin" -var dtb "$dtb")
    read -r d_wall d_steps d_atoms < <(echo "$out" | awk '/^Loop time of/ {print $4, $9, $12}')
    d_dt=$(echo "$out" | awk '/^kinetic-box: phi/ {print $NF}')
    d_ratio=$(echo "$out" | sed -n 's/.*kinetic-box result: .* ratio \([^ ]*\) .*/\1/p')
    out=$(best mpirun --oversubscribe -np "$p" "$lmp" -in "$root/bench/in.granular-box" -log none \
      -var n "$n" -var phi "$phi" -var measure "$measure")
    read -r s_wall s_steps s_atoms < <(echo "$out" | awk '/^Loop time of/ {w=$4; s=$9; a=$12} END {print w, s, a}')
    s_dt=$(echo "$out" | sed -n 's/.*granular-box result: .* dt \([^ ]*\) tc.*/\1/p')
    s_ratio=$(echo "$out" | awk '/granular-box result/ {for (i=1;i<=NF;i++) {if ($i=="frequency") f=$(i+1); if ($i=="Enskog") e=$(i+1)}; print f/e}')
    python3 - "$phi" "$p" "$d_wall" "$d_steps" "$d_atoms" "$d_dt" "$d_ratio" "$s_wall" "$s_steps" "$s_atoms" "$s_dt" "$s_ratio" <<'PY'
import sys
phi, p, dw, ds, da, ddt, dr, sw, ss, sa, sdt, sr = sys.argv[1:]
p = int(p)
dw, ds, da, ddt, dr, sw, ss, sa, sdt, sr = map(float, (dw, ds, da, ddt, dr, sw, ss, sa, sdt, sr))
d_us = dw * p / (ds * da) * 1e6
s_us = sw * p / (ss * sa) * 1e6
d_sim = ds * ddt / dw
s_sim = ss * sdt / sw
print("%-5s %5d | %9.3g %7.4f %10.3f %10.4g | %9.3g %7.4f %10.4f %10.4g | %8.1f" % (
    phi, p, ddt, dr, d_us, d_sim, sdt, sr, s_us, s_sim, d_sim / s_sim))
PY
  done
done
echo "us/b/step: core-microseconds per bubble per DSMC step; sim s/s: simulated seconds per wall second"
