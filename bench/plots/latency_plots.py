#!/usr/bin/python3
"""Charts of `hvss-bench latency` for docs/LATENCY.md.

Reads the CSV written by `hvss-bench latency --csv FILE` (or the `--json` output: the same
columns, without the diagnostics) and writes three PNGs:
  <prefix>_rms.png        force RMS error (relative to the 0-ms peak force) vs one-way delay
  <prefix>_energy.png     port energy and peak device force vs one-way delay
  <prefix>_stability.png  stable / unstable per strategy x (jitter, loss) x delay, with the reason

Uses Debian's python3-matplotlib (deploy/setup.sh), hence /usr/bin/python3 rather than whatever
python3 is first on PATH. Usage:
  bench/plots/latency_plots.py docs/latency.csv [--out-prefix docs/latency]
"""

import argparse
import csv
import json
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STRATEGIES = ["naive", "local_model", "local_model_guard"]
COLOURS = {"naive": "tab:red", "local_model": "tab:blue", "local_model_guard": "tab:green"}


def load(path):
    path = pathlib.Path(path)
    if path.suffix == ".json":
        rows = json.loads(path.read_text())["runs"]
        for r in rows:
            r["variance_x"], r["variance_y"], r["variance_z"] = r.pop("variance")
        return rows
    rows = []
    with path.open() as f:
        for r in csv.DictReader(f):
            for k, v in r.items():
                if k == "stable":
                    r[k] = v == "true"
                elif k not in ("strategy", "reason"):
                    r[k] = float(v)
            rows.append(r)
    return rows


def condition(r):
    """(jitter as a fraction of the delay, loss): the line a run belongs to."""
    frac = round(r["jitter_ms"] / r["delay_ms"], 3) if r["delay_ms"] > 0 else None
    return frac, r["loss"]


def series(rows, strategy, jitter_fraction, loss, key):
    """Points of one line; the 0-ms run (no jitter) opens every jitter line of its loss."""
    pts = []
    for r in rows:
        if r["strategy"] != strategy or r["loss"] != loss:
            continue
        frac, _ = condition(r)
        if frac is None or frac == jitter_fraction:
            pts.append((r["delay_ms"], r[key]))
    return sorted(pts)


def jitter_fractions(rows):
    return sorted({condition(r)[0] for r in rows if condition(r)[0] is not None}) or [0.0]


def losses(rows):
    return sorted({r["loss"] for r in rows})


def style(frac, loss):
    return {"linestyle": "-" if frac == 0 else "--", "marker": "o" if loss == 0 else "x"}


def label(strategy, frac, loss):
    return f"{strategy}, jitter {frac * 100:.0f} %, loss {loss * 100:.0f} %"


def xaxis(ax):
    ax.set_xscale("symlog", linthresh=5)
    ax.set_xlabel("one-way delay (ms), each direction")
    ax.grid(True, which="both", alpha=0.3)


def plot_lines(ax, rows, key):
    for s in STRATEGIES:
        for frac in jitter_fractions(rows):
            for loss in losses(rows):
                pts = series(rows, s, frac, loss, key)
                if pts:
                    ax.plot(*zip(*pts), color=COLOURS[s], label=label(s, frac, loss),
                            **style(frac, loss))


def rms_chart(rows, out):
    fig, ax = plt.subplots(figsize=(9, 5.5))
    plot_lines(ax, rows, "rms_error_rel")
    ax.axhline(0.10, color="k", linewidth=0.8, linestyle=":")
    ax.annotate("floor: 10 % at 50 ms (local_model_guard)", (50, 0.10), xytext=(6, 4),
                textcoords="offset points", fontsize=8)
    ax.axvline(50, color="k", linewidth=0.5, linestyle=":")
    xaxis(ax)
    ax.set_ylabel("force RMS error / peak force of the 0-ms run")
    ax.set_title("Device force error against the 0-ms run of the same strategy (press_tumour)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def energy_chart(rows, out):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5.5))
    plot_lines(ax1, rows, "min_energy_j")
    ax1.axhline(0, color="k", linewidth=0.8)
    ax1.axhline(-1e-4, color="k", linewidth=0.8, linestyle=":")
    ax1.set_yscale("symlog", linthresh=1e-5)
    ax1.set_ylabel("minimum running port energy (J); < -0.1 mJ: energy generated")
    ax1.set_title("Port energy (Hannaford-Ryu observer)")
    xaxis(ax1)
    plot_lines(ax2, rows, "peak_force_n")
    ax2.set_ylabel("peak device force (N)")
    ax2.set_title("Peak device force")
    xaxis(ax2)
    ax2.legend(fontsize=7, ncol=1)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def stability_chart(rows, out):
    delays = sorted({r["delay_ms"] for r in rows})
    lines = []
    for s in STRATEGIES:
        for frac in jitter_fractions(rows):
            for loss in losses(rows):
                lines.append((s, frac, loss))
    fig, ax = plt.subplots(figsize=(1.3 * len(delays) + 3.5, 0.42 * len(lines) + 1.2))
    for y, (s, frac, loss) in enumerate(lines):
        for x, d in enumerate(delays):
            match = [r for r in rows if r["strategy"] == s and r["loss"] == loss and
                     r["delay_ms"] == d and (d == 0 or condition(r)[0] == frac)]
            if not match:
                continue
            r = match[0]
            ax.add_patch(plt.Rectangle((x - 0.5, y - 0.5), 1, 1,
                                       color="#8fd18f" if r["stable"] else "#f08a8a"))
            ax.text(x, y, "stable" if r["stable"] else r["reason"], ha="center", va="center",
                    fontsize=6.5)
    ax.set_xlim(-0.5, len(delays) - 0.5)
    ax.set_ylim(len(lines) - 0.5, -0.5)
    ax.set_xticks(range(len(delays)), [f"{d:g}" for d in delays])
    ax.set_yticks(range(len(lines)), [label(*line) for line in lines], fontsize=7)
    ax.set_xlabel("one-way delay (ms)")
    ax.set_title("Verdict per run (green: stable; red: the failed criteria)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("table", help="CSV from --csv, or JSON from --json")
    p.add_argument("--out-prefix", default="docs/latency", help="PNG path prefix")
    a = p.parse_args()
    rows = load(a.table)
    rms_chart(rows, f"{a.out_prefix}_rms.png")
    energy_chart(rows, f"{a.out_prefix}_energy.png")
    stability_chart(rows, f"{a.out_prefix}_stability.png")
    print(f"wrote {a.out_prefix}_rms.png, {a.out_prefix}_energy.png, {a.out_prefix}_stability.png")


if __name__ == "__main__":
    main()
