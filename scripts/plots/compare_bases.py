"""Plot of the `compare_bases` study: per basis configuration, the mean normalized cost of the last
(up to) 10 iterations against the LIP's (iteration 0), the cost per iteration (with its running
mean over 10), the time per iteration and the ROM planner's solve time (median and p99; n/a
configurations left empty). The x labels carry the number of trainable parameters.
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
def tail_cost(r):  # results written before tail_cost existed: the last iteration
    return val(r.get("tail_cost", r["final_cost"]))


a = ax[0][0]
tails = [tail_cost(r) for r in rows]
a.bar(idx - 0.2, [val(r["first_cost"]) for r in rows], 0.4, label="iteration 0 (LIP)", color="0.7")
a.bar(idx + 0.2, tails, 0.4, label="mean of the last iterations")
for i, r in enumerate(rows):
    n = r.get("tail_iterations", 1)
    ratio = r.get("tail_ratio_to_first")
    note = f"it {r['iterations_done'] - n}-{r['iterations_done'] - 1}"
    if ratio is not None and i > 0:
        note += f"\n×{ratio:.3f} of {names[0]}"
    a.text(i + 0.2, tails[i], note, ha="center", va="bottom", fontsize=6.5)
a.set_ylabel("mean normalized cost")
lo = np.nanmin(tails + [val(r["first_cost"]) for r in rows])
hi = np.nanmax(tails + [val(r["first_cost"]) for r in rows])
a.set_ylim(max(0.0, lo - 0.1), hi + 0.15)
a.legend(fontsize=8, loc="upper right")
a.set_title("cost / full-model cost")
a = ax[0][1]
for i, r in enumerate(rows):
    c = np.array([val(v) for v in r.get("costs", [])])
    if c.size == 0:
        continue
    line, = a.plot(np.arange(c.size), c, lw=0.6, alpha=0.35)
    w = min(10, c.size)
    run = np.convolve(np.nan_to_num(c, nan=np.nanmean(c)), np.ones(w) / w, mode="valid")
    a.plot(np.arange(w - 1, c.size), run, lw=1.8, color=line.get_color(), label=names[i])
a.set_xlabel("iteration (thin: each iteration; thick: running mean of 10)")
a.set_ylabel("mean normalized cost")
a.set_title("cost per iteration (the same tasks in every configuration)")
a.legend(fontsize=7)
a.grid(True, alpha=0.3)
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
labels = [f"{r['name']}\n(θ: {r['n_theta']})" for r in rows]
for a in (ax[0][0], ax[1][0], ax[1][1]):
    a.set_xlim(-0.6, len(rows) - 0.4)
    a.set_xticks(idx)
    a.set_xticklabels(labels, rotation=20, ha="right", fontsize=7)
    a.grid(True, axis="y", alpha=0.3)
fig.suptitle(f"compare_bases ({res['robot']})")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
