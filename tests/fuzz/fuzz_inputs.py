#!/usr/bin/python3
"""Input fuzzing: generated malformed case files and LAMMPS argument lists must each end with a
clear error, a non-zero exit and within seconds (issue 13).

  fuzz_inputs.py --flow FLOW --lmp LMP --plugin SO --root REPO [--only case|lammps|coupled]

case:    mutations of cases/cavity/case.toml (non-finite and out-of-range numbers, wrong types
         and lengths, missing required keys, typos, broken TOML, a directory, garbage bytes).
         `bubbly-flow --check` must reject each with one 'bubbly-flow: error:' line naming the
         file or the --set and the key; and the run itself must agree with --check: whatever
         --check passes runs (or diverges with its message, or is still running after the
         time limit), whatever it rejects the run rejects with the same message.
lammps:  mutations of the plugin's commands (fix bubble/inject, bubble/forces, bubble/wall,
         dsmc/bubble, bubble/couple, pair dsmc/bubble) in a small LAMMPS input run alone: a
         number made a word, nan or inf, a keyword without its value, an unknown keyword, a
         missing argument. Each must end non-zero with an ERROR naming the style.
coupled: through the launcher (scripts/bubbly run): bad knobs of the T1 column's LAMMPS input,
         inputs that restate the case's time steps otherwise, atoms without radii: both
         programs must end non-zero within seconds with LAMMPS's message, the default watchdog
         (300 s) unused; a knob the input lacks: the launcher's error, naming the knobs.

Every input is printed when it fails, with the command that replays it.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "coupling"))
from t1_runs import launch_command  # noqa: E402  (the launcher every coupled run starts with)

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_mpi_yield_when_idle="1")
LIMIT = 20.0  # s: "within seconds" for one input on this 2-core machine

FAILURES = []


def report(name, ok, detail, replay):
    print("%-58s %s" % (name, "ok" if ok else "FAIL"))
    if not ok:
        FAILURES.append(name)
        print("  " + detail.replace("\n", "\n  "))
        print("  replay: " + replay)


def execute(cmd, cwd, limit=LIMIT):
    t0 = time.time()
    try:
        p = subprocess.run(cmd, cwd=cwd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, errors="replace", timeout=limit)
        return p.returncode, p.stdout, time.time() - t0
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        return None, out, time.time() - t0


# --- case files ------------------------------------------------------------------------------
def case_mutations(base):
    """(name, text) pairs: the cavity case with one thing wrong"""
    lines = base.splitlines()

    def replace(key, value, section=None):
        out, current = [], None
        for ln in lines:
            m = re.match(r"\s*\[([a-z_]+)\]", ln)
            if m:
                current = m.group(1)
            if re.match(r"\s*%s\s*=" % re.escape(key), ln) and (section is None or current == section):
                ln = "%s = %s" % (key, value)
            out.append(ln)
        return "\n".join(out) + "\n"

    def drop(key):
        return "\n".join(ln for ln in lines if not re.match(r"\s*%s\s*=" % re.escape(key), ln)) + "\n"

    muts = []
    for key, section in (("hi", "domain"), ("lo", "domain"), ("dt", "time"), ("density", "fluid"),
                         ("viscosity", "fluid"), ("y_hi_velocity", "boundary"),
                         ("pressure_tolerance", "solver")):
        for bad in ("nan", "inf", "-inf"):
            v = "[%s, 1.0, 1.0]" % bad if key in ("hi", "lo", "y_hi_velocity") else bad
            muts.append(("%s.%s = %s" % (section, key, v), replace(key, v, section)))
    for v in ("[0, 64, 1]", "[-4, 64, 1]", "[64, 64]", "[64, 64, 1, 1]", "[2147483648, 1, 1]",
              "[1073741824, 1073741824, 1073741824]", "[100000, 100000, 100000]", "[64.5, 64, 1]",
              '"64"', "[8, 8, nan]"):
        muts.append(("grid.cells = %s" % v, replace("cells", v, "grid")))
    for key, section, v in (("steps", "time", "-5"), ("steps", "time", "1.5"), ("steps", "time", '"ten"'),
                            ("dt", "time", "0.0"), ("dt", "time", "-1e-3"), ("density", "fluid", "0"),
                            ("viscosity", "fluid", "-1e-3"), ("hi", "domain", "[0.0, 1.0, 1.0]"),
                            ("hi", "domain", "[1.0, 1.0]"), ("hi", "domain", '"one"'),
                            ("scheme", "solver", '"implicit"'), ("x_lo", "boundary", '"wal"'),
                            ("z_lo", "boundary", '"wall"'), ("steady_tolerance", "time", "nan"),
                            ("pressure_tolerance", "solver", "-1")):
        muts.append(("%s.%s = %s" % (section, key, v), replace(key, v, section)))
    for key in ("hi", "cells", "dt"):  # the required ones
        muts.append(("missing %s" % key, drop(key)))
    muts.append(("typo viscosty", base.replace("viscosity =", "viscosty =")))
    muts.append(("unknown section [fluids]", base.replace("[fluid]", "[fluids]")))
    muts.append(("duplicate key", base.replace("[time]\n", "[time]\ndt = 1e-3\n", 1)))
    muts.append(("duplicate section", base + "\n[grid]\ncells = [8, 8, 1]\n"))
    muts.append(("unclosed array", replace("cells", "[64, 64, 1", "grid")))
    muts.append(("unclosed string", replace("scheme", '"projection', "solver")))
    muts.append(("truncated file", base[: len(base) // 3]))
    muts.append(("empty file", ""))
    muts.append(("garbage bytes", "\x00\x01\xff\xfe" * 40))
    muts.append(("output.average_from = nan", base.replace("[output]\n", "[output]\naverage_from = nan\n")))
    muts.append(("output.every = -1", base.replace("[output]\n", "[output]\nevery = -1\n")))
    muts.append(("output.directory = 3", base.replace('directory = "out/cavity"', "directory = 3")))
    muts.append(("coupling.watchdog = inf", base + "\n[coupling]\nwatchdog = inf\n"))
    muts.append(("coupling.watchdog = 0", base + "\n[coupling]\nwatchdog = 0\n"))
    muts.append(("initial.velocity = nan", base + '\n[initial]\ntype = "uniform"\nvelocity = nan\n'))
    return muts


def fuzz_cases(args, work):
    base = open(os.path.join(args.root, "cases", "cavity", "case.toml")).read()
    muts = case_mutations(base)
    # and the command line: a directory as the case, a --set with a line break, a missing file
    print("case files: %d mutations of cases/cavity/case.toml, and 4 command lines" % len(muts))
    # the unmutated case must pass, or every rejection below means nothing
    good = os.path.join(work, "good.toml")
    open(good, "w").write(base)
    code, out, _ = execute([args.flow, "--check", good], work)
    report("(the unmutated case passes --check)", code == 0, out, " ".join([args.flow, "--check", good]))
    runs = [(name, [os.path.join(work, "case%02d.toml" % n)], text) for n, (name, text) in enumerate(muts)]
    runs += [("a directory as the case file", [work], None),
             ("a missing case file", [os.path.join(work, "nothing.toml")], None),
             ("--set with a line break", [good, "--set", "grid.cells=[8,8,1]\ntime.steps=3"], None),
             ("--set without a section", [good, "--set", "cells=[8,8,1]"], None)]
    for name, argv, text in runs:
        if text is not None:
            with open(argv[0], "w", errors="surrogateescape") as f:
                f.write(text)
        check = [args.flow, "--check"] + argv
        code, out, took = execute(check, work)
        errors = [ln for ln in out.splitlines() if ln.startswith("bubbly-flow: error:")]
        clear = len(errors) == 1 and "terminate called" not in out and "Abort" not in out
        ok = code == 2 and clear and took < LIMIT
        detail = "exit %s after %.1f s, output:\n%s" % (code, took, out[-1500:])
        if text is not None:
            detail += "\ninput:\n" + text[:1200]
        # the run must agree with --check (a short run: time.steps is kept unless mutated)
        run = [args.flow] + argv  # its output goes below work, the current directory
        rcode, rout, rtook = execute(run, work)
        if code == 2:
            agree = rcode == 2 and errors and errors[0] in rout
        else:
            agree = rcode is None or rcode == 0 or (rcode == 3 and "diverged" in rout)
        if not agree:
            detail += "\nthe run disagrees with --check: exit %s after %.1f s:\n%s" % (rcode, rtook, rout[-1500:])
        report("case: " + name, ok and agree, detail, " ".join(repr(a) for a in check))
    return len(runs)


# --- LAMMPS argument lists -------------------------------------------------------------------
LAMMPS_BASE = """plugin load {plugin}
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block 0 0.15 0 0.15 0 0.45
create_box 1 box
timestep 5e-4
{pair_style}
{pair_coeff}
neighbor 0.004 bin
{inject}
{forces}
{wall}
{dsmc}
run 20
"""
COMMANDS = {
    "pair_style": "pair_style dsmc/bubble 0.012",
    "pair_coeff": "pair_coeff * * 1.0",
    "inject": "fix sparger all bubble/inject diameter 0.004 density 1.0 square 7 0.00625 0.075 0.075 0.006 "
              "superficial 0.0049 velocity 0 0 0.237 jitter 0.003125 column 0.016 tries 32 every 10 seed 2020 "
              "remove_above 0.44",
    "forces": "fix forces all bubble/forces liquid_density 1000 viscosity 1.002e-3 surface_tension 72.86e-3 "
              "gravity 0 0 -9.81 integrator euler swarm yes couple none",
    "wall": "fix walls all bubble/wall all restitution 0.9",
    "dsmc": "fix dsmc all dsmc/bubble seed 2020 collision seed max_substeps 8",
}
STYLE = {"pair_style": "dsmc/bubble", "pair_coeff": "pair", "inject": "bubble/inject",
         "forces": "bubble/forces", "wall": "bubble/wall", "dsmc": "dsmc/bubble"}


def number(tok):
    try:
        float(tok)
        return tok not in ("*",)
    except ValueError:
        return False


def lammps_mutations():
    """(name, part, command) with one argument of one command wrong"""
    muts = []
    for part, cmd in COMMANDS.items():
        toks = cmd.split()
        first = 2 if part in ("pair_style", "pair_coeff") else 4  # past 'fix ID group style'
        if part == "pair_coeff":
            first = 3
        nums = [i for i in range(first, len(toks)) if number(toks[i])]
        # every number made a word, and a spread of them made nan or inf
        for n, i in enumerate(nums):
            muts.append(("%s: %s -> abc" % (part, toks[i - 1] if i > first else toks[i]), part,
                         " ".join(toks[:i] + ["abc"] + toks[i + 1:])))
            if n % 3 == 0:
                muts.append(("%s: %s -> nan" % (part, toks[i - 1]), part, " ".join(toks[:i] + ["nan"] + toks[i + 1:])))
            if n % 3 == 1:
                muts.append(("%s: %s -> inf" % (part, toks[i - 1]), part, " ".join(toks[:i] + ["inf"] + toks[i + 1:])))
        if part not in ("pair_style", "pair_coeff"):
            muts.append(("%s: unknown keyword" % part, part, cmd + " bogus 1"))
            muts.append(("%s: last keyword without value" % part, part, " ".join(toks[:-1])))
            muts.append(("%s: no arguments" % part, part, " ".join(toks[:4])))
    muts += [("pair_coeff: restitution 1.5", "pair_coeff", "pair_coeff * * 1.5"),
             ("pair_coeff: restitution -0.1", "pair_coeff", "pair_coeff * * -0.1"),
             ("pair_style: Rs 0", "pair_style", "pair_style dsmc/bubble 0"),
             ("pair_style: Rs -0.012", "pair_style", "pair_style dsmc/bubble -0.012"),
             ("inject: diameter -0.004", "inject", COMMANDS["inject"].replace("diameter 0.004", "diameter -0.004")),
             ("inject: square 0 nozzles", "inject", COMMANDS["inject"].replace("square 7", "square 0")),
             ("inject: tries 0", "inject", COMMANDS["inject"].replace("tries 32", "tries 0")),
             ("inject: every 0", "inject", COMMANDS["inject"].replace("every 10", "every 0")),
             ("forces: integrator leapfrog", "forces", COMMANDS["forces"].replace("integrator euler", "integrator leapfrog")),
             ("forces: swarm maybe", "forces", COMMANDS["forces"].replace("swarm yes", "swarm maybe")),
             ("forces: viscosity 0", "forces", COMMANDS["forces"].replace("viscosity 1.002e-3", "viscosity 0")),
             ("forces: couple none without liquid", "forces",
              "fix forces all bubble/forces surface_tension 72.86e-3 couple none"),
             ("wall: restitution 1.2", "wall", COMMANDS["wall"].replace("0.9", "1.2")),
             ("wall: face zmid", "wall", "fix walls all bubble/wall zmid"),
             ("dsmc: collision elastic", "dsmc", COMMANDS["dsmc"].replace("collision seed", "collision elastic")),
             ("dsmc: max_substeps 0", "dsmc", COMMANDS["dsmc"].replace("max_substeps 8", "max_substeps 0")),
             ("couple: without bubbly-flow", "dsmc", COMMANDS["dsmc"] + "\nfix couple all bubble/couple substeps 10"),
             ("couple: substeps 0", "dsmc", COMMANDS["dsmc"] + "\nfix couple all bubble/couple substeps 0"),
             ("couple: selftest perhaps", "dsmc", COMMANDS["dsmc"] + "\nfix couple all bubble/couple substeps 10 selftest perhaps")]
    return muts


def fuzz_lammps(args, work):
    muts = lammps_mutations()
    print("LAMMPS argument lists: %d mutations of the plugin's commands, run alone" % len(muts))
    path = os.path.join(work, "in.good")
    open(path, "w").write(LAMMPS_BASE.format(plugin=os.path.abspath(args.plugin), **COMMANDS))
    code, out, _ = execute([args.lmp, "-in", path, "-log", "none"], work)
    report("(the unmutated input runs)", code == 0, out[-1500:], "%s -in %s" % (args.lmp, path))
    for n, (name, part, cmd) in enumerate(muts):
        parts = dict(COMMANDS)
        parts[part] = cmd
        path = os.path.join(work, "in.%02d" % n)
        text = LAMMPS_BASE.format(plugin=os.path.abspath(args.plugin), **parts)
        open(path, "w").write(text)
        code, out, took = execute([args.lmp, "-in", path, "-log", "none"], work)
        errors = [ln for ln in out.splitlines() if ln.startswith("ERROR")]
        ok = (code not in (None, 0) and len(errors) >= 1 and took < LIMIT and "Segmentation" not in out
              and "terminate called" not in out)
        report("lammps: " + name, ok, "exit %s after %.1f s; output:\n%s\ncommand: %s" % (code, took, out[-1200:], cmd),
               "%s -in %s" % (args.lmp, path))
    return len(muts)


# --- coupled ---------------------------------------------------------------------------------
def fuzz_coupled(args, work):
    """through the launcher, as a user runs them: each must end with LAMMPS's own ERROR (not
    the flow's about a lost peer) well within the limit, or, for what the launcher itself can
    see, with its error before any process starts"""
    case = os.path.join(args.root, "cases", "bubble-column-t1")
    toml = os.path.join(case, "case-10mm.toml")
    text = open(os.path.join(case, "in.column")).read()
    knobs = [("e", "1.5"), ("e", "abc"), ("vs", "-0.0049"), ("vs", "nan"), ("swarm", "maybe"), ("seed", "abc")]
    # the time steps are the case's: an input that states others
    contract = [("timestep 1e-4 stated", text.replace("fix couple all bubble/couple", "timestep 1e-4\nfix couple all bubble/couple")),
                ("substeps 7 stated", text.replace("fix couple all bubble/couple", "fix couple all bubble/couple substeps 7"))]
    print("coupled: %d bad knobs of the T1 column's in.column, %d inputs that restate the case's time steps, "
          "a knob it does not have, and an input without radii, default watchdog" % (len(knobs), len(contract)))
    runs = [("coupled: %s = %s" % (name, value), ["%s=%s" % (name, value)], None) for name, value in knobs]
    for n, (name, body) in enumerate(contract):
        path = os.path.join(work, "in.contract%d" % n)
        open(path, "w").write(body)
        runs.append(("coupled: " + name, [], path))
    # an input whose atoms have no radius: the bubbles' volume cannot be deposited
    lmp_in = os.path.join(work, "in.atomic")
    with open(lmp_in, "w") as f:
        f.write("plugin load ${plugin}\nunits si\natom_style atomic\nboundary f f f\n"
                "region box block 0 0.15 0 0.15 0 0.45\ncreate_box 1 box\n"
                "create_atoms 1 random 20 1234 NULL\nmass 1 1e-6\n"
                "fix couple all bubble/couple\nrun ${bubbly_end}\n")
    runs.append(("coupled: atom_style atomic", [], lmp_in))
    for name, variables, lammps_input in runs:
        cmd = launch_command(args, toml, work, "1:1", 20, variables=variables, lammps_input=lammps_input)
        code, out, took = execute(cmd, work, limit=60)
        log = open(os.path.join(work, "run.log"), errors="replace").read()
        errors = [ln for ln in log.splitlines() if ln.startswith("ERROR")]
        ok = code not in (None, 0) and errors and took < LIMIT
        if "atomic" in name:
            ok = ok and "use atom_style sphere" in log
        if "stated" in name:
            ok = ok and "drop it from the input: fix bubble/couple takes the case's" in log
        report(name, ok, "exit %s after %.1f s; output:\n%s" % (code, took, log[-1500:]), " ".join(cmd))
    # a knob the input does not have: the launcher says so, naming the valid ones
    cmd = launch_command(args, toml, work, "1:1", 20, variables=["dt=0"])
    code, out, took = execute(cmd, work, limit=60)
    ok = code == 2 and "has no knob 'dt'; its knobs:" in out and took < LIMIT
    report("launcher: --var dt=0", ok, "exit %s after %.1f s; output:\n%s" % (code, took, out[-1500:]), " ".join(cmd))
    return len(runs) + 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--flow", required=True)
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--plugin", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--only", choices=("case", "lammps", "coupled"))
    args = ap.parse_args()
    args.flow = os.path.abspath(args.flow)
    args.root = os.path.abspath(args.root)  # the runs start in a scratch directory
    total = 0
    with tempfile.TemporaryDirectory() as work:
        if args.only in (None, "case"):
            total += fuzz_cases(args, work)
        if args.only in (None, "lammps"):
            total += fuzz_lammps(args, work)
        if args.only in (None, "coupled"):
            total += fuzz_coupled(args, work)
    print("%d inputs, %d failed%s" % (total, len(FAILURES), ": " + ", ".join(FAILURES) if FAILURES else ""))
    print("PASS" if not FAILURES else "FAIL")
    return 0 if not FAILURES else 1


if __name__ == "__main__":
    sys.exit(main())
