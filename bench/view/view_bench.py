#!/usr/bin/env python3
"""hvss-view's floors (docs/VIEW.md; not in CI). Two phases on a real session
(hvss-server + hvss-client --repeat on the press_tumour path, paper's scene):

  page   hvss-view and one headless Chromium (SwiftShader WebGL) showing the page: the page's own
         JavaScript work per mesh message (apply the changed vertices, colours, normals; median
         of its last 512 in window.hvss.stats), and hvss-view's server step -> page applied
         latency (the page's acknowledgements against the step's end on the server clock, same
         host). Optionally saves a screenshot of the page while the tool presses (--screenshot).
  load   hvss-view with no viewer, then with --viewers scripted viewers (build/bin/hvss-view-load:
         they read and acknowledge the stream as the page does, without rendering): the server's
         rate and overruns in each window (its per-second log lines), and hvss-view's CPU in each.

  bench/view/view_bench.py [--build build] [--out out/view-bench] [--page-seconds 20]
                           [--load-seconds 20] [--viewers 20] [--screenshot docs/view.png]

Loopback only: CYCLONEDDS_URI is removed (the programs' embedded loopback config), a DDS domain
and session of its own, hvss-view on 127.0.0.1. Every process it starts (Chromium's whole process
group included) is stopped at the end, whatever failed. Standard library only.
"""
import argparse
import base64
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
from datetime import datetime
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"


class WebSocket:
    """Minimal RFC 6455 client (text messages) for Chromium's DevTools endpoint."""

    def __init__(self, url):
        host_port, path = url[len("ws://"):].split("/", 1)
        host, port = host_port.split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=60)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {host_port}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self.buf += self.sock.recv(4096)
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if b" 101" not in head.split(b"\r\n")[0]:
            raise RuntimeError(f"DevTools socket not upgraded: {head[:80]!r}")

    def send(self, text):
        payload, mask = text.encode(), os.urandom(4)
        n = len(payload)
        if n < 126:
            head = bytes([0x81, 0x80 | n])
        elif n < 65536:
            head = bytes([0x81, 0x80 | 126]) + struct.pack(">H", n)
        else:
            head = bytes([0x81, 0x80 | 127]) + struct.pack(">Q", n)
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def _need(self, n):
        while len(self.buf) < n:
            data = self.sock.recv(1 << 20)
            if not data:
                raise EOFError("DevTools socket closed")
            self.buf += data

    def receive(self):
        message = b""
        while True:
            self._need(2)
            b0, b1 = self.buf[0], self.buf[1]
            n, at = b1 & 0x7F, 2
            if n == 126:
                self._need(4)
                n, at = struct.unpack(">H", self.buf[2:4])[0], 4
            elif n == 127:
                self._need(10)
                n, at = struct.unpack(">Q", self.buf[2:10])[0], 10
            self._need(at + n)
            message += self.buf[at:at + n]
            self.buf = self.buf[at + n:]
            if b0 & 0x80:
                return message


class DevTools:
    def __init__(self, port):
        for _ in range(200):
            try:
                targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
                pages = [t for t in targets if t.get("type") == "page"]
                if pages:
                    self.ws = WebSocket(pages[0]["webSocketDebuggerUrl"])
                    self.id = 0
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise RuntimeError("no DevTools page target")

    def call(self, method, **params):
        self.id += 1
        self.ws.send(json.dumps({"id": self.id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.receive())
            if m.get("id") == self.id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m["result"]

    def evaluate(self, expression):
        try:
            r = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                          awaitPromise=True)
        except RuntimeError:  # no context yet: the page is still loading
            return None
        if "exceptionDetails" in r:
            return None
        return r["result"].get("value")

    def wait(self, expression, timeout):
        end = time.time() + timeout
        while time.time() < end:
            if self.evaluate(f"!!({expression})"):
                return True
            time.sleep(0.2)
        return False


class Session:
    """The processes of one phase; stop() ends them all (client, server, viewer, browser)."""

    def __init__(self, build, out, domain, session):
        self.build, self.out, self.domain, self.session = Path(build), Path(out), domain, session
        self.env = {k: v for k, v in os.environ.items() if k != "CYCLONEDDS_URI"}
        self.procs = {}
        self.profile = None  # Chromium's profile folder, if it runs

    def start(self, name, args, group=False):
        log = open(self.out / f"{name}.log", "w")
        self.procs[name] = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                            start_new_session=group)
        return self.procs[name]

    def program(self, name, *args):
        return [str(self.build / "bin" / name), "--domain", str(self.domain), "--session",
                self.session, *args]

    def log(self, name):
        return (self.out / f"{name}.log").read_text(errors="replace")

    def wait_log(self, name, pattern, timeout):
        end = time.time() + timeout
        while time.time() < end:
            m = re.search(pattern, self.log(name))
            if m:
                return m
            if self.procs[name].poll() is not None:
                break
            time.sleep(0.1)
        raise RuntimeError(f"{name}: no '{pattern}' in its log:\n{self.log(name)[-2000:]}")

    def stop(self):
        for name in ["load", "client", "server", "view"]:
            p = self.procs.get(name)
            if p and p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        p = self.procs.get("chromium")
        if p:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()
        if self.profile:
            # Anything left holding the profile folder is this browser's.
            for pid in os.listdir("/proc"):
                try:
                    if pid.isdigit() and self.profile in Path(f"/proc/{pid}/cmdline").read_text():
                        os.kill(int(pid), signal.SIGKILL)
                except OSError:
                    pass
            shutil.rmtree(self.profile, ignore_errors=True)


