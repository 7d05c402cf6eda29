#!/usr/bin/python3
"""Pareto chart of `hvss-bench pareto --json` for docs/RESULTS.md.

Three panels against the same cost axis (thread CPU seconds per simulated second: the share of
one core a configuration needs to keep real time, comparable across server rates): force error
against the converged reference (relative RMS), penetration (max, mm) and the Eq. 2 variance of
the force at the 1 kHz device rate (sum over axes, N^2). Colour = method pair, marker = tissue
tier, marker size = mesh resolution; each panel's Pareto front (lower-left non-dominated points)
is drawn as a step line and the paper's configuration (contact surface + insert spring, mass
points, 1x mesh, 10 bisection steps, 250 Hz) is ringed. The vertical line at 1 marks real time on
one core.

Several JSON files (grids run separately) are charted together; the fronts are over all of them.
--merged / --merged-csv write them as one run set (duplicates dropped, on_front recomputed).

Uses Debian's python3-matplotlib (deploy/setup.sh). Usage:
  build/bin/hvss-bench pareto --json --csv docs/pareto.csv > docs/pareto.json
  bench/plots/pareto_plot.py docs/pareto.json [more.json ...] [--out docs/pareto.png]
      [--merged docs/pareto.json --merged-csv docs/pareto.csv]
"""

import argparse
import csv
import json
import math
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

PAIRS = {
    ("penalty", "penalty"): "tab:red",
    ("penalty", "deformable_model"): "salmon",
    ("penalty", "insert_spring"): "darkred",
    ("contact_surface", "penalty"): "lightsteelblue",
    ("contact_surface", "deformable_model"): "tab:blue",
    ("contact_surface", "insert_spring"): "navy",
    ("insert_spring", "penalty"): "palegreen",
    ("insert_spring", "deformable_model"): "tab:olive",
    ("insert_spring", "insert_spring"): "tab:green",
}
MARKERS = {"mass_point": "o", "fem": "^"}
CONFIGURATION = ("deformation", "force", "model", "resolution", "backtracking_steps",
                 "server_rate_hz")
CSV_COLUMNS = CONFIGURATION + (
    "paper", "nodes", "tetrahedra", "steps", "step_us_median", "step_us_p99", "cpu_us_median",
    "cpu_us_p99", "cpu_per_sim_s", "force_rms_error_n", "force_relative_error",
    "force_max_error_n", "penetration_max_m", "penetration_rms_m", "variance_x_n2",
    "variance_y_n2", "variance_z_n2", "hertz_error", "peak_force_n", "cg_iterations",
    "guarded_steps", "non_finite_steps", "on_front")
SIZES = {"0.25x": 14, "0.5x": 26, "1x": 44, "2x": 70, "4x": 105}


def front(points):
    """Indices of the non-dominated points (both coordinates minimised), by cost."""
    ok = sorted((p for p in points if all(math.isfinite(v) for v in p[:2])),
                key=lambda p: (p[0], p[1]))
    out, best = [], math.inf
    for p in ok:
        if p[1] < best:
            out.append(p)
            best = p[1]
    return out


def merge(runs):
    """Runs of several grids as one: a configuration run twice keeps its first run, and on_front
    is recomputed over all of them by hvss-bench pareto's rule (bench/hvss_bench/pareto.cc:
    non-dominated in thread CPU per simulated second and force error)."""
    seen, out = set(), []
    for r in runs:
        key = tuple(r[k] for k in CONFIGURATION)
        if key not in seen:
            seen.add(key)
            out.append(dict(r))
    on = {id(p[2]) for p in front([(r["cpu_per_sim_s"], r["force_relative_error"], r)
                                   for r in out])}
    for r in out:
        r["on_front"] = id(r) in on
    return out


