#!/usr/bin/python3
"""A peer that goes silent ends the coupled job by itself, with the default watchdog (issue 13).

  silent_peer.py --flow FLOW --lmp LMP --plugin SO --case-dir cases/bubble-column-t1
                 [--only nofix|stop-lammps|stop-flow]

nofix:       a LAMMPS input that loads the plugin but has no fix bubble/couple runs and ends;
             the flow, waiting for a peer, must stop within seconds saying so (not after its
             300 s start-up watchdog).
stop-lammps: SIGSTOP to one LAMMPS rank of a running T1 column (1 flow : 2 LAMMPS ranks). The
stop-flow:   same for the flow's rank. The other program's adaptive watchdog (coupler.h: 100 x
             the slowest answer so far, at least 60 s) must end the job non-zero within 60 s
             plus a margin, with a message that says what it saw.
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time

from t1_runs import ENV, launch_command, program_arguments

FLOOR = 60.0   # coupler.h kAnswerFloor
MARGIN = 30.0  # s: start-up, the abort's spread, a loaded machine


def children(pid, name):
    """pids of the processes named `name` below pid"""
    out = subprocess.run(["ps", "-eo", "pid,ppid,comm"], stdout=subprocess.PIPE, text=True).stdout
    tree = {}
    for line in out.splitlines()[1:]:
        p, pp, comm = line.split(None, 2)
        tree.setdefault(int(pp), []).append((int(p), comm.strip()))
    found, todo = [], [pid]
    while todo:
        for p, comm in tree.get(todo.pop(), []):
            todo.append(p)
            if comm.startswith(name):
                found.append(p)
    return found


def nofix(args, work):
    lmp_in = os.path.join(work, "in.nofix")
    with open(lmp_in, "w") as f:
        f.write("plugin load %s\nunits si\natom_style sphere\nregion box block 0 0.15 0 0.15 0 0.45\n"
                "create_box 1 box\nrun 10\n" % os.path.abspath(args.plugin))
    cmd = launch_command(args, os.path.join(os.path.abspath(args.case_dir), "case-10mm.toml"), work, "1:2", 20,
                         lammps_input=lmp_in)
    t0 = time.time()
    p = subprocess.run(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=400)
    took = time.time() - t0
    log = open(os.path.join(work, "run.log")).read()
    said = "LAMMPS ended its input without coupling" in log
    ok = p.returncode != 0 and said and took < 20
    print("input without fix bubble/couple: exit %d after %.1f s, %s: %s"
          % (p.returncode, took, "the flow said why" if said else "NO MESSAGE", "ok" if ok else "FAIL"))
    if not ok:
        print(log[-2000:])
    return ok


def stop(args, work, who):
    cmd = launch_command(args, os.path.join(os.path.abspath(args.case_dir), "case-10mm.toml"), work, "1:2", 5000,
                         ["output.every=0", "output.progress_every=20"])
    p = subprocess.Popen(cmd, env=ENV, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         start_new_session=True)
    # let it run some exchanges, then stop one process of `who`
    time.sleep(8)
    targets = children(p.pid, "bubbly-flow" if who == "flow" else "lmp")
    if p.poll() is not None or not targets:
        print("stop-%s: the run ended or its processes were not found before the stop" % who)
        p.communicate()
        print(open(os.path.join(work, "run.log")).read()[-2000:])
        return False
    os.kill(targets[-1], signal.SIGSTOP)
    t0 = time.time()
    try:
        p.communicate(timeout=FLOOR + MARGIN + 60)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.communicate()
    took = time.time() - t0
    text = open(os.path.join(work, "run.log")).read()
    other = "LAMMPS" if who == "flow" else "bubbly-flow"
    said = "no answer from %s" % ("bubbly-flow" if who == "flow" else "LAMMPS") in text and "answers so far" in text
    ok = p.returncode not in (None, 0) and said and took < FLOOR + MARGIN
    print("SIGSTOP to a %s rank: the job ended %.1f s later, exit %s; %s's watchdog %s: %s"
          % (who, took, p.returncode, other, "said what it saw" if said else "GAVE NO MESSAGE", "ok" if ok else "FAIL"))
    for line in text.splitlines():
        if "no answer from" in line:
            print("  " + line.strip())
            break
    if not ok:
        print(text[-2500:])
    return ok


def main():
    ap = argparse.ArgumentParser()
    program_arguments(ap)
    ap.add_argument("--only", choices=("nofix", "stop-lammps", "stop-flow"))
    args = ap.parse_args()
    args.flow = os.path.abspath(args.flow)
    ok = True
    with tempfile.TemporaryDirectory() as work:
        if args.only in (None, "nofix"):
            ok = nofix(args, work) and ok
        for who in ("lammps", "flow"):
            if args.only in (None, "stop-" + who):
                ok = stop(args, work, who) and ok
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
