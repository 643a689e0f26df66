#!/usr/bin/python3
"""An icoFoam result in bubbly-flow's output layout: the cell velocities of an ASCII `U` file
(blockMesh numbers the cells x fastest) as a fields_<step>.h5 with u, v, w of shape (nz, ny, nx)
and the origin, spacing and time attributes, which cases/cavity/centrelines.py and
cube_centrelines.py read.

  foam_fields.py U_FILE N NZ TIME OUT.h5
"""
import os
import re
import sys

import h5py
import numpy as np


def write(u_file, n, nz, time, out):
    body = open(u_file).read()
    body = body[body.index("internalField"):]
    count = int(re.search(r"nonuniform List<vector>\s*(\d+)", body).group(1))
    vals = re.findall(r"\(([-0-9.eE+]+) ([-0-9.eE+]+) ([-0-9.eE+]+)\)", body)[:count]
    U = np.array(vals, dtype=float).reshape(nz, n, n, 3)
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with h5py.File(out, "w") as f:
        f["u"], f["v"], f["w"] = U[..., 0], U[..., 1], U[..., 2]
        f.attrs["origin"] = [0.0, 0.0, 0.0]
        f.attrs["spacing"] = [1.0 / n, 1.0 / n, 1.0 / n]
        f.attrs["time"] = [time]


if __name__ == "__main__":
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    write(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), sys.argv[5])
