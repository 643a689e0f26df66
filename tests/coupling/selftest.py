#!/usr/bin/python3
"""Coupled self-test of bubbly-flow and LAMMPS (fix bubble/couple) for any A:B layout.

The flow fills its outgoing cell fields with an analytic function of (component, i, j, k, step);
fix bubble/couple checks every value it receives exactly. Every atom deposits (1, id/2^20, its
cell's code, v_x) into its cell; the flow checks the atom count and id sum every step exactly,
that each cell holds only deposits of atoms inside it, and prints a checksum of all deposits,
which must match the stored reference bitwise for every layout.

Fault modes make the job fail on purpose; the run must then end non-zero within the time limit
and print the expected message.
"""
import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "reference", "selftest.ref")
LAUNCHER = os.path.join(os.path.dirname(os.path.dirname(HERE)), "scripts", "bubbly")

BOX_HI = (1.0, 1.2, 0.9)
CELLS = (12, 10, 9)
SUBSTEPS = 4
DT_BUB = 1.0e-3


def write_atoms(path, n, seed, box_hi):
    # a crowded corner, so that 'balance' has something to move; speeds of a few m/s, so that
    # atoms cross many sub-domain boundaries during the run
    rng = random.Random(seed)
    with open(path, "w") as f:
        f.write("bubbly coupling self-test atoms\n\n%d atoms\n1 atom types\n\n" % n)
        for d, name in enumerate("xyz"):
            f.write("0.0 %.17g %slo %shi\n" % (box_hi[d], name, name))
        f.write("\nAtoms # atomic\n\n")
        vel = []
        for i in range(1, n + 1):
            pos = [box_hi[d] * (0.02 + 0.96 * rng.random() ** 2) for d in range(3)]
            f.write("%d 1 %.17g %.17g %.17g\n" % (i, *pos))
            vel.append([rng.uniform(-3.0, 3.0) for _ in range(3)])
        f.write("\nVelocities\n\n")
        for i, v in enumerate(vel, start=1):
            f.write("%d %.17g %.17g %.17g\n" % (i, *v))


def write_case(path, atoms, steps, abort_at, dt_flow, watchdog, periodic=""):
    faces = "".join('%s_lo = "periodic"\n%s_hi = "periodic"\n' % (a, a) for a in periodic)
    with open(path, "w") as f:
        f.write(f"""# coupling self-test case, written by tests/coupling/selftest.py
[domain]
lo = [0.0, 0.0, 0.0]
hi = [{BOX_HI[0]}, {BOX_HI[1]}, {BOX_HI[2]}]

[grid]
cells = [{CELLS[0]}, {CELLS[1]}, {CELLS[2]}]

[time]
dt = {dt_flow!r}
steps = {steps}

[boundary]
{faces}
[launch]
lammps = "in.selftest"

[coupling]
substeps = {SUBSTEPS}
halo = 1
{"" if watchdog is None else "watchdog = %r" % watchdog}

[selftest]
enabled = true
atoms = {atoms}
abort_at_step = {abort_at}
""")


