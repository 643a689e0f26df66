#!/usr/bin/python3
"""DSMC in a periodic box against kinetic theory (cases/kinetic-box/in.kinetic-box).

  kinetic_box.py --lmp LMP --plugin SO --case IN frequency --phi 0.01 0.05 0.1 0.2 0.3 --report 0.4
  kinetic_box.py --lmp LMP --plugin SO --case IN haff --e 0.8 --phi 0.05

frequency: elastic spheres, the measured collision frequency against Enskog's
f = 4 n d^2 g0 sqrt(pi theta) with the Ma-Ahmadi g0, within --tolerance (default 5%).
haff: inelastic spheres cool as theta0 / (1 + t/t0)^2, t0 = 6 / ((1 - e^2) f0), over 10 t0.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def run(args, ranks, cwd=None, **knobs):
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), args.lmp, "-in", os.path.abspath(args.case),
           "-log", "none", "-var", "plugin", os.path.abspath(args.plugin), "-var", "model", args.model]
    for k, v in knobs.items():
        cmd += ["-var", k, str(v)]
    p = subprocess.run(cmd, env=ENV, cwd=cwd or tempfile.gettempdir(), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=1200)
    if p.returncode != 0:
        print(p.stdout)
        sys.exit("LAMMPS failed: " + " ".join(cmd))
    return p.stdout


def result(out):
    m = re.search(r"kinetic-box result: (.*)", out)
    words = m.group(1).split()
    values = dict(zip(words[0::2], [float(w) for w in words[1::2]]))
    names = {"collisions": "coll", "frequency": "f", "Enskog": "fe", "maxP": "maxp", "momentum_change": "dp"}
    return {names.get(k, k): v for k, v in values.items()}


def scope_average_ratio(phi, rs):
    """<N_s g0(phi_s)> / (n V_s g0(phi)): the rate the DSMC aims at, over Enskog's.

    The scope fraction phi_s = N_s V_p / V_s of a bubble fluctuates: for random (Poisson)
    positions N_s has mean n V_s, and g0 is convex, so the mean rate lies a little above
    Enskog's at the mean fraction (1.6% at phi = 0.1, 3.1% at 0.3 for Rs = 3 d).
    """
    ratio = (2.0 * rs) ** 3  # V_s / V_p
    lam = phi * ratio
    total, pk = 0.0, math.exp(-lam)
    for k in range(1, int(lam + 20 * math.sqrt(lam) + 20)):
        pk *= lam / k
        if k / ratio < 0.6435:
            total += pk * k * g0_ma_ahmadi(k / ratio)
    return total / (lam * g0_ma_ahmadi(phi))


def g0_ma_ahmadi(phi):
    r = phi / 0.6435
    return (1 + 2.5 * phi + 4.5904 * phi ** 2 + 4.515439 * phi ** 3) / (1 - r ** 3) ** 0.67802


def santos(g_mono, phi, da, db, sauter):
    base = 1 / (1 - phi)
    return base + (g_mono - base) * da * db / (sauter * 0.5 * (da + db))


def poisson(lam):
    out, pk = [], math.exp(-lam)
    for k in range(int(lam + 20 * math.sqrt(lam) + 20)):
        if k > 0:
            pk *= lam / k
        out.append(pk)
    return out


def mixture_scope_ratio(a, b, d, n, rs):
    """The a-b collision rate the DSMC aims at, over the plain theory at the mean fraction and
    Sauter mean: <N_b g_ab(phi_s, sauter_s)> over the scopes of a-bubbles and the same from b's
    side, averaged (each pair is tried from both ends), with Poisson counts N_1, N_2 in the
    scope, the fraction and the Sauter mean of that scope (including the bubble itself), as
    fix dsmc/bubble computes them."""
    vs = 4 / 3 * math.pi * rs ** 3
    vol = {k: math.pi * d[k] ** 3 / 6 for k in d}
    phi = n[1] * vol[1] + n[2] * vol[2]
    sauter = (n[1] * d[1] ** 3 + n[2] * d[2] ** 3) / (n[1] * d[1] ** 2 + n[2] * d[2] ** 2)
    plain = santos(g0_ma_ahmadi(phi), phi, d[a], d[b], sauter)
    p1, p2 = poisson(n[1] * vs), poisson(n[2] * vs)

    def side(own, other):
        total = 0.0
        for k1, q1 in enumerate(p1):
            for k2, q2 in enumerate(p2):
                ph = (k1 * vol[1] + k2 * vol[2]) / vs
                k_other = k1 if other == 1 else k2
                if ph >= 0.6435 or k_other == 0:
                    continue
                sa = ((d[own] ** 3 + k1 * d[1] ** 3 + k2 * d[2] ** 3)
                      / (d[own] ** 2 + k1 * d[1] ** 2 + k2 * d[2] ** 2))
                total += q1 * q2 * k_other * santos(g0_ma_ahmadi(ph), ph, d[own], d[other], sa)
        return total / (n[other] * vs * plain)

    return 0.5 * (side(a, b) + side(b, a))


def closed_box_ratio(N, L, d, rs, samples=1500):
    """Mean collision rate in a closed box with hard walls over Enskog's at the nominal density
    N / L^3. Centres stay one radius off the walls, so they fill (L - d)^3 uniformly; a bubble at
    x sees the part V(x) of its scope ball inside that box (fix dsmc/bubble computes V(x) the
    same way) and Poisson counts N_s of mean n_eff V(x); its rate is <N_s g0(N_s V_p / V)> / V
    (times the cross-section and mean speed, which cancel). Averaged over x by Monte Carlo."""
    import numpy as np
    rng = np.random.default_rng(20261214)
    vp = math.pi * d ** 3 / 6
    n_nom = N / L ** 3
    n_eff = N / (L - d) ** 3
    ball = rng.uniform(-1, 1, (60000, 3))
    ball = ball[(ball ** 2).sum(axis=1) < 1] * rs
    vball = 4 / 3 * math.pi * rs ** 3
    total = 0.0
    for x in rng.uniform(d / 2, L - d / 2, (samples, 3)):
        p = x + ball
        v = vball * np.all((p > d / 2) & (p < L - d / 2), axis=1).mean()
        lam = n_eff * v
        pk, rate = math.exp(-lam), 0.0
        for k in range(1, int(lam + 20 * math.sqrt(lam) + 20)):
            pk *= lam / k
            if k * vp / v < 0.6435:
                rate += pk * k * g0_ma_ahmadi(k * vp / v)
        total += rate / v
    return total / samples / (n_nom * g0_ma_ahmadi(n_nom * vp))


def walls(args):
    """A closed box with elastic hard walls (fix bubble/wall): the collision rate against the
    closed-box expectation, energy conservation, no bubble lost, and the wall pressure against
    the kinetic pressure n_eff m theta of the centres' accessible volume."""
    out = run(args, args.ranks, phi=args.phi, N=args.N, steps=args.steps, seed=args.seed, walls=1)
    r = result(out)
    m = re.search(r"kinetic-box walls: impulse (\S+) hits (\S+) area (\S+) time (\S+) mass (\S+) n (\S+) "
                  r"bubbles (\S+)", out)
    impulse, hits, area, t, mass, n, bubbles = (float(g) for g in m.groups())
    L = float(re.search(r" L (\S+) g0", out).group(1))
    d = 4e-3
    ok = True
    expected = closed_box_ratio(args.N, L, d, 3 * d)
    err = 1 / math.sqrt(r["coll"])
    # seed-to-seed spread of a nearly frozen configuration, measured ~1.5% (see frequency)
    spread = 0.02
    good = abs(r["ratio"] / expected - 1) <= max(3 * err, spread)
    ok = ok and good
    print("closed box L = %.4g m, %d rank(s): f / f_Enskog(N/L^3) = %.4f, expected %.4f (centres in (L-d)^3, "
          "scope clipped at the walls), stat.err %.4f %s" % (L, args.ranks, r["ratio"], expected, err,
                                                            "ok" if good else "FAIL"))
    n_eff = args.N / (L - d) ** 3
    # the centres meet the walls on the faces of the accessible box (L - d)^3
    p_wall = impulse / (6 * (L - d) ** 2 * t)
    p_kin = n_eff * mass * 1e-4
    perr = 1.2 / math.sqrt(max(hits, 1))
    good = abs(p_wall / p_kin - 1) <= 3 * perr
    ok = ok and good
    print("wall pressure %.5g Pa over n_eff m theta %.5g Pa = %.4f (%d wall hits, stat.err %.3f) %s"
          % (p_wall, p_kin, p_wall / p_kin, hits, perr, "ok" if good else "FAIL"))
    dtheta = abs(r["theta"] / 1e-4 - 1)
    good = dtheta < 1e-12 and bubbles == args.N
    ok = ok and good
    print("theta change %.1e (elastic walls and collisions: round-off), bubbles %d of %d %s"
          % (dtheta, bubbles, args.N, "ok" if good else "FAIL"))
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def frequency(args):
    ok = True
    print("%d rank(s), collision model %s" % (args.ranks, args.model))
    print("f dt = %g, local step %g of the mean free time" % (args.fdt, args.ls))
    print("%-6s %10s %10s %10s %8s %10s %6s %4s %8s %10s %10s" % ("phi", "collisions", "f", "Enskog f", "ratio",
                                                                "stat.err", "maxP", "n_i", "deferred", "d theta",
                                                                "d momentum"), "  scope-averaged")
    for phi in args.phi + args.report:
        r = result(run(args, args.ranks, phi=phi, N=args.N, steps=args.steps, seed=args.seed, fdt=args.fdt,
                       ls=args.ls))
        err = 1.0 / math.sqrt(r["coll"])
        checked = phi not in args.report
        dtheta = abs(r["theta"] / 1e-4 - 1)
        # elastic collisions: energy and momentum to round-off, on any layout
        conserved = dtheta < 1e-12 and r["dp"] < 1e-12
        # the bound against Enskog; the scope-averaged rate is printed as the explanation
        # of the systematic excess, not asserted: the positions barely move over a run (a mean free
        # path is ~0.2 d at phi = 0.3), so one configuration's scope fractions stay correlated and
        # the seed-to-seed spread (~1.5%) exceeds 1/sqrt(collisions)
        expected = scope_average_ratio(phi, 3.0)
        good = abs(r["ratio"] - 1) <= args.tolerance and conserved
        print("%-6g %10.0f %10.4g %10.4g %8.4f %10.4f %6.3f %4.0f %8.0f %10.1e %10.1e   %.4f %s"
              % (phi, r["coll"], r["f"], r["fe"], r["ratio"], err, r["maxp"], r["substeps"], r["deferred"], dtheta,
                 r["dp"], expected,
                 ("" if not checked else "ok" if good else "FAIL")))
        if not conserved:
            good = False
            ok = False
        if checked:
            ok = ok and good
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


