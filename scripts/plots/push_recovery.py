"""Plot of the `push_recovery` study: per ROM, the outcome at each impulse (walked on / fell), and
the pelvis's lateral offset in the heading frame of the push's start against the time since it,
one line per run (solid: walked on, dotted: fell).
usage: push_recovery.py RESULT_DIR out.png   (RESULT_DIR holds result.json and one folder per run)"""
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
res = json.load(open(os.path.join(d, "result.json")))
names = []
for r in res["runs"]:
    if r["name"] not in names:
        names.append(r["name"])
colors = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange"]

fig, ax = plt.subplots(1, 2, figsize=(14, 5.5), gridspec_kw={"width_ratios": [1, 1.4]})
for k, name in enumerate(names):
    runs = [r for r in res["runs"] if r["name"] == name]
    ok = [r["impulse"] for r in runs if r["survived"]]
    bad = [r["impulse"] for r in runs if not r["survived"]]
    ax[0].plot(ok, [k] * len(ok), "o", color="tab:green", ms=9)
    ax[0].plot(bad, [k] * len(bad), "x", color="tab:red", ms=10, mew=2)
    s = next(x for x in res["summary"] if x["name"] == name)
    if s["largest_survived"] is not None:
        ax[0].annotate("%.3g N·s" % s["largest_survived"], (s["largest_survived"], k), textcoords="offset points",
                       xytext=(0, 10), ha="center", fontsize=8)
    for r in runs:
        path = os.path.join(d, r["dir"], "trajectory.csv")
        p = r["push"]
        if not os.path.exists(path) or p["start"] is None:
            continue
        rows = list(csv.DictReader(open(path)))
        t = [float(x["t"]) for x in rows]
        x = [float(v["q_base_x"]) for v in rows]
        y = [float(v["q_base_y"]) for v in rows]
        # the heading frame at the push's start: the pelvis position then, the push's direction
        i0 = min(range(len(t)), key=lambda i: abs(t[i] - p["start"]))
        f = p["force_world"]
        nf = math.hypot(f[0], f[1])
        ux, uy = (f[0] / nf, f[1] / nf) if nf > 0 else (0.0, 1.0)
        off = [(x[i] - x[i0]) * ux + (y[i] - y[i0]) * uy for i in range(len(t))]
        ts = [ti - p["start"] for ti in t]
        ax[1].plot(ts, off, color=colors[k % len(colors)], ls="-" if r["survived"] else ":", lw=1,
                   alpha=0.35 + 0.65 * r["impulse"] / max(1e-9, max(x["impulse"] for x in res["runs"])))
    ax[1].plot([], [], color=colors[k % len(colors)], label=name)
ax[0].set_yticks(range(len(names)))
ax[0].set_yticklabels(names)
ax[0].set_xlabel("push impulse [N·s]")
ax[0].set_title("outcome (o walked on, x fell)\nlabel: the largest impulse survived with every smaller one", fontsize=10)
ax[0].set_ylim(-0.7, len(names) - 0.3)
ax[1].axvline(0, color="0.6", lw=0.6)
ax[1].set_xlabel("time since the push started [s]")
ax[1].set_ylabel("pelvis offset along the push [m]")
ax[1].set_title("pelvis along the push (darker: larger impulse; dotted: fell)")
ax[1].legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
