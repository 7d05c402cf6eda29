#!/usr/bin/env python3
"""The main job's deadlines with and without real-time scheduling (docs/PERFORMANCE.md,
Real-time loops; not in CI).

  bench/realtime/main_job.py [--build build] [--runs 3] [--out out/rt] [--load quiet,cpu]

Each run is deploy/run.sh's job on the built binaries: hvss-server (8 s) and hvss-client
--device sim --server (6 s) on the paper's scene, loopback DDS on a domain and session of their
own. Runs alternate --rt-priority default (both loops SCHED_FIFO, memory locked) and
--rt-priority 0 (off) on both programs, so both see the same machine. Load "cpu": two
`sha256sum /dev/zero` at nice 0 (one per core of a 2-core machine) for the whole run, killed by
their pids afterwards. Prints one row per run and the worst of each mode against the floors:
client overruns <= 0.1 % of ticks, servo lateness p99 <= 100 us, server overruns <= 1 % of steps.
Writes OUT/runs.json (every run's two summaries).
"""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

SCENE = "scenes/kidney_tumor.pbtxt"


def one_run(build, out, tag, rt_args, domain):
    env = dict(os.environ)
    env.pop("CYCLONEDDS_URI", None)  # loopback only: the programs' embedded config
    session = f"rt-{os.getpid()}-{tag}"
    common = ["--scene", SCENE, "--domain", str(domain), "--session", session]
    server = subprocess.Popen(
        [f"{build}/bin/hvss-server", *common, "--duration", "8",
         "--summary-json", str(out / f"{tag}_server.json"), *rt_args],
        stdout=open(out / f"{tag}_server.log", "w"), stderr=subprocess.STDOUT, env=env)
    client = subprocess.run(
        [f"{build}/bin/hvss-client", "--device", "sim", "--server", *common, "--duration", "6",
         "--summary-json", str(out / f"{tag}_client.json"), *rt_args],
        stdout=open(out / f"{tag}_client.log", "w"), stderr=subprocess.STDOUT, env=env)
    server.wait(timeout=60)
    if client.returncode != 0 or server.returncode != 0:
        sys.exit(f"{tag}: client exit {client.returncode}, server exit {server.returncode} "
                 f"(logs in {out})")
    return (json.load(open(out / f"{tag}_server.json")),
            json.load(open(out / f"{tag}_client.json")))


def row(s, c):
    return {
        "client_ticks": c["ticks"],
        "client_overruns": c["overruns"],
        "client_overrun_pct": 100.0 * c["overruns"] / max(1, c["ticks"]),
        "lateness_p99_us": c["lateness_us"]["p99"],
        "lateness_max_us": c["lateness_us"]["max"],
        "tick_work_median_us": c["tick_work_us"]["median"],
        "server_steps": s["steps"],
        "server_overruns": s["overruns"],
        "server_cpu_bound_overruns": s["cpu_bound_overruns"],
        "server_overrun_pct": 100.0 * s["overruns"] / max(1, s["steps"]),
        "step_p99_us": s["step_us"]["p99"],
        "step_cpu_p99_us": s["step_cpu_us"]["p99"],
        "client_policy": c["realtime"]["policy"],
        "server_policy": s["realtime"]["policy"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--runs", type=int, default=3, help="runs per mode and load")
    ap.add_argument("--out", default="out/rt")
    ap.add_argument("--load", default="quiet,cpu")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    domain = 100 + os.getpid() % 100
    modes = {"rt": [], "off": ["--rt-priority", "0"]}
    results = []
    print("load  mode  client overruns  lateness p99/max us  server overruns  "
          "step p99 wall/CPU us  policy")
    for load in args.load.split(","):
        for k in range(args.runs):
            for mode, rt_args in modes.items():
                hogs = []
                if load == "cpu":
                    hogs = [subprocess.Popen(["nice", "-n", "0", "sha256sum", "/dev/zero"],
                                             stdout=subprocess.DEVNULL) for _ in range(2)]
                try:
                    s, c = one_run(args.build, out, f"{load}{k}_{mode}", rt_args, domain)
                finally:
                    for h in hogs:
                        h.kill()
                        h.wait()
                r = row(s, c) | {"load": load, "mode": mode, "run": k}
                results.append({"row": r, "server": s, "client": c})
                print(f"{load:5} {mode:4}  {r['client_overruns']:5} / {r['client_ticks']} "
                      f"({r['client_overrun_pct']:.2f} %)  {r['lateness_p99_us']:7.0f} / "
                      f"{r['lateness_max_us']:6.0f}  {r['server_overruns']:4} / "
                      f"{r['server_steps']} ({r['server_overrun_pct']:.1f} %, "
                      f"{r['server_cpu_bound_overruns']} CPU-bound)  "
                      f"{r['step_p99_us']:6.0f} / {r['step_cpu_p99_us']:5.0f}  {r['server_policy']}/{r['client_policy']}",
                      flush=True)
    json.dump(results, open(out / "runs.json", "w"), indent=1)
    print("\nworst per load and mode (floors: client <= 0.1 %, p99 <= 100 us, server <= 1 %)")
    for load in args.load.split(","):
        for mode in modes:
            rows = [x["row"] for x in results if x["row"]["load"] == load
                    and x["row"]["mode"] == mode]
            print(f"{load:5} {mode:4}  client {max(r['client_overrun_pct'] for r in rows):.2f} %"
                  f"  p99 {max(r['lateness_p99_us'] for r in rows):.0f} us"
                  f"  server {max(r['server_overrun_pct'] for r in rows):.1f} %")


if __name__ == "__main__":
    main()
