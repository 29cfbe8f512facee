"""Plots of the `evaluate` study (paper Fig. 7): per evaluation (trajopt = C1, closed_loop = C2) and
per optimized ROM (R3), a heat map of the cost ratio R3/R2 over the task grid; green: tasks gained
(only R3 succeeds), orange: tasks lost (only R2 succeeds), grey: neither; a pink triangle marks the
largest cost reduction.
usage: evaluate.py result.json out_dir   (writes <out_dir>/evaluate_<evaluation>.png)"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

res = json.load(open(sys.argv[1]))
out_dir = sys.argv[2]
gx, gy = res["grid"]["x"], res["grid"]["y"]
xs, ys = np.array(gx["values"]), np.array(gy["values"])
r3 = [r["name"] for r in res["roms"] if r["label"] == "R3"]
names = {"trajopt": "trajectory optimization (C1)", "closed_loop": "closed-loop simulation (C2)"}


def edges(v):
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    m = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - m[0]], m, [2 * v[-1] - m[-1]]])


for ev, data in res["evaluations"].items():
    fig, axes = plt.subplots(1, len(r3), figsize=(6.5 * len(r3), 5), squeeze=False)
    for ax, name in zip(axes[0], r3):
        ratio = np.full((len(ys), len(xs)), np.nan)
        state = np.full((len(ys), len(xs)), np.nan)  # 0 gained, 1 lost, 2 neither
        for p in data["points"]:
            i, j = p["i"], p["j"]
            r = p["ratio"].get(name)
            if r is not None:
                ratio[j, i] = r
            elif p["gained"].get(name):
                state[j, i] = 0
            elif p["lost"].get(name):
                state[j, i] = 1
            else:
                state[j, i] = 2
        ex, ey = edges(xs), edges(ys)
        finite = ratio[np.isfinite(ratio)]
        lo = min(finite.min(), 0.7) if finite.size else 0.7
        hi = max(finite.max(), 1.0) if finite.size else 1.0
        m = ax.pcolormesh(ex, ey, np.ma.masked_invalid(ratio), cmap="RdBu_r", vmin=lo, vmax=hi, shading="flat")
        fig.colorbar(m, ax=ax, label="cost ratio R3 / R2 (blue: lower cost)")
        if len(xs) * len(ys) <= 150:
            for j in range(len(ys)):
                for i in range(len(xs)):
                    if np.isfinite(ratio[j, i]):
                        ax.text(xs[i], ys[j], "%.2f" % ratio[j, i], ha="center", va="center", fontsize=7)
        ax.pcolormesh(ex, ey, np.ma.masked_invalid(state), cmap=ListedColormap(["tab:green", "tab:orange", "0.75"]),
                      vmin=0, vmax=2, shading="flat")
        s = data["summary"].get(name, {})
        if s.get("max_reduction") is not None:
            at = s["max_reduction_at"]
            ax.plot(xs[at["i"]], ys[at["j"]], "^", color="magenta", markersize=12, markeredgecolor="k",
                    label="max reduction %.1f %%" % (100 * s["max_reduction"]))
        from matplotlib.patches import Patch
        handles = [Patch(color="tab:green", label="gained (%d)" % s.get("gained", 0)),
                   Patch(color="tab:orange", label="lost (%d)" % s.get("lost", 0)),
                   Patch(color="0.75", label="neither (%d)" % s.get("neither", 0))]
        h, _ = ax.get_legend_handles_labels()
        ax.legend(handles=h + handles, loc="upper left", fontsize=8, framealpha=0.8)
        ax.set_xlabel(gx["parameter"])
        ax.set_ylabel(gy["parameter"])
        ax.set_title("%s\n%s vs LIP" % (names.get(ev, ev), os.path.basename(name)), fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "evaluate_%s.png" % ev), dpi=110)
    plt.close(fig)
