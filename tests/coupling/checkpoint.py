#!/usr/bin/python3
"""Coupled checkpoint of the T1 column (cases/bubble-column-t1, 10 mm cells): a run of 2N flow
steps against N steps, a coupled checkpoint (bubbly-flow's checkpoint_N.h5 and LAMMPS's restart
file checkpoint_N.lammps at the same flow step; the random numbers are counter-based, keyed on ids and steps, so
they need no state) and N more steps from it, in fresh processes.

  checkpoint.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/bubble-column-t1 [--steps N]

Both must end bitwise identical: every bubble's id, position and velocity (%.17g), and the
liquid's u, v, w, p and eps_l in every cell. The logs of the split run (the first half's kept by
the launcher as LOG.before-resume) read as one: the hold-up series and the LAMMPS thermo rows
that scripts/column_report.py splices from them are the uninterrupted run's. The uninterrupted run writes the checkpoint too:
LAMMPS re-neighbours on the steps it writes a restart file, and the DSMC scopes follow the
neighbour list, so a run that writes checkpoints is the one a restart continues.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

from t1_runs import ENV, LAUNCHER, column_command, compare_final, final_state, program_arguments, run

sys.path.insert(0, os.path.dirname(LAUNCHER))
from column_report import column_thermo, progress_series  # noqa: E402


def coupled(args, work, steps, sets, resume=False):
    # every run goes to 2N steps' output times: the fields at 2N come from the last
    n = args.steps
    return run(column_command(args, work, steps,
                              ["output.every=%d" % (2 * n), "output.progress_every=%d" % n,
                               "output.average_from=-1"] + sets, ["dump=1"], resume), work)


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    n = args.steps
    with tempfile.TemporaryDirectory() as straight, tempfile.TemporaryDirectory() as split:
        # the uninterrupted run writes the same checkpoint (LAMMPS re-neighbours on the steps
        # it writes restart files, so the reference must write it too)
        coupled(args, straight, 2 * n, ["output.checkpoint_every=%d" % n])
        ref_bubbles, ref_fields = final_state(straight, 2 * n)
        # first half: the flow writes its checkpoint at step n, LAMMPS its restart file there
        coupled(args, split, n, ["output.checkpoint_every=%d" % n])
        left = sorted(os.listdir(os.path.join(split, "fields")))
        pair = ["checkpoint_%d.h5" % n, "checkpoint_%d.lammps" % n]
        if not all(f in left for f in pair) or any(f.endswith(".part") for f in left):
            sys.exit("after the first half the output directory holds %s; expected the pair %s "
                     "and no partial file" % (left, pair))
        # a damaged copy of the pair: one flipped bit in LAMMPS's half is caught by its checksum
        damaged = os.path.join(split, "damaged")
        shutil.copytree(os.path.join(split, "fields"), os.path.join(damaged, "fields"))
        half = os.path.join(damaged, "fields", "checkpoint_%d.lammps" % n)
        with open(half, "r+b") as f:
            f.seek(os.path.getsize(half) // 2)
            byte = f.read(1)[0]
            f.seek(os.path.getsize(half) // 2)
            f.write(bytes([byte ^ 0x04]))
        p = subprocess.run(column_command(args, damaged, 2 * n, ["output.checkpoint_every=%d" % n], resume=True),
                           env=ENV, cwd=damaged, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           timeout=300)
        caught = p.returncode != 0 and "does not match its checksum" in open(os.path.join(damaged, "run.log")).read()
        print("a flipped bit in checkpoint_%d.lammps: exit %d, %s" % (n, p.returncode, "refused by its checksum"
                                                                     if caught else "NOT CAUGHT (FAIL)"))
        if not caught:
            print(p.stdout[-2000:])
        # both programs find the pair by themselves
        out = coupled(args, split, 2 * n, ["output.checkpoint_every=%d" % n], resume=True)
        if "restarted from" not in out:
            sys.exit("bubbly-flow did not restart")
        bubbles, fields = final_state(split, 2 * n)
        # the thermo's time of the resumed run is the flow's clock (a sum of dt_flow), the
        # straight run's LAMMPS's steps x dt_bub: equal to round-off, every other column exact
        series, ref_series = progress_series(split), progress_series(straight)
        thermo, ref_thermo = column_thermo(split), column_thermo(straight)
        logs = (len(series) >= 2 and series == ref_series and len(thermo) == len(ref_thermo) and
                all(abs(a[0] - b[0]) < 1e-9 and a[1:] == b[1:] for a, b in zip(thermo, ref_thermo)))
        print("the split run's logs, spliced: %d progress lines and %d thermo rows, %s" % (
            len(series), len(thermo), "the uninterrupted run's" if logs else "NOT the uninterrupted run's (FAIL)"))
        if not logs:
            print(series, ref_series, thermo, ref_thermo, sep="\n")
    ok = compare_final(bubbles, fields, ref_bubbles, ref_fields,
                       "after %d flow steps, restarted at step %d" % (2 * n, n)) and caught and logs
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
