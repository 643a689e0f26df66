#!/usr/bin/env bash
# Coupling exchange cost on a 64^3 grid with the real field set: 13 scalars to the bubbles
# (u, grad_p, DuDt, vorticity: 3 each; eps_l) and 4 back (bubble_volume, phi: 3), for the
# layouts 1:1 and 2:2 (flow:LAMMPS). LAMMPS runs one step per exchange (substeps 1) with a
# handful of atoms, so the time is the exchange: packing, messages, unpacking, both ways.
# Usage: bench/exchange.sh [steps] [layouts...]    e.g. bench/exchange.sh 100 1:1 2:2 1:2
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
steps="${1:-100}"
shift || true
layouts=("$@")
[ "${#layouts[@]}" -gt 0 ] || layouts=(1:1 2:2)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat >"$work/case.toml" <<TOML
[domain]
hi = [0.32, 0.32, 0.32]
[grid]
cells = [64, 64, 64]
[time]
dt = 1.0e-3
steps = $steps
[launch]
lammps = "in.bench"
[coupling]
substeps = 1
halo = 2
TOML
cat >"$work/in.bench" <<LMP
plugin load \${plugin}
units si
atom_style sphere
boundary f f f
region box block 0 0.32 0 0.32 0 0.32
create_box 1 box
create_atoms 1 random 64 1234 NULL
set type 1 diameter 0.004 density 1.0
fix cpl all bubble/couple watchdog 120
thermo 0
run \${bubbly_end}
LMP
printf '%-8s %14s %16s %16s %14s\n' layout "us/exchange" "MB to LAMMPS" "MB back" "MB/s"
for layout in "${layouts[@]}"; do
  "$root/scripts/bubbly" run "$work/case.toml" --layout "$layout" --out "$work/out" --no-build --quiet \
    >/dev/null
  line=$(grep '^coupling:' "$work/out/run.log")
  us=$(sed -E 's/.* ([0-9.]+) us per exchange.*/\1/' <<<"$line")
  out=$(sed -E 's/.* ([0-9.]+) MB to LAMMPS.*/\1/' <<<"$line")
  back=$(sed -E 's/.* ([0-9.]+) MB back.*/\1/' <<<"$line")
  rate=$(python3 -c "print('%.0f' % (($out + $back) / ($us * 1e-6)))")
  printf '%-8s %14s %16s %16s %14s\n' "$layout" "$us" "$out" "$back" "$rate"
done
echo "($(nproc) cores; layouts with more than $(nproc) processes oversubscribe them with yielding waits)"
