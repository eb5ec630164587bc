"""Timing of a networked run (reads DIR/network.csv, writes DIR/network.png): per-tick latency
(body sent -> command back), electric solve time, and lateness against the real-time deadline."""
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(d):
    t = np.atleast_1d(np.genfromtxt(os.path.join(d, "network.csv"), delimiter=",", names=True))
    if t.size < 2:
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 3.8), gridspec_kw={"width_ratios": [2.2, 1]})
    a.plot(t["t_s"], t["latency_ms"], lw=0.8, label="latency (body -> command)")
    a.plot(t["t_s"], t["solve_ms"], lw=0.8, label="electric solve")
    late = t["lateness_ms"]
    if np.isfinite(late).any():
        period = np.median(np.diff(t["t_s"])) * 1e3
        a.axhline(period, color="r", lw=0.8, ls="--", label=f"tick period {period:.0f} ms")
        miss = late > 0
        a.plot(t["t_s"][miss], t["latency_ms"][miss], "rx", ms=4,
               label=f"missed deadline ({miss.sum()} of {len(t)})")
    a.set_xlabel("simulated time [s]")
    a.set_ylabel("ms")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    lat = t["latency_ms"]
    b.hist(lat, bins=40, color="C0")
    for q, ls in ((50, "-"), (99, "--")):
        b.axvline(np.percentile(lat, q), color="k", ls=ls, lw=0.8,
                  label=f"p{q} {np.percentile(lat, q):.1f} ms")
    b.set_xlabel("latency [ms]")
    b.set_ylabel("ticks")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "network.png"), dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
