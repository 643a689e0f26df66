#!/usr/bin/python3
"""cases/bubble-column-t2/holdup_curve.py's arithmetic on a run built by hand: the numbers a
point of the T2 curve is made of are known here in closed form, so the tool's window, splice
and delivery figures are checked against them, not against a stored output of its own.

  holdup_curve_report.py

The run (a temporary directory laid out as scripts/bubbly run leaves one that was resumed once):
  - run.log.before-resume: the flow's progress lines every 0.25 s from 0 to 6 s, gas volume
    V_g(t) = V (0.20 + 0.01 t); run.log: resumed from the 4 s checkpoint, lines from 4.25 to 10 s
    with V_g(t) = V (0.25 + 0.002 sin(2 pi t)): the resumed run replaces the older lines after
    4 s, so the window 5-10 s holds only the second series: 21 samples at quarter periods, ten
    of them at the sine's extremes, so its mean is 0.25 and its spread 0.002 sqrt(10 / 21);
  - log.lammps.before-resume and log.lammps: the sparger's inserted count rate t (the request)
    up to 5 s, then rate (5 + 0.99 (t - 5)): 1 % owed over the window, whose delivery is
    therefore 0.99 and the run's (5 + 0.99 x 5) / 10 = 0.995.
A run that has not reached the window's end gives no point (and says so). The point's settings
come from the fixes' commands as LAMMPS echoes them (the echo before the variables' substitution
skipped, a keyword the input left out read as the fix's default, a fix that is missing as
unknown), the gas flux from bubbly-flow's `coupling:` line (lagged in a log without it: written
before gas_flux existed); a CSV row of an older file without them reads as unknown (its gas flux
as lagged).
"""
import io
import math
import os
import sys
import tempfile
from contextlib import redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "cases", "bubble-column-t2"))
import holdup_curve  # noqa: E402

VS, AREA, VOLUME = 0.04, 0.04, 0.024  # T2: 0.2 x 0.2 x 0.6 m
RATE = VS * AREA / (math.pi / 6 * holdup_curve.BUBBLE_DIAMETER ** 3)


def progress(t, gas, step):
    return "step %d/4000  t = %r s  CFL 0.2  p: 7 it, res 1e-9  gas %.12e m^3 (max eps_g 0.4)\n" % (step, t, gas)


# the fix commands of in.column as LAMMPS echoes them: with the variables, then substituted
FIXES = ("fix forces all bubble/forces integrator ${integrator} couple couple\n"
         "fix forces all bubble/forces integrator implicit couple couple\n"
         "fix sparger all bubble/inject diameter 0.004 tries ${tries} overlap ${overlap} every 5\n"
         "fix sparger all bubble/inject diameter 0.004 tries 128 overlap 0.2 push 2 every 5\n"
         "fix couple all bubble/couple\n")


def thermo(times, inserted):
    lines = [FIXES, "Step Time Atoms f_sparger[1] f_sparger[5]\n"]
    for t in times:
        n = inserted(t)
        lines.append("%d %r %d %d 0\n" % (round(t / 5e-4), t, n, n))
    return "".join(lines) + "Loop time of 1 on 2 procs\n"


def holdup_curve_main(argv):
    """holdup_curve.main on argv; its exit status"""
    saved = sys.argv
    sys.argv = ["holdup_curve.py"] + argv
    try:
        holdup_curve.main()
        return 0
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 1
    finally:
        sys.argv = saved


