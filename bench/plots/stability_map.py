#!/usr/bin/python3
"""Stability maps of `hvss-bench stability --json`: one panel per method, contact
stiffness scale (x) against integrator / tissue step and tool speed (y), each cell stable (green)
or failed (red, with the reason's initial). Usage: stability_map.py RUNS.json OUT.png"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REASON = {"non_finite": "N", "blow_up": "B", "force_bound": "F", "penetration": "P",
          "oscillation": "O", "not_settled": "S"}


def main(src, dst):
    runs = json.load(open(src))["runs"]
    methods = list(dict.fromkeys(r["method"] for r in runs))
    ks = sorted({r["stiffness_scale"] for r in runs})
    rows = sorted({(r["integrator"], r["dt_s"], r["speed"]) for r in runs},
                  key=lambda t: (t[0], -t[1], t[2]))
    fig, axes = plt.subplots(1, len(methods), figsize=(3.2 * len(methods), 0.55 * len(rows) + 1.6),
                             squeeze=False, sharey=True)
    for ax, m in zip(axes[0], methods):
        for r in runs:
            if r["method"] != m:
                continue
            x, y = ks.index(r["stiffness_scale"]), rows.index((r["integrator"], r["dt_s"], r["speed"]))
            ax.add_patch(plt.Rectangle((x - 0.45, y - 0.4), 0.9, 0.8,
                                       color="#4caf50" if r["stable"] else "#e53935"))
            if not r["stable"]:
                ax.text(x, y, REASON.get(r["reason"], "?"), ha="center", va="center",
                        color="white", fontsize=9, weight="bold")
        ax.set_xlim(-0.6, len(ks) - 0.4)
        ax.set_ylim(-0.6, len(rows) - 0.4)
        ax.set_xticks(range(len(ks)), [f"x{k:g}" for k in ks])
        ax.set_title(m)
        ax.set_xlabel("contact stiffness scale")
    axes[0][0].set_yticks(range(len(rows)),
                          [f"{'Euler' if i == 'implicit_euler' else 'Verlet'} {dt * 1e3:g} ms, v x{v:g}"
                           for i, dt, v in rows])
    fig.suptitle("Where the methods fail (guard off): N non-finite, B blow-up, F force > 20 N, "
                 "P penetration, O oscillation, S not settled", fontsize=9)
    fig.tight_layout()
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
