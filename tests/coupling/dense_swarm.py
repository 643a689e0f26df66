#!/usr/bin/python3
"""[coupling] gas_flux: a dense swarm diverges with the lagged gas flux and runs with the implicit one.

  dense_swarm.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/periodic-swarm

The periodic swarm at 5 cm/s from a warm start at a gas fraction of 0.3 (the dense sparger of
T2 at 5 cm/s: 128 candidates, overlap 0.2; implicit drag), a 2.5 ms flow step of 5 bubble steps,
a progress line every flow step, on 1:1:
  - gas_flux = "lagged" (seed eq. 3 as written): the flow stops with "the flow diverged" before
    1.5 s, its largest |du/dt| growing by more than 1.25 at each of its last five steps: the
    period-two mode of the lagged displacement flow (docs/case-file.md, "Coupled runs"; measured
    when written: at step 308, 0.77 s, 1.33-1.45 per step, the largest gas fraction 0.44-0.49);
  - gas_flux = "implicit", 1 s: the largest |du/dt| stays below 150 m/s^2 at every step (the
    batches' displacement impulses: 42-81 per 25 steps when written, 50-105 in the lagged run
    before its mode grew) while the largest gas fraction passes 0.45, where the lagged run grew;
    the flow's gas volume is what the bubbles deposited to round-off; the bubbles inserted and
    those the nozzles still owe make v_s A t / V_b within one per nozzle (the dense swarm over the
    nozzles leaves 1.6 % owed at 1 s: the sparger's debt, fix bubble/inject push);
  - implicit, 50 steps and then resumed from their checkpoint pair to step 100: every bubble and
    the liquid in every cell bit for bit those of 100 steps straight (the flux weights and u^n
    are rebuilt from the restored state; the thermo's sums over the bubbles may differ in their
    last digit, the atoms being in another order after a restart);
  - implicit on 2:1 flow ranks: the same run as 1:1 for 100 flow steps (the liquid is
    deterministic; LAMMPS on one rank draws the same numbers), the thermo rows equal to 1e-10 of
    max(|value|, 1e-3) (7.7e-14 when written).
"""
import math
import os
import re
import subprocess
import sys
import tempfile

from t1_runs import ENV, case_arguments, compare_final, final_state, launch_command

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(HERE)), "scripts"))
from column_report import thermo  # noqa: E402

VS, AREA = 0.05, 0.06 * 0.06  # cases/periodic-swarm: 0.06 x 0.06 m of nozzles
DIAMETER = 0.004
NOZZLES = 36
RESUME_AT = 50  # the implicit run's checkpoint, resumed to twice that
DT = 0.0025
VARIABLES = ["vs=%g" % VS, "warm=0.3", "warm_velocity=0.13", "integrator=implicit", "tries=128",
             "overlap=0.2"]
PROGRESS = re.compile(r"^step (\d+)/\d+\s+t = (\S+) s .* du/dt (\S+) .* gas (\S+) m\^3 \(max eps_g (\S+)\)",
                      re.M)


def run(args, case, work, name, gas_flux, steps, layout="1:1", checkpoint_every=0, resume=False):
    out = os.path.join(work, name)
    os.makedirs(out, exist_ok=resume)
    # a checkpointing run also writes its fields and bubbles at 2 checkpoint_every (the end of the
    # split runs below)
    every = 2 * checkpoint_every if checkpoint_every else 100000
    cmd = launch_command(args, case, out, layout, steps=steps,
                         sets=["time.dt=%g" % DT, "coupling.substeps=5", "output.progress_every=1",
                               "output.every=%d" % every, "output.checkpoint_every=%d" % checkpoint_every,
                               'coupling.gas_flux="%s"' % gas_flux],
                         variables=VARIABLES + (["dump=1"] if checkpoint_every else []), resume=resume)
    p = subprocess.run(cmd, env=ENV, cwd=out, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=900)
    log = open(os.path.join(out, "run.log")).read()
    lines = [(int(m[0]), float(m[1]), float(m[2]), float(m[3]), float(m[4])) for m in PROGRESS.findall(log)]
    return p, log, lines, out, cmd


