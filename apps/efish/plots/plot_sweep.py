"""Figure of a parameter sweep (`efish sweep`): reads DIR/sweep.json, writes DIR/sweep.png.
One swept key: the mean speed and the time each run lasted against the key's value. Two keys:
the mean speed as a map over the grid (random samples: a scatter coloured by the mean speed).
Runs that failed are marked with a cross. Values that are lists (positions) are shown by label."""
import json
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def as_number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def axis_values(rows, key):
    """Numbers if every value is a number, else category positions and their labels."""
    texts = [r[key] for r in rows]
    numbers = [as_number(t) for t in texts]
    if all(x is not None for x in numbers):
        return np.array(numbers), None
    labels = list(dict.fromkeys(texts))
    return np.array([labels.index(t) for t in texts], dtype=float), labels


def metric(rows, key):
    return np.array([r[key] if r["status"] == "ok" and r[key] is not None else np.nan
                     for r in rows], dtype=float)


def main(out):
    with open(f"{out}/sweep.json") as fh:
        sweep = json.load(fh)
    rows, keys = sweep["rows"], sweep["parameters"]
    failed = np.array([r["status"] != "ok" for r in rows])
    speed, lasted = metric(rows, "mean_speed_m_s"), metric(rows, "sim_time_s")
    if len(keys) == 1:
        x, labels = axis_values(rows, keys[0])
        order = np.argsort(x, kind="stable")
        fig, axes = plt.subplots(2, 1, figsize=(7, 6.5), sharex=True)
        for ax, y, name in ((axes[0], speed, "mean speed [m/s]"), (axes[1], lasted, "run lasted [s]")):
            ax.plot(x[order], y[order], "o-", color="tab:blue")
            if failed.any():
                ax.plot(x[failed], np.zeros(failed.sum()), "x", color="tab:red", label="failed")
                ax.legend()
            ax.set_ylabel(name)
            ax.grid(alpha=0.3)
        if labels:
            axes[1].set_xticks(range(len(labels)), labels, rotation=30, ha="right")
        axes[1].set_xlabel(keys[0])
    elif len(keys) == 2:
        x, xl = axis_values(rows, keys[0])
        y, yl = axis_values(rows, keys[1])
        fig, ax = plt.subplots(figsize=(7.5, 6))
        if sweep["kind"] == "grid":
            xs, ys = np.unique(x), np.unique(y)
            grid = np.full((len(ys), len(xs)), np.nan)
            for xi, yi, v in zip(x, y, speed):
                grid[np.searchsorted(ys, yi), np.searchsorted(xs, xi)] = v
            mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5, grid,
                                 cmap="viridis", shading="flat")
            ax.set_xticks(range(len(xs)), xl if xl else [f"{v:g}" for v in xs], rotation=30)
            ax.set_yticks(range(len(ys)), yl if yl else [f"{v:g}" for v in ys])
            for (xi, yi) in zip(x[failed], y[failed]):
                ax.plot(np.searchsorted(xs, xi), np.searchsorted(ys, yi), "x", color="tab:red", ms=12)
        else:
            mesh = ax.scatter(x, y, c=speed, cmap="viridis", s=40)
            ax.plot(x[failed], y[failed], "x", color="tab:red", ms=10, label="failed")
        fig.colorbar(mesh, ax=ax, label="mean speed [m/s]")
        ax.set_xlabel(keys[0])
        ax.set_ylabel(keys[1])
    else:
        return
    fig.suptitle(f"{sweep['sweep']}: {len(rows)} runs ({sweep['kind']}), {int(failed.sum())} failed")
    fig.tight_layout()
    fig.savefig(f"{out}/sweep.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1])
