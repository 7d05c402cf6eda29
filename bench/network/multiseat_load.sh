#!/usr/bin/env bash
# Load of a training session: one hvss-server with 4 seats, 4 clients pressing four
# places of the kidney at once (simulated PHANToM + hand, press_tumour path shifted per seat, run
# in a loop with --repeat if the client has it), and 8 observers (hvss-observe) following the
# session, all on one machine over loopback DDS.
# Prints the server's achieved rate against its target, step time median / p99, and each
# observer's received bandwidth; keeps the JSON summaries and logs in $OUT.
#
# DDS safety: CYCLONEDDS_URI is unset, so every process uses the embedded loopback-only config
# (common/transport/dds_config.h); never Cyclone's built-in default.
#
# Usage: bench/network/multiseat_load.sh [BUILD_DIR]      (default build)
#   env: DURATION (client run, s; default 20), OBSERVERS (8), DOMAIN (100 + PID % 100), OUT
set -euo pipefail
unset CYCLONEDDS_URI

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$ROOT/build}
BIN=$BUILD/bin
SCENE=$ROOT/scenes/kidney_tumor.pbtxt
DURATION=${DURATION:-20}
OBSERVERS=${OBSERVERS:-8}
DOMAIN=${DOMAIN:-$((100 + $$ % 100))}
SESSION=load-$$
OUT=${OUT:-$(mktemp -d /tmp/hvss_load.XXXXXX)}
mkdir -p "$OUT"

# Seat offsets from the tumour's top (25, 5, 22.1) mm to three places on the kidney's top:
# (-35, 5, 11.8), (-10, 5, 14.7) and (42.5, 0, 9.5) mm (scenes/meshes/kidney.msh).
OFFSETS=("0 0 0" "-0.06 0 -0.0103" "-0.035 0 -0.0074" "0.0175 -0.005 -0.0126")

common=(--domain "$DOMAIN" --session "$SESSION")
"$BIN/hvss-server" --scene "$SCENE" "${common[@]}" --max-seats 4 --duration 0 \
  --summary-json "$OUT/server.json" >"$OUT/server.log" 2>&1 &
server=$!
pids=()
for i in $(seq 1 "$OBSERVERS"); do
  "$BIN/hvss-observe" "${common[@]}" --duration $((DURATION + 8)) \
    --summary-json "$OUT/observer$i.json" >"$OUT/observer$i.log" 2>&1 &
  pids+=($!)
done
for s in 0 1 2 3; do
  # shellcheck disable=SC2206
  off=(${OFFSETS[$s]})
  "$BIN/hvss-client" --device sim --server --scene "$SCENE" "${common[@]}" --seat "$s" \
    --path-offset "${off[@]}" --duration "$DURATION" --wait-server 30 \
    --summary-json "$OUT/client$s.json" >"$OUT/client$s.log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || echo "a process ended with status $? (logs in $OUT)"; done
kill -TERM "$server"
wait "$server" || true

/usr/bin/python3 - "$OUT" "$OBSERVERS" <<'PY'
import json, sys, os
out, n = sys.argv[1], int(sys.argv[2])
s = json.load(open(os.path.join(out, "server.json")))
print(f"server: {s['rate_hz']:.1f} Hz achieved of {s['configured_rate_hz']:.0f} Hz over "
      f"{s['elapsed_s']:.1f} s, step median {s['step_us']['median']:.0f} us p99 "
      f"{s['step_us']['p99']:.0f} us, overruns {s['overruns']}, skipped periods "
      f"{s['schedule']['skipped_periods']}")
for seat in s["seats"]:
    print(f"  seat {seat['seat']}: {seat['commands']} commands, present {seat['present_steps']} steps")
for i in range(4):
    c = json.load(open(os.path.join(out, f"client{i}.json")))
    print(f"client {i}: peak device force {c['peak_device_force_n']:.3f} N, round trip median "
          f"{c['round_trip_us']['median']:.0f} us p99 {c['round_trip_us']['p99']:.0f} us, "
          f"servo overruns {c['overruns']}")
for i in range(1, n + 1):
    o = json.load(open(os.path.join(out, f"observer{i}.json")))
    m = o["mesh"]
    print(f"observer {i}: {m['payload_bytes'] / o['elapsed_s'] / 1e3:.1f} kB/s of mesh payload, "
          f"{m['keyframes_applied']} keyframes + {m['deltas_applied']} deltas applied, "
          f"{m['resyncs']} resyncs")
PY
echo "summaries and logs: $OUT"
