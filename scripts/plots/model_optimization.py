"""Plot of the `model_optimization` study: the mean normalized cost (task cost / full-model cost)
per iteration, each sample's normalized cost as dots, rejected iterations (step rule
"backtrack") as red crosses, and the mean gradient's norm.
usage: model_optimization.py iterations.csv out.png"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.ticker import MaxNLocator

rows = list(csv.DictReader(open(sys.argv[1])))
it = [int(r["iteration"]) for r in rows]
mean = [float(r["mean_normalized_cost"]) if r["mean_normalized_cost"] else float("nan") for r in rows]
gn = [float(r["gradient_norm"]) for r in rows]
fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
for r, k in zip(rows, it):
    ys = [float(v) for key, v in r.items() if key.startswith("cost_") and v]
    ax[0].plot([k] * len(ys), ys, ".", color="0.7", markersize=3)
ax[0].plot(it, mean, "-o", markersize=3, label="mean over the samples")
rej = [(k, m) for r, k, m in zip(rows, it, mean) if r.get("rejected") == "1"]
if rej:  # step rule "backtrack": iterations whose θ was rejected (the cost rose)
    ax[0].plot([k for k, _ in rej], [m for _, m in rej], "x", color="tab:red", label="rejected (backtracked)")
ax[0].set_ylabel("cost / full-model cost")
ax[0].set_title("model optimization: normalized cost (iteration 0 = LIP)")
ax[0].legend()
ax[0].grid(True, alpha=0.3)
ax[1].semilogy(it, gn)
ax[1].set_ylabel("‖mean gradient‖")
ax[1].set_xlabel("iteration")
ax[1].xaxis.set_major_locator(MaxNLocator(integer=True))
ax[1].grid(True, alpha=0.3)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
