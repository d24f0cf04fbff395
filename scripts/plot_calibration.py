#!/usr/bin/python3
"""Plots results/calibration/scene_calibration.json (from `ortamp calibrate`): where on the board a
lone object is graspable from the nominal base and from some base, and the share of grasp positions
each base position reaches. Usage: plot_calibration.py CALIBRATION.json OUT.png"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src, out = sys.argv[1], sys.argv[2]
doc = json.load(open(src))
reach = doc["reach"]
bases = reach["base_x_m"]
nominal = reach["nominal_base_x_m"]
table = reach["pose_table"]
nominal_k = min(range(len(bases)), key=lambda k: abs(bases[k] - nominal))

fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
ax = axes[0]
colours = []
for p in table:
    if nominal_k in p["bases"]:
        colours.append("tab:green")
    elif p["bases"]:
        colours.append("tab:orange")
    else:
        colours.append("tab:red")
ax.scatter([p["y"] for p in table], [p["x"] for p in table], c=colours, s=28, marker="s")
ax.set_xlabel("y along the shelf (m)")
ax.set_ylabel("x into the shelf (m)")
ax.set_title("lone object: green = from the nominal base, orange = only\nfrom another base, "
             "red = from none")
ax.invert_xaxis()
ax.set_aspect("equal")
ax = axes[1]
poses = reach["poses"]
ax.plot(bases, [100.0 * n / poses for n in reach["reachable_from"]], "o-")
ax.axvline(nominal, color="grey", linestyle="--", label=f"nominal base x = {nominal:.2f} m")
ax.axhline(100.0 * reach["from_any_base_share"], color="tab:orange", linestyle=":",
           label=f"from some base: {100 * reach['from_any_base_share']:.1f} %")
ax.set_xlabel("base x on the rail (m)")
ax.set_ylabel("graspable positions (%)")
ax.set_title("share of the board graspable from one base position")
ax.legend(loc="lower right")
ax.grid(alpha=0.3)
fig.tight_layout()
tmp = out + ".tmp.png"
fig.savefig(tmp, dpi=100)
os.replace(tmp, out)
