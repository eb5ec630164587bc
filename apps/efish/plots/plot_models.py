"""Figures 9, 11 and 13 of the paper on both electric models, from the outputs of `efish paper
--study models` (OUT/2d and OUT/3d: each run's timeseries.csv and scenario.resolved.yaml). The
models' currents differ in scale (the 2-D ones are per metre of depth times eta), so each is drawn
as its change relative to a reference: the same swim without objects (fig. 9), the value at the
turn's start C (figs. 11, 13). It only draws: the numbers of models.md are measured in C++."""
import os
import sys

import matplotlib
import numpy as np
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODELS = (("2d", "2-D", "-"), ("3d", "3-D", "--"))
# The drops the paper reports near the objects (its text on fig. 9), per electrode.
PAPER_DROPS = {1: (15.0, "B"), 2: (8.0, "A and B"), 3: (10.0, "A")}


def series(run):
    return np.atleast_1d(np.genfromtxt(os.path.join(run, "timeseries.csv"), delimiter=",",
                                       names=True))


def resolved(run):
    with open(os.path.join(run, "scenario.resolved.yaml")) as f:
        return yaml.safe_load(f)


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=100)
    plt.close(fig)


def at(t, values, t0):
    """The value at the first sample at or after t0 (NaN when the run ends before t0)."""
    k = np.searchsorted(t, t0 - 1e-9)
    return values[k] if k < len(values) else np.nan


def straight_swim(out):
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    s = resolved(os.path.join(out, "2d", "straight"))
    xmax = s["tank"]["center_m"][0] + 0.5 * s["tank"]["size_m"][0]
    for key, label, ls in MODELS:
        run = os.path.join(out, key, "straight")
        d, f = series(run), series(os.path.join(out, key, "straight_free"))
        n = min(len(d), len(f))
        d, f = d[:n], f[:n]
        full = d["t_s"] > 1.0 / resolved(run)["robot"]["gait"]["frequency_hz"]
        for ax, i in zip(axes, (1, 2, 3)):
            rel = 100 * (d[f"Ibar{i}_A"] / f[f"Ibar{i}_A"] - 1)
            ax.plot(xmax - d["x_m"][full], rel[full], ls, lw=1.2, label=f"{label} model")
    for ax, i in zip(axes, (1, 2, 3)):
        drop, where = PAPER_DROPS[i]
        ax.axhline(-drop, color="0.3", ls=":", lw=0.9, label=f"paper: -{drop:g} % near {where}")
        ax.axhline(0, color="0.7", lw=0.6)
        for o in s.get("objects", []):
            ax.axvline(xmax - o["center_m"][0], color="0.5", lw=0.8, ls="-.")
            ax.text(xmax - o["center_m"][0], 0.97, f' {o["name"]}', va="top", fontsize=8,
                    transform=ax.get_xaxis_transform())
        ax.set_ylabel(f"mean I{i} / no objects - 1 [%]")
        ax.legend(fontsize=7, loc="lower left")
        ax.grid(alpha=0.3)
    axes[0].invert_xaxis()
    axes[-1].set_xlabel("distance d from the nose to the wall ahead [m]")
    axes[0].set_title("fig. 9 on both models: the objects' change of the mean currents")
    save(fig, out, "models_fig09.png")


def corner_turn(out):
    s = resolved(os.path.join(out, "2d", "corner_turn"))
    C, E = (p["t_s"] for p in s["control"]["schedule"][:2])
    fig11, ax11 = plt.subplots(figsize=(9, 4.5))
    fig13, ax13 = plt.subplots(figsize=(9, 4.5))
    for key, label, ls in MODELS:
        c = series(os.path.join(out, key, "corner_turn"))
        t = c["t_s"]
        for i in (1, 2, 3):
            m = c[f"Ibar{i}_A"]
            ax11.plot(t, 100 * (m / at(t, m, C) - 1), ls, color=f"C{i - 1}", lw=1.1,
                      label=f"mean I{i}, {label}")
        for col, name, colour in (("Ibar3_A", "mean I3", "C0"), ("Ic3_A", "corrected I3", "C1")):
            v = c[col]
            ax13.plot(t, 100 * (v / at(t, v, C) - 1), ls, color=colour, lw=1.1,
                      label=f"{name}, {label}")
    for ax, title in ((ax11, "fig. 11 on both models: the mean currents during the preset turn"),
                      (ax13, "fig. 13 on both models: mean and corrected I3 during the turn")):
        for t0, name in ((C, "C"), (E, "E")):
            ax.axvline(t0, color="k", lw=0.8)
            ax.text(t0, 0.97, f" {name}", va="top", transform=ax.get_xaxis_transform())
        ax.set_xlabel("t [s]")
        ax.set_ylabel("change from the value at C [%]")
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3)
        ax.set_title(title)
    save(fig11, out, "models_fig11.png")
    save(fig13, out, "models_fig13.png")


def main(out):
    straight_swim(out)
    corner_turn(out)


if __name__ == "__main__":
    main(sys.argv[1])
