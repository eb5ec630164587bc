"""Figure of the eta study (`efish eta --study`): reads DIR/eta_study.json, writes
DIR/eta_study.png. Top: eta (least squares) and the per-electrode ratios against each factor,
the paper's 16.5 mm as a line. Bottom: relative current changes near a wall and near columns,
2-D (any eta) against 3-D, per measurement electrode."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {"depth_m": "water depth [m]", "height_m": "axis above the floor [m]",
          "bend_rad": "S-bend q1 = -q2 [rad]", "wall_m": "gap to the wall [m]"}


def main(path, png):
    with open(path) as fh:
        study = json.load(fh)
    factors = [f for f in LABELS if any(r["factor"] == f for r in study["eta"])]
    causes = sorted({c["cause"] for c in study["changes"]})
    fig, axes = plt.subplots(2, max(len(factors), len(causes)), figsize=(16, 8.5), squeeze=False)
    for k, f in enumerate(factors):
        ax = axes[0][k]
        rows = [r for r in study["eta"] if r["factor"] == f]
        x = [r["value"] for r in rows]
        ax.plot(x, [1e3 * r["eta_m"] for r in rows], "ko-", lw=2, label="eta (least squares)")
        for e in range(5):
            ax.plot(x, [1e3 * r["per_electrode_m"][e] for r in rows], ".--", lw=0.8,
                    label=f"e{e + 1}: I3/I2")
        paper_mm = 1e3 * study["paper_eta_m"]
        ax.axhline(paper_mm, color="tab:red", lw=1, label=f"paper {paper_mm:g} mm")
        ax.set_xlabel(LABELS[f])
        ax.set_ylabel("eta [mm]")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7)
    for k in range(len(factors), axes.shape[1]):
        axes[0][k].axis("off")
    for k, cause in enumerate(causes):
        ax = axes[1][k]
        for e, color in zip(("e1", "e2", "e3"), ("tab:blue", "tab:orange", "tab:green")):
            rows = [c for c in study["changes"] if c["cause"] == cause and c["electrode"] == e]
            g = [c["gap_m"] for c in rows]
            ax.plot(g, [100 * c["change_2d"] for c in rows], "s--", color=color, label=f"{e} 2-D")
            ax.plot(g, [100 * c["change_3d"] for c in rows], "o-", color=color, label=f"{e} 3-D")
        ax.set_title(cause)
        ax.set_xlabel("gap [m]")
        ax.set_ylabel("dI/I [%]")
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7)
    for k in range(len(causes), axes.shape[1]):
        axes[1][k].axis("off")
    fig.suptitle(f"eta study: {study['scenario']} (2-D {study['elements_2d']} elements, "
                 f"3-D {study['elements_3d']} triangles)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
