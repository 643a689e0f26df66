#!/usr/bin/python3
"""Time to steady state of the lid-driven cavity at Re = 1000 (issue 14): bubbly-flow's schemes
beside OpenFOAM's icoFoam on the same grid, at equal or better accuracy.

  bench/steady_state.py [--dim 2|3] [--cells N] [--end T] [--every M] [--tolerance D]
                        [--set SECTION.KEY=VALUE ...] [RUN ...]

RUN is `bubbly:SCHEME:CONVECTION:CFL` (SCHEME projection or simple, CONVECTION barton, central or
quick, CFL the lid's dt / h) or `icofoam:CFL`; the defaults run Barton and QUICK at CFL 0.4 (the
test suite's step) and QUICK at 0.8 beside icoFoam at 0.4 and 0.8. Each run goes to t = T
(default 100 lid times; the cavity is steady by t ~ 70) writing the fields every M steps. Its
time to steady state is the first output after which the two centreline profiles stay within D
(default 1e-3 of the lid speed) of the run's last one — a criterion neither code's own residual
or solver tolerance enters — and its wall time to there is the run's wall time in proportion to
the steps (field output included, on 1 rank). The accuracy is the last profile's largest
deviation from the reference: Ghia et al. (1982) in 2D, Albensoeder & Kuhlmann (2005) in 3D.
--set applies a case-file value to every bubbly-flow run (the pressure tolerance is 1e-8 unless
set). Prints one row per run; builds what is missing (BUBBLY_FLOW=path runs another bubbly-flow).
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "cases", "cavity"))
import centrelines  # noqa: E402
sys.path.insert(0, os.path.join(ROOT, "bench"))
import foam_fields  # noqa: E402
import cube_centrelines  # noqa: E402

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam"))
NU = 1e-3  # Re = 1000 with a unit lid speed and a unit cavity


def profile(path, dim):
    """(u(y) on the vertical centreline, v(x) on the horizontal one) of one output file"""
    if dim == 2:
        _, _, _, v, _, u = centrelines.profiles(path)
    else:
        _, _, _, u, _, v = cube_centrelines.profiles(path)
    return np.concatenate([u, v])


def deviation(path, dim):
    if dim == 3:
        d = cube_centrelines.compare(os.path.dirname(path), os.path.join(ROOT, "tests", "data", "albensoeder2005"))
        return max(d["u_max"], d["v_max"])
    _, _, x, v, y, u = centrelines.profiles(path)
    ghia = os.path.join(ROOT, "tests", "data", "ghia1982")
    gy, gu = centrelines.read_ghia(os.path.join(ghia, "ghia1982_u_vertical_centreline.csv"), "u_Re1000")
    gx, gv = centrelines.read_ghia(os.path.join(ghia, "ghia1982_v_horizontal_centreline.csv"), "v_Re1000")
    return max(np.abs(np.interp(gy, y, u) - gu).max(), np.abs(np.interp(gx, x, v) - gv).max())


def run_bubbly(work, a, scheme, convection, cfl):
    n, h = a.cells, 1.0 / a.cells
    dt = cfl * h
    steps = int(round(a.end / dt))
    out = os.path.join(work, "out")
    # the cavity cases of cases/cavity at Re = 1000 on this grid, run to t = T (no steady stop)
    if a.dim == 3:
        case, grid = os.path.join(ROOT, "cases", "cavity", "cube.toml"), ["grid.cells=[%d,%d,%d]" % (n, n, n)]
    else:
        case = os.path.join(ROOT, "cases", "cavity", "case.toml")
        grid = ["grid.cells=[%d,%d,1]" % (n, n), "domain.hi=[1.0,1.0,%r]" % h]
    own = grid + ["fluid.viscosity=%r" % NU, "time.dt=%r" % dt, "time.steps=%d" % steps,
                  "time.steady_tolerance=0", 'solver.scheme="%s"' % scheme, 'solver.convection="%s"' % convection,
                  "solver.pressure_tolerance=1e-8", "solver.max_cfl=100", 'output.directory="%s"' % out,
                  "output.every=%d" % a.every, "output.progress_every=100000000"]
    flow = os.environ.get("BUBBLY_FLOW", os.path.join(ROOT, "build", "flow", "bubbly-flow"))
    t0 = time.time()
    sets = sum((["--set", kv] for kv in own + a.set), [])
    p = subprocess.run(["mpirun", "--oversubscribe", "-np", "1", flow, case] + sets, env=ENV,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        why = [l for l in p.stdout.splitlines() if "error" in l.lower()] or p.stdout.strip().splitlines()[-1:]
        return None, "bubbly-flow failed: " + why[0].strip()
    files = sorted(glob.glob(os.path.join(out, "fields_*.h5")))
    snaps = [(int(re.search(r"fields_(\d+)", f).group(1)), f) for f in files]
    return (dt, steps, wall, snaps), None


def run_icofoam(work, a, cfl):
    if not shutil.which("icoFoam"):
        return None, "icoFoam not installed (bench/flow.sh installs Debian's openfoam)"
    n, h = a.cells, 1.0 / a.cells
    dt = cfl * h
    steps = int(round(a.end / dt))
    case = os.path.join(work, "foam")
    subprocess.run([os.path.join(ROOT, "bench", "icofoam_case.sh"), case, str(n), repr(dt), str(steps), "1",
                    str(n if a.dim == 3 else 1), "ascii"], check=True, env=ENV)
    cd = os.path.join(case, "system", "controlDict")
    text = open(cd).read()
    text = re.sub(r"writeInterval \d+", "writeInterval %d" % a.every, text)
    open(cd, "w").write(text)
    subprocess.run(["blockMesh"], cwd=case, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    t0 = time.time()
    p = subprocess.run(["icoFoam"], cwd=case, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    if p.returncode != 0:
        return None, "icoFoam failed: " + p.stdout.strip().splitlines()[-1]
    snaps = []
    nz = n if a.dim == 3 else 1
    for d in sorted((d for d in os.listdir(case) if re.fullmatch(r"[0-9.e+-]+", d) and d != "0"), key=float):
        path = os.path.join(case, "h5", "fields_%06d.h5" % int(round(float(d) / dt)))
        foam_fields.write(os.path.join(case, d, "U"), n, nz, float(d), path)
        snaps.append((int(round(float(d) / dt)), path))
    return (dt, steps, wall, snaps), None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dim", type=int, choices=[2, 3], default=2)
    ap.add_argument("--cells", type=int, default=128)
    ap.add_argument("--end", type=float, default=100.0)
    ap.add_argument("--every", type=int, default=200)
    ap.add_argument("--tolerance", type=float, default=1e-3)
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ap.add_argument("runs", nargs="*", default=["bubbly:projection:barton:0.4", "bubbly:projection:quick:0.4",
                                                "bubbly:projection:quick:0.8", "icofoam:0.4", "icofoam:0.8"])
    a = ap.parse_args()
    if not os.environ.get("BUBBLY_FLOW"):
        subprocess.run([os.path.join(ROOT, "scripts", "build.sh")], check=True, stdout=subprocess.DEVNULL)
    grid = "%d^%d" % (a.cells, a.dim)
    print("cavity Re = 1000, %s, to t = %g, fields every %d steps; steady: profiles within %g of the last%s"
          % (grid, a.end, a.every, a.tolerance, "; bubbly-flow --set " + " ".join(a.set) if a.set else ""))
    print("%-32s %8s %9s %10s %9s %10s %9s %10s" % ("run", "dt", "steps", "t_steady", "steps", "wall s", "us/c/s",
                                                   "deviation"))
    cells = a.cells ** a.dim
    for r in a.runs:
        parts = r.split(":")
        work = tempfile.mkdtemp(prefix="bubbly-steady-")
        try:
            if parts[0] == "bubbly" and len(parts) == 4:
                res, err = run_bubbly(work, a, parts[1], parts[2], float(parts[3]))
            elif parts[0] == "icofoam" and len(parts) == 2:
                res, err = run_icofoam(work, a, float(parts[1]))
            else:
                sys.exit("steady_state.py: run '%s': use bubbly:SCHEME:CONVECTION:CFL or icofoam:CFL" % r)
            if err:
                print("%-32s %s" % (r, err))
                continue
            dt, steps, wall, snaps = res
            final = profile(snaps[-1][1], a.dim)
            change = [np.abs(profile(f, a.dim) - final).max() for _, f in snaps]
            k = len(snaps) - 1
            while k > 0 and change[k - 1] < a.tolerance:
                k -= 1
            s = snaps[k][0]
            steady_wall = wall * s / steps
            note = "" if len(snaps) > 1 and change[-2] < 0.1 * a.tolerance else "  (not converged by t = %g)" % a.end
            print("%-32s %8.4g %9d %10.1f %9d %10.1f %9.3f %10.4f%s"
                  % (r, dt, steps, s * dt, s, steady_wall, wall / steps / cells * 1e6,
                     deviation(snaps[-1][1], a.dim), note))
        finally:
            shutil.rmtree(work, ignore_errors=True)
    print("(t_steady, steps: to the steady state; wall s: to there, on 1 rank; us/c/s: wall per cell-step of the"
          " whole run; deviation: from %s)" % ("Ghia et al. 1982" if a.dim == 2 else "Albensoeder & Kuhlmann 2005"))


if __name__ == "__main__":
    main()
