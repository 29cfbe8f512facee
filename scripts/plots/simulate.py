"""Plot of the `simulate` study: pelvis path and height, speed against the command, torques, and
the controller's solve-time histograms.
usage: simulate.py result.json trajectory.csv solve_times.json out.png"""
import csv
import json
import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

res = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
times = json.load(open(sys.argv[3]))
t = [float(r["t"]) for r in rows]
x = [float(r["q_base_x"]) for r in rows]
y = [float(r["q_base_y"]) for r in rows]
z = [float(r["q_base_z"]) for r in rows]
cmd = [float(r["command_forward_velocity"]) for r in rows]
# forward speed along the pelvis heading, from the base velocity (body-frame linear velocity in
# the project's floating-base convention is rotated by the pelvis yaw here through the path)
speed = [0.0]
for i in range(1, len(t)):
    dt = t[i] - t[i - 1]
    speed.append(math.hypot(x[i] - x[i - 1], y[i] - y[i - 1]) / dt if dt > 0 else speed[-1])

fig, ax = plt.subplots(2, 3, figsize=(15, 8))
ax[0, 0].plot(x, y)
for f in res["footsteps"]:
    ax[0, 0].plot(f["position"][0], f["position"][1], "k.", ms=4)
ax[0, 0].set_aspect("equal", adjustable="datalim")
ax[0, 0].set_title(f"{res['robot']} in {res['engine'].split(' (')[0]}: pelvis path, footsteps")
ax[0, 0].set_xlabel("x [m]")
ax[0, 0].set_ylabel("y [m]")
ax[0, 1].plot(t, z)
ax[0, 1].set_title("pelvis height (world z)" + ("  — FELL" if res["fell"] else ""))
ax[0, 1].set_xlabel("t [s]")
ax[0, 1].set_ylabel("m")
ax[0, 2].plot(t, speed, label="pelvis speed")
ax[0, 2].plot(t, cmd, "--", label="command")
ax[0, 2].set_title("speed vs command")
ax[0, 2].set_xlabel("t [s]")
ax[0, 2].set_ylabel("m/s")
ax[0, 2].legend()
for a in res["actuators"]:
    ax[1, 0].plot(t, [float(r["u_" + a]) for r in rows], lw=0.8, label=a)
ax[1, 0].set_title("torques")
ax[1, 0].set_xlabel("t [s]")
ax[1, 0].set_ylabel("N·m")
ax[1, 0].legend(fontsize=6, ncol=2)
for k, (key, label) in enumerate((("planner_s", "planner"), ("qp_s", "QP"))):
    a = ax[1, 1 + k]
    v = [s * 1e3 for s in times[key]]
    if v:
        v.sort()
        p99 = v[min(len(v) - 1, int(0.99 * (len(v) - 1) + 0.5))]
        a.hist([min(s, p99) for s in v], bins=50)
        a.set_title(f"{label} solve time: median {v[len(v) // 2]:.3f} ms, p99 {p99:.3f} ms")
        a.set_xlabel("ms (clipped at p99)")
    else:
        a.set_title(f"{label}: none in this run")
    a.set_xlabel("ms")
for a in ax.flat:
    a.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(sys.argv[4], dpi=100)