def write_csv(runs, path):
    """The columns and order of hvss-bench pareto --csv."""
    with path.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(CSV_COLUMNS)
        for r in runs:
            row = {**r, "paper": int(bool(r["paper"])), "on_front": int(bool(r["on_front"])),
                   "variance_x_n2": r["variance_n2"][0], "variance_y_n2": r["variance_n2"][1],
                   "variance_z_n2": r["variance_n2"][2]}
            w.writerow(["" if row.get(k) is None else
                        (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k])
                        for k in CSV_COLUMNS])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", nargs="+", help="output of hvss-bench pareto --json")
    parser.add_argument("--out", default=None, help="PNG to write (default: beside the first)")
    parser.add_argument("--merged", default=None,
                        help="also write the runs of all inputs as one hvss-bench pareto JSON")
    parser.add_argument("--merged-csv", default=None, help="and as hvss-bench pareto's CSV")
    args = parser.parse_args()
    paths = [pathlib.Path(p) for p in args.json]
    inputs = [json.loads(p.read_text()) for p in paths]
    runs = merge([r for j in inputs for r in j["runs"]])
    if args.merged:
        # The provenance keys hvss-bench writes (bench/hvss_bench/provenance.h), from the first
        # input; inputs from other commits or builds are named.
        merged = {k: inputs[0][k] for k in ("commit", "build", "machine") if k in inputs[0]}
        others = sorted({j.get("commit", "unknown") for j in inputs} - {merged.get("commit")})
        if others:
            merged["other_commits"] = others
        merged["runs"] = runs
        pathlib.Path(args.merged).write_text(json.dumps(merged, indent=1) + "\n")
    if args.merged_csv:
        write_csv(runs, pathlib.Path(args.merged_csv))
    out = pathlib.Path(args.out) if args.out else paths[0].with_suffix(".png")

    metrics = [
        ("force error vs reference (relative RMS)", lambda r: r["force_relative_error"]),
        ("penetration, max (mm)", lambda r: max(1e3 * r["penetration_max_m"], 1e-4)),
        ("Eq. 2 variance, 1 kHz, sum of axes (N$^2$)", lambda r: max(sum(r["variance_n2"]), 1e-12)),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.6))
    for ax, (ylabel, metric) in zip(axes, metrics):
        pts = []
        for r in runs:
            x, y = r["cpu_per_sim_s"], metric(r)
            pts.append((x, y, r))
            colour = PAIRS.get((r["deformation"], r["force"]), "grey")
            ax.scatter([x], [y], s=SIZES.get(r["resolution"], 30),
                       marker=MARKERS.get(r["model"], "x"), color=colour, alpha=0.8,
                       edgecolors="black" if r["server_rate_hz"] > 250 else "none",
                       linewidths=0.6)
            if r["paper"]:
                ax.scatter([x], [y], s=320, facecolors="none", edgecolors="black",
                           linewidths=1.6, zorder=5)
                ax.annotate("paper", (x, y), textcoords="offset points", xytext=(8, 8))
        f = front(pts)
        if f:
            xs, ys = [p[0] for p in f], [p[1] for p in f]
            ax.step(xs, ys, where="post", color="black", linewidth=1, zorder=4,
                    label="Pareto front")
        ax.axvline(1.0, color="grey", linestyle=":", linewidth=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("thread CPU s per simulated s (1 = real time on one core)")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    # One legend for everything: pairs (colour), tiers (marker), resolutions (size).
    handles = []
    present = {(r["deformation"], r["force"]) for r in runs}
    for (d, f), colour in PAIRS.items():
        if (d, f) in present:
            handles.append(plt.Line2D([], [], marker="s", linestyle="none", color=colour,
                                      label=f"{d} + {f}"))
    for m, marker in MARKERS.items():
        handles.append(plt.Line2D([], [], marker=marker, linestyle="none", color="grey",
                                  label={"mass_point": "mass points", "fem": "corot. FEM"}[m]))
    for res, size in SIZES.items():
        handles.append(plt.Line2D([], [], marker="o", linestyle="none", color="lightgrey",
                                  markersize=math.sqrt(size), label=f"mesh {res}"))
    handles.append(plt.Line2D([], [], marker="o", linestyle="none", color="white",
                              markeredgecolor="black", label="server rate > 250 Hz"))
    handles.append(plt.Line2D([], [], color="black", label="Pareto front"))
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=8, frameon=False)
    fig.suptitle("hvss-bench pareto: kidney scene, press_tumour path (docs/RESULTS.md)")
    fig.tight_layout(rect=(0, 0.1, 1, 0.96))
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
