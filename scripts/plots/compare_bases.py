"""Plot of the `compare_bases` study: per basis configuration, the final normalized cost (and the
LIP's, iteration 0), the number of parameters, the time per iteration and the ROM planner's
solve time (median and p99; n/a configurations left empty).
usage: compare_bases.py result.json out.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

res = json.load(open(sys.argv[1]))
rows = res["configurations"]
names = [r["name"] for r in rows]
idx = np.arange(len(rows))


def val(v):
    return np.nan if v is None else float(v)


fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
a = ax[0][0]
a.bar(idx - 0.2, [val(r["first_cost"]) for r in rows], 0.4, label="iteration 0 (LIP)", color="0.7")
a.bar(idx + 0.2, [val(r["final_cost"]) for r in rows], 0.4, label="last iteration")
for i, r in enumerate(rows):
    a.text(i + 0.2, val(r["final_cost"]), f"{r['iterations_done']} it", ha="center", va="bottom", fontsize=7)
a.set_ylabel("mean normalized cost")
lo = np.nanmin([val(r["final_cost"]) for r in rows] + [val(r["first_cost"]) for r in rows])
a.set_ylim(max(0.0, lo - 0.1), None)
a.legend(fontsize=8)
a.set_title("cost / full-model cost")
a = ax[0][1]
a.bar(idx, [r["n_theta"] for r in rows])
a.set_yscale("log")
a.set_ylabel("trainable parameters")
a.set_title("number of parameters θ")
a = ax[1][0]
a.bar(idx, [val(r["seconds_per_iteration"]) for r in rows])
a.set_ylabel("s / iteration (wall)")
a.set_title("time per model-optimization iteration")
a = ax[1][1]
med = [1e3 * val(r["planner"].get("solve_median_s")) if r["planner"]["available"] else np.nan for r in rows]
p99 = [1e3 * val(r["planner"].get("solve_p99_s")) if r["planner"]["available"] else np.nan for r in rows]
a.bar(idx - 0.2, med, 0.4, label="median")
a.bar(idx + 0.2, p99, 0.4, label="p99")
for i, r in enumerate(rows):
    if not r["planner"]["available"]:
        a.text(i, 0, "n/a", ha="center", va="bottom", fontsize=8)
a.set_ylabel("ms per solve")
if all(np.isnan(m) for m in med):
    a.set_ylim(0, 1)
a.set_title("ROM planner solve time")
a.legend(fontsize=8)
for row in ax:
    for a in row:
        a.set_xlim(-0.6, len(rows) - 0.4)
        a.set_xticks(idx)
        a.set_xticklabels(names, rotation=20, ha="right", fontsize=8)
        a.grid(True, axis="y", alpha=0.3)
fig.suptitle(f"compare_bases ({res['robot']})")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
