"""efish from Python, as a notebook would use it (docs/python.md): load the default scenario,
run 10 s of the closed loop, plot the electrode currents and the nose's path, and solve the
electric problem at the start pose.

    PYTHONPATH=build/python python3 examples/notebook_quickstart.py [--out DIR] [--duration S]

Writes DIR/quickstart.png (default out/quickstart); needs no display."""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import efish  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/quickstart")
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args()

    scenario = efish.load_scenario(os.path.join(HERE, "..", "scenarios", "default.yaml"),
                                   set=[f"simulation.duration_s={args.duration}"])
    run = efish.run(scenario)
    ts, summary = run["timeseries"], run["summary"]
    print(f"{summary['scenario']}: {summary['end_reason']} after {summary['sim_time_s']:.1f} s, "
          f"mean speed {summary['mean_speed_m_s']:.3f} m/s, {summary['realtime_factor']:.1f}x real time")

    start = efish.currents(scenario)
    print("currents at the start pose [mA]:",
          ", ".join(f"{k} {1e3 * v:.3f}" for k, v in start["currents_A"].items()))

    fig, (ax_i, ax_xy) = plt.subplots(1, 2, figsize=(12, 4.5))
    for k in range(1, 6):
        ax_i.plot(ts["t_s"], 1e3 * ts[f"I{k}_A"], label=f"e{k}")
    ax_i.set_xlabel("t [s]")
    ax_i.set_ylabel("current [mA]")
    ax_i.legend(ncol=5, fontsize=8)
    for seg, e in zip(start["mesh"]["segments_m"], start["mesh"]["electrode"]):
        ax_xy.plot(seg[:, 0], seg[:, 1], color="tab:orange" if e >= 0 else "0.4", lw=1)
    ax_xy.plot(ts["x_m"], ts["y_m"], color="tab:blue", label="nose")
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.legend()
    fig.suptitle(f"efish quickstart: {args.duration:g} s of {summary['scenario']}")
    fig.tight_layout()
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "quickstart.png")
    fig.savefig(path, dpi=100)
    print("figure:", path)


if __name__ == "__main__":
    main()
