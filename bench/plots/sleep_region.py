#!/usr/bin/python3
"""Chart of `hvss-bench sleep --csv FILE` (docs/RESULTS.md, "Region sleeping"): on the Hertz block,
step time against the awake (disturbed) region per sleep setting, and the force error sleeping
costs against the Eq. 2 smoothing level: like for like, both after the 1 kHz map +
smooth the device receives (columns error_eq2_z_smoothed_n2, smoothing_level_z_n2 of the
reference run), with the raw server-side error for comparison.

Usage: bench/plots/sleep_region.py docs/sleep_region.csv [docs/sleep_region.png]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# docs/RESULTS.md, Table III, "insert spring + map + smooth", z axis (N^2).
SMOOTHED_EQ2_Z = 4.0e-7


def main():
    src = sys.argv[1]
    dst = sys.argv[2] if len(sys.argv) > 2 else src.rsplit(".", 1)[0] + ".png"
    rows = [r for r in csv.DictReader(open(src)) if r["scene"] == "hertz_block"]
    settings = list(dict.fromkeys(r["setting"] for r in rows))
    fig, (ax_t, ax_e) = plt.subplots(1, 2, figsize=(11, 4.2))
    for s in settings:
        rs = sorted((r for r in rows if r["setting"] == s), key=lambda r: float(r["tool_radius_m"]))
        radius = [1e3 * float(r["tool_radius_m"]) for r in rs]
        awake = [100 * float(r["awake_mean"]) / float(r["free_nodes"]) for r in rs]
        step = [1e-3 * float(r["step_us_median"]) for r in rs]
        colour = f"C{settings.index(s)}"
        if s != "perturbed":  # the control (sleeping off, CG tolerance 1 % tighter): error only
            ax_t.plot(awake, step, "o-", color=colour, label=s)
            for x, y, rad in zip(awake, step, radius):
                ax_t.annotate(f"r={rad:g}", (x, y), textcoords="offset points", xytext=(4, 4),
                              fontsize=7)
        if s != "off":
            smoothed = "error_eq2_z_smoothed_n2" in rs[0] if rs else False
            if smoothed:
                ax_e.semilogy(radius, [max(float(r["error_eq2_z_smoothed_n2"]), 1e-20) for r in rs],
                              "o-", color=colour, label=f"{s}: Eq. 2 of the error after map + smooth")
            ax_e.semilogy(radius, [max(float(r["error_eq2_z_n2"]), 1e-20) for r in rs], "s--",
                          color=colour, alpha=0.5, label=f"{s}: Eq. 2 of the raw error")
    ref = sorted((r for r in rows if r["setting"] == "off"), key=lambda r: float(r["tool_radius_m"]))
    if ref and "smoothing_level_z_n2" in ref[0]:
        ax_e.semilogy([1e3 * float(r["tool_radius_m"]) for r in ref],
                      [float(r["smoothing_level_z_n2"]) for r in ref], "k^:",
                      label="smoothing level (Eq. 2 of the reference after map + smooth)")
    else:
        ax_e.axhline(SMOOTHED_EQ2_Z, color="k", lw=1, ls=":", label="Eq. 2 after smoothing (#3, z)")
    ax_t.set_xlabel("awake nodes during contact (% of free nodes)")
    ax_t.set_ylabel("server step, median thread CPU (ms)")
    ax_t.set_title("Hertz block (mass points): press to 0.1 r")
    ax_t.legend()
    ax_t.grid(alpha=0.3)
    ax_e.set_xlabel("tool radius (mm)")
    ax_e.set_ylabel("N$^2$")
    ax_e.set_title("force error (z) against sleeping off")
    ax_e.legend(fontsize=7)
    ax_e.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(dst, dpi=120)
    print(dst)


if __name__ == "__main__":
    main()
