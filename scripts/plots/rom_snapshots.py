"""Intermediate ROMs of one model optimization in closed loop: for the snapshots of a
`model_optimization` run (setting `rom_every`, files roms/rom_<k>.json) evaluated as R3 in one
`evaluate` run with C2, the mean normalized trajectory-optimization cost of the 10 iterations up
to k (from the run's history) beside the tasks each snapshot walks (both walk / lost / gained
against the LIP) and the mean C2 cost ratio where both walk. Other R3 files of the evaluate run
are placed at the iteration given by --at NAME=K (e.g. a separately trained ROM).
usage: rom_snapshots.py MODELOPT_DIR EVALUATE_DIR out.png [--at NAME=K ...]"""
import json
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

mo = json.load(open(os.path.join(sys.argv[1], "result.json")))
ev = json.load(open(os.path.join(sys.argv[2], "result.json")))
out = sys.argv[3]
at = {}
for a in sys.argv[4:]:
    if a == "--at":
        continue
    name, k = a.split("=")
    at[name] = int(k)

hist = mo["history"]
costs = np.array([np.nan if h["mean_normalized_cost"] is None else h["mean_normalized_cost"] for h in hist])
summary = ev["evaluations"]["closed_loop"]["summary"]
rows = []
for name, s in summary.items():
    m = re.search(r"rom_(\d+)\.json$", name)
    base = os.path.basename(name)
    k = int(m.group(1)) if m else at.get(base, at.get(name))
    if k is None:
        continue
    tail = np.nanmean(costs[max(0, k - 10):k]) if k > 0 else np.nan
    rows.append((k, base, s["both_succeed"], s["lost"], s["gained"], s.get("mean_ratio"), tail))
rows.sort()
ks = np.array([r[0] for r in rows])
lip_walks = rows[0][2] + rows[0][3] if rows else 0

fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
a = ax[0]
a.plot(np.arange(len(costs)), costs, color="0.75", lw=0.8, label="per iteration")
a.plot(ks, [r[6] for r in rows], "o-", color="C0", label="mean of the 10 iterations before the snapshot")
a.set_xlabel("iterations")
a.set_ylabel("mean normalized cost (trajectory optimization)")
a.set_title("training cost")
a.legend(fontsize=8)
a.grid(alpha=0.3)
a = ax[1]
a.bar(ks - 3, [r[2] for r in rows], width=3, color="C2", label="walks (both)")
a.bar(ks, [r[3] for r in rows], width=3, color="C3", label="lost")
a.bar(ks + 3, [r[4] for r in rows], width=3, color="C0", label="gained")
a.axhline(lip_walks, color="k", ls="--", lw=0.8, label="the LIP walks")
for r in rows:
    if r[5] is not None:
        a.annotate("%.3f" % r[5], (r[0], r[2]), textcoords="offset points", xytext=(-14, 3), fontsize=7)
a.set_xlabel("iterations (snapshot)")
a.set_ylabel("closed-loop tasks (C2)")
a.set_title("closed loop: tasks walked / lost (labels: mean C2 cost ratio)")
a.legend(fontsize=8)
a.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)
