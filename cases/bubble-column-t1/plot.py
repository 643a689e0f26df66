#!/usr/bin/python3
"""Plots of a T1 column run (cases/bubble-column-t1/run): the time-averaged axial liquid velocity
along x at z = 0.56 H, y = 0.5 D (seed Fig. 11) from the last field file that holds the running
averages, and the gas hold-up over time from the bubbly-flow log, each beside the seed's figure
(Fig. 11: a peak of about 0.2-0.25 m/s near x/L = 0.5; Table 11: <N_b> = 5e3 bubbles), and the
residence-time budget of the bubbles from the LAMMPS log (delivered per second x mean time in
the column = mean count).

  plot.py OUT_DIR [--from T]   writes OUT_DIR/axial_velocity.png, holdup.png, holdup.csv and
                               prints figures (means over t >= T, default half the run)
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

L, D, H = 0.15, 0.15, 0.45
BUBBLE_DIAMETER = 0.004  # in.column's sparger
BUBBLE_VOLUME = np.pi / 6 * BUBBLE_DIAMETER ** 3
SEED_BUBBLES = 5e3          # seed Table 11, T1 <N_b>
SEED_PEAK = (0.20, 0.25)    # seed Fig. 11, the time-averaged peak near x/L = 0.5, m/s


def lammps_thermo(path):
    """(time, atoms, inserted, rise, liquid, slip) rows of in.column's thermo output (nan for a
    column the log does not have)."""
    rows, names = [], None
    for line in open(path):
        words = line.split()
        if words[:3] == ["Step", "Time", "Atoms"]:
            names = words
            continue
        if names and len(words) == len(names):
            try:
                values = [float(w) for w in words]
            except ValueError:
                names = None
                continue
            def column(name):
                return values[names.index(name)] if name in names else float("nan")
            # the mean rise velocity, and (fix bubble/forces) the liquid's at the bubbles and slip
            rows.append((values[1], values[2], values[names.index("f_sparger[1]")],
                         column("c_rise"), column("f_forces[5]"), column("f_forces[6]")))
        elif names and words[:1] == ["Loop"]:
            names = None
    return rows


def budget(out, start):
    """Residence-time budget over t >= start: bubbles delivered per second (the slope of the
    inserted count), their mean number in the column and the mean time each spends there."""
    path = os.path.join(out, "log.lammps")
    if not os.path.exists(path):
        return
    rows = [r for r in lammps_thermo(path) if r[0] >= start]
    if len(rows) < 2:
        return
    t0, in0 = rows[0][0], rows[0][2]
    t1, in1 = rows[-1][0], rows[-1][2]
    rate = (in1 - in0) / (t1 - t0)
    count = np.mean([r[1] for r in rows])
    rise, liquid, slip = (np.mean([r[c] for r in rows]) for c in (3, 4, 5))
    print("budget over %.1f-%.1f s: %.1f bubbles/s delivered x %.3f s mean residence = %.0f bubbles "
          "(seed Table 11: %.0f, which needs %.2f s); mean bubble rise velocity %.3f m/s"
          % (t0, t1, rate, count / rate, count, SEED_BUBBLES, SEED_BUBBLES / rate, rise))
    # in a steady column the number-weighted mean rise velocity is the rise height over the
    # mean residence, so the count splits into what the liquid carries and the bubbles' slip
    if not np.isnan(slip):
        print("  rise velocity %.3f m/s = liquid at the bubbles %.3f + slip %.3f m/s (a lone 4 mm "
              "bubble slips at 0.237 m/s)" % (liquid + slip, liquid, slip))


def main():
    out = sys.argv[1]
    start = float(sys.argv[sys.argv.index("--from") + 1]) if "--from" in sys.argv else None
    # hold-up: gas volume on the grid over the column volume, from the progress lines
    times, holdup = [], []
    for line in open(os.path.join(out, "run.log")):
        m = re.match(r"step \d+/\d+\s+t = (\S+) s .* gas (\S+) m\^3", line)
        if m:
            times.append(float(m.group(1)))
            holdup.append(float(m.group(2)) / (L * D * H))
    with open(os.path.join(out, "holdup.csv"), "w") as f:
        f.write("time_s,gas_holdup\n")
        for t, h in zip(times, holdup):
            f.write("%.4f,%.6e\n" % (t, h))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(times, 100 * np.array(holdup), label="bubbly")
    seed = 100 * SEED_BUBBLES * BUBBLE_VOLUME / (L * D * H)
    ax.axhline(seed, color="C3", ls="--", label="seed Table 11: <N_b> = 5e3 (%.2f%%)" % seed)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("gas hold-up (%)")
    # the same axis in bubbles (one size: N_b = hold-up x column volume / V_b)
    right = ax.secondary_yaxis("right", functions=(lambda h: h / 100 * L * D * H / BUBBLE_VOLUME,
                                                   lambda n: 100 * n * BUBBLE_VOLUME / (L * D * H)))
    right.set_ylabel("bubbles in the column")
    ax.set_title("T1 column: gas hold-up")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "holdup.png"), dpi=120)
    if times and start is None:
        start = 0.5 * times[-1]
    late = [h for t, h in zip(times, holdup) if t >= start] if times else []
    if late:
        print("gas hold-up %.4f%% (mean over t >= %.1f s, standard deviation %.4f%%): %.0f bubbles"
              % (100 * np.mean(late), start, 100 * np.std(late),
                 np.mean(late) * L * D * H / BUBBLE_VOLUME))
        budget(out, start)
    # time-averaged axial velocity at z = 0.56 H, y = 0.5 D
    files = sorted(glob.glob(os.path.join(out, "fields", "fields_*.h5")))
    for path in reversed(files):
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
            plt.fill_between([0.4, 0.6], SEED_PEAK[0], SEED_PEAK[1], color="C3", alpha=0.25,
                             label="seed Fig. 11 peak (%.2f-%.2f m/s)" % SEED_PEAK)
            plt.legend(loc="lower center")
            plt.axhline(0, color="k", lw=0.5)
            plt.xlabel("x / L")
            plt.ylabel("time-averaged axial liquid velocity (m/s)")
            plt.title("T1 column, z = 0.56 H, y = 0.5 D (%s)" % os.path.basename(path))
            plt.grid(alpha=0.3)
            plt.tight_layout()
            plt.savefig(os.path.join(out, "axial_velocity.png"), dpi=120)
            print("axial velocity at z = 0.56 H, y = 0.5 D: centre %.4f m/s, near the walls %.4f / %.4f m/s (%s)"
                  % (profile[nx // 2], profile[0], profile[-1], os.path.basename(path)))
            break
    else:
        print("no field file with time averages yet (output.average_from later than the run?)")
    print("wrote %s" % ", ".join(os.path.join(out, n) for n in ("holdup.png", "axial_velocity.png")))


if __name__ == "__main__":
    main()
