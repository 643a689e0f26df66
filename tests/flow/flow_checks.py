#!/usr/bin/python3
"""Validation runs of bubbly-flow (the liquid alone) used by the test suite.

  flow_checks.py --flow BIN --root REPO cavity --re 100 --cells 32 --tolerance 0.02
  flow_checks.py --flow BIN --root REPO cube --cells 16 24 --tolerance 0.1 --min-order 0.8
  flow_checks.py --flow BIN --root REPO taylor-green --cells 16 32 64 --min-order 1.8
  flow_checks.py --flow BIN --root REPO vreman --cells 32 --cs 0.5 --tolerance 0.03
  flow_checks.py --flow BIN --root REPO ranks --ranks 1 2 3 4 5 7 --tolerance 1e-6
  flow_checks.py --flow BIN --root REPO channel --cells 8 16 --tolerance 0.01
  flow_checks.py --flow BIN --root REPO outlet-patch --ranks 1 3 --tolerance 1e-8
  flow_checks.py --flow BIN --root REPO disk-full --ranks 2
  flow_checks.py --flow BIN --root REPO --set 'solver.scheme="simple"' cavity --dt-factor 10

--set section.key=value (repeatable) applies to every run, after the check's own settings:
the same checks then run the SIMPLE scheme.

Each prints what it measured and exits 1 when the measurement misses its bound.
"""
import argparse
import glob
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1", OMPI_MCA_rmaps_base_oversubscribe="1")



def newest_checkpoint(out):
    """the newest checkpoint_<step>.h5 in an output directory"""
    steps = [int(m.group(1)) for m in (re.fullmatch(r"checkpoint_(\d+)\.h5", f) for f in os.listdir(out)) if m]
    if not steps:
        sys.exit("no checkpoint_<step>.h5 in " + out)
    return os.path.join(out, "checkpoint_%d.h5" % max(steps))

def run_flow(args, case, ranks, sets, outdir):
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), args.flow, case,
           "--set", 'output.directory="%s"' % outdir] + sum([["--set", s] for s in sets + args.set], [])
    p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    if p.returncode != 0:
        print(p.stdout)
        sys.exit("bubbly-flow failed (exit %d): %s" % (p.returncode, " ".join(cmd)))
    return p.stdout


def last_fields(outdir):
    path = sorted(glob.glob(os.path.join(outdir, "fields_*.h5")))[-1]
    f = h5py.File(path, "r")
    return f


def cavity(args, work):
    case = os.path.join(args.root, "cases", "cavity", "case.toml")
    n = args.cells
    nu = 1.0 / args.re
    # AB2 with explicit diffusion is stable for nu dt (4/dx^2 + 4/dy^2) < 1; also keep CFL < 0.5;
    # an implicit scheme (SIMPLE) runs at --dt-factor times that
    h = 1.0 / n
    dt = min(0.8 * h * h / (8 * nu), 0.4 * h) * args.dt_factor
    out = os.path.join(work, "cavity")
    log = run_flow(args, case, args.ranks[0], ["fluid.viscosity=%r" % nu, "grid.cells=[%d,%d,1]" % (n, n),
                                                "domain.hi=[1.0,1.0,%r]" % h, "time.dt=%r" % dt,
                                                "time.steps=200000", "output.progress_every=1000000"], out)
    print("\n".join(l for l in log.splitlines() if l.startswith("steady") or l.startswith("step")))
    if "steady state" not in log:
        print("FAIL: no steady state")
        return 1
    script = os.path.join(args.root, "cases", "cavity", "centrelines.py")
    ghia = os.path.join(args.root, "tests", "data", "ghia1982")
    p = subprocess.run([sys.executable, script, out, "--compare", ghia, "--re", str(args.re),
                        "--tolerance", str(args.tolerance)], stdout=subprocess.PIPE, text=True)
    print("\n".join(p.stdout.splitlines()[-2:]))
    cfl = max(float(x) for x in re.findall(r"CFL ([0-9.e+-]+)", log))
    limit = 1.0 / (nu * 8 / (h * h))
    print("grid %d x %d, dt %.4g (%.3g x the explicit viscous limit %.4g, largest CFL %.3g), Re %d"
          % (n, n, dt, dt / limit, limit, cfl, args.re))
    return p.returncode


