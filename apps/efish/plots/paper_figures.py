"""Figures 7-16 of the paper and report.{md,json}, from the outputs of `efish paper` (reads only
the CSV / JSON files it wrote)."""
import glob
import json
import os
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from plot_run import draw_scene, load  # noqa: E402

PERIOD = 1.25  # s, 0.8 Hz


def save(fig, out, name):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=100)
    plt.close(fig)


def write_whole(path, text):
    """Writes text to path through a temporary file, so a failure never leaves half a report."""
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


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
    report = []

    def q(quantity, ours, paper, unit):
        report.append({"quantity": quantity, "ours": None if ours is None else float(ours), "paper": paper, "unit": unit})

    # ---- fig. 7, 9: straight swim ----
    d, scene = load(os.path.join(out, "straight"))
    f, _ = load(os.path.join(out, "straight_free"))
    n = min(len(d), len(f))
    d, f = d[:n], f[:n]
    fig, ax = plt.subplots(figsize=(8, 6))
    trajectory(ax, d, scene)
    ax.set_title("fig. 7: straight swim toward the wall past A (right) and B (left)")
    save(fig, out, "fig07_straight_trajectory.png")
    full = d["t_s"] > PERIOD
    # Distance from the nose to the wall ahead (the robot swims along +x toward x = x_max).
    xmax = max(v[0] for b in scene["boundaries"] if b["tank"] for v in b["vertices_m"])
    d_front = xmax - d["x_m"]
    rel = {i: d[f"Ibar{i}_A"] / f[f"Ibar{i}_A"] - 1 for i in (1, 2, 3)}
    A, B = object_centre(scene, "A"), object_centre(scene, "B")

    # The period mean trails by half a period (~0.1 m at 0.17 m/s) and the side electrodes sit
    # 65 mm behind the nose, so an object's response peaks ~0.2 m past it: the two objects'
    # windows split at their midpoint shifted by 0.2 m.
    split = 0.5 * (A[0] + B[0]) + 0.2

    def drop(i, centre):
        w = full & ((d["x_m"] < split) if centre[0] < split else (d["x_m"] >= split))
        return -100 * rel[i][w].min() if w.any() else None

    q("I1 drop near B (left), mean currents", drop(1, B), 15, "%")
    q("I1 change near A (right)", drop(1, A), 0, "%")
    q("I3 drop near A (right)", drop(3, A), 10, "%")
    q("I3 change near B (left)", drop(3, B), 0, "%")
    q("I2 drop near A", drop(2, A), 8, "%")
    q("I2 drop near B", drop(2, B), 8, "%")
    # Wall: in the run without objects, where the mean front current departs by 1 % and by 2 %
    # from its value 0.5 m from the wall (the paper: noticeable within about 0.2-0.3 m).
    wf = xmax - f["x_m"]
    ref = np.interp(0.5, wf[::-1], f["Ibar2_A"][::-1])
    dev = np.abs(f["Ibar2_A"] / ref - 1)
    for pct in (1, 2):
        near = [x for x, v in zip(wf, dev) if v > pct / 100 and x < 0.5]
        q(f"wall effect on mean I2 ({pct} % below its value at d = 0.5 m) from d =",
          max(near) if near else None, "0.2-0.3", "m")
    q("mean I2 drop at the wall (last sample, no objects)", 100 * (1 - f["Ibar2_A"][-1] / ref), None, "%")
    # Undulation ripple: raw current against its centred period mean (the recorded mean trails by
    # half a period), and what is left of it in the mean (the mean minus its own centred mean).
    rate = 1.0 / np.median(np.diff(d["t_s"]))
    win = int(round(PERIOD * rate))

    def centred(x):
        return np.convolve(x, np.ones(win) / win, mode="same")

    for i in (1, 3):
        raw, mean = d[f"I{i}_A"], d[f"Ibar{i}_A"]
        sl = slice(win, len(raw) - win)
        ripple = 100 * np.max(np.abs(raw[sl] - centred(raw)[sl])) / raw[sl].mean()
        left = 100 * np.max(np.abs(mean[sl] - centred(mean)[sl])) / mean[sl].mean()
        q(f"undulation ripple of I{i} (max deviation from its period mean)", ripple, 7, "%")
        q(f"ripple left in the mean of I{i}", left, None, "%")
        q(f"ripple reduction by the period mean (I{i})", ripple / max(left, 1e-12), ">= 5 (target)", "x")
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
    # Variation (max - min) of the mean and the corrected I3 over [C, E] (as the target words it: the
    # mean goes from the straight to the bent body's value, which the correction should remove),
    # and over [C + one period, E] (once the period mean holds only bent swimming; most of the
    # curvature step is then already in, so the tank's slow drift weighs more).
    def variations(d, lo):
        w = (d["t_s"] >= lo - 1e-9) & (d["t_s"] <= E + 1e-9)
        return np.ptp(d["Ibar3_A"][w]), np.ptp(d["Ic3_A"][w]), w

    for lo, span in ((C, "between C and E"), (C + PERIOD, "between C + one period and E")):
        vm, vc, _ = variations(c, lo)
        q(f"variation of mean I3 {span}", 1e6 * vm, None, "uA")
        q(f"variation of corrected I3 {span}", 1e6 * vc, None, "uA")
        q(f"reduction of the I3 variation by the correction ({span})", vm / max(vc, 1e-30),
          ">= 3 (target)" if lo == C else None, "x")
    free_dir = os.path.join(out, "corner_turn_free")
    cf = None
    if os.path.exists(os.path.join(free_dir, "timeseries.csv")):
        cf = np.genfromtxt(os.path.join(free_dir, "timeseries.csv"), delimiter=",", names=True)
        vm, vc, _ = variations(cf, C)
        q("same turn in unbounded water: variation of mean I3 between C and E", 1e6 * vm, None, "uA")
        q("same turn in unbounded water: variation of corrected I3 between C and E", 1e6 * vc, None, "uA")
        q("same turn in unbounded water: reduction by the correction", vm / max(vc, 1e-30), ">= 3 (target)", "x")
        # The body moves the same in both runs (the tank only changes the field), so the tank run's
        # corrected I3 minus the unbounded run's is the tank's own influence along the path: what
        # the correction leaves because it is not a curvature effect.
        n = min(len(c), len(cf))
        if np.allclose(c["x_m"][:n], cf["x_m"][:n]) and np.allclose(c["y_m"][:n], cf["y_m"][:n]):
            w = variations(c[:n], C)[2]
            share = np.ptp((c["Ic3_A"][:n] - cf["Ic3_A"][:n])[w])
            q("variation between C and E of the tank's influence on corrected I3 (tank - unbounded, same path)",
              1e6 * share, None, "uA")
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
    q("closed-loop corner scenario: time with the head in the tank", asum["sim_time_s"], ">= 60 (target)", "s")
    q("closed-loop corner scenario: time the body touched a wall",
      asum.get("contact_ticks", 0) / asum["electric_rate_hz"], None, "s")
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
        surv = {"empty": [], "object": []}
        for r in runs:
            kind = "object" if "object" in os.path.basename(r) else "empty"
            rd, rs = load(r)
            with open(os.path.join(r, "summary.json")) as fh:
                s = json.load(fh)
            surv[kind].append(s["sim_time_s"])
            trajectory(axes[0 if kind == "empty" else 1], rd, rs)
        for ax, kind in zip(axes, ("empty", "object")):
            ax.set_title(f"fig. 16: closed loop, tank {kind}")
        save(fig, out, "fig16_trajectories.png")
        for kind, v in surv.items():
            if v:
                q(f"fig. 16 runs ({kind}): mean time in the tank (60 s max)", np.mean(v), "quite long", "s")

    write_whole(os.path.join(out, "report.json"), json.dumps(report, indent=2) + "\n")
    lines = ["# Reproduction of the paper's studies", "",
             "Geometry of the tank, objects and start points: paper/*.yaml (the paper does not give them).", "",
             "| quantity | ours | paper | unit |", "|---|---|---|---|"]
    for r in report:
        ours = "n/a" if r["ours"] is None else f'{r["ours"]:.3g}'
        lines.append(f'| {r["quantity"]} | {ours} | {r["paper"] if r["paper"] is not None else "-"} | {r["unit"]} |')
    write_whole(os.path.join(out, "report.md"), "\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
