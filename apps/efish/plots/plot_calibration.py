"""Calibration figures: measured vs fitted currents, residuals vs object distance."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, out):
    with open(src) as f:
        r = json.load(f)
    ms = r["measurements"]
    fig, ax = plt.subplots(figsize=(6, 6))
    for e in ["e1", "e2", "e3", "e4", "e5"]:
        sel = [m for m in ms if m["electrode"] == e]
        ax.plot([abs(m["model_A"]) * 1e3 for m in sel], [abs(m["measured_A"]) * 1e3 for m in sel], "o", ms=4, label=e)
    lim = [min(abs(m["model_A"]) for m in ms) * 1e3 * 0.9, max(abs(m["model_A"]) for m in ms) * 1e3 * 1.1]
    ax.plot(lim, lim, "k-", lw=1)
    ax.plot(lim, [1.1 * x for x in lim], "k:", lw=1, label="+-10 %")
    ax.plot(lim, [0.9 * x for x in lim], "k:", lw=1)
    ax.set_xlabel("|fitted current| [mA]")
    ax.set_ylabel("|measured current| [mA]")
    ax.set_title(f'eta = {r["eta_m"]:.5g} m +- {r["eta_std_error_m"]:.2g}')
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "measured_vs_fitted.png"), dpi=100)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    sel = [m for m in ms if m["object_distance_m"] is not None]
    ax.plot([m["object_distance_m"] for m in sel], [m["residual_sigma"] for m in sel], "o", ms=4)
    ax.axhline(0, color="k", lw=1)
    ax.set_xlabel("object distance to the robot's nose frame origin [m]")
    ax.set_ylabel("residual [sigma]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "residuals_vs_distance.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
