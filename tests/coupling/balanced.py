#!/usr/bin/python3
"""A re-balanced column (cases/bubble-column-t1, 10 mm cells) against the same run on LAMMPS's
fixed brick: in.column's balance knob, the coupler re-mapping after every change of LAMMPS's
sub-domains.

  balanced.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/bubble-column-t1 [--steps 150]
              [--layout 1:3] [--mode rcb[,rcb_scopes,shift]]

While the column fills, the bubbles sit in its lower part, so a brick that splits the height
gives its upper ranks nothing to do. The runs start empty and go --steps flow steps; the
balanced ones (each --mode) re-balance every 5 flow steps. Checks, for each mode:
- the re-balanced run re-mapped the coupling (at least twice) and its bubble-steps per
  rank are even: max/mean <= 1.15 over the run (the first re-balance comes after 5 flow steps;
  not for rcb_scopes, which weighs crowded bubbles more), and at most half the brick's excess;
- both conserve: the liquid impulse equals minus the bubbles' to round-off, the gas on the grid
  equals the bubbles' volume to round-off;
- the same column: the bubbles inserted agree within 0.5 %, the gas hold-up and the bubbles'
  mean rise velocity at the end within 2 % (the layouts differ only in round-off, which the
  sparger's overlap checks can turn into a different bubble now and then).
"""
import argparse
import os
import re
import sys
import tempfile

from t1_runs import launch_command, program_arguments, run


def per_rank(log, name, what):
    """a PhaseTimer's per-rank list (particles/phase_timer.h): 'cpu' or 'work' (a timer that
    counted no work prints none: zeros)"""
    m = re.search(r"timer " + re.escape(name) + r"[^\n]*\n((?:  [^\n]*\n)*)", log)
    if not m:
        sys.exit("log.lammps holds no timer %s" % name)
    lists = dict(re.findall(r"  (\w+) by rank:([^\n]*)", m.group(1)))
    if what not in lists:
        return [0.0] * len(lists["cpu"].split())
    return [float(v) for v in lists[what].split()]


def column(args, work, mode):
    case = os.path.join(os.path.abspath(args.case_dir), "case-10mm.toml")
    out = run(launch_command(args, case, work, layout=args.layout, steps=args.steps,
                             sets=["output.every=0", "output.checkpoint_every=0", "output.average_from=-1",
                                   "output.progress_every=%d" % args.steps],
                             variables=["balance=" + mode, "balance_every=5"]), work, "the %s run" % mode)
    log = open(os.path.join(work, "log.lammps")).read()
    rows = [line.split() for line in log.splitlines()]
    header = next(r for r in rows if r[:2] == ["Step", "Time"])
    last = dict(zip(header, map(float, [r for r in rows if len(r) == len(header) and r[0].isdigit()][-1])))
    m = re.search(r"coupling totals: impulse given to the liquid \((\S+), (\S+), (\S+)\) N s", out)
    if not m:
        sys.exit("no coupling totals in the bubbly-flow output of the %s run" % mode)
    steps = per_rank(log, "bubble/forces", "work")
    mean = sum(steps) / len(steps)
    remaps = per_rank(log, "bubble/couple re-mapping", "work")
    return {"ratio": max(steps) / mean, "remaps": max(remaps), "inserted": last["f_sparger[1]"],
            "holdup": last["v_holdup"], "rise": last["c_rise"],
            "impulse": abs(float(m.group(3)) + last["f_forces[3]"]) / abs(last["f_forces[3]"]),
            "gas": abs(last["f_couple[5]"] - last["f_couple[6]"]) / last["f_couple[5]"]}


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    ap.add_argument("--steps", type=int, default=150)
    ap.add_argument("--layout", default="1:3")
    ap.add_argument("--mode", default="rcb", help="comma-separated: shift, rcb, rcb_scopes")
    args = ap.parse_args()
    modes = args.mode.split(",")
    for mode in modes:
        if mode not in ("shift", "rcb", "rcb_scopes"):
            ap.error("--mode %s: choose from shift, rcb, rcb_scopes" % mode)
    result = {}
    for mode in ["brick"] + modes:
        with tempfile.TemporaryDirectory() as work:
            result[mode] = column(args, work, mode)
    brick = result["brick"]
    ok = True

    def check(good, text):
        nonlocal ok
        ok = ok and good
        print(text + (" ok" if good else " FAIL"))

    for mode, r in result.items():
        print("%-10s on %s: bubble-steps per rank max/mean %.3f, %d re-maps, %d bubbles inserted, hold-up %.6f, "
              "rise %.5f m/s; impulse sum %.1e, gas grid/bubbles %.1e"
              % (mode, args.layout, r["ratio"], r["remaps"], r["inserted"], r["holdup"], r["rise"], r["impulse"],
                 r["gas"]))
        check(r["impulse"] < 1e-12 and r["gas"] < 1e-12, "  %s conserves impulse and gas to round-off:" % mode)
    # fix balance acts when the most loaded rank holds 5 % more than the mean: a few times while
    # the column fills
    # rcb_scopes weighs a bubble by 1 + n_Rs / 15 (its DSMC scope): near the nozzles, where the
    # filling column's bubbles crowd, a rank holds fewer of them on purpose, so only the bound
    # against the brick applies to its bubble-steps
    for mode in modes:
        bal = result[mode]
        even = 1.15 if mode != "rcb_scopes" else brick["ratio"]
        check(bal["remaps"] >= 2, "%s re-mapped the coupling %d times (>= 2):" % (mode, bal["remaps"]))
        check(bal["ratio"] <= even and bal["ratio"] - 1 <= 0.5 * (brick["ratio"] - 1),
              "%s evens the bubble-steps: max/mean %.3f against the brick's %.3f:" % (mode, bal["ratio"], brick["ratio"]))
        for key, tol in (("inserted", 0.005), ("holdup", 0.02), ("rise", 0.02)):
            dev = abs(bal[key] / brick[key] - 1)
            check(dev <= tol, "%s: %s against the brick's, off by %.2e (bound %g):" % (key, mode, dev, tol))
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