def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def busy():
    """(busy, total) jiffies of the whole machine (/proc/stat)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + v[4]
    return sum(v) - idle, sum(v)


def wait_cpu(proc, timeout):
    """Waits for proc; its CPU seconds (user + system) from wait4."""
    end = time.time() + timeout
    while time.time() < end:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return usage.ru_utime + usage.ru_stime
        time.sleep(0.1)
    proc.kill()
    _, _, usage = os.wait4(proc.pid, 0)
    return usage.ru_utime + usage.ru_stime


def server_rates(log, t0, t1):
    """The server's per-second lines ('step N: X Hz, ... overruns K') between wall times t0, t1."""
    today = datetime.now().date()
    rates, overruns = [], []
    for m in re.finditer(r"\[(\d\d:\d\d:\d\d\.\d+)\] \[info\] step \d+: ([\d.]+) Hz.*?overruns (\d+)",
                         log):
        t = datetime.combine(today, datetime.strptime(m[1], "%H:%M:%S.%f").time()).timestamp()
        if t0 <= t <= t1:
            rates.append(float(m[2]))
            overruns.append(int(m[3]))
    return {"seconds": len(rates), "rate_hz_mean": sum(rates) / len(rates) if rates else 0.0,
            "overruns": overruns[-1] - overruns[0] if len(overruns) > 1 else 0}


def start_session(s, scene, mesh_rate):
    s.start("view", s.program("hvss-view", "--scene", scene, "--listen", "127.0.0.1:0"))
    port = int(s.wait_log("view", r"open http://127\.0\.0\.1:(\d+)/", 30)[1])
    s.start("server", s.program("hvss-server", "--scene", scene, "--duration", "0", "--mesh-rate",
                                str(mesh_rate), "--summary-json", str(s.out / "server.json")))
    s.wait_log("server", r"networked server:", 60)
    s.start("client", s.program("hvss-client", "--device", "sim", "--server", "--scene", scene,
                                "--duration", "3600", "--repeat"))
    return port


def stats_json(port):
    return json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/stats.json"))


def page_phase(args, scene, out):
    s = Session(args.build, out, args.domain, f"viewbench-page-{os.getpid()}")
    try:
        port = start_session(s, scene, args.mesh_rate)
        profile = s.profile = tempfile.mkdtemp(prefix="hvss-view-bench-")
        s.start("chromium", [CHROMIUM, "--headless=new", "--use-angle=swiftshader",
                             "--enable-unsafe-swiftshader", "--no-sandbox", "--disable-gpu-sandbox",
                             "--no-first-run", "--disable-background-networking",
                             "--disable-component-update", "--disable-sync",
                             f"--user-data-dir={profile}", "--remote-debugging-port=0",
                             "--window-size=1280,800", f"http://127.0.0.1:{port}/"], group=True)
        active = Path(profile) / "DevToolsActivePort"
        for _ in range(600):
            if active.exists() and active.read_text().split():
                break
            time.sleep(0.1)
        page = DevTools(int(active.read_text().split()[0]))
        if not page.wait("window.hvss && hvss.stats.meshUpdates > 10", 120):
            raise RuntimeError("the page got no meshes")
        time.sleep(args.page_seconds)
        if args.screenshot:
            # While the tool presses: freeze the page (it renders its newest state once), give
            # the compositor time to show that frame, capture, resume.
            page.wait("hvss.stats.force[0] && Math.hypot(...hvss.stats.force[0]) > 0.5", 60)
            page.evaluate("hvss.pause(true)")
            time.sleep(3)
            shot = page.call("Page.captureScreenshot", format="png")
            Path(args.screenshot).write_bytes(base64.b64decode(shot["data"]))
            page.evaluate("hvss.pause(false)")
        figures = page.evaluate(
            "({work_ms_median: hvss.stats.meshWorkMedianMs, work_samples: "
            "hvss.stats.meshWorkSamples, mesh_updates: hvss.stats.meshUpdates, frames: "
            "hvss.stats.framesDrawn, vertices: hvss.stats.vertices, errors: hvss.errors})")
        figures["viewer"] = stats_json(port)
        return figures
    finally:
        s.stop()