# Energy a collision dissipates, over the hard-sphere value (1 - e^2) m <(g.n)^2> / 4 with the
# impact density ~ g.n on the approaching hemisphere (<cos^2> = 1/2). The seed's Algorithm 3.1
# accepts an approaching pair at a rate ~ |g| whatever its normal, so with isotropic relative
# positions the normal is uniform on that hemisphere: <cos^2> = 1/3, two thirds of the
# dissipation, and Haff's t0 is 3/2 as long (doc/fix_dsmc_bubble.md). impact draws the
# hard-sphere kernel.
HAFF_KERNEL = {"seed": 2.0 / 3.0, "impact": 1.0}


def haff(args):
    e, phi = args.e, args.phi[0]
    # t0 = 6 / ((1 - e^2) f0); run 10 t0 at f0 dt = fdt
    # deferred conflicts and the local step keep the rate whole at any f dt; 0.05 keeps the
    # cooling well resolved in time
    fdt = 0.05
    steps = int(math.ceil(10 * 6 / ((1 - e * e) * fdt)))
    out = run(args, args.ranks, phi=phi, e=e, N=args.N, steps=steps, seed=args.seed, fdt=fdt)
    dp = result(out)["dp"]
    print("momentum change over the run: %.1e of M sqrt(theta0) (bound 1e-12)" % dp)
    f0 = float(re.search(r"Enskog f (\S+) 1/s dt (\S+)", out).group(1))
    dt = float(re.search(r"Enskog f (\S+) 1/s dt (\S+)", out).group(2))
    theta0 = 1e-4
    t0 = 6 / ((1 - e * e) * f0 * HAFF_KERNEL[args.model])
    print("collision model %s: dissipation per collision %.4g of the hard-sphere value" % (args.model,
                                                                                       HAFF_KERNEL[args.model]))
    rows = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 11 and parts[0].isdigit():
            rows.append((int(parts[0]), float(parts[3])))
    worst = 0.0
    print("%8s %10s %12s %12s %8s" % ("t/t0", "step", "theta", "Haff", "ratio"))
    for step, th in rows:
        t = step * dt
        haff_theta = theta0 / (1 + t / t0) ** 2
        ratio = th / haff_theta
        worst = max(worst, abs(ratio - 1))
        print("%8.2f %10d %12.4e %12.4e %8.4f" % (t / t0, step, th, haff_theta, ratio))
    ok = worst <= args.tolerance and dp < 1e-12
    print("%s: largest deviation from Haff's law over 10 t0: %.2f%% (bound %.0f%%)"
          % ("PASS" if ok else "FAIL", 100 * worst, 100 * args.tolerance))
    return 0 if ok else 1


