"""Figures 7-16 of the paper from the outputs of `efish paper` (reads only the CSV / JSON / YAML
files it wrote). It only draws: the report's quantities are measured in C++ (efish::studies,
MeasurePaperReport), which writes report.json and report.md."""
import glob
import json
import os
import sys

import matplotlib
import numpy as np
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from plot_run import draw_scene, load  # noqa: E402


def gait_period(run):
    """One gait period [s] of a run, from its resolved scenario (robot.gait.frequency_hz)."""
    with open(os.path.join(run, "scenario.resolved.yaml")) as f:
        return 1.0 / float(yaml.safe_load(f)["robot"]["gait"]["frequency_hz"])


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=100)
    plt.close(fig)


def trajectory(ax, d, scene, label=None, color="b"):
    draw_scene(ax, scene)
    ax.plot(d["x_m"], d["y_m"], "-", color=color, lw=1, label=label)
    ax.plot(d["x_m"][0], d["y_m"][0], "o", color=color, ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def object_centre(scene, name):
    for b in scene["boundaries"]:
        if name in b["name"] and not b["tank"]:
            v = np.array(b["vertices_m"])
            return v.mean(axis=0)
    return None


def main(out):
    # ---- fig. 7, 9: straight swim ----
    d, scene = load(os.path.join(out, "straight"))
    f, _ = load(os.path.join(out, "straight_free"))
    n = min(len(d), len(f))
    d, f = d[:n], f[:n]
    fig, ax = plt.subplots(figsize=(8, 6))
    trajectory(ax, d, scene)
    ax.set_title("fig. 7: straight swim toward the wall past A (right) and B (left)")
    save(fig, out, "fig07_straight_trajectory.png")
    full = d["t_s"] > gait_period(os.path.join(out, "straight"))
    # Distance from the nose to the wall ahead (the robot swims along +x toward x = x_max).
    xmax = max(v[0] for b in scene["boundaries"] if b["tank"] for v in b["vertices_m"])
    d_front = xmax - d["x_m"]
    A, B = object_centre(scene, "A"), object_centre(scene, "B")
    wf = xmax - f["x_m"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for ax, i in zip(axes, (1, 2, 3)):
        ax.plot(d_front, d[f"I{i}_A"] * 1e3, lw=0.7, label=f"I{i}")
        ax.plot(d_front[full], d[f"Ibar{i}_A"][full] * 1e3, "--", label=f"mean I{i}")
        ax.plot(wf[full[: len(wf)]], f[f"Ibar{i}_A"][full[: len(wf)]] * 1e3, ":", label=f"mean I{i}, no objects")
        ax.set_ylabel("[mA]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].invert_xaxis()
    axes[-1].set_xlabel("distance d from the nose to the wall ahead [m]")
    for ax in axes:
        for centre, name in ((A, "A"), (B, "B")):
            ax.axvline(xmax - centre[0], color="0.5", lw=0.8, ls="-.")
            ax.text(xmax - centre[0], ax.get_ylim()[1], name, va="top", fontsize=8)
    axes[0].set_title("fig. 9: currents vs distance to the wall")
    save(fig, out, "fig09_currents_vs_wall_distance.png")

    # ---- fig. 8: field around A ----
    fdir = os.path.join(out, "field")
    if os.path.exists(os.path.join(fdir, "field.csv")):
        g = np.genfromtxt(os.path.join(fdir, "field.csv"), delimiter=",", names=True)
        with open(os.path.join(fdir, "scene.json")) as fh:
            fscene = json.load(fh)
        nx = len(np.unique(g["x_m"]))
        shape = (len(g) // nx, nx)
        X, Y = g["x_m"].reshape(shape), g["y_m"].reshape(shape)
        fig, ax = plt.subplots(figsize=(7, 6))
        c = ax.contourf(X, Y, g["phi_V"].reshape(shape), 30, cmap="RdBu_r")
        fig.colorbar(c, label="phi [V]", shrink=0.8)
        ax.streamplot(X, Y, g["Ex_V_m"].reshape(shape), g["Ey_V_m"].reshape(shape), color="k", density=1.4, linewidth=0.5)
        draw_scene(ax, fscene)
        ax.set_xlim(X.min(), X.max())
        ax.set_ylim(Y.min(), Y.max())
        ax.set_aspect("equal")
        ax.set_title("fig. 8: electric field lines around object A")
        save(fig, out, "fig08_field_around_A.png")

    # ---- fig. 10, 11, 13: preset corner turn ----
    c, cscene = load(os.path.join(out, "corner_turn"))
    C, E = 5.0, 11.0
    fig, ax = plt.subplots(figsize=(8, 6))
    trajectory(ax, c, cscene)
    for t0, lab in ((C, "C"), (E, "E")):
        k = np.argmin(np.abs(c["t_s"] - t0))
        ax.plot(c["x_m"][k], c["y_m"][k], "rs")
        ax.annotate(lab, (c["x_m"][k], c["y_m"][k]), textcoords="offset points", xytext=(5, 5))
    ax.set_title("fig. 10: preset turn (alpha = 20 deg to the right between C and E)")
    save(fig, out, "fig10_corner_turn_trajectory.png")
    fig, ax = plt.subplots(figsize=(9, 4))
    for i in (1, 2, 3):
        ax.plot(c["t_s"], c[f"I{i}_A"] * 1e3, lw=0.7, label=f"I{i}")
        ax.plot(c["t_s"], c[f"Ibar{i}_A"] * 1e3, "--", label=f"mean I{i}")
    for t0 in (C, E):
        ax.axvline(t0, color="k", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[mA]")
    ax.legend(fontsize=7, ncol=3)
    ax.set_title("fig. 11: currents during the preset turn")
    save(fig, out, "fig11_corner_turn_currents.png")
    free_dir = os.path.join(out, "corner_turn_free")
    cf = None
    if os.path.exists(os.path.join(free_dir, "timeseries.csv")):
        cf = np.genfromtxt(os.path.join(free_dir, "timeseries.csv"), delimiter=",", names=True)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(c["t_s"], c["Ibar3_A"] * 1e3, label="mean I3")
    ax.plot(c["t_s"], c["Ic3_A"] * 1e3, label="corrected I3")
    if cf is not None:
        ax.plot(cf["t_s"], cf["Ibar3_A"] * 1e3, ":", color="C0", label="mean I3, unbounded water")
        ax.plot(cf["t_s"], cf["Ic3_A"] * 1e3, ":", color="C1", label="corrected I3, unbounded water")
    for t0 in (C, E):
        ax.axvline(t0, color="k", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[mA]")
    ax.legend()
    ax.set_title("fig. 13: mean and corrected I3 during the preset turn")
    save(fig, out, "fig13_correction.png")

    # ---- fig. 12: free-space table ----
    tpath = os.path.join(out, "free_space.csv")
    if os.path.exists(tpath):
        with open(tpath) as fh:
            rows = [line for line in fh if not line.startswith("#")]
        t = np.genfromtxt(rows, delimiter=",", names=True)
        fig, ax = plt.subplots(figsize=(7, 4))
        for i in (1, 2, 3):
            ax.plot(t["alpha_deg"], t[f"I{i}_A"] * 1e3, "o-", label=f"mean I{i} (free space)")
        ax.set_xlabel("alpha [deg] (> 0: bent to the left)")
        ax.set_ylabel("[mA]")
        ax.legend()
        ax.set_title("fig. 12: free-space mean currents vs curvature")
        save(fig, out, "fig12_free_space_table.png")

    # ---- fig. 14, 15: closed-loop corner avoidance ----
    a, ascene = load(os.path.join(out, "corner_avoidance"))
    with open(os.path.join(out, "corner_avoidance", "summary.json")) as fh:
        asum = json.load(fh)
    fig, ax = plt.subplots(figsize=(8, 6))
    trajectory(ax, a, ascene)
    ax.set_title(f'fig. 14: closed-loop corner avoidance ({asum["end_reason"]} at {asum["sim_time_s"]:.1f} s)')
    save(fig, out, "fig14_corner_avoidance.png")
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for i in (1, 2, 3):
        axes[0].plot(a["t_s"], a[f"Ibar{i}_A"] * 1e3, label=f"mean I{i}")
    axes[0].set_ylabel("[mA]")
    axes[1].plot(a["t_s"], a["c_h"], label="c_h")
    axes[1].plot(a["t_s"], a["c_f"], label="c_f")
    axes[2].plot(a["t_s"], a["alpha_cmd_deg"], label="alpha [deg]")
    axes[3].plot(a["t_s"], a["q1_deg"], label="q1")
    axes[3].plot(a["t_s"], a["q2_deg"], label="q2")
    axes[3].set_xlabel("t [s]")
    for ax in axes:
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title("fig. 15: mean currents, c_h, c_f, alpha, q1, q2")
    save(fig, out, "fig15_avoidance_signals.png")

    # ---- fig. 16: several closed-loop runs ----
    # Run folders only (a figure of an earlier call, fig16_trajectories.png, matches the pattern too).
    runs = sorted(r for r in glob.glob(os.path.join(out, "fig16_*"))
                  if os.path.isfile(os.path.join(r, "timeseries.csv")))
    if runs:
        fig, axes = plt.subplots(1, 2, figsize=(14, 5.5))
        for r in runs:
            kind = "object" if "object" in os.path.basename(r) else "empty"
            rd, rs = load(r)
            trajectory(axes[0 if kind == "empty" else 1], rd, rs)
        for ax, kind in zip(axes, ("empty", "object")):
            ax.set_title(f"fig. 16: closed loop, tank {kind}")
        save(fig, out, "fig16_trajectories.png")


if __name__ == "__main__":
    main(sys.argv[1])
