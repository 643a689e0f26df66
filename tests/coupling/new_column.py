#!/usr/bin/python3
"""The column generator (scripts/bubbly new-column, scripts/bubbly_column.py) against the seed and
against the cases made with it.

  new_column.py --flow FLOW --root REPO

1. Every generated case (the seed's columns, the periodic swarm) says in its header the command
   that made it ("Made by:"); run again, it must write the same bytes (case file and in.column),
   so T1, T2 and P1-P3 are instances of the generator and nothing was edited by hand after it.
2. Their numbers against the seed's tables, read from the files (an independent statement of
   what they must be): Table 7 (T1, T2), Table 9 (P2) and Table 11 (T1, P1, P3): size, nozzle
   count and pitch, bubble diameter, superficial velocity, cell size and cell count; the slits a
   third of the wall wide and one (T1) or two (T2) cells high (seed §5.3, Fig. 10).
3. The release velocity: Tomiyama's pure-water drag against buoyancy for a 4 mm bubble, 0.2367
   m/s (the terminal velocity the single-bubble test checks the coupled run against).
4. bubbly-flow --check accepts every generated case (memory estimate included).
5. Bad arguments end with exit 2 and a message naming the option.
6. With --lmp and --plugin: a small column made by the generator (0.06 x 0.06 x 0.18 m, 9
   nozzles) runs coupled through the launcher, and its sparger delivers the gas asked for
   (tests/coupling/sparger.py: Q t / V_b within 0.5%, the gas on the grid = the bubbles').
"""
import argparse
import math
import os
import re
import shlex
import subprocess
import sys
import tempfile
import tomllib

import h5py
import numpy as np

# (directory, case file, the seed's numbers: size m, nozzles, pitch m, diameter m, superficial m/s,
#  cell m, cells or None, slit cells)
SEED = [
    ("bubble-column-t1", "case.toml", (0.15, 0.15, 0.45), 49, 6.25e-3, 4e-3, 0.49e-2, 5e-3, 8.1e4, 1),
    ("bubble-column-t1", "case-10mm.toml", (0.15, 0.15, 0.45), 49, 6.25e-3, 4e-3, 0.49e-2, 10e-3, None, 1),
    ("bubble-column-t2", "case.toml", (0.2, 0.2, 0.6), 625, 8e-3, 4e-3, 1e-2, 5e-3, None, 2),
    ("bubble-column-t2", "case-10mm.toml", (0.2, 0.2, 0.6), 625, 8e-3, 4e-3, 1e-2, 10e-3, None, 1),
    ("bubble-column-p1", "case.toml", (0.45, 0.45, 1.35), 441, 6.25e-3, 4e-3, 1e-2, 5e-3, 2.2e6, 1),
    ("bubble-column-p2", "case.toml", (0.5, 0.5, 2.0), 3844, 8e-3, 4e-3, 1e-2, 5e-3, 4.0e6, 2),
    ("bubble-column-p3", "case.toml", (1.0, 1.0, 10.0), 625, 8e-3, 8e-3, 0.6e-2, 10e-3, 1e7, 1),
]
TOMIYAMA_4MM = 0.236707  # m/s, tests/coupling/single_bubble.py


def made_by(path):
    """the generator's command from a case file's header (its first comment lines; the command
    is the last of them, wrapped at spaces)"""
    header = []
    for line in open(path):
        if not line.startswith("#"):
            break
        header.append(line[1:].strip())
    text = " ".join(header)
    if "Made by: " not in text:
        sys.exit("%s: no 'Made by:' line in its header" % path)
    return shlex.split(text.split("Made by: ", 1)[1])


def sparger(in_column):
    joined = re.sub(r"&\s*\n", " ", open(in_column).read())
    line = next(ln for ln in joined.splitlines() if " bubble/inject " in ln and not ln.lstrip().startswith("#"))
    knobs = dict(re.findall(r"^variable (\w+) index (\S+)", joined, re.M))
    words = re.sub(r"\$\{(\w+)\}", lambda m: knobs.get(m.group(1), m.group(0)), line).split()
    return lambda key, n=1: [float(w) for w in words[words.index(key) + 1:words.index(key) + 1 + n]]


