#!/usr/bin/env bash
# Round trip of the hvss loop beside Cyclone's own ddsperf, in the same run, on the same machine
# and the same DDS config (docs/PERFORMANCE.md):
#   1. ddsperf ping-pong (listener mode, the receive path common/transport uses) for DDSPERF_S s;
#   2. hvss-server + hvss-client --device sim on the kidney scene (press_tumour path) for CLIENT_S s;
#   3. prints both medians / p99 and the issue's floor:
#        client round-trip median <= 2 x ddsperf round-trip median + one server period.
#
# DDS safety (docs/ARCHITECTURE.md): every DDS program here runs with CYCLONEDDS_URI set to the
# project's loopback-only config (deploy/cyclonedds/loopback.xml). Cyclone's built-in default would
# use eth0.
# ddsperf prints HALF the round trip (its "latency"); the figures below are doubled to round trips.
#
# Usage: bench/network/rtt_vs_ddsperf.sh [BUILD_DIR]      (default build-net)
#   env: DOMAIN (default 100 + PID % 100), DDSPERF_S (10), DDSPERF_SIZE (100 B), CLIENT_S (8),
#        SERVER_ARGS (extra hvss-server flags, e.g. "--deformation contact_surface --force
#        insert_spring"), OUT (a directory to keep the JSON summaries and logs in)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build-net}
BIN=$BUILD/bin
SCENE=$ROOT/scenes/kidney_tumor.pbtxt
DOMAIN=${DOMAIN:-$((100 + $$ % 100))}
DDSPERF_S=${DDSPERF_S:-10}
DDSPERF_SIZE=${DDSPERF_SIZE:-100}
CLIENT_S=${CLIENT_S:-8}
SERVER_ARGS=${SERVER_ARGS:-}
OUT=${OUT:-$(mktemp -d /tmp/hvss_rtt.XXXXXX)}
mkdir -p "$OUT"

export CYCLONEDDS_URI="file://$ROOT/deploy/cyclonedds/loopback.xml"
[[ -f ${CYCLONEDDS_URI#file://} ]] || { echo "missing ${CYCLONEDDS_URI#file://}" >&2; exit 1; }
command -v ddsperf > /dev/null || { echo "ddsperf not found (apt install cyclonedds-tools)" >&2; exit 1; }
for p in hvss-server hvss-client; do
  [[ -x $BIN/$p ]] || { echo "$BIN/$p not built" >&2; exit 1; }
done

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done; }
trap cleanup EXIT

echo "machine: $(nproc) CPUs, $(lscpu | sed -n 's/^Model name: *//p' | head -1), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "config: $CYCLONEDDS_URI, domain $DOMAIN, results in $OUT"

# 1. ddsperf: a pong process, a ping process for DDSPERF_S s.
ddsperf -i "$DOMAIN" -D $((DDSPERF_S + 3)) pong listener > "$OUT/ddsperf_pong.txt" 2>&1 &
pids+=($!)
sleep 0.5
ddsperf -i "$DOMAIN" -D "$DDSPERF_S" ping size "$DDSPERF_SIZE" listener > "$OUT/ddsperf_ping.txt" 2>&1
wait "${pids[0]}" 2> /dev/null || true
pids=()

# 2. hvss: server until SIGTERM, client for CLIENT_S s on the press_tumour path.
# shellcheck disable=SC2086  # SERVER_ARGS is a list of flags
"$BIN/hvss-server" --scene "$SCENE" --domain "$DOMAIN" --session rtt-$$ --duration 0 \
  --summary-json "$OUT/server.json" --log-level warn $SERVER_ARGS > "$OUT/server.log" 2>&1 &
server=$!
pids+=("$server")
"$BIN/hvss-client" --device sim --server --scene "$SCENE" --domain "$DOMAIN" --session rtt-$$ \
  --duration "$CLIENT_S" --summary-json "$OUT/client.json" --log-level warn > "$OUT/client.log" 2>&1
kill -TERM "$server"
wait "$server" || true
pids=()

# 3. Report.
python3 - "$OUT" "$DDSPERF_SIZE" << 'PYEOF'
import json, re, statistics, sys
out, size = sys.argv[1], sys.argv[2]
rows = []
for line in open(f"{out}/ddsperf_ping.txt"):
    m = re.search(r"size (\d+) mean ([\d.]+)us min [\d.]+us 50% ([\d.]+)us 90% ([\d.]+)us "
                  r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)", line)
    if m:
        rows.append([float(x) for x in m.groups()])
if len(rows) < 2:
    sys.exit("ddsperf printed no latency windows: see " + out + "/ddsperf_ping.txt")
rows = rows[1:]  # the first window includes discovery and warm-up
# Per-second windows; ddsperf's latency is half the round trip: x2.
d_med = 2 * statistics.median(r[2] for r in rows)
d_p99 = 2 * statistics.median(r[4] for r in rows)
d_cnt = sum(int(r[6]) for r in rows)
s = json.load(open(f"{out}/server.json"))
c = json.load(open(f"{out}/client.json"))
rt = c["round_trip_us"]
period_us = 1e6 / s["configured_rate_hz"]
floor = 2 * d_med + period_us
print(f"ddsperf ping-pong, {size} B, listener, reliable: round trip median {d_med:.1f} us, "
      f"p99 {d_p99:.1f} us (median of {len(rows)} 1-s windows, {d_cnt} samples; printed "
      f"values x2)")
print(f"hvss server + client: round trip median {rt['median']:.0f} us, p99 {rt['p99']:.0f} us, "
      f"max {rt['max']:.0f} us ({rt['count']} samples)")
print(f"server: {s['steps']} steps at {s['rate_hz']:.1f} Hz of {s['configured_rate_hz']} Hz, step "
      f"median {s['step_us']['median']:.0f} us p99 {s['step_us']['p99']:.0f} us, "
      f"{s['contact_steps']} contact steps, {s['overruns']} overruns")
print(f"client: tick work median {c['tick_work_us']['median']:.1f} us p99 "
      f"{c['tick_work_us']['p99']:.1f} us, lateness median {c['lateness_us']['median']:.1f} us "
      f"p99 {c['lateness_us']['p99']:.1f} us")
met = rt["median"] <= floor
print(f"floor: 2 x {d_med:.1f} + {period_us:.0f} = {floor:.0f} us -> "
      f"{'MET' if met else 'NOT MET'} (median {rt['median']:.0f} us)")
PYEOF
