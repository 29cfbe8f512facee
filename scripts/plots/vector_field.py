"""Plots of the `vector_field` study (paper Figs. 10-11): per slice (rows), the vector field of
(g_x, g_z) over the x-z grid for the ROM, the compared field (the LIP by default) and their
difference (columns), arrows scaled per panel (relative magnitude, as in the paper) and coloured
by |g|; and the magnitude |g| as heat maps with the g_x = 0 line.
usage: vector_field.py result.json out.png magnitude.png"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

res = json.load(open(sys.argv[1]))
x = np.array(res["x"])
z = np.array(res["z"])
X, Z = np.meshgrid(x, z)
slices = res["slices"]
has_cmp = res["compare"] is not None


def arr(v):
    return np.array([[np.nan if e is None else e for e in row] for row in v], dtype=float)


def name(info):
    if info["kind"] == "lip_closed_form":
        return "LIP"
    src = info["source"]
    return "ROM" if src == "lip_rom" else src.split("/")[-1]


rom_name = name(res["rom"])
cmp_name = name(res["compare"]) if has_cmp else None
cols = [("rom", rom_name)] + ([("compare", cmp_name), ("difference", f"{rom_name} − {cmp_name}")] if has_cmp else [])


def slice_title(s):
    return "" if s["y"] is None else f"y = {s['y']:g} m"


fig, axes = plt.subplots(len(slices), len(cols), figsize=(4.6 * len(cols), 3.8 * len(slices)), squeeze=False)
for i, s in enumerate(slices):
    for j, (key, label) in enumerate(cols):
        ax = axes[i][j]
        gx, gz = arr(s[key]["gx"]), arr(s[key]["gz"])
        mag = np.hypot(gx, gz)
        q = ax.quiver(X, Z, gx, gz, mag, cmap="viridis", angles="xy", pivot="mid")
        fig.colorbar(q, ax=ax, label="|(g_x, g_z)| [m/s²]")
        if key != "difference":
            zero = s[key].get("zero_gx_x")
            if zero:
                zx = [np.nan if v is None else v for v in zero]
                ax.plot(zx, z, "r--", lw=1, label="g_x = 0")
                ax.legend(loc="upper right", fontsize=7)
        ax.set_title(f"{label}  {slice_title(s)}", fontsize=9)
        ax.set_xlabel("CoM x [m]")
        ax.set_ylabel("CoM z [m]")
        ax.set_xlim(x[0] - 0.02 * (x[-1] - x[0]), x[-1] + 0.02 * (x[-1] - x[0]))
fig.suptitle("ROM dynamics g over the CoM x–z plane (ẏ = %s)" % res["ydot"], fontsize=10)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)

fig, axes = plt.subplots(len(slices), len(cols) if has_cmp else 1, figsize=(4.6 * len(cols), 3.6 * len(slices)),
                         squeeze=False)
for i, s in enumerate(slices):
    vmax = max(s["rom"]["max_magnitude"], s["compare"]["max_magnitude"] if has_cmp else 0) or 1.0
    for j, (key, label) in enumerate(cols):
        ax = axes[i][j]
        gx, gy, gz = arr(s[key]["gx"]), arr(s[key]["gy"]), arr(s[key]["gz"])
        mag = np.sqrt(gx ** 2 + np.nan_to_num(gy) ** 2 + gz ** 2)
        im = ax.pcolormesh(X, Z, mag, shading="auto", cmap="magma", vmin=0, vmax=None if key == "difference" else vmax)
        fig.colorbar(im, ax=ax, label="|g| [m/s²]" if key != "difference" else "|Δg| [m/s²]")
        ax.set_title(f"|g|: {label}  {slice_title(s)}", fontsize=9)
        ax.set_xlabel("CoM x [m]")
        ax.set_ylabel("CoM z [m]")
fig.tight_layout()
fig.savefig(sys.argv[3], dpi=110)
