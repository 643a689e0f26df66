#!/usr/bin/python3
"""Statistics of a T1 column run in consecutive time windows, to tell a difference between two
runs (time steps, grids) from the run-to-run spread: for each window the mean gas hold-up (from
the progress lines) and the time-averaged axial liquid velocity at z = 0.56 H, y = 0.5 D (from
the running averages of the field files: the mean over [a, t2] times (t2 - a) less the mean over
[a, t1] times (t1 - a) is the window [t1, t2]), then their mean and standard deviation over the
windows.

  windows.py OUT_DIR --from A [--window W]
      A: the run's output.average_from, s; W: the window length, s (default 10); the field files
      must be written at least every W seconds of simulated time
"""
import glob
import os
import re
import sys

import h5py
import numpy as np

L, D, H = 0.15, 0.15, 0.45


def profiles(out):
    """{time: profile along x} of every field file that holds running averages."""
    found = {}
    for path in sorted(glob.glob(os.path.join(out, "fields", "fields_*.h5"))):
        with h5py.File(path, "r") as h:
            if "mean_w" not in h:
                continue
            w = np.array(h["mean_w"])
            t = float(np.ravel(h.attrs["time"])[0])
        nz, ny, nx = w.shape
        k = min(nz - 1, int(0.56 * H / (H / nz)))
        j0 = int(0.5 * ny - 0.5) if ny % 2 else ny // 2 - 1
        j1 = j0 if ny % 2 else j0 + 1
        found[round(t, 9)] = 0.5 * (w[k, j0, :] + w[k, j1, :])
    return found


def main():
    out = sys.argv[1]
    window = float(sys.argv[sys.argv.index("--window") + 1]) if "--window" in sys.argv else 10.0
    times, gas = [], []
    for line in open(os.path.join(out, "run.log")):
        m = re.match(r"step \d+/\d+\s+t = (\S+) s .* gas (\S+) m\^3", line)
        if m:
            times.append(float(m.group(1)))
            gas.append(float(m.group(2)))
    times, holdup = np.array(times), np.array(gas) / (L * D * H)
    found = profiles(out)
    if not found:
        sys.exit("no field file with running averages in %s/fields" % out)
    start = float(sys.argv[sys.argv.index("--from") + 1])
    marks = sorted(t for t in found if t > start)
    edges = [start]
    for t in marks:
        if t - edges[-1] >= window - 1e-9:
            edges.append(t)
    rows = []
    print("window (s)     hold-up (%)   w centre (m/s)   w max (m/s)   w walls (m/s)")
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (times > a) & (times <= b)
        hold = 100 * holdup[sel].mean()
        pb = found[b]
        pa = found[a] if a in found else np.zeros_like(pb)
        prof = (pb * (b - start) - pa * (a - start)) / (b - a)
        nx = len(prof)
        rows.append((hold, prof[nx // 2], prof.max(), prof[0], prof[-1]))
        print("%5.1f-%5.1f   %10.4f   %12.4f   %12.4f   %6.3f / %6.3f" % ((a, b) + rows[-1]))
    if len(rows) > 1:
        r = np.array(rows)
        print("mean          %10.4f   %12.4f   %12.4f" % tuple(r[:, :3].mean(0)))
        print("std over windows %7.4f   %12.4f   %12.4f" % tuple(r[:, :3].std(0, ddof=1)))


if __name__ == "__main__":
    main()