def cube(args, work):
    """The lid-driven cube at Re = 1000 to steady state on each grid, against Albensoeder &
    Kuhlmann (2005): the largest centreline deviation on the finest grid and its observed order
    of convergence between the grids."""
    sys.path.insert(0, os.path.join(args.root, "cases", "cavity"))
    from cube_centrelines import compare
    ref = os.path.join(args.root, "tests", "data", "albensoeder2005")
    worst = []
    for n in args.cells:
        h = 1.0 / n
        out = os.path.join(work, "cube%d" % n)
        case = os.path.join(args.root, "cases", "cavity", "cube.toml")
        log = run_flow(args, case, args.ranks[0], ["grid.cells=[%d,%d,%d]" % (n, n, n), "time.dt=%r" % (0.4 * h)], out)
        steady = [l for l in log.splitlines() if l.startswith("steady")]
        if not steady:
            print("FAIL: %d^3 reached no steady state" % n)
            return 1
        d = compare(out, ref)
        worst.append(max(d["u_max"], d["v_max"]))
        print("%d^3 (dt %.4g, %s): u(y) max |dev| %.4f rms %.4f, v(x) max |dev| %.4f rms %.4f"
              % (n, 0.4 * h, steady[0].split(": ", 1)[1], d["u_max"], d["u_rms"], d["v_max"], d["v_rms"]))
    ok = worst[-1] <= args.tolerance
    print("largest deviation on %d^3: %.4f (bound %.3g)" % (args.cells[-1], worst[-1], args.tolerance))
    for a, b, e0, e1 in zip(args.cells, args.cells[1:], worst, worst[1:]):
        order = math.log(e0 / e1) / math.log(b / a)
        print("observed order %d^3 -> %d^3: %.2f (at least %.2f)" % (a, b, order, args.min_order))
        ok = ok and order >= args.min_order
    return 0 if ok else 1


def write_tg_case(case, nu, T, dt):
    L = 2 * math.pi
    with open(case, "w") as f:
        f.write("""[domain]
hi = [%r, %r, 1.0]
[grid]
cells = [16, 16, 1]
[time]
dt = %r
steps = %d
[fluid]
density = 1.0
viscosity = %r
[solver]
pressure_tolerance = 1e-12
[boundary]
x_lo = "periodic"
x_hi = "periodic"
y_lo = "periodic"
y_hi = "periodic"
z_lo = "periodic"
z_hi = "periodic"
[initial]
type = "taylor-green"
velocity = 1.0
[output]
progress_every = 100000
""" % (L, L, dt, int(round(T / dt)), nu))


def taylor_green(args, work):
    case = os.path.join(work, "tg.toml")
    L = 2 * math.pi
    nu, T, dt = 0.05, 1.0, args.dt
    write_tg_case(case, nu, T, dt)
    errors = []
    for n in args.cells:
        out = os.path.join(work, "tg%d" % n)
        run_flow(args, case, args.ranks[0], ["grid.cells=[%d,%d,1]" % (n, n), "domain.hi=[%r,%r,%r]" % (L, L, L / n)], out)
        with last_fields(out) as f:
            u, v = f["u"][0], f["v"][0]
            t = float(f.attrs["time"][0])
        h = L / n
        xc = (np.arange(n) + 0.5) * h
        X, Y = np.meshgrid(xc, xc)  # (ny, nx)
        decay = math.exp(-2 * nu * t)
        ue, ve = -np.cos(X) * np.sin(Y) * decay, np.sin(X) * np.cos(Y) * decay
        err = math.sqrt(np.mean((u - ue) ** 2 + (v - ve) ** 2))
        errors.append(err)
        print("N = %3d: L2 velocity error %.4e at t = %.3f" % (n, err, t))
    orders = [math.log(errors[i] / errors[i + 1]) / math.log(args.cells[i + 1] / args.cells[i])
              for i in range(len(errors) - 1)]
    print("observed orders of accuracy: " + ", ".join("%.3f" % o for o in orders))
    ok = min(orders) >= args.min_order
    print("%s: minimum order %.3f, required %.2f" % ("PASS" if ok else "FAIL", min(orders), args.min_order))
    return 0 if ok else 1


