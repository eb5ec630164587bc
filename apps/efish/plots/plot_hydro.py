"""Free-swimming speed curves of the hydro validation report -> PNG."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    with open(src) as f:
        r = json.load(f)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    f = r["speed_vs_frequency"]
    a = r["speed_vs_amplitude"]
    axes[0].plot([p["frequency_hz"] for p in f], [p["speed_m_s"] for p in f], "o-", label="U")
    axes[0].plot([p["frequency_hz"] for p in f], [p["wave_speed_m_s"] for p in f], "k--", label="wave speed c")
    # The fixed parameters of each sweep, from its points.
    axes[0].set_xlabel(
        f"frequency nu [Hz] (A = {f[0]['amplitude_deg']:g} deg, k = {f[0]['wave_number']:g})")
    axes[0].set_ylabel("speed [m/s]")
    axes[0].legend()
    axes[1].plot([p["amplitude_deg"] for p in a], [p["speed_m_s"] for p in a], "o-")
    axes[1].set_xlabel(
        f"amplitude A [deg] (nu = {a[0]['frequency_hz']:g} Hz, k = {a[0]['wave_number']:g})")
    axes[1].set_ylabel("speed [m/s]")
    axes[2].plot([p["frequency_hz"] for p in f], [p["slip"] for p in f], "o-", label="slip U/c")
    axes[2].plot([p["frequency_hz"] for p in f], [p["strouhal"] for p in f], "s-", label="Strouhal")
    axes[2].set_xlabel("frequency nu [Hz]")
    axes[2].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("AmphiBot, prescribed joints, Lighthill reactive + resistive fluid forces")
    fig.tight_layout()
    fig.savefig(dst, dpi=100)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
