"""Plot of the `track` study: the course in xy with each ROM's pelvis path (falls and off-track
points marked), the pelvis speed along the course (against the arc length), and the time per
course row (bar chart; rows a ROM did not finish are marked "failed").
usage: track.py RESULT_DIR out.png   (RESULT_DIR holds result.json, course.json and one folder per ROM)"""
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Polygon

d = sys.argv[1]
res = json.load(open(os.path.join(d, "result.json")))
course = json.load(open(os.path.join(d, "course.json")))

fig, ax = plt.subplots(1, 3, figsize=(18, 6), gridspec_kw={"width_ratios": [1.2, 1.2, 1]})
# the course: tiles coloured by height, the path's centre line
zs = [p["point"][2] for p in course["terrain"]["planes"]]
zmin, zmax = min(zs), max(zs)
cmap = plt.get_cmap("Greys")
for p in course["terrain"]["planes"]:
    reg = p.get("region")
    if not reg:
        continue
    n = p["normal"]
    z = [p["point"][2] - (n[0] * (x - p["point"][0]) + n[1] * (y - p["point"][1])) / n[2] for x, y in reg]
    zc = sum(z) / len(z)
    c = cmap(0.15 + 0.5 * (zc - zmin) / (zmax - zmin + 1e-9))
    ax[0].add_patch(Polygon(reg, closed=True, facecolor=c, edgecolor="0.6", lw=0.3))
colors = ["tab:blue", "tab:red", "tab:green", "tab:purple"]
for k, run in enumerate(res["runs"]):
    path = os.path.join(d, run["dir"], "trajectory.csv")
    if not os.path.exists(path):
        continue
    rows = list(csv.DictReader(open(path)))
    t = [float(r["t"]) for r in rows]
    x = [float(r["q_base_x"]) for r in rows]
    y = [float(r["q_base_y"]) for r in rows]
    s = [float(r["path_s"]) for r in rows]
    c = colors[k % len(colors)]
    label = "%s (%s)" % (run["name"], run["status"])
    ax[0].plot(x, y, color=c, lw=1.2, label=label)
    if run["status"] != "completed" and x:
        ax[0].plot(x[-1], y[-1], "x", color=c, ms=10, mew=2)
    # speed along the course: pelvis xy speed against the progress
    sp, ss = [], []
    for i in range(1, len(t)):
        dt = t[i] - t[i - 1]
        if dt > 0:
            sp.append(math.hypot(x[i] - x[i - 1], y[i] - y[i - 1]) / dt)
            ss.append(s[i])
    # smooth over ~0.35 s (one stride) so the stride's oscillation does not hide the mean
    w = max(1, int(0.35 / max(t[1] - t[0], 1e-6))) if len(t) > 1 else 1
    sm = [sum(sp[max(0, i - w):i + 1]) / len(sp[max(0, i - w):i + 1]) for i in range(len(sp))]
    ax[1].plot(ss, sm, color=c, label=run["name"])
    cmd = [float(r["command_forward_velocity"]) for r in rows]
    ax[1].plot(s, cmd, color=c, ls=":", lw=0.8, label=run["name"] + " command")
# row boundaries on the speed plot
segs = course["path"]["segments"]
ends, acc = [], 0.0
for g in segs:
    acc += g["straight"] if "straight" in g else abs(g["turn"]) * g["radius"]
    ends.append(acc)
for row in course["rows"]:
    e = ends[row["segments"][-1]]
    ax[1].axvline(e, color="0.7", lw=0.5)
    ax[1].text(e, 0.02, row["name"], rotation=90, fontsize=7, va="bottom", ha="right", transform=ax[1].get_xaxis_transform())
ax[0].set_aspect("equal")
ax[0].autoscale()
ax[0].set_xlabel("x [m]")
ax[0].set_ylabel("y [m]")
ax[0].set_title("course (darker: higher) and pelvis paths")
ax[0].legend(fontsize=8)
ax[1].set_xlabel("progress along the path [m]")
ax[1].set_ylabel("pelvis speed [m/s] (one-stride mean)")
ax[1].set_title("speed along the course")
ax[1].legend(fontsize=8)
# bar chart
names = [r["segment"] for r in res["table"]]
nr = len(res["runs"])
bw = 0.8 / max(nr, 1)
for k, run in enumerate(res["runs"]):
    vals = [r["times"].get(run["name"]) for r in res["table"]]
    xs = [i + (k - (nr - 1) / 2) * bw for i in range(len(names))]
    ax[2].bar(xs, [v if v is not None else 0 for v in vals], bw, color=colors[k % len(colors)], label=run["name"])
    for xi, v in zip(xs, vals):
        ax[2].text(xi, (v or 0) + 0.2, "failed" if v is None else "%.1f" % v, ha="center", fontsize=7,
                   rotation=90 if v is None else 0)
ax[2].set_xticks(range(len(names)))
ax[2].set_xticklabels(names, rotation=35, ha="right", fontsize=8)
ax[2].set_ylabel("time [s]")
ax[2].set_title("time per segment (Table IV)")
ax[2].legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