def load_phase(args, scene, out):
    s = Session(args.build, out, args.domain, f"viewbench-load-{os.getpid()}")
    try:
        port = start_session(s, scene, args.mesh_rate)
        s.wait_log("server", r"seats connected \[0\]", 60)
        time.sleep(3)  # past start-up
        view_pid, server_pid = s.procs["view"].pid, s.procs["server"].pid
        rounds = []
        # Alternating windows (none, scripted, none, scripted, ...): the machine's other load
        # drifts, and alternation spreads the drift over both.
        for r in range(args.rounds):
            for viewers in (0, args.viewers):
                t0, c0, cs0, busy0 = time.time(), cpu_s(view_pid), cpu_s(server_pid), busy()
                load_cpu = 0.0
                if viewers:
                    # nice: the scripted viewers stand in for browsers on other machines.
                    load = s.start("load", ["nice", "-n", "10",
                                            str(Path(args.build) / "bin" / "hvss-view-load"),
                                            "--port", str(port), "--viewers", str(viewers),
                                            "--duration", str(args.load_seconds), "--summary-json",
                                            str(out / "load.json")])
                    load_cpu = wait_cpu(load, args.load_seconds + 60)
                else:
                    time.sleep(args.load_seconds)
                t1, c1, cs1, busy1 = time.time(), cpu_s(view_pid), cpu_s(server_pid), busy()
                time.sleep(1.5)  # the server's line for the last second
                w = server_rates(s.log("server"), t0 + 1, t1)
                w.update({"round": r, "viewers": viewers, "seconds_wall": t1 - t0,
                          "view_cpu_percent": 100 * (c1 - c0) / (t1 - t0),
                          "server_cpu_percent": 100 * (cs1 - cs0) / (t1 - t0),
                          "load_cpu_percent": 100 * load_cpu / (t1 - t0),
                          "machine_busy_percent": 100 * (busy1[0] - busy0[0]) /
                          max(1, busy1[1] - busy0[1])})
                rounds.append(w)
        windows = {"rounds": rounds}
        for label, viewers in (("none", 0), ("scripted", args.viewers)):
            ws = [w for w in rounds if w["viewers"] == viewers]
            windows[label] = {k: sum(w[k] for w in ws) / len(ws)
                              for k in ("rate_hz_mean", "overruns", "view_cpu_percent",
                                        "server_cpu_percent", "load_cpu_percent",
                                        "machine_busy_percent")}
            windows[label]["viewers"] = viewers
        windows["load"] = json.loads((out / "load.json").read_text())
        windows["load"].pop("per_viewer", None)
        windows["viewer"] = stats_json(port)
        return windows
    finally:
        s.stop()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="out/view-bench")
    ap.add_argument("--page-seconds", type=float, default=20)
    ap.add_argument("--load-seconds", type=float, default=20)
    ap.add_argument("--viewers", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=2, help="alternating windows of each kind")
    ap.add_argument("--mesh-rate", type=float, default=30)
    ap.add_argument("--domain", type=int, default=150 + os.getpid() % 50)
    ap.add_argument("--screenshot", help="save a screenshot of the page while the tool presses")
    ap.add_argument("--skip-page", action="store_true")
    ap.add_argument("--skip-load", action="store_true")
    args = ap.parse_args()
    root = Path(__file__).resolve().parents[2]
    scene = str(root / "scenes" / "kidney_tumor.pbtxt")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = {"command": " ".join(sys.argv), "load_average": os.getloadavg(),
              "cpus": os.cpu_count()}
    if not args.skip_page:
        (out / "page").mkdir(exist_ok=True)
        report["page"] = page_phase(args, scene, out / "page")
    if not args.skip_load:
        (out / "load").mkdir(exist_ok=True)
        report["load"] = load_phase(args, scene, out / "load")
    report["load_average_after"] = os.getloadavg()
    (out / "view_bench.json").write_text(json.dumps(report, indent=2))
    if "page" in report:
        p = report["page"]
        print(f"page: mesh work median {p['work_ms_median']:.3f} ms over the last "
              f"{p['work_samples']} of {p['mesh_updates']} mesh messages (floor 2 ms); "
              f"server step -> page median {p['viewer']['latency_ms']['median']:.1f} ms "
              f"(p99 {p['viewer']['latency_ms']['p99']:.1f}, floor 50 ms)")
    if "load" not in report:
        print(f"report: {out / 'view_bench.json'}")
        return
    ld = report["load"]
    a, b = ld["none"], ld["scripted"]
    change = 100 * (b["rate_hz_mean"] - a["rate_hz_mean"]) / a["rate_hz_mean"] if a["rate_hz_mean"] else 0
    print(f"load: server {a['rate_hz_mean']:.2f} Hz ({a['overruns']} overruns) with no viewer, "
          f"{b['rate_hz_mean']:.2f} Hz ({b['overruns']} overruns) with {b['viewers']} "
          f"({change:+.2f} %, floor 1 %); hvss-view CPU {a['view_cpu_percent']:.1f} % -> "
          f"{b['view_cpu_percent']:.1f} % "
          f"({(b['view_cpu_percent'] - a['view_cpu_percent']) / max(1, b['viewers']):.2f} % "
          f"per viewer), the scripted viewers {b['load_cpu_percent']:.1f} %, machine busy "
          f"{a['machine_busy_percent']:.0f} % / {b['machine_busy_percent']:.0f} %; each viewer got {ld['load']['mesh_per_viewer_per_s']:.1f} mesh and "
          f"{ld['load']['state_per_viewer_per_s']:.1f} state messages/s")
    print(f"report: {out / 'view_bench.json'}")


if __name__ == "__main__":
    main()