def vreman(args, work):
    """The Vreman sub-grid model in the solver (seed eq. 7): from the 2D Taylor-Green vortex
    u = -cos x sin y, v = sin x cos y, where alpha = [[s, c], [-c, -s]] (c = cos x cos y,
    s = sin x sin y), the model gives nu_T = 2.5 Cs^2 h^2 |c^2 - s^2| / sqrt(2 (c^2 + s^2)) and
    takes kinetic energy out at the rate integral 2 nu_T S_ij S_ij dA, S_ij S_ij = 2 s^2. Two
    short runs, with and without the model, differ in energy by that rate times the time."""
    L = 2 * math.pi
    n, cs, dt, steps = args.cells, args.cs, 1e-3, 10
    case = os.path.join(work, "tg.toml")
    write_tg_case(case, 0.01, steps * dt, dt)
    energies = {}
    for les in ("none", "vreman"):
        out = os.path.join(work, "tg_" + les)
        run_flow(args, case, args.ranks[0], ["grid.cells=[%d,%d,1]" % (n, n),
                                             "domain.hi=[%r,%r,%r]" % (L, L, L / n),
                                             'solver.les="%s"' % les, "solver.vreman_cs=%r" % cs,
                                             "output.checkpoint_every=%d" % steps], out)
        with h5py.File(newest_checkpoint(out), "r") as f:
            u, v = f["u_face"][:], f["v_face"][:]
        h = L / n
        # the staggered kinetic energy per unit depth (each face counted once: periodic)
        energies[les] = 0.5 * (np.sum(u[..., :n] ** 2) + np.sum(v[:, :n, :] ** 2)) * h * h
    measured = (energies["none"] - energies["vreman"]) / (steps * dt)
    m = 1024  # the integral by the midpoint rule, far finer than the grid
    xc = (np.arange(m) + 0.5) * L / m
    X, Y = np.meshgrid(xc, xc)
    c, s = np.cos(X) * np.cos(Y), np.sin(X) * np.sin(Y)
    h = L / n
    nu_t = 2.5 * cs * cs * h * h * np.abs(c * c - s * s) / np.sqrt(2 * (c * c + s * s))
    expected = np.sum(2 * nu_t * 2 * s * s) * (L / m) ** 2
    dev = abs(measured - expected) / expected
    print("Vreman, Cs %.2f on %d x %d: sub-grid dissipation %.6e (energy difference over %d steps "
          "/ time), analytic %.6e, relative deviation %.2e (bound %.2g)"
          % (cs, n, n, measured, steps, expected, dev, args.tolerance))
    ok = dev < args.tolerance
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def ranks(args, work):
    case = os.path.join(args.root, "cases", "cavity", "case.toml")
    ref = None
    worst = 0.0
    counts = []
    for r in args.ranks:
        out = os.path.join(work, "ranks%d" % r)
        log = run_flow(args, case, r, ["grid.cells=[30,26,1]", "domain.hi=[1.0,1.0,0.03]", "time.dt=0.008",
                                       "time.steps=%d" % args.steps, "time.steady_tolerance=0",
                                       "solver.pressure_tolerance=1e-13",
                                       "output.progress_every=%d" % args.steps], out)
        last = [l for l in log.splitlines() if l.startswith("step %d/%d" % (args.steps, args.steps))][0]
        its = re.search(r"p: (\d+) it", last).group(1)
        counts.append(int(its))
        simple = re.search(r"SIMPLE (\d+) it.*mom: (\d+) it", last)
        if simple:
            its += ", SIMPLE outer iterations %s, momentum BiCGStab/GMRES iterations %s" % simple.groups()
        div = float(re.search(r"div ([0-9.e+-]+)", last).group(1))
        with last_fields(out) as f:
            uv = np.stack([f["u"][:], f["v"][:]])
        if ref is None:
            ref = uv
            dev = 0.0
        else:
            dev = np.abs(uv - ref).max() / np.abs(ref).max()
        worst = max(worst, dev)
        print("%d rank(s): pressure CG iterations %s, max divergence %.2e, max velocity deviation from 1 rank %.2e"
              % (r, its, div, dev))
        if div > 1e-8:
            print("FAIL: divergence %.2e is not at the solver tolerance" % div)
            return 1
    ok = worst <= args.tolerance
    print("%s: largest relative deviation %.2e, tolerance %.0e" % ("PASS" if ok else "FAIL", worst, args.tolerance))
    spread = max(counts) - min(counts)
    if spread > args.max_iteration_spread:
        print("FAIL: pressure CG iteration counts %s differ by %d across the layouts (at most %d allowed)"
              % (counts, spread, args.max_iteration_spread))
        ok = False
    return 0 if ok else 1


