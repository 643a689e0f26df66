"""Shared by the coupled tests of the T1 column (cases/bubble-column-t1, 10 mm cells): the
programs' arguments, the mpirun command of one coupled run, and the final state a run leaves."""
import argparse
import os
import subprocess
import sys

import h5py
import numpy as np

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1")
# the launcher every coupled case, bench and test starts its job with
LAUNCHER = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                        "scripts", "bubbly")


def program_arguments(ap):
    """--flow, --lmp, --plugin, --case-dir"""
    ap.add_argument("--flow", required=True)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--case-dir", required=True)


def case_arguments(case_file="case.toml"):
    """the parsed program_arguments and the path of case_file in --case-dir"""
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    args = ap.parse_args()
    return args, os.path.join(os.path.abspath(args.case_dir), case_file)


def launch_command(args, case_file, work, layout="1:1", steps=None, sets=(), variables=(), resume=False,
                   lammps_input=None):
    """scripts/bubbly run of a case with this build's programs: output in work (run.log,
    log.lammps, fields/), no build, no post-processing, no progress line"""
    cmd = [LAUNCHER, "run", case_file, "--out", work, "--layout", layout, "--no-build", "--no-post", "--quiet",
           "--flow", os.path.abspath(args.flow), "--lmp", args.lmp, "--plugin", os.path.abspath(args.plugin)]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    for s in sets:
        cmd += ["--set", s]
    for v in variables:
        cmd += ["--var", v]
    if resume:
        cmd.append("--resume")
    if lammps_input:
        cmd += ["--lammps-input", lammps_input]
    return cmd


def column_command(args, work, steps, sets=(), variables=(), resume=False):
    """a coupled run of the 10 mm T1 column for `steps` flow steps on 1:1 ranks, output in work"""
    return launch_command(args, os.path.join(os.path.abspath(args.case_dir), "case-10mm.toml"), work,
                          steps=steps, sets=sets, variables=variables, resume=resume)


def run(cmd, work, what="the coupled run"):
    """runs to the end and returns the job's output (work/run.log); on failure prints the
    launcher's report and exits naming the command"""
    p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=3000)
    if p.returncode != 0:
        print(p.stdout[-3000:])
        sys.exit(what + " failed: " + " ".join(cmd))
    return open(os.path.join(work, "run.log")).read()


def final_state(work, steps):
    """the bubbles LAMMPS dumped (column.bubbles, dump 1) and the liquid at flow step `steps`"""
    with open(os.path.join(work, "column.bubbles")) as f:
        bubbles = f.read().splitlines()[9:]
    with h5py.File(os.path.join(work, "fields", "fields_%06d.h5" % steps), "r") as h:
        fields = {k: np.array(h[k]) for k in ("u", "v", "w", "p", "eps_l")}
    return bubbles, fields


def compare_final(bubbles, fields, ref_bubbles, ref_fields, what):
    """prints the bitwise comparison with a reference run; True when identical"""
    same = bubbles == ref_bubbles
    print("%d bubbles %s: ids, positions and velocities %s"
          % (len(bubbles), what, "bitwise identical" if same else "DIFFER (FAIL)"))
    if not same:
        for a, b in zip(bubbles, ref_bubbles):
            if a != b:
                print("  first difference:\n    this run      %s\n    the reference %s" % (a, b))
                break
    ok = same
    for k in ref_fields:
        d = float(np.max(np.abs(fields[k] - ref_fields[k])))
        ok = ok and d == 0.0
        print("  liquid %-6s largest difference %.3e %s" % (k, d, "ok" if d == 0.0 else "FAIL"))
    return ok
