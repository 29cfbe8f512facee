"""Plot of the `standing` study: static torques (as a share of each limit) over pelvis height.
usage: standing.py result.json out.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

res = json.load(open(sys.argv[1]))
poses = [p for p in res["poses"] if p["status"] != "infeasible"]
names = [a["name"] for a in res["actuators"]]
limits = [a["torque_limit"] for a in res["actuators"]]
h = [p["pelvis_height"] for p in poses]
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
for k, name in enumerate(names):
    ax1.plot(h, [p["static_torques"][k] for p in poses], "o-", label=name)
    ax2.plot(h, [abs(p["static_torques"][k]) / limits[k] for p in poses], "o-", label=name)
ax1.set_xlabel("pelvis height [m]")
ax1.set_ylabel("static torque [N·m]")
ax1.set_title(f"{res['robot']}: torques that hold the standing pose")
ax2.axhline(1.0, color="k", lw=0.8, ls="--")
ax2.set_xlabel("pelvis height [m]")
ax2.set_ylabel("|u| / limit")
ax2.set_title("share of each torque limit")
ax2.legend(fontsize=7, ncol=2)
for ax in (ax1, ax2):
    ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