def write_lammps_input(path, plugin, style, balance, steps, dt_bub, fault, watchdog, periodic=""):
    boundary = " ".join("p" if a in periodic else "f" for a in "xyz")
    walls = " ".join("%slo EDGE %shi EDGE" % (a, a) for a in "xyz" if a not in periodic)
    total = steps * SUBSTEPS
    half = (steps // 2) * SUBSTEPS
    if balance == "fix":
        how = "shift xyz 10 1.0" if style == "brick" else "rcb"
        bal_fix = f"fix bal all balance {2 * SUBSTEPS} 1.0 {how}"
    else:
        bal_fix = ""
    if balance == "command":
        how = "shift xyz 10 1.0" if style == "brick" else "rcb"
        runs = f"run {half}\nbalance 1.0 {how}\nrun {total - half}"
    elif fault == "lammps-error":
        runs = f"run {half}\nfix broken all no/such/style\nrun {total - half}"
    elif fault == "lammps-error-end":  # after the last exchange, while the flow ends
        runs = f"run {total}\nfix broken all no/such/style"
    elif fault == "lammps-short":
        runs = f"run {half}"
    elif fault == "flow-short":
        runs = f"run {total + 2 * SUBSTEPS}"
    elif fault == "lammps-stall":  # a peer that stops answering without an error
        runs = f"run {half}\nshell sleep 120\nrun {total - half}"
    else:
        runs = f"run {total}"
    second = f"fix cpl2 all bubble/couple substeps {SUBSTEPS} selftest yes\n" if fault == "two-couplings" else ""
    # before the coupling starts: an error in the set-up, before fix bubble/couple exists
    early = "velocity all create no-such-temperature 1\n" if fault == "lammps-error-start" else ""
    with open(path, "w") as f:
        f.write(f"""# coupling self-test, written by tests/coupling/selftest.py
variable plugin index {plugin}
plugin load ${{plugin}}
units si
atom_style atomic
atom_modify map array
boundary {boundary}
comm_style {style}
read_data atoms.data
mass 1 1.0e-6
neighbor 0.05 bin
neigh_modify every 1 delay 0 check yes
timestep {dt_bub!r}
{early}fix move all nve
{"fix walls all wall/reflect " + walls if walls else ""}
{bal_fix}
fix cpl all bubble/couple substeps {SUBSTEPS} selftest yes{"" if watchdog is None else " watchdog %r" % watchdog}
{second}thermo_style custom step atoms f_cpl[1] f_cpl[2]
thermo {SUBSTEPS * 4}
{runs}
print "selftest: LAMMPS checked $(f_cpl[3]:%.0f) field values exactly; map rebuilt $(f_cpl[2]:%.0f) time(s)"
""")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--flow", required=True, help="path of bubbly-flow")
    ap.add_argument("--lmp", required=True, help="path of the LAMMPS executable")
    ap.add_argument("--plugin", required=True, help="path of bubblyplugin.so")
    ap.add_argument("-A", "--flow-ranks", type=int, default=1)
    ap.add_argument("-B", "--lammps-ranks", type=int, default=1)
    ap.add_argument("--style", choices=["brick", "tiled"], default="brick")
    ap.add_argument("--balance", choices=["none", "command", "fix"], default="none")
    ap.add_argument("--atoms", type=int, default=400)
    ap.add_argument("--periodic", default="", help="periodic axes of the grid and the box, e.g. xy")
    ap.add_argument("--steps", type=int, default=24)
    ap.add_argument("--fault", choices=["none", "domain", "dt", "lammps-error", "flow-abort", "lammps-short",
                                        "flow-short", "lammps-stall", "two-couplings", "lammps-error-start",
                                        "lammps-error-end", "flow-abort-first", "flow-abort-last"],
                    default="none")
    ap.add_argument("--color-flag", choices=["-m", "-mpicolor"], default="-m",
                    help="how LAMMPS is told its colour (the set-up patches LAMMPS to accept -mpicolor)")
    ap.add_argument("--time-limit", type=float, default=30.0, help="seconds the job may take (default 30)")
    ap.add_argument("--regenerate", action="store_true", help="rewrite the reference checksum from this run")
    ap.add_argument("--keep", action="store_true", help="keep the run directory")
    args = ap.parse_args()

    work = tempfile.mkdtemp(prefix="bubbly-selftest-")
    box_hi = list(BOX_HI)
    dt_bub = DT_BUB
    abort_at = -1
    if args.fault == "domain":
        box_hi[2] = 1.0
    if args.fault == "dt":
        dt_bub = 2.0e-3
    abort_at = {"flow-abort": args.steps // 2, "flow-abort-first": 0,
                "flow-abort-last": args.steps - 1}.get(args.fault, -1)
    # every error must end the job at once with the default watchdog (300 s at start-up,
    # adaptive after), not when it fires; the stall tests a stated one
    watchdog = 5.0 if args.fault == "lammps-stall" else None
    write_atoms(os.path.join(work, "atoms.data"), args.atoms, 2026, box_hi)
    write_case(os.path.join(work, "case.toml"), args.atoms, args.steps, abort_at, SUBSTEPS * DT_BUB, watchdog,
               args.periodic)
    write_lammps_input(os.path.join(work, "in.selftest"), os.path.abspath(args.plugin), args.style,
                       args.balance, args.steps, dt_bub, args.fault, watchdog, args.periodic)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_mpi_yield_when_idle="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    if args.color_flag == "-m":
        # as a user runs it: the launcher, which reads the case's [launch] and adds the plugin
        cmd = [LAUNCHER, "run", os.path.join(work, "case.toml"), "--out", work,
               "--layout", "%d:%d" % (args.flow_ranks, args.lammps_ranks), "--no-build", "--no-post", "--quiet",
               "--flow", os.path.abspath(args.flow), "--lmp", os.path.abspath(args.lmp),
               "--plugin", os.path.abspath(args.plugin)]
    else:
        # LAMMPS's long colour flag (our set-up's patch): the one job built here by hand
        cmd = ["mpirun", "--oversubscribe", "-np", str(args.flow_ranks), os.path.abspath(args.flow), "case.toml",
               ":", "-np", str(args.lammps_ranks), os.path.abspath(args.lmp), args.color_flag, "1",
               "-in", "in.selftest", "-var", "plugin", os.path.abspath(args.plugin), "-log", "none"]
    print("layout %d:%d, LAMMPS %s, balance %s, fault %s" % (args.flow_ranks, args.lammps_ranks, args.style,
                                                           args.balance, args.fault))
    print("run:", " ".join(cmd), "(in %s)" % work)
    sys.stdout.flush()
    start = time.time()
    proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=args.time_limit + 30)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        hung = True
    elapsed = time.time() - start
    if args.color_flag == "-m" and os.path.exists(os.path.join(work, "run.log")):
        out = open(os.path.join(work, "run.log"), errors="replace").read()  # both programs' output
    print(out)
    print("exit code %s after %.1f s" % (proc.returncode, elapsed))
    failures = []
    if hung:
        failures.append("the job hung and was killed after %.0f s" % elapsed)

    if args.fault == "none":
        if proc.returncode != 0:
            failures.append("exit code %d" % proc.returncode)
        m = re.search(r"selftest: deposit checksum ([0-9a-f]{16})", out)
        checked = re.search(r"selftest: LAMMPS checked (\d+) field values exactly; map rebuilt (\d+)", out)
        if not m:
            failures.append("the flow printed no deposit checksum")
        if not checked or int(checked.group(1)) == 0:
            failures.append("LAMMPS checked no field values")
        if args.balance != "none" and checked and int(checked.group(2)) == 0:
            failures.append("balance did not move the LAMMPS sub-domains (no map rebuild); the test proves nothing")
        if m:
            key = "atoms=%d steps=%d" % (args.atoms, args.steps) + (" periodic=" + args.periodic if args.periodic else "")
            if args.regenerate:
                # this key's line, the others kept
                os.makedirs(os.path.dirname(REFERENCE), exist_ok=True)
                lines = open(REFERENCE).read().splitlines() if os.path.exists(REFERENCE) else []
                lines = [ln for ln in lines if not ln.startswith("#") and not ln.startswith(key + " ")]
                with open(REFERENCE, "w") as f:
                    f.write("# bubbly coupling self-test: deposit checksums, each generated on layout 1:1 by\n"
                            "# tests/coupling/selftest.py --regenerate [--periodic AXES]; every layout must\n"
                            "# match its line bitwise\n")
                    f.write("".join(ln + "\n" for ln in sorted(lines + ["%s %s" % (key, m.group(1))])))
                print("reference line written:", REFERENCE, key)
            else:
                ref = None
                with open(REFERENCE) as f:
                    for line in f:
                        if line.rsplit(" ", 1)[0] == key:
                            ref = line.split()[-1]
                if ref is None:
                    failures.append("no reference for %s in %s (run with --regenerate)" % (key, REFERENCE))
                elif ref != m.group(1):
                    failures.append("deposit checksum %s differs from the reference %s" % (m.group(1), ref))
                else:
                    print("deposit checksum %s matches the reference bitwise" % ref)
    else:
        expect = {
            # Both programs print the mismatch before either ends the job (they meet once more
            # after printing); LAMMPS's own "ERROR: fix bubble/couple" line that follows may be cut
            # off by the other side's MPI_Abort, so it is not required.
            "domain": [r"bubbly-flow: coupling handshake failed", r"LAMMPS: coupling handshake failed",
                       r"domain: bubbly-flow has lo = .*hi = \(1, 1\.2, 0\.9\).*"
                       r"LAMMPS has lo = .*hi = \(1, 1\.2, 1\)"],
            "dt": [r"bubbly-flow: coupling handshake failed", r"LAMMPS: coupling handshake failed",
                   r"time steps: dt_flow = N_i dt_bub must hold; bubbly-flow has dt_flow = 0.004 s .*"
                   r"LAMMPS needs timestep 0.001 s; LAMMPS has timestep 0.002 s"],
            "lammps-error": [r"ERROR: Unrecognized fix style 'no/such/style'"],
            "flow-abort": [r"bubbly-flow: error on rank \d+: self-test: injected flow failure at step"],
            "flow-abort-first": [r"bubbly-flow: error on rank \d+: self-test: injected flow failure at step 0 "],
            "flow-abort-last": [r"bubbly-flow: error on rank \d+: self-test: injected flow failure at step 23 "],
            "lammps-error-start": [r"ERROR: .*velocity"],
            "lammps-error-end": [r"ERROR: Unrecognized fix style 'no/such/style'"],
            "lammps-short": [r"bubbly-flow: error on rank \d+: LAMMPS ended after 12 flow steps, but the case has 24"],
            "flow-short": [r"ERROR: Fix bubble/couple: bubbly-flow has finished after 24 flow steps, but this LAMMPS run"],
            "lammps-stall": [r"bubbly-flow: error on rank \d+: bubbly-flow rank \d+: no answer from LAMMPS for 5 s"],
            "two-couplings": [r"ERROR: Fix bubble/couple cpl2: fix cpl is a bubble/couple too"],
        }[args.fault]
        if proc.returncode == 0:
            failures.append("the job exited 0 although it should have failed")
        for pat in expect:
            if not re.search(pat, out):
                failures.append("missing message /%s/" % pat)
        if elapsed > args.time_limit:
            failures.append("took %.1f s, more than %.0f s" % (elapsed, args.time_limit))
    if failures:
        print("FAIL: " + "; ".join(failures))
        print("run directory kept:", work)
        return 1
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
