#!/usr/bin/python3
"""A homogeneous bubble swarm (cases/periodic-swarm: periodic in x and y, 36 nozzles over the
whole bottom, 3 s) checks the swarm drag and the periodic coupling.

  periodic_swarm.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/periodic-swarm

At 2 cm/s (gas fraction about 0.11) and 1 cm/s (about 0.045) the bubbles' mean slip over
1.5-3 s must be within 3% of the slip that balances their buoyancy in the mixture's pressure
gradient against Tomiyama's drag times Roghair et al.'s swarm factor (seed Table 2): 0.172 and
0.202 m/s, against 0.237 m/s for a lone bubble, so the swarm factor and the mixture's weight are
what the test sees. The 2 cm/s swarm runs on 2:2 and 3:1 ranks: its LAMMPS thermo rows (bubble
count, gas, slip, forces) must agree to 1e-9 relative (results do not depend on the
layout beyond the round-off of sums over ranks), and every run's gas on the grid must equal the bubbles' to round-off.
"""
import argparse
import os
import subprocess
import sys
import tempfile

from t1_runs import ENV, launch_command, program_arguments


def thermo_rows(path):
    rows, names, header = [], None, None
    for line in open(path):
        words = line.split()
        if words[:3] == ["Step", "Time", "Atoms"]:
            names = header = words
            continue
        if names and len(words) == len(names) and words[0].isdigit():
            rows.append(words)
        elif words[:1] == ["Loop"]:
            names = None
    return header, rows


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    args = ap.parse_args()
    case = os.path.abspath(args.case_dir)
    report = os.path.join(case, "swarm.py")
    ok = True
    rows = {}
    with tempfile.TemporaryDirectory() as work:
        for name, layout, vs in (("2cm-2:2", "2:2", "0.02"), ("2cm-3:1", "3:1", "0.02"), ("1cm-2:2", "2:2", "0.01")):
            out = os.path.join(work, name)
            os.makedirs(out)
            cmd = launch_command(args, os.path.join(case, "case.toml"), out, layout,
                                 sets=["output.progress_every=20"], variables=["vs=" + vs])
            p = subprocess.run(cmd, env=ENV, cwd=out, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=900)
            if p.returncode != 0:
                print(p.stdout[-3000:])
                sys.exit("the swarm run failed: " + " ".join(cmd))
            names, rows[name] = thermo_rows(os.path.join(out, "log.lammps"))
            last = dict(zip(names, map(float, rows[name][-1])))
            gas = abs(last["f_couple[5]"] / last["f_couple[6]"] - 1)
            r = subprocess.run([sys.executable, report, out, "--tolerance", "0.03"], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
            print("%s (vs %s m/s on %s):\n  %s" % (name, vs, layout, r.stdout.strip().replace("\n", "\n  ")))
            print("  gas on the grid against the bubbles': relative difference %.1e %s" % (gas, "ok" if gas < 1e-12 else "FAIL"))
            ok = ok and r.returncode == 0 and gas < 1e-12
    # the bubbles (count, insertions, collisions, positions) are the same; the reported sums
    # over LAMMPS ranks (2 against 1) differ in their last digits only
    a, b = rows["2cm-2:2"], rows["2cm-3:1"]
    worst = 0.0
    same = len(a) == len(b) > 0
    for ra, rb in zip(a, b):
        for x, y in zip(map(float, ra), map(float, rb)):
            worst = max(worst, abs(x - y) / max(abs(x), abs(y), 1e-300) if x != y else 0.0)
    same = same and worst < 1e-9  # sums with cancellation (forces) amplify the round-off
    print("the 2 cm/s swarm on 2:2 and 3:1: %d thermo rows, largest relative difference %.1e %s"
          % (len(a), worst, "ok" if same else "(FAIL: more than round-off)"))
    ok = ok and same
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
