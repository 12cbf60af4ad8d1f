#!/usr/bin/python3
"""Memory per idle WebSocket viewer of a finished run (BENCHMARKS.md, Connections).

Starts rollout-server on 127.0.0.1, stores one finished run, then opens N viewers of its stream
that complete the upgrade and never read, and reports the server's resident memory (VmRSS of
/proc/PID/status) before and after: (after - before) / N is the state per idle viewer. Bounded:
N sockets, a few seconds, loopback only.

  bench/connections_rss.py build/dev/server/rollout-server [N] [output_dt | lifecycle]
"""
import json
import os
import resource
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def request(port, method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=10) as r:
        return json.loads(r.read() or b"null")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main():
    binary = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 500
    # "lifecycle": viewers of /api/stream instead (connected, nothing to send: the bare state).
    lifecycle = len(sys.argv) > 3 and sys.argv[3] == "lifecycle"
    output_dt = float(sys.argv[3]) if len(sys.argv) > 3 and not lifecycle else 0.0
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, max(soft, 2 * n + 256)), hard))
    port = free_port()
    # A build without the per-client bound (for an old/new comparison) does not know the flag.
    help_text = subprocess.run([binary, "--help"], capture_output=True, text=True).stdout
    extra = (["--max-connections-per-client", str(n + 10), "--ws-write-timeout-ms", "600000"]
             if "--max-connections-per-client" in help_text else [])
    with tempfile.TemporaryDirectory() as tmp:
        server = subprocess.Popen(
            [binary, "--host", "127.0.0.1", "--port", str(port), "--db", f"{tmp}/r.db",
             "--web", tmp, "--max-subscribers", str(n + 10)] + extra,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for _ in range(200):
                try:
                    request(port, "GET", "/api/health")
                    break
                except OSError:
                    time.sleep(0.05)
            params = {"t_f": 4}
            if output_dt > 0:
                params["output_dt"] = output_dt
            run = request(port, "POST", "/api/runs",
                          {"scenario": "unicycle.straight", "params": params})
            for _ in range(500):
                run = request(port, "GET", f"/api/runs/{run['id']}")
                if run["status"] == "succeeded":
                    break
                time.sleep(0.02)
            time.sleep(0.5)
            before = rss_kib(server.pid)
            viewers = []
            target = "/api/stream" if lifecycle else f"/api/runs/{run['id']}/stream"
            upgrade = (f"GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                       "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                       "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                       "Sec-WebSocket-Version: 13\r\n\r\n").encode()
            for _ in range(n):
                s = socket.socket()
                s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
                s.connect(("127.0.0.1", port))
                s.sendall(upgrade)
                viewers.append(s)
            # Settled: the server has taken every upgrade and written what the sockets hold.
            after = rss_kib(server.pid)
            for _ in range(40):
                time.sleep(0.5)
                now = rss_kib(server.pid)
                if abs(now - after) < 0.002 * now:
                    break
                after = now
            after = rss_kib(server.pid)
            fds = len(os.listdir(f"/proc/{server.pid}/fd"))
            print(json.dumps({"viewers": n, "server_fds": fds, "samples": run["samples"],
                              "rss_before_kib": before,
                              "rss_after_kib": after,
                              "kib_per_viewer": round((after - before) / n, 1)}))
            for s in viewers:
                s.close()
        finally:
            server.terminate()
            server.wait(timeout=20)


if __name__ == "__main__":
    main()
