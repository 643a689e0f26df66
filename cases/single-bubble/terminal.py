#!/usr/bin/python3
"""Reads a single-bubble run (LAMMPS log and the job's output), writes the velocity history as
CSV and prints the terminal velocity (mean v_z over the last 20% of the run) and the coupling
balances: the impulse the liquid received against minus the interphase impulse on the bubble,
and the gas volume on the grid against the bubble's volume.

  terminal.py OUT_DIR                       (scripts/bubbly run cases/single-bubble: its
                                            log.lammps and run.log, writes history.csv there)
  terminal.py log.lammps run.log history.csv
"""
import os
import re
import sys


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from column_report import thermo as history  # noqa: E402  (every thermo row, by column name)


def main():
    if len(sys.argv) == 2:
        log, run, csv = (os.path.join(sys.argv[1], f) for f in ("log.lammps", "run.log", "history.csv"))
    else:
        log, run, csv = sys.argv[1:4]
    rows = history(log)
    with open(csv, "w") as f:
        f.write("time_s,x_m,z_m,vz_m_per_s\n")
        for r in rows:
            f.write("%.6f,%.10g,%.10g,%.10g\n" % (r["Time"], r["v_x"], r["v_z"], r["v_vz"]))
    t_end = rows[-1]["Time"]
    late = [r["v_vz"] for r in rows if r["Time"] >= 0.8 * t_end]
    terminal = sum(late) / len(late)
    print("terminal velocity %.6f m/s (mean over t >= %.3f s; Tomiyama pure-water drag alone: 0.236707)"
          % (terminal, 0.8 * t_end))
    out = open(run).read()
    m = re.search(r"coupling totals: impulse given to the liquid \((\S+), (\S+), (\S+)\) N s; gas volume on the "
                  r"grid (\S+) m\^3", out)
    if m:
        liquid = [float(m.group(i)) for i in (1, 2, 3)]
        bubbles = rows[-1]["f_forces[3]"]
        vol = 3.14159265358979 / 6 * 0.004 ** 3
        print("liquid impulse z %.12e N s, interphase impulse on the bubble z %.12e N s: sum %.2e (relative %.1e)"
              % (liquid[2], bubbles, liquid[2] + bubbles, abs(liquid[2] + bubbles) / abs(bubbles)))
        print("gas volume on the grid %.12e m^3, bubble %.12e m^3: relative difference %.1e"
              % (float(m.group(4)), vol, abs(float(m.group(4)) - vol) / vol))


if __name__ == "__main__":
    main()
