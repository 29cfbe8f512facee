"""Plots of the `trajopt` study: per solved stride, joint angles, torques, CoM and feet paths and
the ROM trajectory (trajopt_<i>.png); and the cost of every solve (trajopt_costs.png).
usage: trajopt.py result.json out_dir"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

res = json.load(open(sys.argv[1]))
out = sys.argv[2]
base_nq = 7 if len(res["q_names"]) > len(res["v_names"]) else (3 if res["q_names"][0] == "base_x" else 0)
for i, s in enumerate(res["solves"]):
    if s["status"] != "solved" or "trajectory" not in s:
        continue
    tr = s["trajectory"]
    t = tr["t"]
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    for k in range(base_nq, len(res["q_names"])):
        ax[0, 0].plot(t, [q[k] for q in tr["q"]], label=res["q_names"][k])
    ax[0, 0].set_title("joint angles [rad]")
    ax[0, 0].legend(fontsize=6, ncol=2)
    for k, name in enumerate(res["actuators"]):
        ax[0, 1].plot(t, [u[k] for u in tr["u"]], label=name)
    ax[0, 1].set_title("joint torques [N·m]")
    ax[0, 1].legend(fontsize=6, ncol=2)
    p = s.get("paths", {})
    if p:
        ax[1, 0].plot([c[0] for c in p["com"]], [c[2] for c in p["com"]], "k.-", label="CoM")
        for f, name in enumerate(res["feet"]):
            ax[1, 0].plot([c[0] for c in p["feet"][f]], [c[2] for c in p["feet"][f]], ".-", label=name + " foot")
        ax[1, 0].set_xlabel("x [m]")
        ax[1, 0].set_ylabel("z [m]")
        ax[1, 0].axis("equal")
        ax[1, 0].legend(fontsize=7)
    ax[1, 0].set_title("CoM and feet (side view)")
    if tr["y"]:
        for k in range(len(tr["y"][0])):
            ax[1, 1].plot(t, [y[k] for y in tr["y"]], label=f"y{k + 1}")
            ax[1, 1].plot(t, [y[k] for y in tr["ydot"]], "--", label=f"ẏ{k + 1}")
        ax[1, 1].legend(fontsize=7, ncol=2)
        ax[1, 1].set_title("ROM trajectory")
    else:
        ax[1, 1].text(0.5, 0.5, "full model (no ROM)", ha="center", va="center")
        ax[1, 1].set_title("ROM trajectory")
    for a in ax.flat:
        a.grid(alpha=0.3)
    for a in (ax[0, 0], ax[0, 1], ax[1, 1]):
        a.set_xlabel("t [s]")
    task = ", ".join(f"{k} {v:g}" for k, v in s["task"].items() if v is not None)
    fig.suptitle(f"{res['robot']} {s['setting']} ({s['rom']}): {task}; cost {s['cost']:.4g}")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"trajopt_{i}.png"), dpi=100)
    plt.close(fig)

fig, ax = plt.subplots(figsize=(7, 4))
settings = sorted({s["setting"] for s in res["solves"]})
for st in settings:
    pts = [(s["task_index"], s["cost"]) for s in res["solves"] if s["setting"] == st and s["status"] == "solved"]
    bad = [s["task_index"] for s in res["solves"] if s["setting"] == st and s["status"] != "solved"]
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=st)
    if bad:
        ax.plot(bad, [0] * len(bad), "rx", label=f"{st} failed")
ax.set_xlabel("task")
ax.set_ylabel("cost")
ax.set_title(f"{res['robot']}: cost per task")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(out, "trajopt_costs.png"), dpi=100)
