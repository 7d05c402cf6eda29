#!/usr/bin/python3
"""Scaling chart of `hvss-bench scaling --json` for docs/PERFORMANCE.md.

Two panels on log-log axes against the number of nodes: the tissue's time per server step and
the collision's (preprocessing + BVH refit + penetration query), medians over the steps in
contact, per tissue tier; the kidney resamples as a line, SOFA's raptor (a shape no one here
made) as a separate marker. Dotted guides: slope 1 (linear in points) and slope 2/3 (surface
size) through the smallest kidney, and each series' fitted slope in the legend.

Uses Debian's python3-matplotlib (deploy/setup.sh). Usage:
  build/bin/hvss-bench scaling --json > docs/scaling.json
  bench/plots/scaling_plot.py docs/scaling.json [--out docs/scaling.png]
"""

import argparse
import json
import math
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"mass_point": ("tab:orange", "mass points"), "fem": ("tab:blue", "corotational FEM")}


def slope(xs, ys):
    """Least-squares slope of log y against log x."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="output of hvss-bench scaling --json")
    parser.add_argument("--out", default=None, help="PNG to write (default: beside the JSON)")
    args = parser.parse_args()
    path = pathlib.Path(args.json)
    runs = [r for r in json.loads(path.read_text())["runs"] if not r.get("error")]
    out = pathlib.Path(args.out) if args.out else path.with_suffix(".png")

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, key, title in ((axes[0], "tissue_us", "tissue (sub-steps) per server step"),
                           (axes[1], "collision_us", "collision per server step")):
        smallest = None
        for model, (colour, label) in STYLE.items():
            kid = sorted((r for r in runs if r["model"] == model and r["name"] != "raptor"),
                         key=lambda r: r["nodes"])
            if not kid:
                continue
            xs = [r["nodes"] for r in kid]
            ys = [r[key] for r in kid]
            ax.plot(xs, ys, "o-", color=colour,
                    label=f"kidney, {label}: slope {slope(xs, ys):.2f}")
            for r in (r for r in runs if r["model"] == model and r["name"] == "raptor"):
                ax.plot([r["nodes"]], [r[key]], "*", color=colour, markersize=13,
                        markeredgecolor="black", label=f"raptor (SOFA), {label}")
            if smallest is None or xs[0] < smallest[0]:
                smallest = (xs[0], ys[0])
        if smallest:
            x0, y0 = smallest
            xs = [x0, x0 * 100]
            ax.plot(xs, [y0, y0 * 100], "k:", linewidth=0.8, label="slope 1")
            ax.plot(xs, [y0, y0 * 100 ** (2 / 3)], color="grey", linestyle="--", linewidth=0.8,
                    label="slope 2/3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("nodes")
        ax.set_ylabel("median time in contact (µs)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("hvss-bench scaling: step time against mesh size (docs/PERFORMANCE.md)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
