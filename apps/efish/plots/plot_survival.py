"""Figure of a survival study (`efish paper --study survival`): reads DIR/survival.json, writes
DIR/survival.png. One panel per condition: the cells of the coverage grid (one body width) that
the runs' noses visited, shaded by how many runs did (from the 4 Hz paths), every run's nose path
in the tank coloured by how it ended (time limit, left the tank, nose in the object), its start
marked and each contact's onset as a red dot; below, the time each run lasted. The titles give
the paper's survival and the safe exploration (no contact, the threshold's coverage) rates."""
import json
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from plot_run import draw_scene  # noqa: E402

OUTCOMES = (("time limit", "survived", "tab:green"), ("left the tank", "left the tank", "tab:red"),
            ("object", "nose in the object", "tab:purple"))


def outcome(reason):
    for key, label, color in OUTCOMES:
        if key in reason:
            return label, color
    return reason, "0.3"


def covered_cells(ax, runs, scene, cell):
    """Shade the grid cells the runs' noses visited (how many runs visited each)."""
    tank = [b for b in (scene or {}).get("boundaries", []) if b.get("tank")]
    if not tank:
        return
    v = np.array(tank[0]["vertices_m"]).reshape(-1, 2)
    x0, y0 = v.min(axis=0)
    nx = int(np.ceil((v[:, 0].max() - x0) / cell - 1e-9))
    ny = int(np.ceil((v[:, 1].max() - y0) / cell - 1e-9))
    count = np.zeros((ny, nx))
    for r in runs:
        p = np.array(r.get("path_m") or [r["start_m"]])
        i = np.clip(((p[:, 0] - x0) // cell).astype(int), 0, nx - 1)
        j = np.clip(((p[:, 1] - y0) // cell).astype(int), 0, ny - 1)
        seen = np.zeros_like(count, dtype=bool)
        seen[j, i] = True
        count += seen
    count[count == 0] = np.nan
    top = max(2.0, 0.5 * len(runs))  # a cell one run visited is already visible
    ax.imshow(count, origin="lower", extent=(x0, x0 + nx * cell, y0, y0 + ny * cell),
              cmap="Blues", alpha=0.6, vmin=-0.4 * top, vmax=top, zorder=0,
              interpolation="nearest")


def main(path):
    with open(path) as fh:
        study = json.load(fh)
    kinds = study.get("conditions") or [k for k in ("empty", "object") if k in study]
    fig, axes = plt.subplots(2, len(kinds), figsize=(7.5 * len(kinds), 9.5), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 1]})
    for col, kind in enumerate(kinds):
        ax, bar = axes[0][col], axes[1][col]
        scene = study.get("scenes", {}).get(kind)
        if scene:
            draw_scene(ax, scene)
        runs = sorted((r for r in study["runs"] if r["kind"] == kind), key=lambda r: r["run"])
        covered_cells(ax, runs, scene, study.get("coverage_cell_m", 0.04))
        seen = set()
        for r in runs:
            label, color = outcome(r["end_reason"])
            p = np.array(r.get("path_m") or [r["start_m"]])
            ax.plot(p[:, 0], p[:, 1], "-", color=color, lw=0.7, alpha=0.8,  # nose, 4 Hz samples
                    label=None if label in seen else label)
            seen.add(label)
            ax.plot(*r["start_m"], "o", color=color, ms=4)
            ax.annotate(str(r["run"]), r["start_m"], fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
            if label != "survived":
                ax.plot(p[-1, 0], p[-1, 1], "x", color=color, ms=7)
            for q in r.get("contact_points_m", []):
                ax.plot(q[0], q[1], "o", color="red", ms=3.5,
                        label=None if "contact" in seen else "contact")
                seen.add("contact")
        s = study[kind]
        where = f"{kind} tank" if kind in ("empty", "object") else kind
        title = (f"{where}: {100 * s['survived_fraction']:.0f} % of {s['runs']} runs "
                 f"lasted {study['duration_s']:.0f} s (seed {study['seed']})")
        if "safe_explore_fraction" in s:
            lo, hi = s["safe_explore_ci95"]
            title += (f"\nsafe exploration {100 * s['safe_explore_fraction']:.0f} % "
                      f"({100 * lo:.0f}-{100 * hi:.0f} %), mean coverage "
                      f"{100 * s['mean_coverage']:.1f} % (shaded: cells visited)")
        ax.set_title(title, fontsize=10)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(fontsize=8, loc="upper right")
        bar.bar([r["run"] for r in runs], [r["sim_time_s"] for r in runs],
                color=[outcome(r["end_reason"])[1] for r in runs])
        bar.axhline(study["duration_s"], color="k", lw=0.8, ls="--")
        bar.set_xlabel("run (o: start of the path above, x: where it ended)")
        bar.set_ylabel("time in the tank [s]")
    fig.tight_layout()
    out = os.path.join(os.path.dirname(os.path.abspath(path)), "survival.png")
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, out)


if __name__ == "__main__":
    main(sys.argv[1])
