#!/usr/bin/python3
"""Centreline profiles of the lid-driven cube (unit cube, lid y = 1 moving +x) from the last
fields_*.h5 of an output folder, against Albensoeder & Kuhlmann (2005) at Re = 1000.

  cube_centrelines.py OUTPUT_DIR [--compare DIR] [--csv FILE]

u(y) on the line x = z = 0.5 and v(x) on y = z = 0.5 (the mid-span plane), from the cell-centred
values, bilinearly interpolated across the line and linearly along it (walls 0, lid 1). With
--compare (tests/data/albensoeder2005), the deviation at the reference's points: the largest and
the rms along each line, and the extrema u_min and v_min, v_max beside the reference's.
"""
import argparse
import csv
import glob
import os
import sys

import h5py
import numpy as np


def last_output(directory):
    files = sorted(glob.glob(os.path.join(directory, "fields_*.h5")))
    if not files:
        sys.exit("cube_centrelines.py: no fields_*.h5 in %s" % directory)
    return files[-1]


def across(a, axis_a, axis_b):
    """Value on the line where axes axis_a and axis_b are at 0.5: a bilinear mean of the cells
    that straddle it (nearest two per axis), for every cell along the third axis."""
    def weights(n):
        x = (np.arange(n) + 0.5) / n
        i = np.searchsorted(x, 0.5) - 1
        t = (0.5 - x[i]) / (x[i + 1] - x[i])
        return i, t
    ia, ta = weights(a.shape[axis_a])
    ib, tb = weights(a.shape[axis_b])
    def take(i, j):
        return np.take(np.take(a, [i], axis=axis_a), [j], axis=axis_b).squeeze()
    return ((1 - ta) * (1 - tb) * take(ia, ib) + ta * (1 - tb) * take(ia + 1, ib) +
            (1 - ta) * tb * take(ia, ib + 1) + ta * tb * take(ia + 1, ib + 1))


def profiles(path):
    with h5py.File(path, "r") as f:
        u = f["u"][...]  # (nz, ny, nx)
        v = f["v"][...]
        time = float(f.attrs["time"][0])
    nz, ny, nx = u.shape
    yc = (np.arange(ny) + 0.5) / ny
    xc = (np.arange(nx) + 0.5) / nx
    u_line = across(u, 2, 0)  # x = z = 0.5, along y
    v_line = across(v, 1, 0)  # y = z = 0.5, along x
    y = np.concatenate([[0.0], yc, [1.0]])
    x = np.concatenate([[0.0], xc, [1.0]])
    return time, (nx, ny, nz), y, np.concatenate([[0.0], u_line, [1.0]]), \
        x, np.concatenate([[0.0], v_line, [0.0]])


def read_ref(path, pos, val):
    rows = [r for r in csv.reader(open(path)) if r and not r[0].startswith("#")]
    h = rows[0]
    data = np.array([[float(r[h.index(pos)]), float(r[h.index(val)])] for r in rows[1:]])
    order = np.argsort(data[:, 0])
    return data[order, 0], data[order, 1]


def compare(output_dir, ref_dir):
    """Deviations from Albensoeder & Kuhlmann at their points: largest and rms (inner points)
    along each line, and the extrema of both profiles beside the table's."""
    time, cells, y, u, x, v = profiles(last_output(output_dir))
    ry, ru = read_ref(os.path.join(ref_dir, "cube_re1000_lid_velocity.csv"), "y", "u")
    rx, rv = read_ref(os.path.join(ref_dir, "cube_re1000_normal_velocity.csv"), "x", "v")
    du = np.interp(ry, y, u) - ru
    dv = np.interp(rx, x, v) - rv
    fine = np.linspace(0, 1, 2001)
    uf, vf = np.interp(fine, y, u), np.interp(fine, x, v)
    return {"time": time, "cells": cells,
            "u_max": np.abs(du).max(), "u_rms": np.sqrt(np.mean(du[1:-1] ** 2)),
            "v_max": np.abs(dv).max(), "v_rms": np.sqrt(np.mean(dv[1:-1] ** 2)),
            "u_min": (uf.min(), ru.min()), "v_max_value": (vf.max(), rv.max()),
            "v_min": (vf.min(), rv.min())}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("output_dir")
    ap.add_argument("--compare", metavar="DIR", help="tests/data/albensoeder2005")
    ap.add_argument("--csv", help="write the two profiles here")
    a = ap.parse_args()
    time, cells, y, u, x, v = profiles(last_output(a.output_dir))
    print("cube %dx%dx%d at t = %g" % (*cells, time))
    if a.csv:
        with open(a.csv, "w") as f:
            f.write("line,coordinate,velocity\n")
            for p, q in zip(y, u):
                f.write("u(y),%.6f,%.6f\n" % (p, q))
            for p, q in zip(x, v):
                f.write("v(x),%.6f,%.6f\n" % (p, q))
    if not a.compare:
        return 0
    d = compare(a.output_dir, a.compare)
    # the wall and lid points hold by construction; the rms is over the inner points
    print("Albensoeder & Kuhlmann u(y): max |dev| %.4f, rms %.4f; v(x): max |dev| %.4f, rms %.4f"
          % (d["u_max"], d["u_rms"], d["v_max"], d["v_rms"]))
    print("extrema: u_min %.4f (reference table %.4f), v_max %.4f (%.4f), v_min %.4f (%.4f)"
          % (*d["u_min"], *d["v_max_value"], *d["v_min"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