def main():
    quarter = [0.25 * k for k in range(41)]
    inserted = lambda t: round(RATE * (t if t <= 5 else 5 + 0.99 * (t - 5)))  # noqa: E731
    checks = []

    def check(good, text):
        checks.append(good)
        print("%s %s" % (text, "ok" if good else "FAIL"))

    with tempfile.TemporaryDirectory() as run:
        with open(os.path.join(run, "run.log.before-resume"), "w") as f:
            f.writelines(progress(t, VOLUME * (0.20 + 0.01 * t), round(t / 2.5e-3)) for t in quarter if t <= 6)
        with open(os.path.join(run, "run.log"), "w") as f:
            f.write("coupling: gas_pressure implicit, gas_flux implicit (docs/case-file.md)\n")
            f.write("restarted from fields/checkpoint_1600.h5 at step 1600, t = 4 s\n")
            f.writelines(progress(t, VOLUME * (0.25 + 0.002 * math.sin(2 * math.pi * t)), round(t / 2.5e-3))
                         for t in quarter if t > 4)
        with open(os.path.join(run, "log.lammps.before-resume"), "w") as f:
            f.write(thermo([t for t in quarter if t <= 6], inserted))
        with open(os.path.join(run, "log.lammps"), "w") as f:
            f.write(thermo([t for t in quarter if t >= 4], inserted))

        p = holdup_curve.point(run, VS, VOLUME, AREA, 5.0, 10.0, warm=0.28)
        series = [0.25 + 0.002 * math.sin(2 * math.pi * t) for t in quarter if t >= 5]
        mean = sum(series) / len(series)
        spread = math.sqrt(sum((h - mean) ** 2 for h in series) / len(series))
        check(p.samples == 21 and abs(p.holdup - 0.25) < 1e-12 and abs(p.holdup - mean) < 1e-14,
              "window 5-10 s: %d samples (21 expected: the resumed run's), hold-up %.15f (0.25)"
              % (p.samples, p.holdup))
        exact = 0.002 * math.sqrt(10 / 21)
        check(abs(p.spread - spread) < 1e-14 and abs(p.spread - exact) < 1e-9 * exact,
              "spread %.9e against %.9e (0.002 sqrt(10/21) = %.9e)" % (p.spread, spread, exact))
        check(abs(p.delivered_window - 0.99) < 1e-5 and abs(p.delivered - 0.995) < 1e-5,
              "delivered / requested: window %.6f (0.99), run %.6f (0.995)" % (p.delivered_window, p.delivered))
        check(p.warm == 0.28 and (p.start, p.end) == (5.0, 10.0), "the point keeps its start and window")
        check(p.settings == ("128", "0.2", "implicit", "default", "2", "implicit"),
              "settings from the echoed fixes and the flow's log: %s (128 0.2 implicit default 2 implicit)"
              % " ".join(p.settings))
        with open(os.path.join(run, "run.log")) as f:  # a flow log from before gas_flux existed
            lines = f.readlines()
        with open(os.path.join(run, "run.log"), "w") as f:
            f.writelines(lines[1:])
        check(holdup_curve.run_settings(run)[5] == "lagged", "a flow log without the coupling line: lagged")
        with open(os.path.join(run, "log.lammps"), "w") as f:  # a log without fix bubble/forces
            f.write(thermo([t for t in quarter if t >= 4], inserted).replace("bubble/forces", "other"))
        check(holdup_curve.run_settings(run)[2] == "?", "a fix missing from the log: unknown")
        with open(os.path.join(run, "old.csv"), "w") as f:  # a ten-column file of session 20
            f.write(holdup_curve.CSV_HEADER.split(",tries")[0] + "\n"
                    "0.0100,4.844396e-02,1.803378e-05,21,1.00001,5.036576e-02,0,nan,10,20\n")
        with redirect_stdout(io.StringIO()) as said:
            code = holdup_curve_main(["--case", "case-10mm.toml", "--vs", "0.02", "--report-only",
                                      "--merge", os.path.join(run, "old.csv"), "--out", run])
        merged = open(os.path.join(run, "holdup_curve.csv")).read().split("\n")[1]
        check(code == 0 and merged.endswith(",10,20,?,?,?,?,?,lagged"), "an older CSV's row merged: %s" % merged)
        with redirect_stdout(io.StringIO()) as said:
            early = holdup_curve.point(run, VS, VOLUME, AREA, 10.0, 20.0)
        check(early is None and "reaches t = 10 s of 20 s" in said.getvalue(),
              "a run short of the window's end gives no point: %s" % said.getvalue().strip())
    ok = all(checks)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
