#!/usr/bin/python3
"""Chart of `hvss-bench peer --json` for docs/PERFORMANCE.md.

Three panels: each run's thread CPU seconds per simulated second (whole press, and the steps in
contact hatched; log scale, with the floor's verdict in the title), the force on the tool along
+z against time (how each solver's force is measured is in the JSON's force_source: hvss's force
method, Bullet FEM's support reaction, Bullet's classic contact impulses / dt), and the sphere's
penetration into the surface against time. The hold's averaging window is shaded.

Uses Debian's python3-matplotlib (deploy/setup.sh). Usage:
  build/bin/hvss-bench peer --json > docs/peer.json
  bench/plots/peer_plot.py docs/peer.json [--out docs/peer.png]
"""

import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "bullet_deformable": ("tab:red", "-", "Bullet FEM, 10 CG it."),
    "bullet_deformable_converged": ("tab:pink", "--", "Bullet FEM, converged"),
    "bullet_classic": ("tab:purple", ":", "Bullet classic soft body"),
    "hvss_mass_point": ("tab:orange", "-", "hvss mass points"),
    "hvss_fem": ("tab:blue", "-", "hvss corotational FEM"),
}


def label(run, iterations):
    colour, line, text = STYLE.get(run["name"], ("grey", "-", run["name"]))
    if run["name"] == "bullet_deformable":
        text = f"Bullet FEM, {iterations} CG it."
    return colour, line, text


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("json", help="output of hvss-bench peer --json")
    parser.add_argument("--out", default=None, help="PNG to write (default: beside the JSON)")
    args = parser.parse_args()
    path = pathlib.Path(args.json)
    data = json.loads(path.read_text())
    runs = data["runs"]
    out = pathlib.Path(args.out) if args.out else path.with_suffix(".png")
    iterations = data["cg_iterations"]
    window = (data["path_s"]["hold_end"] - data["path_s"]["settle_window"],
              data["path_s"]["hold_end"])

    fig, (ax_c, ax_f, ax_p) = plt.subplots(1, 3, figsize=(16, 4.8),
                                           gridspec_kw={"width_ratios": [1, 1.3, 1.3]})
    xs = range(len(runs))
    for i, r in enumerate(runs):
        colour, _, _ = label(r, iterations)
        ax_c.bar(i - 0.2, r["cpu_per_sim_s"], 0.4, color=colour)
        ax_c.bar(i + 0.2, r["contact_cpu_per_sim_s"], 0.4, color=colour, alpha=0.5, hatch="//")
        ax_c.text(i - 0.2, r["cpu_per_sim_s"] * 1.08, f"{r['cpu_per_sim_s']:.3g}",
                  ha="center", fontsize=8)
    ax_c.set_xticks(list(xs))
    ax_c.set_xticklabels([label(r, iterations)[2] for r in runs], rotation=30, ha="right",
                         fontsize=8)
    ax_c.set_yscale("log")
    ax_c.set_ylabel("thread CPU s per simulated s")
    floor = data["floor"]
    verdict = "met" if floor["met"] else "NOT met"
    ax_c.set_title(f"cost (hatched: in contact); hvss FEM {floor['ratio']:.1f}x cheaper than "
                   f"Bullet FEM\n(floor >= {floor['required']:.0f}x: {verdict})", fontsize=9)
    ax_c.grid(True, axis="y", which="both", alpha=0.3)

    for r in runs:
        colour, line, text = label(r, iterations)
        s = r["series"]
        ax_f.plot(s["t"], s["force_z"], line, color=colour, label=text, linewidth=1.2)
        ax_p.plot(s["t"], [1e3 * p for p in s["penetration"]], line, color=colour, label=text,
                  linewidth=1.2)
    for ax in (ax_f, ax_p):
        ax.axvspan(*window, color="grey", alpha=0.15, label="hold window")
        ax.set_xlabel("time (s)")
        ax.grid(True, alpha=0.3)
    ax_f.set_ylabel("force on the tool along +z (N)")
    ax_f.set_title("force (hvss: force method; Bullet FEM: support reaction;\n"
                   "Bullet classic: contact impulses / dt)", fontsize=9)
    ax_f.legend(fontsize=8)
    ax_p.set_ylabel("sphere penetration into the surface (mm)")
    ax_p.set_title("penetration (the same measure on every solver's nodes)", fontsize=9)

    mesh = data["mesh"]
    fig.suptitle(f"hvss-bench peer: {mesh['file']} ({mesh['nodes']} nodes, "
                 f"{mesh['tetrahedra']} tets), sphere r = {1e3 * data['tool_radius_m']:.0f} mm "
                 f"pressed {1e3 * data['depth_m']:.0f} mm, dt = {1e3 * data['dt_s']:.0f} ms; "
                 f"commit {data['commit']}, {data['machine']['cpu']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
