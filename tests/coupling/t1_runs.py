"""Shared by the coupled tests of the T1 column (cases/bubble-column-t1, 10 mm cells): the
programs' arguments, the mpirun command of one coupled run, and the final state a run leaves."""
import os
import subprocess
import sys

import h5py
import numpy as np

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1")
SUBSTEPS = 10  # the case's coupling.substeps


def program_arguments(ap):
    """--flow, --lmp, --plugin, --case-dir"""
    ap.add_argument("--flow", required=True)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--case-dir", required=True)


def column_command(args, work, steps, flow_extra=(), lammps_extra=()):
    """a coupled run of `steps` flow steps on 1:1 ranks, output in work/out; LAMMPS keeps the
    first definition of an index variable, so its extras go first"""
    case = os.path.abspath(args.case_dir)
    return (["mpirun", "--oversubscribe", "-np", "1", os.path.abspath(args.flow),
             os.path.join(case, "case-10mm.toml"), "--set", "time.steps=%d" % steps,
             "--set", 'output.directory="%s"' % os.path.join(work, "out")] + list(flow_extra) +
            [":", "-np", "1", args.lmp, "-m", "1", "-in", os.path.join(case, "in.column")] +
            list(lammps_extra) + ["-var", "plugin", os.path.abspath(args.plugin),
                                  "-var", "steps", str(SUBSTEPS * steps),
                                  "-log", os.path.join(work, "log.lammps")])


def run(cmd, work, what="the coupled run"):
    """runs to the end; on failure prints the output's tail and exits naming the command"""
    p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, timeout=3000)
    if p.returncode != 0:
        print(p.stdout[-3000:])
        sys.exit(what + " failed: " + " ".join(cmd))
    return p.stdout


def final_state(work, steps):
    """the bubbles LAMMPS dumped (column.bubbles, dump 1) and the liquid at flow step `steps`"""
    with open(os.path.join(work, "column.bubbles")) as f:
        bubbles = f.read().splitlines()[9:]
    with h5py.File(os.path.join(work, "out", "fields_%06d.h5" % steps), "r") as h:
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