def mixture(args):
    """Binary mixture: collision counts per species pair against kinetic theory with the
    Santos et al. g_ij (seed eq. 11): Z_ab = n_a n_b pi d_ab^2 g_ab sqrt(8 kT / (pi mu_ab)),
    half that for a = b, at the common temperature of equipartition."""
    kB = 1.380649e-23
    d = {1: args.d1, 2: args.d2}
    out = run(args, args.ranks, phi=args.phi, x2=args.x2, d1=args.d1, d2=args.d2, N=args.N,
              steps=args.steps, seed=args.seed)
    m = re.search(r"kinetic-box pairs: 11 (\S+) 12 (\S+) 22 (\S+) time (\S+) volume (\S+) T (\S+) n1 (\S+) n2 (\S+)", out)
    c11, c12, c22, t, V, T, n1, n2 = (float(x) for x in m.groups())
    n = {1: n1 / V, 2: n2 / V}
    mass = {a: 1.2 * math.pi * d[a] ** 3 / 6 for a in d}
    sauter = (n1 * d[1] ** 3 + n2 * d[2] ** 3) / (n1 * d[1] ** 2 + n2 * d[2] ** 2)
    phi = args.phi
    r = phi / 0.6435
    g_mono = (1 + 2.5 * phi + 4.5904 * phi ** 2 + 4.515439 * phi ** 3) / (1 - r ** 3) ** 0.67802
    ok = True
    print("binary mixture: phi %.3g, d1 %.3g m, d2 %.3g m, %d + %d bubbles, Sauter mean %.4g m, %d rank(s)"
          % (phi, d[1], d[2], n1, n2, sauter, args.ranks))
    print("%-5s %10s %10s %8s %10s %8s %10s" % ("pair", "measured", "theory", "ratio", "stat.err", "g_ab",
                                                "scope-avg"))
    for (a, b), count in (((1, 1), c11), ((1, 2), c12), ((2, 2), c22)):
        dab = 0.5 * (d[a] + d[b])
        gab = santos(g_mono, phi, d[a], d[b], sauter)
        mu = mass[a] * mass[b] / (mass[a] + mass[b])
        Z = n[a] * n[b] * math.pi * dab ** 2 * gab * math.sqrt(8 * kB * T / (math.pi * mu))
        if a == b:
            Z *= 0.5
        expected = Z * V * t
        ratio = count / expected
        err = 1 / math.sqrt(max(count, 1))
        # against the rate the algorithm aims at once the scope's fluctuating fraction and Sauter
        # mean are averaged (it lies 2-5% above the plain theory, most for the large bubbles)
        scope = mixture_scope_ratio(a, b, d, n, 3.0 * d[1])
        good = abs(ratio / scope - 1) <= max(args.tolerance, 3 * err)
        ok = ok and good
        print("%d-%d   %10.0f %10.0f %8.4f %10.4f %8.4f %10.4f %s" % (a, b, count, expected, ratio, err, gab, scope,
                                                                   "ok" if good else "FAIL"))
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def relax(args):
    """An anisotropic start (x velocities scaled by --aniso) relaxes to an isotropic Maxwellian:
    equal variances per component and the Gaussian kurtosis 3, with the energy conserved."""
    out = run(args, args.ranks, aniso=args.aniso, N=args.N, steps=args.steps, seed=args.seed)
    m = re.search(r"kinetic-box components: theta_x (\S+) theta_y (\S+) theta_z (\S+) kurtosis_x (\S+) "
                  r"collisions_per_bubble (\S+)", out)
    tx, ty, tz, kurt, per = (float(x) for x in m.groups())
    mean = (tx + ty + tz) / 3
    # the start's energy, shared out equally: the mean of the step-0 variances (thermo row 0)
    row0 = [l.split() for l in out.splitlines() if len(l.split()) == 11 and l.split()[0] == "0"][0]
    expected = (float(row0[7]) + float(row0[8]) + float(row0[9])) / 3
    spread = max(abs(tx - mean), abs(ty - mean), abs(tz - mean)) / mean
    noise = math.sqrt(2.0 / args.N)  # relative standard error of a variance estimate
    print("start: theta_x %.4e theta_y %.4e theta_z %.4e; after %.1f collisions per bubble:"
          % (float(row0[7]), float(row0[8]), float(row0[9]), per))
    print("theta_x %.4e theta_y %.4e theta_z %.4e (mean %.4e, expected %.4e); spread %.2f%% "
          "(noise %.2f%%); kurtosis_x %.3f (Maxwellian 3)" % (tx, ty, tz, mean, expected, 100 * spread,
                                                               100 * noise, kurt))
    ok = spread < 4 * noise and abs(kurt - 3) < 0.15 and abs(mean / expected - 1) < 1e-9
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def galilean(args):
    """The box moving as a whole at --shift thermal speeds: the sub-steps of Algorithm 3.1 (the
    local collision step and the reach R_s^new, line 7, from the relative velocities |v_ij|) and
    the collision rate must be those of the box at rest; a bound on the absolute speeds would
    split the step ever finer as the box moves faster (11 rounds instead of 2 at 20 thermal
    speeds, f dt = 0.1) and shift the rate."""
    rows = []
    for shift in (0.0, args.shift):
        r = result(run(args, args.ranks, phi=args.phi, N=args.N, steps=args.steps, seed=args.seed,
                       fdt=args.fdt, shift=shift))
        rows.append(r)
        print("shift %5.1f sqrt(theta): collisions %.0f ratio to Enskog %.5f, largest n_i %.0f, deferred %.0f"
              % (shift, r["coll"], r["ratio"], r["substeps"], r["deferred"]))
    a, b = rows
    # the two runs draw the same numbers on nearly the same relative velocities: the counts
    # differ by far less than the independent-sample noise used as the bound
    noise = math.sqrt(1.0 / a["coll"] + 1.0 / b["coll"])
    diff = abs(b["ratio"] / a["ratio"] - 1)
    print("rate difference %.2e (bound 3 x noise %.2e); largest n_i %.0f and %.0f"
          % (diff, 3 * noise, a["substeps"], b["substeps"]))
    ok = diff < 3 * noise and a["substeps"] == b["substeps"] and b["dp"] < 1e-12
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def bitwise(args):
    """With the bubble ids fixed by a data file, the collisions and final velocities must be
    bitwise the same on every rank layout (draws keyed on ids, scopes in id order, one
    collision per bubble and step, the same floating-point additions wherever j lives)."""
    work = tempfile.mkdtemp(prefix="bubbly-dsmc-bitwise-")
    run(args, 1, cwd=work, write=1, steps=0, N=args.N, seed=args.seed)
    digests = {}
    for r in args.layouts:
        res = result(run(args, r, cwd=work, read=1, dump=1, N=args.N, steps=args.steps, seed=args.seed,
                         nn=args.nn, fdt=args.fdt))
        with open(os.path.join(work, "kinetic-box.velocities"), "rb") as f:
            data = f.read()
        import hashlib
        digests[r] = (hashlib.sha256(data).hexdigest()[:16], int(res["coll"]), res["remote"])
        print("%d rank(s): %d collisions (%d with a ghost partner, %d nearest-neighbour), momentum change "
              "%.1e, final velocities sha256 %s" % (r, digests[r][1], digests[r][2], res["nearest"], res["dp"],
                                                   digests[r][0]))
        if args.nn > 0 and (res["nearest"] <= 0 or res["dp"] > 1e-12):
            print("FAIL: nearest_neighbour on, but no such collision or momentum not conserved")
            return 1
    same = len({d[:2] for d in digests.values()}) == 1
    print("PASS: bitwise identical on every layout" if same else "FAIL: the layouts differ")
    return 0 if same else 1


