#!/usr/bin/python3
"""The report of a bubble-column run (scripts/bubbly run of a column from scripts/bubbly
new-column, or T1's cases/bubble-column-t1/plot.py with the seed's references): the gas hold-up
over time from the flow's progress lines, the time-averaged axial liquid velocity along x at
z = 0.56 H, y = 0.5 D from the last field file that holds the running averages, and the
residence-time budget of the bubbles from the LAMMPS log (delivered per second x mean time in
the column = mean count). The column's size comes from the field files, the bubble size from
the bubbles' series beside them.

  column_report.py OUT_DIR [--from T]   writes OUT_DIR/axial_velocity.png, holdup.png (+ CSV)
                                        and prints figures (means over t >= T, default half the run)
"""
import glob
import os
import re
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bubbly_column import terminal_velocity  # noqa: E402


class Column:
    """the run's column: size from its field files, bubble diameter from its bubbles' series"""

    def __init__(self, out):
        self.files = sorted(glob.glob(os.path.join(out, "fields", "fields_*.h5")))
        if not self.files:
            sys.exit("column_report: no field files in %s" % os.path.join(out, "fields"))
        with h5py.File(self.files[-1], "r") as h:
            shape = h["w"].shape[::-1]  # (x, y, z)
            self.L, self.D, self.H = (float(n * s) for n, s in zip(shape, h.attrs["spacing"]))
        self.volume = self.L * self.D * self.H
        self.diameter = None
        for path in sorted(glob.glob(os.path.join(out, "fields", "bubbles_*.h5")), reverse=True):
            with h5py.File(path, "r") as b:
                if len(b["diameter"]):
                    self.diameter = float(np.max(b["diameter"]))
                    break
        self.bubble_volume = None if self.diameter is None else np.pi / 6 * self.diameter ** 3


def thermo(path):
    """every thermo row of a LAMMPS log whose columns start with Step and Time, as a dict by
    column name (the runs one after another)"""
    rows, names = [], None
    for line in open(path):
        words = line.split()
        if words[:2] == ["Step", "Time"]:
            names = words
            continue
        if names and len(words) == len(names):
            try:
                rows.append(dict(zip(names, map(float, words))))
            except ValueError:
                names = None
        elif names and words[:1] == ["Loop"]:
            names = None
    return rows


def resumed_logs(out, name):
    """the log `name` of the run in out and, oldest first before it, those of the runs it resumed
    (scripts/bubbly run --resume keeps them as NAME.before-resume, NAME.before-resume-2, ...)"""
    older, n = [], 1
    while True:
        path = os.path.join(out, name + (".before-resume" if n == 1 else ".before-resume-%d" % n))
        if not os.path.exists(path):
            break
        older.append(path)
        n += 1
    current = os.path.join(out, name)
    return older + ([current] if os.path.exists(current) else [])


def spliced(pieces):
    """one series from the (restart time, rows) of logs written one after another, each run
    resumed from a checkpoint of the one before: a resumed log replaces the rows after its
    restart time (restart None: its first row's time). At the restart time itself the earlier
    log's row stays, the checkpoint's state complete (a resumed LAMMPS's first thermo row is
    its set-up, before the fixes have stepped). Rows are tuples, the time first."""
    rows = []
    for restart, piece in pieces:
        if not piece:
            continue
        restart = piece[0][0] if restart is None else restart
        rows = [r for r in rows if r[0] <= restart + 1e-9]
        have = bool(rows) and abs(rows[-1][0] - restart) <= 1e-9
        rows += [r for r in piece if r[0] > restart + 1e-9 or not have]
    return rows


def progress_series(out):
    """(t, gas volume on the grid in m^3) from the flow's progress lines of the run in out and of
    the runs it resumed"""
    pieces = []
    for path in resumed_logs(out, "run.log"):
        start, rows = None, []
        for line in open(path):
            m = re.match(r"restarted from .* at step \d+, t = (\S+) s", line)
            if m:
                start = float(m.group(1))
            m = re.match(r"step \d+/\d+\s+t = (\S+) s .* gas (\S+) m\^3", line)
            if m:
                rows.append((float(m.group(1)), float(m.group(2))))
        pieces.append((start, rows))
    return spliced(pieces)


def column_thermo(out):
    """lammps_thermo of the run in out and of the runs it resumed, spliced"""
    return spliced((None, lammps_thermo(path)) for path in resumed_logs(out, "log.lammps"))


def lammps_thermo(path):
    """(time, atoms, inserted, rise, liquid, slip) rows of in.column's thermo output (nan for a
    column the log does not have)."""
    nan = float("nan")
    # the mean rise velocity, and (fix bubble/forces) the liquid's at the bubbles and slip
    return [(r["Time"], r["Atoms"], r["f_sparger[1]"], r.get("c_rise", nan), r.get("f_forces[5]", nan),
             r.get("f_forces[6]", nan)) for r in thermo(path) if "Atoms" in r]