def restart(args, work):
    """A run stopped at a checkpoint and restarted must continue bitwise on the same rank
    count, and to solver tolerance on another."""
    case = os.path.join(args.root, "cases", "cavity", "case.toml")
    common = ["grid.cells=[32,32,1]", "domain.hi=[1.0,1.0,0.03125]", "time.dt=0.008",
              "time.steady_tolerance=0", "solver.pressure_tolerance=1e-12", "output.progress_every=1000",
              "output.average_from=0.05"]
    a, b, c = (os.path.join(work, x) for x in ("straight", "stopped", "other"))
    run_flow(args, case, args.ranks[0], common + ["time.steps=40"], a)
    run_flow(args, case, args.ranks[0], common + ["time.steps=20", "output.checkpoint_every=20"], b)
    ck = newest_checkpoint(b)
    for out, ranks in ((b, args.ranks[0]), (c, args.ranks[1])):
        cmd_sets = common + ["time.steps=40"]
        cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), args.flow, case, "--restart", ck,
               "--set", 'output.directory="%s"' % out] + sum([["--set", s] for s in cmd_sets + args.set], [])
        p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
        if p.returncode != 0:
            print(p.stdout)
            return 1
    ok = True
    with h5py.File(os.path.join(a, "fields_000040.h5"), "r") as fa, \
            h5py.File(os.path.join(b, "fields_000040.h5"), "r") as fb, \
            h5py.File(os.path.join(c, "fields_000040.h5"), "r") as fc:
        for n in ("u", "v", "w", "p", "mean_u", "rs_uv"):
            same = np.array_equal(fa[n][:], fb[n][:])
            scale = max(np.abs(fa[n][:]).max(), 1e-300)
            dev = np.abs(fa[n][:] - fc[n][:]).max() / scale
            print("%s: restart on %d rank(s) %s; restart on %d rank(s) deviates %.2e" %
                  (n, args.ranks[0], "bitwise identical" if same else "DIFFERS", args.ranks[1], dev))
            ok = ok and same and dev < 1e-8
    # a restart that has nothing to run, or a checkpoint whose step is not a step, is an error
    bad = os.path.join(work, "bad-step.h5")
    shutil.copy(ck, bad)
    with h5py.File(bad, "r+") as h:
        h.attrs["step"] = np.array([12.7])
    # one flipped bit in a dataset's bytes (a damaged disk) is caught by its checksum
    flipped = os.path.join(work, "flipped.h5")
    shutil.copy(ck, flipped)
    with h5py.File(flipped, "r") as h:
        name = sorted(h.keys())[0]
        offset = h[name].id.get_offset() + 8 * (h[name].size // 2) + 3
    with open(flipped, "r+b") as f:
        f.seek(offset)
        byte = f.read(1)[0]
        f.seek(offset)
        f.write(bytes([byte ^ 0x10]))
    for path, steps, expect in ((ck, 20, "nothing to run"), (bad, 40, "is not a whole number"),
                                (flipped, 40, "dataset '%s' does not match its checksum" % name)):
        cmd = ["mpirun", "--oversubscribe", "-np", "1", args.flow, case, "--restart", path,
               "--set", 'output.directory="%s"' % os.path.join(work, "refused")] + \
            sum([["--set", s] for s in common + ["time.steps=%d" % steps] + args.set], [])
        p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
        refused = p.returncode != 0 and expect in p.stdout
        print("restart of %s with time.steps = %d: exit %d, %s" % (os.path.basename(path), steps, p.returncode,
              "refused: '%s'" % expect if refused else "NOT REFUSED as expected:\n" + p.stdout[-800:]))
        ok = ok and refused
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def averages(args, work):
    """Running means and Reynolds stresses of the decaying Taylor-Green vortex against the same
    averages of the exact solution over the same samples."""
    case = os.path.join(work, "tg.toml")
    L, n = 2 * math.pi, args.cells
    nu, T, dt, t0 = 0.05, 1.0, 0.004, 0.5
    write_tg_case(case, nu, T, dt)
    out = os.path.join(work, "avg")
    run_flow(args, case, args.ranks[0], ["grid.cells=[%d,%d,1]" % (n, n), "domain.hi=[%r,%r,%r]" % (L, L, L / n),
                                         "output.average_from=%r" % t0], out)
    steps = int(round(T / dt))
    times = np.array([k * dt for k in range(1, steps + 1) if k * dt >= t0 - 1e-12 * dt])
    decay = np.exp(-2 * nu * times)
    m1, m2 = decay.mean(), (decay ** 2).mean()
    h = L / n
    xc = (np.arange(n) + 0.5) * h
    X, Y = np.meshgrid(xc, xc)
    u0, v0 = -np.cos(X) * np.sin(Y), np.sin(X) * np.cos(Y)
    with last_fields(out) as f:
        got = {k: f[k][0] for k in ("mean_u", "mean_v", "rs_uu", "rs_vv", "rs_uv", "tke")}
    exact = {"mean_u": u0 * m1, "mean_v": v0 * m1, "rs_uu": u0 ** 2 * (m2 - m1 ** 2),
             "rs_vv": v0 ** 2 * (m2 - m1 ** 2), "rs_uv": u0 * v0 * (m2 - m1 ** 2),
             "tke": 0.5 * (u0 ** 2 + v0 ** 2) * (m2 - m1 ** 2)}
    ok = True
    print("%d samples from t = %.3f to %.3f on %d x %d cells" % (len(times), times[0], times[-1], n, n))
    for k in exact:
        rel = np.abs(got[k] - exact[k]).max() / np.abs(exact[k]).max()
        bound = 5e-3 if k.startswith("mean") else 2e-2  # the 64^2 discretisation error is ~1e-3
        print("%-7s max deviation %.2e of its largest exact value (bound %.0e)" % (k, rel, bound))
        ok = ok and rel <= bound
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


PERIODIC_XZ = """[boundary]
x_lo = "periodic"
x_hi = "periodic"
y_lo = "%s"
y_hi = "%s"
z_lo = "periodic"
z_hi = "periodic"
"""


def periodic_case(path, hi, cells, dt, steps, walls_y, body):
    """A 2D case periodic in x and z with liquid of rho = 1, mu = 0.01; `body` adds sections."""
    with open(path, "w") as f:
        f.write("[domain]\nhi = [%r, %r, %r]\n[grid]\ncells = [%d, %d, 1]\n[time]\ndt = %r\nsteps = %d\n"
                "[fluid]\ndensity = 1.0\nviscosity = 0.01\n[solver]\npressure_tolerance = 1e-12\n"
                % (hi[0], hi[1], hi[2], cells[0], cells[1], dt, steps) + body + PERIODIC_XZ % (walls_y, walls_y))


def porosity(args, work):
    """Variable liquid fraction: (1) uniform flow through a porosity step keeps eps_l u constant
    along the flow; (2) a liquid fraction oscillating in space and time keeps the liquid
    continuity (seed eq. 3) to solver tolerance in every cell, on any rank count."""
    ok = True
    step = os.path.join(work, "step.toml")
    periodic_case(step, (1.0, 0.25, 0.0625), (32, 8), 0.005, 100, "slip", """[liquid_fraction]
type = "step"
axis = "x"
position = 0.5
below = 1.0
above = 0.6
[initial]
type = "uniform"
velocity = 0.5
[output]
checkpoint_every = 100
progress_every = 100
""")
    out = os.path.join(work, "step")
    run_flow(args, step, args.ranks[0], [], out)
    with h5py.File(newest_checkpoint(out), "r") as f:
        u, e = f["u_face"][0], f["eps_l"][0]
    flux = 0.5 * (e + np.roll(e, 1, axis=1)) * u  # eps at x-faces (periodic) times u
    spread = (flux.max() - flux.min()) / np.abs(flux).mean()
    print("porosity step 1.0 -> 0.6: eps_f u = %.12f, relative spread along the flow %.2e (bound 1e-10)"
          % (flux.mean(), spread))
    ok = ok and spread < 1e-10

    wave = os.path.join(work, "wave.toml")
    periodic_case(wave, (1.0, 1.0, 0.03125), (32, 32), 0.004, 75, "wall", """[liquid_fraction]
type = "wave"
axis = "x"
amplitude = 0.2
period = 0.4
waves = 2
[output]
progress_every = 1
""")
    ref = None
    for r in args.ranks:
        out = os.path.join(work, "wave%d" % r)
        log = run_flow(args, wave, r, [], out)
        worst = max(float(re.search(r"div ([0-9.e+-]+)", l).group(1)) for l in log.splitlines()
                    if l.startswith("step "))
        with last_fields(out) as f:
            uv = np.stack([f["u"][:], f["v"][:]])
            eps = f["eps_l"][:]
        dev = 0.0 if ref is None else np.abs(uv - ref).max() / np.abs(ref).max()
        if ref is None:
            ref = uv
        print("eps_l wave (range %.2f..%.2f) on %d rank(s): max |d eps/dt + div(eps u)| over 75 steps "
              "%.2e 1/s (bound 1e-8); velocity deviation from the first layout %.2e"
              % (eps.min(), eps.max(), r, worst, dev))
        ok = ok and worst < 1e-8 and dev < 1e-6 and np.abs(uv).max() > 1e-3
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


CHANNEL = """[domain]
hi = [%(L)r, %(H)r, %(dz)r]
[grid]
cells = [%(nx)d, %(ny)d, 1]
[time]
dt = %(dt)r
steps = 100000
steady_tolerance = %(steady)r
[fluid]
density = 1.0
viscosity = %(mu)r
[solver]
pressure_tolerance = 1e-12
[boundary]
x_lo = "inflow"
x_lo_velocity = [%(U)r, 0.0, 0.0]
x_lo_profile = "%(profile)s"
x_hi = "outlet"
x_hi_pressure = 0.0
z_lo = "periodic"
z_hi = "periodic"
[output]
progress_every = 1000000
"""


def channel_run(args, work, name, ny, profile, L=4.0, H=1.0, U=1.0, mu=0.1):
    """A plane channel (walls at y, one periodic cell in z) fed at x_lo, open at x_hi (p = 0),
    run to a steady state; returns (x, y, u, p) at cell centres and the log."""
    h = H / ny
    nx = int(round(L / h))
    nu = mu  # density 1
    # 0.4 of AB2's viscous limit nu dt sum 4/h^2 <= 1: at cell Peclet numbers near 2 the
    # convection moves the eigenvalues off the real axis, where AB2's region is narrower
    dt = 0.4 / (nu * 8.0 / (h * h)) * args.dt_factor
    case = os.path.join(work, name + ".toml")
    with open(case, "w") as f:
        f.write(CHANNEL % dict(L=L, H=H, dz=h, nx=nx, ny=ny, dt=dt, steady=1e-8 * U * U / H, mu=mu, U=U,
                               profile=profile))
    out = os.path.join(work, name)
    log = run_flow(args, case, args.ranks[0], [], out)
    if "steady state" not in log:
        print(log)
        sys.exit("FAIL: %s did not reach a steady state" % name)
    with last_fields(out) as f:
        u, p = f["u"][0], f["p"][0]
    x = (np.arange(nx) + 0.5) * L / nx
    y = (np.arange(ny) + 0.5) * h
    return x, y, u, p, log


def channel(args, work):
    """(1) Exact parabolic inflow into a plane channel with a pressure outlet: the profile must
    stay Poiseuille and the pressure drop be 12 mu U L / H^2, to second-order discretisation
    error. (2) Uniform inflow: the centreline velocity must develop to 1.5 U downstream."""
    L, H, U, mu = 4.0, 1.0, 1.0, 0.1  # Re = U H / nu = 10
    dp_exact = 12 * mu * U * L / H ** 2
    ok = True
    errs, devs = [], []
    for ny in args.cells:
        x, y, u, p, log = channel_run(args, work, "poiseuille%d" % ny, ny, "parabolic", L, H, U, mu)
        ue = 6 * U * y * (H - y) / H ** 2
        dev = np.abs(u - ue[:, None]).max() / (1.5 * U)
        pm = p.mean(axis=0)
        # p on the inflow plane by linear extrapolation of the first two cells; p = 0 on the outlet
        dp = 1.5 * pm[0] - 0.5 * pm[1]
        grad = -np.polyfit(x, pm, 1)[0]
        err = dp / dp_exact - 1
        errs.append(err)
        steps = re.search(r"after (\d+) steps", log).group(1)
        print("Poiseuille, %d x %d cells (steady after %s steps): max |u - u_exact| / u_max %.3e; "
              "pressure drop %.6f vs 12 mu U L / H^2 = %.6f (error %+.3e), mean gradient error %+.3e"
              % (len(x), ny, steps, dev, dp, dp_exact, err, grad * L / dp_exact - 1))
        devs.append(dev)
    orders = [math.log(abs(errs[i] / errs[i + 1])) / math.log(args.cells[i + 1] / args.cells[i])
              for i in range(len(errs) - 1)]
    if orders:
        print("observed order of the pressure-drop error: " + ", ".join("%.2f" % o for o in orders))
    # the bounds apply on the finest grid; the order shows the error is discretisation error
    ok = ok and devs[-1] < args.tolerance and abs(errs[-1]) < args.tolerance and all(o > 1.8 for o in orders)

    ny = args.cells[-1] + 1  # odd: a cell centre on the centreline
    x, y, u, p, log = channel_run(args, work, "developing", ny, "uniform", L, H, U, mu)
    uc = u[ny // 2]
    ratio = uc / U
    at = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0]
    idx = [min(len(x) - 1, int(a / (L / len(x)))) for a in at]
    print("uniform inflow, %d x %d cells: centreline u_c / U at x/H = %s: %s" %
          (len(x), ny, ", ".join("%.3g" % x[i] for i in idx), ", ".join("%.4f" % ratio[i] for i in idx)))
    # the discrete developed profile peaks at 1.5 U (1 - 1/n^2); downstream of x = 2H it must be there
    far = ratio[x > 2 * H]
    dev = np.abs(far - 1.5).max() / 1.5
    print("downstream of x = 2H: max |u_c - 1.5 U| / 1.5 U = %.3e (bound %.0e); at the inlet u_c = %.3f U"
          % (dev, args.tolerance, ratio[0]))
    ok = ok and dev < args.tolerance and ratio[0] < 1.2
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


COLUMN = """[domain]
hi = [0.12, 0.12, 0.24]
[grid]
cells = [12, 12, 24]
[time]
dt = 0.004
steps = %(steps)d
[fluid]
density = 1.0
viscosity = 0.001
[solver]
pressure_tolerance = 1e-12
[boundary]
z_lo = "inflow"
z_lo_velocity = [0.0, 0.0, 0.05]
z_hi = "slip"
[output]
progress_every = 1000000
# a patch of the free surface, across all three ranks of a 3-rank layout
[[outlet]]
face = "z_hi"
lo = [0.03, 0.04]
hi = [0.09, 0.08]
# slits one cell high near the top of every vertical wall (seed §5.3)
[[outlet]]
face = "x_lo"
lo = [0.04, 0.20]
hi = [0.08, 0.21]
[[outlet]]
face = "x_hi"
lo = [0.04, 0.20]
hi = [0.08, 0.21]
pressure = 0.0005
[[outlet]]
face = "y_lo"
lo = [0.04, 0.20]
hi = [0.08, 0.21]
[[outlet]]
face = "y_hi"
lo = [0.04, 0.20]
hi = [0.08, 0.21]
"""


def outlet_patch(args, work):
    """Mass conservation through outlet patches: the liquid fed through z_lo must leave through
    the patch on z_hi and the four wall slits, to solver tolerance, on any rank count; a
    restart continues bitwise."""
    case = os.path.join(work, "column.toml")
    with open(case, "w") as f:
        f.write(COLUMN % dict(steps=args.steps))
    ok = True
    ref = None
    for r in args.ranks:
        out = os.path.join(work, "column%d" % r)
        log = run_flow(args, case, r, [], out)
        q = [float(v) for v in re.search(r"boundary fluxes.*?x_lo (\S+) x_hi (\S+) y_lo (\S+) y_hi (\S+) "
                                         r"z_lo (\S+) z_hi (\S+);", log).groups()]
        last = [l for l in log.splitlines() if l.startswith("step %d/" % args.steps)][0]
        its = re.search(r"p: (\d+) it", last).group(1)
        inflow = -q[4]
        outflow = q[0] + q[1] + q[2] + q[3] + q[5]
        imbalance = abs(inflow - outflow) / inflow
        with last_fields(out) as f:
            fields = np.stack([f[k][:] for k in ("u", "v", "w", "p")])
        dev = 0.0 if ref is None else max(np.abs(fields[n] - ref[n]).max() / np.abs(ref[n]).max()
                                          for n in range(4))
        if ref is None:
            ref = fields
        print("%d rank(s): inflow %.12e m^3/s, out through the z_hi patch %.6e and the slits %.6e %.6e %.6e "
              "%.6e; |in - out| / in = %.2e (bound %.0e); pressure CG %s it; deviation from the first "
              "layout %.2e (bound %.0e)" % (r, inflow, q[5], q[0], q[1], q[2], q[3], imbalance,
                                           args.imbalance, its, dev, args.tolerance))
        # every outlet carries flow (the slits on x_hi sit at a higher pressure than the others)
        ok = ok and imbalance < args.imbalance and dev < args.tolerance and min(q[0], q[1], q[2], q[3], q[5]) > 0
    # the outlet faces on high boundaries live beyond the owned cells: a checkpoint must keep them
    r, half = args.ranks[-1], args.steps // 2
    stopped = os.path.join(work, "stopped")
    run_flow(args, case, r, ["time.steps=%d" % half, "output.checkpoint_every=%d" % half], stopped)
    cmd = ["mpirun", "--oversubscribe", "-np", str(r), args.flow, case, "--restart",
           newest_checkpoint(stopped), "--set", 'output.directory="%s"' % stopped] + \
        sum([["--set", s] for s in args.set], [])
    p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    if p.returncode != 0:
        print(p.stdout)
        return 1
    name = "fields_%06d.h5" % args.steps
    with h5py.File(os.path.join(work, "column%d" % r, name), "r") as fa, \
            h5py.File(os.path.join(stopped, name), "r") as fb:
        same = all(np.array_equal(fa[k][:], fb[k][:]) for k in ("u", "v", "w", "p"))
    print("restart at step %d on %d ranks: %s" % (half, r, "bitwise identical" if same else "DIFFERS"))
    ok = ok and same
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def disk_full(args, work):
    """A write that fails (the field index on a full disk, /dev/full standing in for it) ends
    the run non-zero with a message naming the file and the cause, and the index written before
    stays whole."""
    case = os.path.join(args.root, "cases", "cavity", "case.toml")
    out = os.path.join(work, "disk-full")
    small = ["grid.cells=[8,8,1]", "domain.hi=[1.0,1.0,0.125]", "time.dt=0.01", "time.steps=4",
             "output.every=2"]
    run_flow(args, case, args.ranks[0], small, out)
    index = os.path.join(out, "fields.xmf")
    before = open(index, "rb").read()
    # the next run writes its index to fields.xmf.part first: make that the full device
    os.symlink("/dev/full", index + ".part")
    cmd = ["mpirun", "--oversubscribe", "-np", str(args.ranks[0]), args.flow, case,
           "--set", 'output.directory="%s"' % out] + sum([["--set", s] for s in small], [])
    p = subprocess.run(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=120)
    print(p.stdout[-600:])
    after = open(index, "rb").read()
    fails = []
    if p.returncode == 0:
        fails.append("the run ended 0 on a full disk")
    if "fields.xmf.part" not in p.stdout or "No space left on device" not in p.stdout:
        fails.append("the message does not name fields.xmf.part and 'No space left on device'")
    if after != before or not after.rstrip().endswith(b"</Xdmf>"):
        fails.append("fields.xmf changed or is not whole (%d bytes, %d before)" % (len(after), len(before)))
    print("exit %d; fields.xmf %d bytes, unchanged: %s" % (p.returncode, len(after), after == before))
    for f in fails:
        print("FAIL:", f)
    return 1 if fails else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flow", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--set", action="append", default=[], help="section.key=value for every run")
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("cavity")
    c.add_argument("--re", type=int, default=100)
    c.add_argument("--cells", type=int, default=32)
    c.add_argument("--tolerance", type=float, default=0.02)
    c.add_argument("--ranks", type=int, nargs="+", default=[1])
    c.add_argument("--dt-factor", type=float, default=1.0, help="times the explicit scheme's dt")
    cu = sub.add_parser("cube")
    cu.add_argument("--cells", type=int, nargs="+", default=[16, 24])
    cu.add_argument("--tolerance", type=float, default=0.1)
    cu.add_argument("--min-order", type=float, default=0.8)
    cu.add_argument("--ranks", type=int, nargs="+", default=[1])
    t = sub.add_parser("taylor-green")
    t.add_argument("--cells", type=int, nargs="+", default=[16, 32, 64])
    t.add_argument("--min-order", type=float, default=1.8)
    t.add_argument("--dt", type=float, default=0.004)
    t.add_argument("--ranks", type=int, nargs="+", default=[1])
    vr = sub.add_parser("vreman")
    vr.add_argument("--cells", type=int, default=32)
    vr.add_argument("--cs", type=float, default=0.5)
    vr.add_argument("--tolerance", type=float, default=0.03)
    vr.add_argument("--ranks", type=int, nargs="+", default=[1])
    r = sub.add_parser("ranks")
    r.add_argument("--ranks", type=int, nargs="+", default=[1, 2, 3, 4, 5, 7])
    r.add_argument("--tolerance", type=float, default=1e-6)
    r.add_argument("--steps", type=int, default=100)
    r.add_argument("--max-iteration-spread", type=int, default=2,
                   help="largest allowed difference of the last step's pressure CG iterations")
    av = sub.add_parser("averages")
    av.add_argument("--cells", type=int, default=32)
    av.add_argument("--ranks", type=int, nargs="+", default=[2])
    po = sub.add_parser("porosity")
    po.add_argument("--ranks", type=int, nargs="+", default=[1, 3])
    rs = sub.add_parser("restart")
    rs.add_argument("--ranks", type=int, nargs=2, default=[2, 3], help="first run, other layout")
    ch = sub.add_parser("channel")
    ch.add_argument("--cells", type=int, nargs="+", default=[8, 16], help="cells across the channel")
    ch.add_argument("--tolerance", type=float, default=0.01)
    ch.add_argument("--ranks", type=int, nargs="+", default=[1])
    ch.add_argument("--dt-factor", type=float, default=1.0, help="times the explicit scheme's dt")
    op = sub.add_parser("outlet-patch")
    op.add_argument("--ranks", type=int, nargs="+", default=[1, 3])
    op.add_argument("--steps", type=int, default=60)
    op.add_argument("--imbalance", type=float, default=1e-10)
    op.add_argument("--tolerance", type=float, default=1e-8)
    df = sub.add_parser("disk-full")
    df.add_argument("--ranks", type=int, nargs="+", default=[2])
    args = ap.parse_args()
    args.flow = os.path.abspath(args.flow)
    work = tempfile.mkdtemp(prefix="bubbly-flow-check-")
    try:
        rc = {"cavity": cavity, "cube": cube, "taylor-green": taylor_green, "vreman": vreman, "ranks": ranks, "restart": restart, "averages": averages, "porosity": porosity,
              "channel": channel, "outlet-patch": outlet_patch, "disk-full": disk_full}[args.what](args, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
