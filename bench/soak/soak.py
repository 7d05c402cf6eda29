#!/usr/bin/env python3
"""Soak benchmark (not in CI): hvss-server + hvss-client for a long run with the
press_tumour path repeated (hvss-client --repeat), sampling the resident memory (VmRSS) of both
processes over time, then reporting growth and the servo overruns.

  bench/soak/soak.py [--duration 600] [--interval 5] [--build build] [--out out/soak] [--plot]

Loopback only: CYCLONEDDS_URI is removed, so both programs use their embedded loopback config, on
a domain id and session of their own. Writes OUT/rss.csv (t_s, server_rss_kb, client_rss_kb),
OUT/soak.json (the report below plus both programs' summaries), OUT/server.log, OUT/client.log,
and with --plot OUT/soak_rss.png.

Memory growth is judged on the second half of the run (after start-up and the first passes have
touched every buffer): a least-squares slope of RSS over time. Part of the growth is expected and
bounded: both programs keep every per-tick timing sample for their percentiles in vectors
reserved at start (client: tick work and lateness, 8 B each per tick, plus a round-trip sample
per feedback; server: step time per step) -- reserved memory becomes resident only as it is
written. The report gives that expected rate beside the measured one.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def slope_kb_per_min(ts, ys):
    n = len(ts)
    if n < 2:
        return 0.0
    mt, my = sum(ts) / n, sum(ys) / n
    var = sum((t - mt) ** 2 for t in ts)
    if var == 0:
        return 0.0
    return 60.0 * sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / var


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--duration", type=float, default=600, help="client run time, s")
    ap.add_argument("--interval", type=float, default=5, help="RSS sampling period, s")
    ap.add_argument("--build", default="build", help="build directory (bin/hvss-*)")
    ap.add_argument("--scene", default="scenes/kidney_tumor.pbtxt")
    ap.add_argument("--out", default="out/soak")
    ap.add_argument("--plot", action="store_true", help="also write OUT/soak_rss.png")
    args = ap.parse_args()

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env.pop("CYCLONEDDS_URI", None)  # loopback only: the programs' embedded config
    domain = str(150 + os.getpid() % 50)
    session = f"soak-{os.getpid()}"
    bin_dir = Path(args.build) / "bin"
    common = ["--scene", args.scene, "--domain", domain, "--session", session]
    load_start = os.getloadavg()
    server = subprocess.Popen(
        [bin_dir / "hvss-server", *common, "--duration", "0",
         "--summary-json", out / "server.json"],
        stdout=open(out / "server.log", "w"), stderr=subprocess.STDOUT, env=env)
    client = subprocess.Popen(
        [bin_dir / "hvss-client", "--device", "sim", "--server", *common, "--repeat",
         "--wait-server", "120", "--duration", str(args.duration),
         "--summary-json", out / "client.json"],
        stdout=open(out / "client.log", "w"), stderr=subprocess.STDOUT, env=env)

    samples = []
    t0 = time.monotonic()
    loop_start = None  # when the client's servo loop started (its "device ..." log line)
    try:
        while client.poll() is None:
            if loop_start is None and "] device " in (out / "client.log").read_text():
                loop_start = time.monotonic() - t0
            s, c = rss_kb(server.pid), rss_kb(client.pid)
            if s is not None and c is not None:
                samples.append((time.monotonic() - t0, s, c))
            if server.poll() is not None:
                print("soak: the server ended early", file=sys.stderr)
                break
            time.sleep(args.interval)
    finally:
        if client.poll() is None:
            client.send_signal(signal.SIGTERM)
        client.wait(timeout=60)
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=60)
    load_end = os.getloadavg()
    loop_wall_s = max(1.0, time.monotonic() - t0 - (loop_start or 0.0))

    with open(out / "rss.csv", "w") as f:
        f.write("t_s,server_rss_kb,client_rss_kb\n")
        for t, s, c in samples:
            f.write(f"{t:.1f},{s},{c}\n")
    cj = json.load(open(out / "client.json"))
    sj = json.load(open(out / "server.json"))
    # The second half of the servo loop's run.
    mid = (loop_start or 0.0) + loop_wall_s / 2
    half = [x for x in samples if x[0] >= mid]
    ticks, steps = cj["ticks"], sj["steps"]
    rt = (cj.get("round_trip_us") or {}).get("count", 0)
    report = {
        "duration_s": args.duration,
        "load_average_start": load_start,
        "load_average_end": load_end,
        "samples": len(samples),
        "server_rss_kb": {"first": samples[0][1], "last": samples[-1][1],
                          "max": max(x[1] for x in samples),
                          "slope_2nd_half_kb_per_min": slope_kb_per_min(
                              [x[0] for x in half], [x[1] for x in half])},
        "client_rss_kb": {"first": samples[0][2], "last": samples[-1][2],
                          "max": max(x[2] for x in samples),
                          "slope_2nd_half_kb_per_min": slope_kb_per_min(
                              [x[0] for x in half], [x[2] for x in half])},
        # What the reserved timing-sample vectors add when written (see the docstring), KB/min.
        # Over the loop's wall time (on a loaded machine the 600 000 ticks take longer than
        # --duration: overruns skip periods).
        "client_loop_wall_s": loop_wall_s,
        "expected_sample_growth_kb_per_min": {
            "client": 60.0 * (2 * 8 * ticks + 8 * rt) / loop_wall_s / 1024,
            "server": 60.0 * 8 * steps / max(1.0, sj["elapsed_s"]) / 1024},
        "client": {"ticks": ticks, "overruns": cj["overruns"],
                   "tick_work_us": cj["tick_work_us"], "lateness_us": cj["lateness_us"],
                   "peak_device_force_n": cj["peak_device_force_n"],
                   "rejected_feedback": cj["rejected_feedback"],
                   "feedback_received": cj["server"]["feedback_received"],
                   "round_trip_us": cj["round_trip_us"]},
        "server": {"steps": steps, "rate_hz": sj["rate_hz"],
                   "configured_rate_hz": sj["configured_rate_hz"], "overruns": sj["overruns"],
                   "step_us": sj["step_us"], "non_finite_steps": sj["non_finite_steps"],
                   "contact_steps": sj["contact_steps"], "commands_received": sj["commands_received"]},
    }
    json.dump(report, open(out / "soak.json", "w"), indent=2)
    print(json.dumps(report, indent=2))
    if args.plot:
        try:
            import matplotlib
        except ImportError:
            print("soak: --plot needs matplotlib (Debian: python3-matplotlib)", file=sys.stderr)
            return 1
        matplotlib.use("Agg")  # noqa: E402
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 3.5))
        ax.plot([x[0] / 60 for x in samples], [x[1] / 1024 for x in samples], label="hvss-server")
        ax.plot([x[0] / 60 for x in samples], [x[2] / 1024 for x in samples], label="hvss-client")
        ax.set_xlabel("time (min)")
        ax.set_ylabel("RSS (MiB)")
        ax.set_title("soak: press_tumour repeated")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / "soak_rss.png", dpi=110)
    ok = sj["non_finite_steps"] == 0 and cj["rejected_feedback"] == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
