#!/usr/bin/python3
"""fix bubble/couple grow: a new bubble's gas entering the grid over a time after its batch
takes the step-to-step shaking out of a swarm at a short flow step, and keeps the gas accounted.

  swarm_grow.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/periodic-swarm

The periodic swarm at 2 cm/s from a warm start at 0.1, at a 2.5 ms flow step (5 bubble steps of
0.5 ms), 1.5 s on 1:1, a thermo row every flow step, once with the gas of a new bubble whole at
once (grow 0) and once growing over 12.5 ms (about the 1 / 60 s between two bubbles of a nozzle):
  - the alternation of the bubbles' mean rise from one flow step to the next over 0.5-1.5 s
    (scripts/flow_step_alternation.py) falls to less than a third (measured when written:
    0.0293 -> 0.0045 m/s over 1.5-3 s of the case's cold start, cases/periodic-swarm/README.md);
  - gas: the flow's gas volume is what LAMMPS deposited (f_couple[6]) and what its bubbles put
    on the grid (f_couple[5]) to round-off, and the gas still growing, N V_b - f_couple[5], is
    between 0 and the bubbles of the last 12.5 ms (Q T / V_b of them), on average within 10 % of
    Q (T + dt) / (2 V_b): a batch comes at the start of a flow step and the gas is deposited at
    its end, so a bubble's shares at the deposits are 0, dt / T, 2 dt / T, ... 1, and over its
    growth it owes the grid (T + dt) / 2 of its volume-seconds;
  - delivery: the bubbles inserted are v_s A t / V_b within 0.5 % in both runs;
  - an input asking for grow without the birth times (in.column without its fix property/atom)
    ends both programs with the message naming the fix to define.
"""
import math
import os
import re
import subprocess
import sys
import tempfile

from t1_runs import ENV, case_arguments, launch_command

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "scripts"))
from column_report import thermo  # noqa: E402
from flow_step_alternation import alternation  # noqa: E402

VS, AREA = 0.02, 0.06 * 0.06  # cases/periodic-swarm: 0.06 x 0.06 m
DIAMETER = 0.004
GROW = 0.0125
DT = 0.0025  # the flow step of the runs
WINDOW = (0.5, 1.5)


def main():
    args, case = case_arguments()
    vb = math.pi / 6 * DIAMETER ** 3
    rate = VS * AREA / vb
    checks, rise = [], {}

    def check(good, text):
        checks.append(good)
        print("%s %s" % (text, "ok" if good else "FAIL"))

    with tempfile.TemporaryDirectory() as work:
        for grow in (0.0, GROW):
            out = os.path.join(work, "grow%g" % grow)
            os.makedirs(out)
            cmd = launch_command(args, case, out, "1:1", steps=600,
                                 sets=["time.dt=%g" % DT, "coupling.substeps=5", "output.progress_every=1",
                                       "output.every=100000", "output.checkpoint_every=0"],
                                 variables=["vs=%g" % VS, "warm=0.1", "warm_velocity=0.17", "grow=%g" % grow])
            p = subprocess.run(cmd, env=ENV, cwd=out, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               timeout=900)
            if p.returncode != 0:
                print(p.stdout[-3000:])
                sys.exit("the swarm run failed: " + " ".join(cmd))
            rows = thermo(os.path.join(out, "log.lammps"))
            window = [r for r in rows if WINDOW[0] <= r["Time"] <= WINDOW[1] + 1e-9]
            rise[grow] = alternation([r["c_rise"] for r in window])
            last = rows[-1]
            gas = [float(g) for g in re.findall(r"step \d+/\d+\s+t = \S+ s .* gas (\S+) m\^3",
                                                open(os.path.join(out, "run.log")).read())]
            check(abs(gas[-1] / last["f_couple[6]"] - 1) < 1e-9 and
                  abs(last["f_couple[5]"] - last["f_couple[6]"]) < 1e-12 * last["f_couple[5]"],
                  "grow %g: gas %.12e m^3 on the flow's grid, deposited %.12e, put there by the bubbles %.12e"
                  % (grow, gas[-1], last["f_couple[6]"], last["f_couple[5]"]))
            growing = [(r["Atoms"] * vb - r["f_couple[5]"]) / vb for r in window]
            if grow == 0:
                check(max(abs(g) for g in growing) < 1e-6,
                      "grow 0: the grid holds every bubble whole (largest shortfall %.1e bubbles)"
                      % max(abs(g) for g in growing))
            else:
                mean = sum(growing) / len(growing)
                expect = 0.5 * rate * (grow + DT)
                check(min(growing) > -1e-6 and max(growing) <= rate * grow + 1 and abs(mean / expect - 1) < 0.1,
                      "grow %g: the gas still growing is %.1f-%.1f bubbles, mean %.2f, against Q T / V_b = %.2f "
                      "and Q (T + dt) / (2 V_b) = %.2f" % (grow, min(growing), max(growing), mean, rate * grow, expect))
            requested = rate * last["Time"]
            check(abs(last["f_sparger[1]"] / requested - 1) < 5e-3,
                  "grow %g: %d bubbles inserted in %.3f s against v_s A t / V_b = %.1f"
                  % (grow, last["f_sparger[1]"], last["Time"], requested))
            print("grow %g: the mean rise alternates by %.5f m/s over %g-%g s (%d rows)"
                  % (grow, rise[grow], WINDOW[0], WINDOW[1], len(window)))
        # grow without the birth times: a clear error, both programs end
        bad = os.path.join(work, "in.no-birth")
        with open(os.path.join(os.path.abspath(args.case_dir), "in.column")) as f, open(bad, "w") as g:
            g.write("".join(line for line in f if "property/atom d_bubbly_birth" not in line))
        out = os.path.join(work, "no-birth")
        os.makedirs(out)
        cmd = launch_command(args, case, out, "1:1", steps=4, variables=["vs=%g" % VS, "grow=%g" % GROW],
                             lammps_input=bad)
        p = subprocess.run(cmd, env=ENV, cwd=out, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        said = p.stdout + "".join(open(os.path.join(out, f)).read() for f in ("run.log",)
                                  if os.path.exists(os.path.join(out, f)))
        check(p.returncode != 0 and "define 'fix ID all property/atom d_bubbly_birth'" in said,
              "grow without the birth times: exit %d, the message names the fix to define" % p.returncode)
    check(rise[GROW] < rise[0.0] / 3,
          "the alternation of the mean rise falls from %.5f to %.5f m/s (ratio %.3f, bound 1/3)"
          % (rise[0.0], rise[GROW], rise[GROW] / rise[0.0]))
    ok = all(checks)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