def boundary_nearest(args):
    """boundary_nearest yes (the seed's §4.4.2): the nearest-neighbour rule for bubbles within
    Rs of a process boundary. On one rank of a periodic box there is no process boundary, so
    the run must be bitwise the plain one; on several ranks nearest-neighbour collisions must
    occur there, and every pair must still conserve momentum to round-off."""
    work = tempfile.mkdtemp(prefix="bubbly-dsmc-boundary-nearest-")
    run(args, 1, cwd=work, write=1, steps=0, N=args.N, seed=args.seed)
    digests, ok = {}, True
    for r, bnn in [(1, "no"), (1, "yes")] + [(r, "yes") for r in args.layouts]:
        res = result(run(args, r, cwd=work, read=1, dump=1, N=args.N, steps=args.steps, seed=args.seed,
                         bnn=bnn))
        with open(os.path.join(work, "kinetic-box.velocities"), "rb") as f:
            import hashlib
            digest = hashlib.sha256(f.read()).hexdigest()[:16]
        digests[(r, bnn)] = digest
        print("%d rank(s), boundary_nearest %s: %d collisions, %d nearest-neighbour, f/f_Enskog %.4f, "
              "momentum change %.1e, velocities sha256 %s" % (r, bnn, int(res["coll"]), int(res["nearest"]),
                                                             res["ratio"], res["dp"], digest))
        if res["dp"] > 1e-12:
            print("FAIL: momentum not conserved")
            ok = False
        if r == 1 and res["nearest"] != 0:
            print("FAIL: a single rank of a periodic box has no process boundary")
            ok = False
        if r > 1 and res["nearest"] <= 0:
            print("FAIL: no nearest-neighbour collision near the process boundaries")
            ok = False
    if digests[(1, "no")] != digests[(1, "yes")]:
        print("FAIL: on one rank boundary_nearest changed the run")
        ok = False
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--N", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--tolerance", type=float, default=0.05)
    ap.add_argument("--model", default="seed", choices=sorted(HAFF_KERNEL),
                    help="collision model of fix dsmc/bubble (default seed: Algorithm 3.1)")
    sub = ap.add_subparsers(dest="what", required=True)
    f = sub.add_parser("frequency")
    f.add_argument("--phi", type=float, nargs="*", default=[0.01, 0.05, 0.1, 0.2, 0.3])
    f.add_argument("--report", type=float, nargs="*", default=[0.4], help="reported, not checked")
    f.add_argument("--fdt", type=float, default=0.02, help="f_Enskog * dt: collisions per bubble per step")
    f.add_argument("--ls", type=float, default=1.0 / 3.0, help="local_step of fix dsmc/bubble")
    h = sub.add_parser("haff")
    h.add_argument("--e", type=float, default=0.8)
    h.add_argument("--phi", type=float, nargs=1, default=[0.05])
    mx = sub.add_parser("mixture")
    mx.add_argument("--phi", type=float, default=0.1)
    mx.add_argument("--x2", type=float, default=0.3)
    mx.add_argument("--d1", type=float, default=4e-3)
    mx.add_argument("--d2", type=float, default=6e-3)
    rl = sub.add_parser("relax")
    rl.add_argument("--aniso", type=float, default=2.0)
    w = sub.add_parser("walls")
    w.add_argument("--phi", type=float, default=0.1)
    b = sub.add_parser("bitwise")
    b.add_argument("--layouts", type=int, nargs="+", default=[1, 2, 3, 4])
    b.add_argument("--nn", type=float, default=0, help="nearest_neighbour with this tau_l (0: off)")
    b.add_argument("--fdt", type=float, default=0.02, help="f_Enskog * dt (above 1/3: sub-steps)")
    gl = sub.add_parser("galilean")
    gl.add_argument("--phi", type=float, default=0.3)
    gl.add_argument("--fdt", type=float, default=0.1, help="f_Enskog * dt")
    gl.add_argument("--shift", type=float, default=20.0, help="the box's speed in thermal speeds")
    bn = sub.add_parser("boundary-nearest")
    bn.add_argument("--layouts", type=int, nargs="+", default=[2, 3])
    args = ap.parse_args()
    return {"boundary-nearest": boundary_nearest, "frequency": frequency, "haff": haff, "bitwise": bitwise, "galilean": galilean, "mixture": mixture, "relax": relax,
            "walls": walls}[args.what](args)


if __name__ == "__main__":
    sys.exit(main())