def budget(out, start, seed_bubbles=None, diameter=None):
    """Residence-time budget over t >= start: bubbles delivered per second (the slope of the
    inserted count), their mean number in the column and the mean time each spends there."""
    if not os.path.exists(os.path.join(out, "log.lammps")):
        return
    rows = [r for r in column_thermo(out) if r[0] >= start]
    if len(rows) < 2:
        return
    t0, in0 = rows[0][0], rows[0][2]
    t1, in1 = rows[-1][0], rows[-1][2]
    rate = (in1 - in0) / (t1 - t0)
    count = np.mean([r[1] for r in rows])
    rise, liquid, slip = (np.mean([r[c] for r in rows]) for c in (3, 4, 5))
    seed = "" if seed_bubbles is None else " (seed Table 11: %.0f, which needs %.2f s)" % (
        seed_bubbles, seed_bubbles / rate)
    print("budget over %.1f-%.1f s: %.1f bubbles/s delivered x %.3f s mean residence = %.0f bubbles"
          "%s; mean bubble rise velocity %.3f m/s" % (t0, t1, rate, count / rate, count, seed, rise))
    # in a steady column the number-weighted mean rise velocity is the rise height over the
    # mean residence, so the count splits into what the liquid carries and the bubbles' slip
    if not np.isnan(slip) and diameter:
        print("  rise velocity %.3f m/s = liquid at the bubbles %.3f + slip %.3f m/s (a lone %.3g mm "
              "bubble slips at %.3f m/s)" % (liquid + slip, liquid, slip, 1e3 * diameter,
                                            terminal_velocity(diameter)))


def report(out, start=None, name="column", seed_bubbles=None, seed_peak=None):
    """the plots and figures of the run in out; seed_bubbles (Table 11's <N_b>) and seed_peak
    (Fig. 11's peak range, m/s) add the seed's values where the column is one of its cases"""
    col = Column(out)
    L, D, H = col.L, col.D, col.H
    # hold-up: gas volume on the grid over the column volume, from the progress lines
    series = progress_series(out)
    times = [t for t, _ in series]
    holdup = [gas / (L * D * H) for _, gas in series]
    with open(os.path.join(out, "holdup.csv"), "w") as f:
        f.write("time_s,gas_holdup\n")
        for t, h in zip(times, holdup):
            f.write("%.4f,%.6e\n" % (t, h))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(times, 100 * np.array(holdup), label="bubbly")
    if seed_bubbles is not None and col.bubble_volume:
        seed = 100 * seed_bubbles * col.bubble_volume / (L * D * H)
        ax.axhline(seed, color="C3", ls="--", label="seed Table 11: <N_b> = %.3g (%.2f%%)" % (seed_bubbles, seed))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("gas hold-up (%)")
    # the same axis in bubbles (one size: N_b = hold-up x column volume / V_b)
    vb = col.bubble_volume
    if vb:
        right = ax.secondary_yaxis("right", functions=(lambda h: h / 100 * L * D * H / vb,
                                                       lambda n: 100 * n * vb / (L * D * H)))
        right.set_ylabel("bubbles in the column")
    ax.set_title("%s: gas hold-up" % name)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "holdup.png"), dpi=120)
    written = ["holdup.png"]
    if times and start is None:
        start = 0.5 * times[-1]
    late = [h for t, h in zip(times, holdup) if t >= start] if times else []
    if late:
        count = ": %.0f bubbles" % (np.mean(late) * L * D * H / vb) if vb else ""
        print("gas hold-up %.4f%% (mean over t >= %.1f s, standard deviation %.4f%%)%s"
              % (100 * np.mean(late), start, 100 * np.std(late), count))
        budget(out, start, seed_bubbles, col.diameter)
    # time-averaged axial velocity at z = 0.56 H, y = 0.5 D
    for path in reversed(col.files):
        with h5py.File(path, "r") as h:
            if "mean_w" not in h:
                continue
            w = np.array(h["mean_w"])  # (z, y, x)
            nz, ny, nx = w.shape
            z = 0.56 * H
            k = min(nz - 1, int(z / (H / nz)))
            # y = 0.5 D falls on a cell face for even ny: average the two cells beside it
            j0 = int(0.5 * ny - 0.5) if ny % 2 else ny // 2 - 1
            j1 = j0 if ny % 2 else j0 + 1
            profile = 0.5 * (w[k, j0, :] + w[k, j1, :])
            x = (np.arange(nx) + 0.5) / nx
            with open(os.path.join(out, "axial_velocity.csv"), "w") as f:
                f.write("x_over_L,mean_w_m_per_s\n")
                for a, b in zip(x, profile):
                    f.write("%.4f,%.6e\n" % (a, b))
            plt.figure(figsize=(6, 4))
            plt.plot(x, profile, "o-", label="bubbly")
            if seed_peak is not None:
                plt.fill_between([0.4, 0.6], seed_peak[0], seed_peak[1], color="C3", alpha=0.25,
                                 label="seed Fig. 11 peak (%.2f-%.2f m/s)" % tuple(seed_peak))
            plt.legend(loc="lower center")
            plt.axhline(0, color="k", lw=0.5)
            plt.xlabel("x / L")
            plt.ylabel("time-averaged axial liquid velocity (m/s)")
            plt.title("%s, z = 0.56 H, y = 0.5 D (%s)" % (name, os.path.basename(path)))
            plt.grid(alpha=0.3)
            plt.tight_layout()
            plt.savefig(os.path.join(out, "axial_velocity.png"), dpi=120)
            written.append("axial_velocity.png")
            print("axial velocity at z = 0.56 H, y = 0.5 D: centre %.4f m/s, near the walls %.4f / %.4f m/s (%s)"
                  % (profile[nx // 2], profile[0], profile[-1], os.path.basename(path)))
            break
    else:
        print("no field file with time averages yet (output.average_from later than the run?)")
    print("wrote %s" % ", ".join(os.path.join(out, n) for n in written))


def start_argument(argv):
    return float(argv[argv.index("--from") + 1]) if "--from" in argv else None


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    report(sys.argv[1], start_argument(sys.argv))
