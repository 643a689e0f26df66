#!/usr/bin/python3
"""Plots of a T1 column run (scripts/bubbly run cases/bubble-column-t1[/case-10mm.toml]): the
column report (scripts/column_report.py: hold-up over time, the time-averaged axial liquid
velocity at z = 0.56 H, y = 0.5 D, the residence-time budget) beside the seed's figures for T1
(Fig. 11: a peak of about 0.2-0.25 m/s near x/L = 0.5; Table 11: <N_b> = 5e3 bubbles).

  plot.py OUT_DIR [--from T]   writes OUT_DIR/axial_velocity.png, holdup.png, holdup.csv and
                               prints figures (means over t >= T, default half the run)
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from column_report import report, start_argument  # noqa: E402

SEED_BUBBLES = 5e3          # seed Table 11, T1 <N_b>
SEED_PEAK = (0.20, 0.25)    # seed Fig. 11, the time-averaged peak near x/L = 0.5, m/s

if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    report(sys.argv[1], start_argument(sys.argv), "T1 column", SEED_BUBBLES, SEED_PEAK)
