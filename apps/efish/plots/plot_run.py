"""Figures of one run: trajectory in the tank and the currents (reads DIR/timeseries.csv, DIR/scene.json)."""
import json
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(d):
    data = np.genfromtxt(os.path.join(d, "timeseries.csv"), delimiter=",", names=True)
    with open(os.path.join(d, "scene.json")) as f:
        scene = json.load(f)
    return np.atleast_1d(data), scene


def draw_scene(ax, scene):
    for b in scene["boundaries"]:
        v = np.array(b["vertices_m"] + [b["vertices_m"][0]])
        if b["tank"]:
            ax.plot(v[:, 0], v[:, 1], "k-", lw=2)
        else:
            ax.fill(v[:, 0], v[:, 1], color="0.6")
            ax.text(v[:, 0].mean(), v[:, 1].mean(), b["name"].replace("object ", "").strip("'"),
                    ha="center", va="center", fontsize=8, clip_on=True)


def draw_bodies(ax, scene):
    """The robot's outline and heading at regular times (scene.json's once-a-second outlines,
    thinned to at most 12 so that they stay apart), the first and last labelled with their time."""
    outlines = scene.get("robot_outlines", [])
    if not outlines:
        return
    step = max(1, int(np.ceil(len(outlines) / 12)))
    shown = outlines[::step]
    if shown[-1] is not outlines[-1]:
        shown.append(outlines[-1])
    for k, o in enumerate(shown):
        v = np.array(o["vertices_m"] + [o["vertices_m"][0]])
        ax.fill(v[:, 0], v[:, 1], facecolor=(0.88, 0.48, 0.0, 0.35), edgecolor=(0.48, 0.26, 0.0),
                lw=0.6, label="body (every %g s)" % step if k == 0 else None)
        h = np.radians(o["heading_deg"])
        tip = np.array(o["vertices_m"])
        # The nose is the outline point farthest along the heading.
        along = tip @ np.array([np.cos(h), np.sin(h)])
        nose = tip[np.argmax(along)]
        ax.annotate("", xy=(nose[0] + 0.05 * np.cos(h), nose[1] + 0.05 * np.sin(h)), xytext=nose,
                    arrowprops=dict(arrowstyle="->", lw=0.8, color="k"))
        if k in (0, len(shown) - 1):
            ax.text(nose[0], nose[1] + 0.03, "t = %.0f s" % o["t_s"], fontsize=7, ha="center")


def main(d):
    data, scene = load(d)
    fig, ax = plt.subplots(figsize=(8, 6))
    draw_scene(ax, scene)
    draw_bodies(ax, scene)
    ax.plot(data["x_m"], data["y_m"], "b-", lw=1, label="head (nose)")
    ax.plot(data["x_m"][0], data["y_m"][0], "go", label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8)
    ax.set_title(os.path.basename(os.path.normpath(d)))
    fig.tight_layout()
    fig.savefig(os.path.join(d, "trajectory.png"), dpi=100)
    plt.close(fig)

    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    t = data["t_s"]
    for i, c in zip((1, 2, 3), ("C0", "C1", "C2")):
        axes[0].plot(t, data[f"I{i}_A"] * 1e3, color=c, lw=0.7, label=f"I{i}")
        axes[0].plot(t, data[f"Ibar{i}_A"] * 1e3, color=c, lw=1.5, ls="--", label=f"mean I{i}")
    axes[0].set_ylabel("head currents [mA]")
    axes[0].legend(fontsize=7, ncol=3)
    axes[1].plot(t, data["c_f"], label="c_f")
    axes[1].plot(t, data["c_h"], label="c_h")
    axes[1].plot(t, data["alpha_cmd_deg"] / 10, label="alpha / 10 [deg]")
    axes[1].set_ylabel("sensed changes, curvature")
    axes[1].legend(fontsize=7)
    axes[2].plot(t, data["q1_deg"], label="q1")
    axes[2].plot(t, data["q2_deg"], label="q2")
    axes[2].set_ylabel("joints [deg]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=7)
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "currents.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
