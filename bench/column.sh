#!/usr/bin/env bash
# Cost of the coupled T1 column per flow step, split into flow / DSMC / forces+filter /
# exchange, for several launch layouts (flow ranks : LAMMPS ranks; when A + B exceeds the cores
# the programs take turns, the waiting one sleeping in the coupler).
# Usage: bench/column.sh [small|full] [flow steps] [layouts...]   e.g. bench/column.sh small 300 1:1 2:2 1:2
# PLUGIN=path/to/bubblyplugin.so runs another build's plugin (an A/B comparison in one sitting);
# SETS='section.key=value ...' adds case overrides (e.g. SETS='coupling.gas_flux="implicit"').
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/build.sh" >/dev/null 2>&1
size="${1:-small}"
steps="${2:-300}"
shift 2 || true
layouts=("$@")
sets=()
for s in ${SETS:-}; do sets+=(--set "$s"); done
[ "${#layouts[@]}" -gt 0 ] || layouts=(1:1 2:2 1:2 2:1)
case "$size" in
  small) toml="$root/cases/bubble-column-t1/case-10mm.toml" ;;
  full) toml="$root/cases/bubble-column-t1/case.toml" ;;
  *) echo "usage: $0 [small|full] [flow steps] [layouts...]" >&2; exit 2 ;;
esac
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
echo "bench/column.sh: T1 column ($size), $steps flow steps from the start, $(nproc) cores; ms per flow step"
printf "%-6s %8s | %8s %8s %8s %8s | %8s %8s %8s %8s | %7s\n" layout wall flow: mom press other \
  "DSMC" "forces" "deposit" "exch.wait" bubbles
for layout in "${layouts[@]}"; do
  start=$(date +%s.%N)
  "$root/scripts/bubbly" run "$toml" --layout "$layout" --steps "$steps" --out "$work" --no-build --no-post \
    ${PLUGIN:+--plugin "$PLUGIN"} ${sets[@]+"${sets[@]}"} \
    --quiet --set output.every=0 --set output.checkpoint_every=0 --set output.average_from=-1 \
    --set "output.progress_every=$steps" >/dev/null
  end=$(date +%s.%N)
  python3 - "$layout" "$steps" "$start" "$end" "$work/run.log" "$work/log.lammps" <<'PY'
import re, sys
layout, steps, start, end, run, log = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5], sys.argv[6]
r = open(run).read()
l = open(log).read()
m = re.search(r"timers \(rank 0, s\): momentum (\S+)\s+halo (\S+)\s+pressure (\S+)\s+projection\+checks (\S+)"
              r"\s+pressure operator refresh (\S+)", r)
mom, halo, press, proj, refresh = map(float, m.groups())
press += refresh  # the pressure column: operator + preconditioner refresh and the solve
def timer(name):
    m = re.search(r"timer " + re.escape(name) + r"[^:]*: (\S+) s", l)
    return float(m.group(1)) if m else float("nan")
dsmc = timer("dsmc/bubble")
forces = timer("bubble/forces")
deposit = timer("bubble/couple deposits")
wait = timer("bubble/couple exchange")
atoms = re.findall(r"Loop time of \S+ on \d+ procs for \d+ steps with (\d+) atoms", l)
per = 1e3 / steps
wall = (end - start) * per
print("%-6s %8.1f | %8.1f %8.1f %8.1f %8.1f | %8.1f %8.1f %8.1f %8.1f | %7s" % (
    layout, wall, (mom + halo + press + proj) * per, mom * per, press * per, (halo + proj) * per,
    dsmc * per, forces * per, deposit * per, wait * per, atoms[-1] if atoms else "?"))
PY
done
echo "flow: bubbly-flow's timers on its rank 0 (momentum, pressure: operator refresh + solve, halo + projection); DSMC, forces (interpolation,"
echo "closures, integration, reaction), deposit (filter) and exch.wait (sending + waiting for the flow): the"
echo "slowest LAMMPS rank. wall includes start-up. Each run: scripts/bubbly run CASE --layout A:B --steps N."
