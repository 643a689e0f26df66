#!/usr/bin/python3
"""The single rising bubble coupled end to end (seed §5.2, Fig. 9; cases/single-bubble).

  single_bubble.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/single-bubble \
      [--steps 250] [--layouts 1:1 8:3]

Runs explicit Euler on every layout and RK4 on the first, and checks: the terminal velocity
(mean v_z over the last 20% of the run) within 3% of Tomiyama's pure-water drag law
(0.236707 m/s for these properties); the velocity histories of the layouts within 1% of each
other, and Euler's within 1% of RK4's; no jump when the bubble crosses a sub-domain boundary
(successive samples after the start-up differ by less than 0.5%); every run's impulse balance
(liquid + bubble) and gas volume on the grid at round-off.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

from t1_runs import ENV, launch_command

terminal = None  # cases/single-bubble/terminal.py, imported in main()
TOMIYAMA = 0.236707


def run(args, layout, integrator, work):
    case = os.path.join(os.path.abspath(args.case_dir), "case.toml")
    cmd = launch_command(args, case, work, layout, args.steps, ["output.every=0"], ["integrator=" + integrator])
    t0 = time.time()
    p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=1800)
    if p.returncode != 0:
        print(p.stdout[-3000:])
        sys.exit("the coupled run failed: " + " ".join(cmd))
    rows = terminal.history(os.path.join(work, "log.lammps"))
    m = re.search(r"coupling totals: impulse given to the liquid \((\S+), (\S+), (\S+)\) N s; gas volume on the "
                  r"grid (\S+) m\^3", open(os.path.join(work, "run.log")).read())
    return rows, float(m.group(3)), float(m.group(4)), time.time() - t0


def liquid_mismatch(args):
    """The liquid is stated once, in the case file: an input that states another density ends
    both programs at the handshake, non-zero, within seconds, naming both values."""
    case = os.path.abspath(args.case_dir)
    with tempfile.TemporaryDirectory() as work:
        text = open(os.path.join(case, "in.single-bubble")).read()
        text = text.replace("bubble/forces surface_tension", "bubble/forces liquid_density 800 surface_tension")
        with open(os.path.join(work, "in.mismatch"), "w") as f:
            f.write(text)
        cmd = launch_command(args, os.path.join(case, "case.toml"), work, "1:2", 2,
                             lammps_input=os.path.join(work, "in.mismatch"))
        t0 = time.time()
        p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=120)
        wall = time.time() - t0
        log = open(os.path.join(work, "run.log")).read()
    print(log[-1500:])
    expect = "liquid density: bubbly-flow has 1000 kg/m^3 ([fluid] density); LAMMPS has 800"
    fails = []
    if p.returncode == 0:
        fails.append("the job exited 0")
    # fix bubble/forces comes after fix bubble/couple: the liquid is compared at the first run
    if "fix bubble/couple: fix forces states another liquid than the case" not in log or expect not in log:
        fails.append("missing the message '%s'" % expect)
    if wall > 30:
        fails.append("took %.0f s (more than 30)" % wall)
    print("liquid_density 800 against the case's 1000: exit %d after %.1f s" % (p.returncode, wall))
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--liquid-mismatch", action="store_true",
                    help="check instead that a restated, different liquid density is refused")
    ap.add_argument("--flow", required=True)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--case-dir", required=True)
    ap.add_argument("--steps", type=int, default=250)
    ap.add_argument("--layouts", nargs="+", default=["1:1", "8:3"])
    args = ap.parse_args()
    if args.liquid_mismatch:
        return liquid_mismatch(args)
    global terminal
    sys.path.insert(0, os.path.abspath(args.case_dir))
    import terminal  # the case's own log reader
    ok = True
    histories = {}
    jobs = [(layout, "euler") for layout in args.layouts] + [(args.layouts[0], "rk4")]
    vol = 3.141592653589793 / 6 * 0.004 ** 3
    for layout, integrator in jobs:
        with tempfile.TemporaryDirectory() as work:
            rows, liquid_z, gas, wall = run(args, layout, integrator, work)
        histories[(layout, integrator)] = rows
        t_end = rows[-1]["Time"]
        late = [r["v_vz"] for r in rows if r["Time"] >= 0.8 * t_end]
        rise = sum(late) / len(late)
        good = abs(rise / TOMIYAMA - 1) <= 0.03
        ok = ok and good
        print("%s %s (%.0f s): terminal velocity %.5f m/s, %.2f%% from %.6f %s"
              % (layout, integrator, wall, rise, 100 * (rise / TOMIYAMA - 1), TOMIYAMA,
                 "ok" if good else "FAIL"))
        bubble_z = rows[-1]["f_forces[3]"]
        balance = abs(liquid_z + bubble_z) / abs(bubble_z)
        gas_err = abs(gas - vol) / vol
        good = balance < 1e-12 and gas_err < 1e-12
        ok = ok and good
        print("  impulse: liquid %.12e + bubble %.12e N s, relative %.1e; gas on the grid off by %.1e %s"
              % (liquid_z, bubble_z, balance, gas_err, "ok" if good else "FAIL"))
        jumps = [abs(b["v_vz"] - a["v_vz"]) / b["v_vz"] for a, b in zip(rows, rows[1:]) if a["Time"] >= 0.05]
        good = max(jumps, default=0.0) < 0.005
        ok = ok and good
        print("  largest change between samples (every 0.01 s) after t = 0.05 s: %.2e %s"
              % (max(jumps, default=0.0), "ok" if good else "FAIL"))

    def compare(a, b, what):
        ra, rb = histories[a], histories[b]
        worst = max(abs(x["v_vz"] - y["v_vz"]) / abs(y["v_vz"]) for x, y in zip(ra, rb) if y["Time"] >= 0.01)
        good = worst <= 0.01
        print("%s: largest relative difference of v_z(t) %.2e %s" % (what, worst, "ok" if good else "FAIL"))
        return good

    first = args.layouts[0]
    for layout in args.layouts[1:]:
        ok = compare((layout, "euler"), (first, "euler"), "%s against %s" % (layout, first)) and ok
    ok = compare((first, "euler"), (first, "rk4"), "Euler against RK4 on %s" % first) and ok
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
