#!/usr/bin/python3
"""The sparger delivers the gas asked for in a coupled run (bubbly-flow + LAMMPS, 1:1).

  sparger.py --flow FLOW --lmp LMP --plugin SO --case-dir DIR --toml CASE.toml --in IN
             --steps FLOW_STEPS [--tolerance 0.005]

Runs the case for FLOW_STEPS flow steps and checks: the bubbles inserted over the run equal
Q t / V_b within the tolerance (relative), with Q = superficial velocity x the box's x-y
cross-section, V_b = pi D^3 / 6 and t = FLOW_STEPS x dt_flow, all read from the case (the case
file's domain and time step, the LAMMPS input's sparger line and the default of its variable vs);
the nozzles never owe more than one bubble each at any thermo output; and the bubbles of the last
insertion batch (those still at the sparger's exact release velocity: the batch falls on the
last step, and the forces integrate in the next one) are at least a diameter from every other
bubble. The LAMMPS input must write its bubbles with -var dump 1 (sorted, with velocities).
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np

from t1_runs import ENV, launch_command, program_arguments


def sparger_line(text):
    # the fix bubble/inject command, its '&' continuations joined
    joined = re.sub(r"&\s*\n", " ", text)
    return next(line for line in joined.splitlines() if re.match(r"fix \S+ \S+ bubble/inject ", line))


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    ap.add_argument("--toml", required=True, help="the case file in --case-dir ([launch] names its LAMMPS input)")
    ap.add_argument("--steps", type=int, required=True, help="flow steps")
    ap.add_argument("--tolerance", type=float, default=0.005)
    args = ap.parse_args()
    case = os.path.abspath(args.case_dir)
    toml_path = os.path.join(case, args.toml)
    with open(toml_path, "rb") as f:
        cfg = tomllib.load(f)
    args.lammps_in = cfg["launch"]["lammps"]
    in_path = os.path.join(case, args.lammps_in)
    text = open(in_path).read()
    knobs = dict(re.findall(r"^variable (\w+) index (\S+)", text, re.M))
    line = sparger_line(text)
    words = re.sub(r"\$\{(\w+)\}", lambda m: knobs.get(m.group(1), m.group(0)), line).split()
    value = lambda key, n=1: words[words.index(key) + 1:words.index(key) + 1 + n]
    d = float(value("diameter")[0])
    nozzles = int(value("square")[0]) ** 2
    vs = float(value("superficial")[0])
    release = [float(v) for v in value("velocity", 3)]
    lo, hi = cfg["domain"]["lo"], cfg["domain"]["hi"]
    dt = cfg["time"]["dt"]
    t = args.steps * dt
    vb = math.pi * d ** 3 / 6
    q = vs * (hi[0] - lo[0]) * (hi[1] - lo[1])
    requested = q * t / vb
    with tempfile.TemporaryDirectory() as work:
        cmd = launch_command(args, toml_path, work, "1:1", args.steps,
                             ["output.every=%d" % args.steps, "output.checkpoint_every=0"], ["dump=1"])
        start = time.time()
        p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=3000)
        wall = time.time() - start
        if p.returncode != 0:
            print(p.stdout[-3000:])
            sys.exit("the coupled run failed: " + " ".join(cmd))
        lammps = open(os.path.join(work, "log.lammps")).read()
        dump = [f for f in os.listdir(work) if f.endswith(".bubbles")]
        rows = open(os.path.join(work, dump[0])).read().splitlines()[9:]
    bubbles = np.array([[float(w) for w in r.split()[1:7]] for r in rows])
    table = [r.split() for r in lammps.splitlines()]
    header = next(r for r in table if r[:2] == ["Step", "Time"])
    thermo = [dict(zip(header, map(float, r))) for r in table if len(r) == len(header) and r[0].isdigit()]
    last = thermo[-1]
    ok = True
    inserted = last["f_sparger[1]"]
    dev = inserted / requested - 1
    good = abs(dev) <= args.tolerance and abs(last["Time"] - t) < 1e-9
    print("%s + %s, %d flow steps (%.3g s) in %.0f s: Q = %.4g m^3/s (%g m/s over %g x %g m), %d nozzles, "
          "%.1f bubbles per nozzle per second" % (args.toml, args.lammps_in, args.steps, t, wall, q, vs,
                                                  hi[0] - lo[0], hi[1] - lo[1], nozzles, q / vb / nozzles))
    print("inserted %d, Q t / V_b = %.1f: relative deviation %+.2e (bound %g) %s"
          % (inserted, requested, dev, args.tolerance, "ok" if good else "FAIL"))
    ok = ok and good
    owed = [(r["Time"], r["f_sparger[5]"]) for r in thermo]
    worst = max(o for _, o in owed)
    good = worst <= nozzles
    print("owed over time (s, bubbles): %s; at most %d (bound %d, one per nozzle) %s"
          % (" ".join("%.2g:%d" % o for o in owed), worst, nozzles, "ok" if good else "FAIL"))
    ok = ok and good
    fresh = np.all(bubbles[:, 3:6] == np.array(release), axis=1)
    closest = np.inf
    for i in np.nonzero(fresh)[0]:
        others = np.delete(bubbles[:, :3], i, axis=0)
        closest = min(closest, float(np.min(np.linalg.norm(others - bubbles[i, :3], axis=1))))
    good = fresh.sum() > 0 and closest >= d * (1 - 1e-12)
    print("the last batch: %d bubbles, closest centre to any other bubble %.6g m (diameter %g) %s"
          % (fresh.sum(), closest, d, "ok" if good else "FAIL"))
    ok = ok and good
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
