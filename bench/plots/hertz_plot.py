#!/usr/bin/python3
"""Chart of `hvss-bench hertz --json` for docs/RESULTS.md.

Reads the JSON and writes one PNG with two panels: force against depth on log-log axes (Hertz's
F = 4/3 E/(1-nu^2) sqrt(R) d^1.5 as a line, each tissue model's raw samples as markers), and each
model's relative error against Hertz per depth, with the 10 % accuracy floor.

Uses Debian's python3-matplotlib (deploy/setup.sh), hence /usr/bin/python3 rather than whatever
python3 is first on PATH. Usage:
  build/bin/hvss-bench hertz --json > docs/hertz.json
  bench/plots/hertz_plot.py docs/hertz.json [--out docs/hertz.png]
"""

import argparse
import json
import math
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "fem": ("tab:blue", "o", "corotational FEM"),
    "mass_point": ("tab:orange", "s", "Teschner mass points"),
}


def hertz(e, nu, r, d):
    return 4.0 / 3.0 * e / (1 - nu * nu) * math.sqrt(r) * d**1.5


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="output of hvss-bench hertz --json")
    parser.add_argument("--out", default=None, help="PNG to write (default: beside the JSON)")
    args = parser.parse_args()
    path = pathlib.Path(args.json)
    data = json.loads(path.read_text())
    e, nu, r = data["E"], data["nu"], data["R"]
    out = pathlib.Path(args.out) if args.out else path.with_suffix(".png")

    fig, (ax_f, ax_e) = plt.subplots(1, 2, figsize=(11, 4.5))
    depths = [d for m in data["models"].values() for d, _ in m["samples"]]
    lo, hi = min(depths), max(depths)
    line = [lo * (hi / lo) ** (k / 100) for k in range(101)]
    ax_f.plot([d * 1e3 for d in line], [hertz(e, nu, r, d) * 1e3 for d in line], "k-",
              label="Hertz")
    for name, model in data["models"].items():
        colour, marker, label = STYLE.get(name, ("tab:grey", "x", name))
        d = [s[0] for s in model["samples"]]
        f = [s[1] for s in model["samples"]]
        ax_f.plot([x * 1e3 for x in d], [y * 1e3 for y in f], marker, color=colour,
                  linestyle="none",
                  label=f"{label}: exponent {model['exponent']:.3f}, "
                        f"max error {100 * model['rel_error']:.1f} %")
        ax_e.plot([x * 1e3 for x in d],
                  [100 * (y / hertz(e, nu, r, x) - 1) for x, y in zip(d, f)],
                  marker + "-", color=colour, label=label)
    ax_f.set_xscale("log")
    ax_f.set_yscale("log")
    ax_f.set_xlabel("depth d (mm)")
    ax_f.set_ylabel("force on the tool F (mN)")
    ax_f.set_title(f"sphere R = {r * 1e3:g} mm into a block, E = {e / 1e3:g} kPa, nu = {nu:g}")
    ax_f.grid(True, which="both", alpha=0.3)
    ax_f.legend(fontsize=8)
    for level in (10, -10):
        ax_e.axhline(level, color="tab:red", linestyle="--", linewidth=1)
    ax_e.axhline(0, color="k", linewidth=0.8)
    ax_e.set_xscale("log")
    ax_e.set_xlabel("depth d (mm)")
    ax_e.set_ylabel("F / F_Hertz - 1 (%)")
    ax_e.set_title("error against Hertz (dashed: the issue's 10 % floor)")
    ax_e.grid(True, which="both", alpha=0.3)
    ax_e.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
