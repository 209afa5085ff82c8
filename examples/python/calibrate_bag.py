# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
# Reads a bag, calibrates it and plots the cloud before and after (a top view), with the Python
# module limo_calib. docs/python.md shows this file; the test suite runs it on a simulated bag.
# Usage: python3 calibrate_bag.py BAG RIG.yaml [OUT_DIR]
import os
import sys

import numpy as np

import limo_calib

bag, rig = sys.argv[1], sys.argv[2]
out = sys.argv[3] if len(sys.argv) > 3 else "."

recording = limo_calib.read_bag(bag, rig=rig)  # the topics from the rig, or the only ones
print(recording)
try:
    result = limo_calib.calibrate(recording, rig, progress=lambda line: print(" ", line))
except limo_calib.Error as e:  # ConfigError, IoError, ParseError, InputError, ...
    sys.exit(f"{type(e).__name__}: {e}")
print(result)
print("verdict:", result.verdict, " 1-sigma:", result.stddev)
for hint in result.hints:
    print("hint:", hint)
result.to_yaml(os.path.join(out, "result.yaml"))  # as `limo calibrate --output`

# The motor-compensated cloud under the initial guess and under the result.
before = limo_calib.assemble(recording, rig)
after = limo_calib.assemble(recording, result)
try:
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: no plot")
    sys.exit(0)
fig, axes = plt.subplots(1, 2, figsize=(12, 6), sharex=True, sharey=True)
for ax, cloud, title in ((axes[0], before, "initial guess"), (axes[1], after, "calibrated")):
    keep = np.abs(cloud[:, 2] - np.median(cloud[:, 2])) < 1.0  # a slice around the sensor
    ax.scatter(cloud[keep, 0], cloud[keep, 1], s=0.05, c=cloud[keep, 2], cmap="viridis")
    ax.set_title(f"{title}: top view (x, y [m])")
    ax.set_aspect("equal")
lo, hi = np.percentile(after[:, :2], [0.2, 99.8], axis=0)  # outliers and stray returns left out
axes[0].set_xlim(lo[0] - 1, hi[0] + 1)
axes[0].set_ylim(lo[1] - 1, hi[1] + 1)
fig.tight_layout()
fig.savefig(os.path.join(out, "clouds.png"), dpi=120)
print("wrote", os.path.join(out, "clouds.png"))
