"""Plot of a `gait_library` result: every gait's CoM relative to the stance foot (x, y, z) and
its forward velocity over the stride, coloured by stride length (gait_library.png).
usage: gait_library.py gait_library.json out_dir"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

lib = json.load(open(sys.argv[1]))
out = sys.argv[2]
axes = lib["axes"]
sizes = [len(a["values"]) for a in axes]
stride_axis = next((i for i, a in enumerate(axes) if a["parameter"] == "stride_length"), None)
cmap = plt.get_cmap("viridis")
fig, ax = plt.subplots(2, 2, figsize=(11, 7))
titles = ["CoM − stance foot, x [m]", "CoM − stance foot, y [m]", "CoM − stance foot, z [m]", "CoM velocity, x [m/s]"]
for g_index, g in enumerate(lib["gaits"]):
    # the grid index along the stride axis (row-major, the last axis fastest)
    colour = "k"
    if stride_axis is not None:
        rest, idx = g_index, 0
        for a in range(len(axes) - 1, -1, -1):
            if a == stride_axis:
                idx = rest % sizes[a]
            rest //= sizes[a]
        colour = cmap(idx / max(1, sizes[stride_axis] - 1))
    K = len(g["y"])
    t = [k * g["duration"] / (K - 1) for k in range(K)]
    for d in range(3):
        ax.flat[d].plot(t, [y[d] for y in g["y"]], color=colour, lw=0.8)
    ax.flat[3].plot(t, [v[0] for v in g["ydot"]], color=colour, lw=0.8)
for a, title in zip(ax.flat, titles):
    a.set_title(title)
    a.set_xlabel("t [s]")
    a.grid(alpha=0.3)
label = ", ".join("%s %s" % (a["parameter"], a["values"]) for a in axes)
fig.suptitle("gait library (%d gaits; colour: stride length)\n%s" % (len(lib["gaits"]), label), fontsize=9)
fig.tight_layout()
fig.savefig(os.path.join(out, "gait_library.png"), dpi=110)
