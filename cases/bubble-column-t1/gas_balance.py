#!/usr/bin/python3
"""Gas balance of a T1 column run, step by step: the gas volume of the bubbles (LAMMPS's
f_couple[5]), the gas the filter deposited on the grid (f_couple[6]) and the gas bubbly-flow
received into eps_l (its progress lines), at every flow step both logs report. With the
dense-region guard off (the default with [coupling] gas_pressure = "implicit") eps_l holds all
of the gas: 1 - eps_l summed over the cells is the bubbles' volume.

  gas_balance.py OUT_DIR    (run.log and log.lammps of scripts/bubbly run cases/bubble-column-t1; for every
                             step: --set output.progress_every=1, which run passes to LAMMPS)

Prints the steps compared, the largest relative differences, the guard's lines and the largest
local gas fraction; exits 1 if the bubbles' and the grid's gas differ beyond round-off (1e-12;
the flow prints 10 digits, so against its lines 1e-9), or if the guard removed gas.
"""
import os
import re
import sys


def main():
    out = sys.argv[1]
    flow, guard, eps_max = {}, 0, 0.0
    for line in open(os.path.join(out, "run.log")):
        m = re.match(r"step (\d+)/\d+ .* gas (\S+) m\^3 \(max eps_g (\S+)\)", line)
        if m:
            flow[int(m.group(1))] = float(m.group(2))
            eps_max = max(eps_max, float(m.group(3)))
        if "liquid-fraction guard" in line:
            guard += 1
    substeps = None
    rows, names = [], None
    for line in open(os.path.join(out, "log.lammps")):
        words = line.split()
        m = re.match(r"fix couple all bubble/couple substeps (\d+)", line)
        if m:
            substeps = int(m.group(1))
        if words[:3] == ["Step", "Time", "Atoms"]:
            names = words
            continue
        if names and len(words) == len(names):
            try:
                rows.append(dict(zip(names, (float(w) for w in words))))
            except ValueError:
                names = None
        elif words[:1] == ["Loop"]:
            names = None
    if substeps is None:
        sys.exit("no 'fix couple ... bubble/couple substeps N' line in log.lammps")
    worst_grid = worst_flow = 0.0
    compared = 0
    for r in rows:
        bubbles, grid = r["f_couple[5]"], r["f_couple[6]"]
        if bubbles <= 0:
            continue
        worst_grid = max(worst_grid, abs(grid - bubbles) / bubbles)
        step = int(round(r["Step"])) // substeps
        if step in flow:
            worst_flow = max(worst_flow, abs(flow[step] - bubbles) / bubbles)
            compared += 1
    print("%d flow steps compared (of %d in run.log, %d LAMMPS rows)" % (compared, len(flow), len(rows)))
    print("deposited on the grid against the bubbles' volume: largest relative difference %.1e" % worst_grid)
    print("received by bubbly-flow (10 printed digits) against the bubbles': %.1e" % worst_flow)
    print("dense-region guard: %d line(s); largest local gas fraction %.3f" % (guard, eps_max))
    ok = compared > 0 and worst_grid < 1e-12 and worst_flow < 1e-9 and guard == 0
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
