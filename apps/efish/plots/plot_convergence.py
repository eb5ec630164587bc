"""Log-log plot of a convergence report (bem_convergence.json) -> PNG."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    with open(src) as f:
        cases = json.load(f)["cases"]
    elements = [e for e in ("constant", "quadratic") if any(c["element"] == e for c in cases)]
    fig, axes = plt.subplots(1, len(elements), figsize=(6.5 * len(elements), 5.5), sharey=True,
                             squeeze=False)
    axes = axes[0]
    for ax, element in zip(axes, elements):
        for c in cases:
            if c["element"] != element:
                continue
            key = "error_" + c["order_quantity"]
            h = [1.0 / n for n in c["n"]]
            p = "exact" if c["order_fitted"] is None else f'p={c["order_fitted"]:.2f}'
            err = [max(e, 1e-16) for e in c[key]]
            ax.loglog(h, err, "o-", label=f'{c["name"]} ({c["order_quantity"]}, {p})')
        p = 2 if element == "constant" else 3
        ns = [n for c in cases if c["element"] == element for n in c["n"]]
        h0 = [1.0 / min(ns), 1.0 / max(ns)]
        ax.loglog(h0, [1e-2 * (x / h0[0]) ** p for x in h0], "k--", label=f"slope {p}")
        ax.set_title(f"{element} elements")
        ax.set_xlabel("h = 1/n")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("relative error")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