def close(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(abs(a), abs(b))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--flow", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--lmp", help="with --plugin: also run a small generated column coupled")
    ap.add_argument("--plugin")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    launcher = os.path.join(root, "scripts", "bubbly")
    fails = []

    def check(ok, what):
        print("%-4s %s" % ("ok" if ok else "FAIL", what))
        if not ok:
            fails.append(what)

    with tempfile.TemporaryDirectory() as work:
        repo = os.path.join(work, "repo")
        os.makedirs(repo)
        os.symlink(os.path.join(root, "scripts"), os.path.join(repo, "scripts"))
        # 1. every case the generator made (its header says so), made again: the same bytes
        # (a case's variants sit in folders of its own: cases/bubble-column-p1/scaled)
        folders = sorted(os.path.relpath(d, os.path.join(root, "cases"))
                         for d, _, _ in os.walk(os.path.join(root, "cases")))
        for directory in folders:
            for name in sorted(os.listdir(os.path.join(root, "cases", directory))):
                case = os.path.join(root, "cases", directory, name)
                if not name.endswith(".toml") or "Made by: scripts/bubbly new-column" not in open(case).read():
                    continue
                # the recorded command, typed at the root of a checkout whose scripts/ is this one's
                cmd = made_by(case)
                p = subprocess.run(cmd, cwd=repo, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                same = p.returncode == 0 and all(
                    open(os.path.join(repo, "cases", directory, f)).read() ==
                    open(os.path.join(root, "cases", directory, f)).read() for f in (name, "in.column"))
                check(same, "%s/%s: its 'Made by' command writes it again byte for byte%s"
                      % (directory, name, "" if same else ":\n" + p.stdout))
        for directory, name, size, nozzles, pitch, d, vs, cell, count, slit in SEED:
            case = os.path.join(root, "cases", directory, name)
            where = "%s/%s" % (directory, name)
            # 2. against the seed's tables
            c = tomllib.load(open(case, "rb"))
            lo, hi = c["domain"]["lo"], c["domain"]["hi"]
            got = [h - l for h, l in zip(hi, lo)]
            cells = c["grid"]["cells"]
            spacing = [g / n for g, n in zip(got, cells)]
            value = sparger(os.path.join(root, "cases", directory, "in.column"))
            n = int(value("square")[0])
            ok = (all(close(a, b) for a, b in zip(got, size)) and n * n == nozzles and close(value("square", 2)[1], pitch)
                  and close(value("diameter")[0], d) and close(value("superficial")[0], vs)
                  and all(close(s, cell) for s in spacing)
                  and (count is None or abs(cells[0] * cells[1] * cells[2] / count - 1) < 0.05))
            check(ok, "%s: %s m, %d nozzles at %g mm, %g mm bubbles, %g cm/s, %g mm cells (%d) as the seed's tables"
                  % (where, " x ".join("%g" % g for g in got), n * n, 1e3 * value("square", 2)[1],
                     1e3 * value("diameter")[0], 1e2 * value("superficial")[0], 1e3 * spacing[0],
                     cells[0] * cells[1] * cells[2]))
            outlets = c.get("outlet", [])
            ok = len(outlets) == 4 and {o["face"] for o in outlets} == {"x_lo", "x_hi", "y_lo", "y_hi"}
            for o in outlets:
                width = got[1] if o["face"][0] == "x" else got[0]
                # centred on the wall, so within a cell of a third
                ok = ok and abs((o["hi"][0] - o["lo"][0]) / width - 1 / 3) < 1 / cells[0]
                ok = ok and close(o["lo"][0] + o["hi"][0], width)
                ok = ok and close(o["hi"][1] - o["lo"][1], slit * spacing[2]) and close(o["hi"][1], got[2])
            check(ok, "%s: four slits a third of the wall wide (to a cell) and %d cell(s) high at the top" % (where, slit))
            # 4. bubbly-flow accepts it
            p = subprocess.run([args.flow, "--check", case], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 0, "%s: bubbly-flow --check passes%s" % (where, "" if p.returncode == 0 else ":\n" + p.stdout))
        # 3. the release velocity
        sys.path.insert(0, os.path.join(root, "scripts"))
        import bubbly_column
        u = bubbly_column.terminal_velocity(4e-3)
        check(abs(u / TOMIYAMA_4MM - 1) < 1e-4, "terminal velocity of a 4 mm bubble %.6f m/s (Tomiyama: %.6f)" % (u, TOMIYAMA_4MM))
        t1 = sparger(os.path.join(root, "cases", "bubble-column-t1", "in.column"))
        check(close(t1("velocity", 3)[2], round(u, 3)), "T1 releases its bubbles at %.3f m/s" % t1("velocity", 3)[2])
        # 5. bad arguments
        base = ["new-column", os.path.join(work, "bad"), "--size", "0.15x0.15x0.45", "--cells", "15x15x45",
                "--nozzles", "7x7", "--pitch", "0.00625", "--bubble-diameter", "0.004", "--superficial", "0.0049"]
        bad = [(["--nozzles", "30x30"], "wider than the column"), (["--size", "0.15x0.15"], "--size 0.15x0.15"),
               (["--pitch", "0.003"], "below the bubble diameter"), (["--cells", "15x15x2"], "at least 3"),
               (["--nozzles", "7x6"], "expected N or NxN"), (["--time", "20.001"], "whole number of flow steps"),
               (["--slit-cells", "0"], "--slit-cells 0")]
        def changed(argv, change):
            # the generator's arguments with these options replaced or added
            argv = list(argv)
            for i in range(0, len(change), 2):
                if change[i] in argv:
                    argv[argv.index(change[i]) + 1] = change[i + 1]
                else:
                    argv += change[i:i + 2]
            return argv

        for change, message in bad:
            argv = changed(base, change)
            p = subprocess.run([launcher] + argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 2 and message in p.stdout and "bubbly: error: new-column:" in p.stdout,
                  "%s: exit %d, '%s'" % (" ".join(change), p.returncode, p.stdout.strip()))
        # the plume warning: P1's sparger (8.5 % of the bottom) at the default step, and not at
        # the step its case uses, nor for a sparger over the whole bottom (P2's pitch)
        plume = ["new-column", os.path.join(work, "plume"), "--size", "0.45x0.45x0.45", "--cell-size", "0.01",
                 "--nozzles", "21x21", "--pitch", "0.00625", "--bubble-diameter", "0.004", "--superficial", "0.01",
                 "--force"]
        warned = []
        for extra in ([], ["--dt", "0.0025"], ["--nozzles", "56x56", "--pitch", "0.008"]):
            argv = changed(plume, extra)
            p = subprocess.run([launcher] + argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            warned.append(p.returncode == 0 and "warning: the sparger covers part of the bottom" in p.stdout)
        check(warned == [True, False, False], "the plume warning: P1's sparger at dt 5 ms %s, at 2.5 ms %s, a full "
              "sparger %s" % tuple("warned" if w else "quiet" for w in warned))
        # the gas-flux rule: T2's full sparger implicit from a drift-flux hold-up of 25 % (3.5
        # cm/s: 26.5 %; 3 cm/s: 21.1 %, where the periodic swarm ran stable lagged; the hold-up
        # an independent bisection of eps v_slip(eps) = v_s here), P1's plume lagged at any flow
        t2 = ["new-column", os.path.join(work, "dense"), "--size", "0.2x0.2x0.6", "--cell-size", "0.01",
              "--nozzles", "25x25", "--pitch", "0.008", "--bubble-diameter", "0.004", "--force"]

        def swarm_holdup(vs, d=0.004):
            lo, hi = 0.0, 0.5
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if mid * bubbly_column.terminal_velocity(d, mid) < vs else (lo, mid)
            return 0.5 * (lo + hi)

        # and with the flux the rest of the dense-column rule: half the flow step (the bubble step
        # kept), in.column's dense sparger (tries 128, overlap 0.05, 0.2 from 40 %) and implicit drag
        flux, knobs = [], []
        for cmd in (t2 + ["--superficial", "0.03"], t2 + ["--superficial", "0.035"],
                    t2 + ["--superficial", "0.05"], changed(plume, ["--superficial", "0.05", "--dt", "0.0025"])):
            p = subprocess.run([launcher] + cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            toml = tomllib.load(open(os.path.join(cmd[1], "case.toml"), "rb")) if p.returncode == 0 else {}
            flux.append(toml.get("coupling", {}).get("gas_flux", "lagged") if toml else "failed")
            given = dict(re.findall(r"^variable (\w+) index (\S+)", open(os.path.join(cmd[1], "in.column")).read(), re.M)) \
                if toml else {}
            knobs.append((toml["time"]["dt"], toml["time"]["dt"] / toml["coupling"]["substeps"],
                          given.get("tries"), given.get("overlap"), given.get("integrator")) if toml else None)
        eps = [swarm_holdup(v) for v in (0.03, 0.035)]
        check(flux == ["lagged", "implicit", "implicit", "lagged"] and eps[0] < 0.25 <= eps[1],
              "the gas-flux rule: a full sparger at 3 / 3.5 / 5 cm/s (drift-flux hold-up %.1f / %.1f %%) %s, "
              "P1's plume at 5 cm/s %s" % (100 * eps[0], 100 * eps[1], " / ".join(flux[:3]), flux[3]))
        want = [(0.005, 0.0005, "32", "0", "euler"), (0.0025, 0.0005, "128", "0.05", "implicit"),
                (0.0025, 0.0005, "128", "0.2", "implicit"), (0.0025, 0.00025, "32", "0", "euler")]
        check(all(k is not None and close(k[0], w[0]) and close(k[1], w[1]) and k[2:] == w[2:]
                  for k, w in zip(knobs, want)),
              "the dense-column rule: (flow step, bubble step, tries, overlap, integrator) %s" % knobs)
        # an existing case that differs is kept
        first = subprocess.run([launcher] + base, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        argv = list(base)
        argv[argv.index("--nozzles") + 1] = "5"
        p = subprocess.run([launcher] + argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        check(first.returncode == 0 and p.returncode == 2 and "exists and differs; --force replaces it" in p.stdout,
              "a second column into the same directory without --force: refused")
        # 6. a generated column runs
        if args.lmp:
            small = os.path.join(work, "small")
            p = subprocess.run([launcher, "new-column", small, "--size", "0.06x0.06x0.18", "--cell-size", "0.01",
                                "--nozzles", "3", "--pitch", "0.01", "--bubble-diameter", "0.004",
                                "--superficial", "0.004", "--time", "1"], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 0, "a small column made: %s" % p.stdout.strip().splitlines()[0])
            here = os.path.dirname(os.path.abspath(__file__))
            p = subprocess.run([sys.executable, os.path.join(here, "sparger.py"), "--flow", args.flow, "--lmp", args.lmp,
                                "--plugin", args.plugin, "--case-dir", small, "--toml", "case.toml", "--steps", "200"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            print(p.stdout.rstrip())
            check(p.returncode == 0, "the small generated column runs coupled and delivers its gas")
            # 8. the same job for a cluster: a SLURM batch script with A + B tasks and the MPMD
            # line without oversubscription; a bad time limit refused before anything is written
            job = os.path.join(work, "small.slurm")
            p = subprocess.run([launcher, "run", small, "--layout", "2:3", "--slurm", job, "--walltime", "2:00:00",
                                "--no-build", "--flow", args.flow, "--lmp", args.lmp, "--plugin", args.plugin],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            text = open(job).read() if os.path.exists(job) else ""
            mpmd = [ln for ln in text.splitlines() if ln.startswith("mpirun ")]
            check(p.returncode == 0 and "#SBATCH --ntasks=5" in text and "#SBATCH --time=2:00:00" in text
                  and len(mpmd) == 1 and " -np 2 " in mpmd[0] and " : -np 3 " in mpmd[0]
                  and "--oversubscribe" not in mpmd[0],
                  "--slurm: a batch script of 5 tasks with the 2 : 3 MPMD line (%s)" % (mpmd[0][:60] if mpmd else "none"))
            p = subprocess.run([launcher, "run", small, "--slurm", job + "2", "--walltime", "2h", "--no-build",
                                "--flow", args.flow, "--lmp", args.lmp, "--plugin", args.plugin],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            check(p.returncode == 2 and "--walltime 2h: expected H:MM:SS" in p.stdout and not os.path.exists(job + "2"),
                  "--slurm with --walltime 2h: refused, nothing written")
            # 7. its warm start: bubbles on a jittered lattice at the gas fraction asked for, none
            # overlapping, their gas the flow's initial liquid fraction (no outflow burst: it runs)
            warm_out = os.path.join(work, "warm")
            env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
            p = subprocess.run([launcher, "run", os.path.join(small, "case.toml"), "--steps", "20", "--var", "warm=0.1",
                                "--set", "output.every=20", "--out", warm_out, "--layout", "1:2", "--no-build",
                                "--no-post", "--quiet", "--flow", args.flow, "--lmp", args.lmp, "--plugin", args.plugin],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
            a = (math.pi / 6 * 0.004 ** 3 / 0.1) ** (1.0 / 3.0)
            # the rows at x = (k + 1/2) a, y = (l + 1/2) a inside the seeded block (in.column:
            # d .. L - d, from the top of the release zone to the removal height), each with its
            # bubbles at z = (n + f) a, f = (5 (4 (k mod 4) + l mod 4) mod 16) / 16
            (x0, x1), (y0, y1), (z0, z1) = (0.004, 0.056), (0.004, 0.056), (0.022, 0.17)
            expect = sum(1 for k in range(40) for l in range(40) for n in range(60)
                         if x0 <= (k + 0.5) * a <= x1 and y0 <= (l + 0.5) * a <= y1
                         and z0 <= (n + (5 * (4 * (k % 4) + l % 4) % 16) / 16) * a <= z1)
            with h5py.File(os.path.join(warm_out, "fields", "bubbles_000000.h5"), "r") as b:
                x = np.array(b["position"])
            gap = min(float(np.min(np.linalg.norm(x[n + 1:] - x[n], axis=1))) for n in range(len(x) - 1))
            log = open(os.path.join(warm_out, "run.log")).read() if os.path.exists(os.path.join(warm_out, "run.log")) else ""
            check(p.returncode == 0 and len(x) == expect and gap >= 0.004 and "warm start: the %d bubbles" % expect in log,
                  "warm start at gas fraction 0.1: %d bubbles at t = 0 (the lattice holds %d), closest pair %.2f mm "
                  "apart (d = 4 mm), taken as the initial liquid fraction, 20 steps run" % (len(x), expect, 1e3 * gap))
    print("FAIL: %d check(s)" % len(fails) if fails else "PASS")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
