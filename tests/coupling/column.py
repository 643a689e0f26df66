#!/usr/bin/python3
"""Shortened T1 bubble column (cases/bubble-column-t1, 10 mm cells) against stored values.

  column.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/bubble-column-t1 [--steps 400]
            [--regenerate]

Runs the coupled column for --steps flow steps (2.5 s by default: the plume has reached the top,
gas is leaving and liquid flows back in through the slits) on 1:1 and compares with
tests/coupling/reference/column.ref: the gas hold-up at the end and averaged over the second
half, the bubbles requested (inserted + owed), inserted and in the column, and the liquid's
axial velocity at z = 0.56 H, y = 0.5 D (its maximum over x and its mean). The run is
deterministic on one layout (counter-based random numbers), so the stored values should
come back to round-off; the tolerances (stated per value below) leave room for other compilers
and libraries, whose round-off the plume amplifies. Also checks that the liquid impulse equals
minus the interphase impulse on the bubbles and the gas volume on the grid equals the bubbles'
to round-off, and that the bubbles' HDF5/XDMF series (bubbles.xmf) sits beside the fields' at the
same step and time with the bubbles the flow received.
"""
import argparse
import os
import re
import sys
import tempfile

import h5py
import numpy as np

from t1_runs import column_command, program_arguments, run

REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "reference", "column.ref")
# value: relative tolerance
# (the bubbles the nozzles were asked for by the end, inserted + still owed, follow from the
# gas rate and the nozzles' random phases alone: exact; how many of them are in depends on the
# sparger's overlap checks, which the collisions' round-off can turn: within 0.5 %)
TOLERANCE = {"holdup_end": 0.03, "holdup_mean": 0.03, "requested": 0.0, "inserted": 0.005,
             "in_column": 0.03, "w_max": 0.05, "w_mean": 0.10}


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--regenerate", action="store_true")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as work:
        cmd = column_command(args, work, args.steps, ["output.every=%d" % args.steps, "output.progress_every=20",
                                                      "output.checkpoint_every=0"])
        out = run(cmd, work, "the coupled column")
        with h5py.File(os.path.join(work, "fields", "fields_%06d.h5" % args.steps), "r") as h:
            w = np.array(h["w"])  # (z, y, x)
        lammps = open(os.path.join(work, "log.lammps")).read()
        # the bubbles' series beside the fields (ParaView opens both): same steps, same times
        series = {}
        for kind in ("fields", "bubbles"):
            index = open(os.path.join(work, "fields", kind + ".xmf")).read()
            series[kind] = re.findall(r'<Grid Name="%s_(\d+)\.h5" GridType="Uniform">\n<Time Value="([^"]+)"' % kind,
                                      index)
        with h5py.File(os.path.join(work, "fields", "bubbles_%06d.h5" % args.steps), "r") as b, \
                h5py.File(os.path.join(work, "fields", "fields_%06d.h5" % args.steps), "r") as f:
            bubbles = {"time_same": float(b.attrs["time"][0]) == float(f.attrs["time"][0]),
                       "ids": np.array(b["id"]), "x": np.array(b["position"]), "d": np.array(b["diameter"])}
    volume = 0.15 * 0.15 * 0.45
    gas = [(float(t), float(v) / volume) for t, v in re.findall(r"step \d+/\d+\s+t = (\S+) s .* gas (\S+) m\^3", out)]
    t_end = gas[-1][0]
    values = {"holdup_end": gas[-1][1],
              "holdup_mean": float(np.mean([h for t, h in gas if t >= 0.5 * t_end]))}
    rows = [line.split() for line in lammps.splitlines()]
    header = next(r for r in rows if r[:2] == ["Step", "Time"])
    last = [r for r in rows if len(r) == len(header) and r[0].isdigit()][-1]
    row = dict(zip(header, map(float, last)))
    values["requested"] = row["f_sparger[1]"] + row["f_sparger[5]"]
    values["inserted"] = row["f_sparger[1]"]
    values["in_column"] = row["Atoms"]
    nz, ny, nx = w.shape
    k = int(0.56 * nz)
    profile = 0.5 * (w[k, ny // 2 - 1, :] + w[k, ny // 2, :]) if ny % 2 == 0 else w[k, ny // 2, :]
    values["w_max"] = float(profile.max())
    values["w_mean"] = float(profile.mean())
    ok = True
    m = re.search(r"coupling totals: impulse given to the liquid \((\S+), (\S+), (\S+)\) N s", out)
    if not m:
        sys.exit("no coupling totals in the bubbly-flow output")
    liquid_z = float(m.group(3))
    bubble_z = row["f_forces[3]"]
    balance = abs(liquid_z + bubble_z) / abs(bubble_z)
    gas_balance = abs(row["f_couple[5]"] - row["f_couple[6]"]) / row["f_couple[5]"]
    good = balance < 1e-12 and gas_balance < 1e-12
    ok = ok and good
    # the series: the last output of both at the same step and time; the bubbles' own volume
    # is the gas the flow received for that step (f_couple[5]); ids unique and sorted
    ids, x = bubbles["ids"], bubbles["x"]
    series_gas = float(np.sum(np.pi / 6 * bubbles["d"] ** 3))
    series_ok = (bubbles["time_same"] and series["bubbles"][-1] == series["fields"][-1]
                 and bool(np.all(np.diff(ids) > 0)) and abs(series_gas / row["f_couple[5]"] - 1) < 1e-12
                 and bool(np.all((x >= 0) & (x <= [0.15, 0.15, 0.45]))))
    ok = ok and series_ok
    print("bubbles.xmf: %d bubbles at step %s, t = %s s as fields.xmf's last (%s); their volume %.12e m^3 against "
          "the gas deposited %.12e m^3 %s" % (len(ids), series["bubbles"][-1][0], series["bubbles"][-1][1],
                                               series["fields"][-1], series_gas, row["f_couple[5]"],
                                               "ok" if series_ok else "FAIL"))
    print("run of %d flow steps (%.2f s): liquid impulse z %.12e N s, on the bubbles %.12e N s (relative sum "
          "%.1e); gas volume grid/bubbles off by %.1e %s"
          % (args.steps, t_end, liquid_z, bubble_z, balance, gas_balance, "ok" if good else "FAIL"))
    if args.regenerate:
        with open(REFERENCE, "w") as f:
            f.write("# T1 column (case-10mm.toml + in.column), %d flow steps on 1:1, written by\n"
                    "# tests/coupling/column.py --regenerate\n" % args.steps)
            for k2, v in values.items():
                f.write("%s %.12e\n" % (k2, v))
        print("reference rewritten:", REFERENCE)
        return 0
    ref = {}
    for line in open(REFERENCE):
        if line.startswith("#") or not line.strip():
            continue
        name, value = line.split()
        ref[name] = float(value)
    for name, value in values.items():
        if name not in ref:
            print("%-12s %.6e  no reference in %s FAIL" % (name, value, REFERENCE))
            ok = False
            continue
        tol = TOLERANCE[name]
        dev = abs(value - ref[name]) / max(abs(ref[name]), 1e-300)
        good = dev <= tol
        ok = ok and good
        print("%-12s %.6e  reference %.6e  relative deviation %.1e (bound %g) %s"
              % (name, value, ref[name], dev, tol, "ok" if good else "FAIL"))
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
