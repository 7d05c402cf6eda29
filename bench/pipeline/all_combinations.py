#!/usr/bin/env python3
"""Runs the press_tumour path offline for every deformation x force method (the
performance table) and prints a Markdown table: server step median / p99, CPU ms per simulated
ms, realtime factor, peak force, deepest penetration.

    bench/pipeline/all_combinations.py [--server build/bin/hvss-server] [--scene FILE]
"""
import argparse
import json
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEFORMATIONS = ["penalty", "contact_surface", "insert_spring"]
FORCES = ["penalty", "deformable_model", "insert_spring"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--server", default=str(ROOT / "build/bin/hvss-server"))
    ap.add_argument("--scene", default=str(ROOT / "scenes/kidney_tumor.pbtxt"))
    args = ap.parse_args()
    print("| deformation | force | step median (µs) | step p99 (µs) | CPU ms per sim ms "
          "| realtime factor | peak force (N) | max penetration (mm) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "summary.json"
        for d in DEFORMATIONS:
            for f in FORCES:
                subprocess.run([args.server, "--scene", args.scene, "--offline", "--deformation", d,
                                "--force", f, "--summary-json", str(out), "--log-level", "warn"],
                               check=True)
                s = json.loads(out.read_text())
                print(f"| {d} | {f} | {s['step_us']['median']:.0f} | {s['step_us']['p99']:.0f} "
                      f"| {s['cpu_ms'] / s['sim_ms']:.2f} | {s['realtime_factor']:.2f} "
                      f"| {s['peak_force_n']:.3f} | {1e3 * s['max_penetration_m']:.3f} |",
                      flush=True)


if __name__ == "__main__":
    main()