def main():
    args, case = case_arguments()
    vb = math.pi / 6 * DIAMETER ** 3
    checks = []

    def check(good, text):
        checks.append(good)
        print("%s %s" % (text, "ok" if good else "FAIL"))

    with tempfile.TemporaryDirectory() as work:
        p, log, lines, _, cmd = run(args, case, work, "lagged", "lagged", 600)
        said = p.stdout + log
        grew = [b[2] / a[2] for a, b in zip(lines[-6:], lines[-5:])]
        check(p.returncode != 0 and "the flow diverged" in said and len(lines) >= 6 and min(grew) > 1.25,
              "lagged: exit %d at step %d (t = %.4f s), the largest |du/dt| of its last steps %s m/s^2 "
              "(growth %s), the largest gas fraction %s" % (
                  p.returncode, lines[-1][0] if lines else -1, lines[-1][1] if lines else -1,
                  " ".join("%.3g" % l[2] for l in lines[-6:]), " ".join("%.2f" % g for g in grew),
                  " ".join("%.3f" % l[4] for l in lines[-6:])))

        p, log, lines, out, cmd = run(args, case, work, "implicit", "implicit", 400)
        if p.returncode != 0:
            print(p.stdout[-3000:])
            sys.exit("the implicit run failed: " + " ".join(cmd))
        rows = thermo(os.path.join(out, "log.lammps"))
        last = rows[-1]
        worst = max(l[2] for l in lines)
        dense = max(l[4] for l in lines)
        check(len(lines) == 400 and worst < 150 and dense > 0.45,
              "implicit: %d flow steps, the largest |du/dt| %.1f m/s^2 (bound 150), the largest gas fraction %.3f "
              "(above 0.45)" % (len(lines), worst, dense))
        check(abs(lines[-1][3] / last["f_couple[6]"] - 1) < 1e-9 and
              abs(last["f_couple[5]"] - last["f_couple[6]"]) < 1e-12 * last["f_couple[5]"],
              "implicit: gas %.12e m^3 on the flow's grid, deposited %.12e, put there by the bubbles %.12e"
              % (lines[-1][3], last["f_couple[6]"], last["f_couple[5]"]))
        requested = VS * AREA / vb * last["Time"]
        check(abs(last["f_sparger[1]"] + last["f_sparger[5]"] - requested) <= NOZZLES,
              "implicit: %d bubbles inserted and %d owed in %.3f s against v_s A t / V_b = %.1f"
              % (last["f_sparger[1]"], last["f_sparger[5]"], last["Time"], requested))

        # 2 RESUME_AT steps straight, and RESUME_AT then resumed from that pair to 2 RESUME_AT (the
        # straight run writes the checkpoint too: LAMMPS re-neighbours where it writes one)
        for name, steps, resume in (("straight", 2 * RESUME_AT, False), ("split", RESUME_AT, False),
                                    ("split", 2 * RESUME_AT, True)):
            p, log, _, _, cmd = run(args, case, work, name, "implicit", steps, checkpoint_every=RESUME_AT,
                                    resume=resume)
            if p.returncode != 0:
                print(p.stdout[-3000:])
                sys.exit("the %s run failed: %s" % (name, " ".join(cmd)))
        bubbles, fields = final_state(os.path.join(work, "split"), 2 * RESUME_AT)
        ref_bubbles, ref_fields = final_state(os.path.join(work, "straight"), 2 * RESUME_AT)
        check(compare_final(bubbles, fields, ref_bubbles, ref_fields,
                            "implicit, after %d flow steps, resumed at step %d" % (2 * RESUME_AT, RESUME_AT)),
              "implicit, resumed: the straight run's state")

        first = [r for r in rows if r["Time"] <= 100 * DT + 1e-9]
        p, log, lines2, out2, cmd = run(args, case, work, "implicit-2-1", "implicit", 100, layout="2:1")
        if p.returncode != 0:
            print(p.stdout[-3000:])
            sys.exit("the 2:1 run failed: " + " ".join(cmd))
        other = thermo(os.path.join(out2, "log.lammps"))
        keys = [k for k in first[0] if k != "Step"]
        differ = 0.0
        for a, b in zip(first, other):
            for k in keys:
                differ = max(differ, abs(a[k] - b[k]) / max(abs(a[k]), abs(b[k]), 1e-3))
        check(len(other) == len(first) and differ < 1e-10,
              "implicit on 2:1 flow ranks: %d thermo rows, the largest difference from 1:1 %.2e (bound 1e-10)"
              % (len(other), differ))
    ok = all(checks)
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
