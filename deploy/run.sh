#!/usr/bin/env bash
# Sets up, builds and runs the main job: the networked loop on the paper's kidney / tumour /
# sphere-tool scene. hvss-server runs the hybrid collision response at the scene's rate; hvss-client
# runs the 1 kHz servo loop on a simulated PHANToM Desktop whose simulated hand follows the
# press_tumour path; they talk over Cyclone DDS on loopback only (the programs' embedded config),
# on a domain id of their own. Outputs go to out/:
#   out/server.json, out/server.log   server summary (steps, rate, step time, commands, drops)
#   out/client.json, out/client.log   client summary (device force, Eq. 2 variance, servo timing,
#                                     round trip)
#   out/client.csv                    one row per servo tick
# Both loop threads ask for SCHED_FIFO (server 40, client 80) with memory locked; where the
# process may not, each log says why and the loop runs as a normal thread
# (docs/PERFORMANCE.md#real-time-loops). HVSS_CLIENT_ARGS adds options to hvss-client (e.g.
# "--rt-priority 0" for a run without real-time scheduling).
# Extra arguments go to hvss-server (e.g. --deformation contact_surface).
#
# HVSS_VIEW=1 ./deploy/run.sh watches it live instead (docs/VIEW.md): hvss-view serves the page,
# the script prints its URL, and the session stays up (the client repeats the press path) until
# Ctrl-C. HVSS_VIEW_LISTEN (default 127.0.0.1:8080) and HVSS_VIEW_TOKEN (needed off loopback) go
# to hvss-view; its log is out/view.log.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake --preset default
view=${HVSS_VIEW:-0}
targets=(hvss-server hvss-client)
[[ $view == 1 ]] && targets+=(hvss-view)
cmake --build --preset default --target "${targets[@]}"
mkdir -p out

# Loopback only: never let a CYCLONEDDS_URI from the caller's environment pick another network.
unset CYCLONEDDS_URI
domain=${HVSS_DOMAIN:-$((100 + $$ % 100))}
session="run-$$"
scene=scenes/kidney_tumor.pbtxt

if [[ $view == 1 ]]; then
  view_args=(--listen "${HVSS_VIEW_LISTEN:-127.0.0.1:8080}")
  [[ -n ${HVSS_VIEW_TOKEN:-} ]] && view_args+=(--token "$HVSS_VIEW_TOKEN")
  ./build/bin/hvss-view --scene "$scene" --domain "$domain" --session "$session" "${view_args[@]}" \
    >out/view.log 2>&1 &
  view_pid=$!
  ./build/bin/hvss-server --scene "$scene" --domain "$domain" --session "$session" --duration 0 \
    --summary-json out/server.json "$@" >out/server.log 2>&1 &
  server_pid=$!
  ./build/bin/hvss-client --device sim --server --scene "$scene" --domain "$domain" \
    --session "$session" --duration 86400 --repeat --summary-json out/client.json \
    >out/client.log 2>&1 &
  client_pid=$!
  # Ctrl-C: the client first (its tool leaves), then the server (final mesh), then the viewer.
  stop_all() {
    kill -TERM "$client_pid" 2>/dev/null || true
    wait "$client_pid" 2>/dev/null || true
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
    kill -TERM "$view_pid" 2>/dev/null || true
    wait "$view_pid" 2>/dev/null || true
  }
  trap stop_all EXIT
  trap 'exit 0' INT TERM
  url=
  for _ in $(seq 100); do
    url=$(grep -o 'open http[^ ]*' out/view.log 2>/dev/null | head -n 1 | cut -d' ' -f2) || true
    [[ -n $url ]] && break
    kill -0 "$view_pid" 2>/dev/null || { cat out/view.log >&2; exit 1; }
    sleep 0.1
  done
  echo "domain $domain, session $session: watch it at $url"
  echo "(the client repeats the press path; Ctrl-C ends the session; logs in out/)"
  wait "$server_pid"
  exit 0
fi

./build/bin/hvss-server --scene "$scene" --domain "$domain" --session "$session" --duration 8 \
  --summary-json out/server.json "$@" >out/server.log 2>&1 &
server_pid=$!
trap 'kill "$server_pid" 2>/dev/null || true' EXIT

client_rc=0
./build/bin/hvss-client --device sim --server --scene "$scene" --domain "$domain" \
  --session "$session" --duration 6 --trace out/client.csv --summary-json out/client.json \
  ${HVSS_CLIENT_ARGS:-} >out/client.log 2>&1 || client_rc=$?
server_rc=0
wait "$server_pid" || server_rc=$?
trap - EXIT
if [[ $client_rc -ne 0 || $server_rc -ne 0 ]]; then
  echo "hvss-client exit $client_rc, hvss-server exit $server_rc; logs:" >&2
  tail -n 20 out/server.log out/client.log >&2
  exit 1
fi

echo "domain $domain, session $session"
if command -v python3 >/dev/null; then
  python3 - <<'PY'
import json
s = json.load(open("out/server.json"))
c = json.load(open("out/client.json"))
rt = c.get("round_trip_us") or {}
print(f"server : {s['steps']} steps at {s['rate_hz']:.1f} Hz (scene {s['configured_rate_hz']} Hz), "
      f"step median {s['step_us']['median']:.0f} us p99 {s['step_us']['p99']:.0f} us, "
      f"{s['overruns']} overruns, {s['commands_received']} commands, "
      f"peak response force {s['peak_force_n']:.3f} N, dropped {s['dropped']}")
print(f"client : {c['ticks']} ticks, tick work median {c['tick_work_us']['median']:.1f} us "
      f"p99 {c['tick_work_us']['p99']:.1f} us, lateness median {c['lateness_us']['median']:.1f} us "
      f"p99 {c['lateness_us']['p99']:.1f} us, {c['overruns']} overruns")
print(f"force  : peak device force {c['peak_device_force_n']:.3f} N, "
      "Eq. 2 variance of the device force (x, y, z) " +
      ", ".join(f"{v:.3g}" for v in c['variance']) + " N^2")
def sched(j):
    r = j.get("realtime") or {}
    if r.get("policy") == "SCHED_FIFO":
        lock = "memory locked" if r.get("memory_locked") else "memory not locked"
        cpu = f", CPU {r['cpu']}" if r.get("cpu") is not None else ""
        return f"SCHED_FIFO {r['priority']} ({lock}{cpu})"
    return "SCHED_OTHER" + (" (refused: see the log)" if r.get("refused") else "")
print(f"rt     : server simulation thread {sched(s)}, client servo thread {sched(c)}")
print(f"network: round trip median {rt.get('median', 0):.0f} us p99 {rt.get('p99', 0):.0f} us "
      f"({rt.get('count', 0)} samples), feedback {c['server']['feedback_received']} received")
PY
else
  cat out/server.json out/client.json
fi
echo "outputs: out/server.json out/client.json out/client.csv (logs: out/server.log out/client.log)"
