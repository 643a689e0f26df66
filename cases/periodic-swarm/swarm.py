#!/usr/bin/python3
"""The swarm drag of a homogeneous bubble swarm (cases/periodic-swarm): the bubbles' mean slip
against the liquid (fix bubble/forces f_ID[6]) at the swarm's gas fraction (the gas on the grid
over the box, v_holdup), over t >= T, beside the slip that balances buoyancy in the mixture's
pressure gradient against Tomiyama's drag with Roghair et al.'s swarm factor (seed Table 2;
scripts/bubbly_column.py terminal_velocity), and a lone bubble's slip.

  swarm.py OUT_DIR [--from T] [--tolerance TOL]   (exit 1 when |slip / balance - 1| > TOL)
"""
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from bubbly_column import terminal_velocity  # noqa: E402
from column_report import Column, thermo  # noqa: E402


def main():
    out = sys.argv[1]
    rows = thermo(os.path.join(out, "log.lammps"))
    end = rows[-1]["Time"]
    start = float(sys.argv[sys.argv.index("--from") + 1]) if "--from" in sys.argv else 0.5 * end
    late = [r for r in rows if r["Time"] >= start]
    holdup = statistics.mean(r["v_holdup"] for r in late)
    slip = statistics.mean(r["f_forces[6]"] for r in late)
    spread = statistics.pstdev(r["f_forces[6]"] for r in late)
    d = Column(out).diameter
    balance = terminal_velocity(d, holdup)
    print("swarm of %.0f bubbles of %g mm over %.2f-%.2f s: gas fraction %.4f, mean slip %.4f m/s (spread %.4f)"
          % (statistics.mean(r["Atoms"] for r in late), 1e3 * d, start, end, holdup, slip, spread))
    print("the balance with Roghair's swarm factor in the mixture's pressure gradient: %.4f m/s (slip / it = %.4f); "
          "a lone bubble: %.4f m/s" % (balance, slip / balance, terminal_velocity(d)))
    if "--tolerance" in sys.argv:
        tol = float(sys.argv[sys.argv.index("--tolerance") + 1])
        ok = abs(slip / balance - 1) <= tol
        print("%s: within %g of the balance" % ("ok" if ok else "FAIL", tol))
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
