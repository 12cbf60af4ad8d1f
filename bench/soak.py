#!/usr/bin/python3
"""Soak: a mixed load against a real rollout-server on 127.0.0.1 for a bounded time.

    bench/soak.py PATH/TO/rollout-server [--minutes 10] [--out soak.json]

Starts the server on 127.0.0.1 (an OS-chosen port, a fresh SQLite file in a temporary directory)
and runs, concurrently, until the time is up:
  live    live runs (unicycle.straight, t_f 4 s, speed 2) with 3 viewers each over the WebSocket;
          one viewer pauses, resumes, paces and disturbs. Zero loss: every viewer receives every
          stored row exactly once, in order (frames' first_index contiguous from 0), and the count
          equals the run's `samples` and the rows of GET /samples.
  batch   batch runs (unicycle.canudas_de_wit), polled to the end; GET /samples must hold exactly
          `samples` rows with indices 0..n-1.
  history GET /api/runs pages (limit 20, up to 5 pages by cursor): newest first (by the store's
          insertion order; concurrent submissions may differ from created_at by a few ms, so
          only an inversion of more than 1 s counts), no id twice.
  delete  DELETE of the oldest finished batch run, then GET must be 404.
  download  the whole of a large run (unicycle.straight, 20 s at 5 kHz: 100 001 rows) as CSV
          and as JSON.
  health  GET /api/health every 0.5 s.
Every loop is bounded by the deadline; every request has a timeout. It records the server's RSS
every 10 s and the latency of every operation, prints a summary and writes it as JSON (--out).
Exit status 1 on any loss, error or unexpected status.
Runs on Debian's /usr/bin/python3 with python3-websockets (scripts/setup.sh installs it).
"""
import argparse
import asyncio
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

import websockets

TIMEOUT = 30  # seconds, any one HTTP request or WebSocket read


class Soak:
    def __init__(self, base, pid, deadline):
        self.base = base
        self.pid = pid
        self.deadline = deadline
        self.lat = {}        # op -> [seconds]
        self.errors = []     # strings
        self.checks = {}     # name -> count of passed zero-loss checks
        self.rss = []        # (elapsed s, MB)
        self.finished_batch = []
        self.bytes_downloaded = 0
        self.t0 = time.monotonic()

    def left(self):
        return self.deadline - time.monotonic()

    def error(self, what):
        self.errors.append(f"[{time.monotonic() - self.t0:6.1f} s] {what}")
        print("ERROR:", what, file=sys.stderr)

    def passed(self, name):
        self.checks[name] = self.checks.get(name, 0) + 1

    def _http(self, method, path, body=None):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method)
        if data is not None:
            req.add_header("Content-Type", "application/json")
        try:
            with urllib.request.urlopen(req, timeout=TIMEOUT) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    async def http(self, op, method, path, body=None, expect=(200,)):
        t = time.monotonic()
        status, payload = await asyncio.to_thread(self._http, method, path, body)
        self.lat.setdefault(op, []).append(time.monotonic() - t)
        if status not in expect:
            self.error(f"{op}: {method} {path} -> {status} {payload[:200]!r}")
            return None
        return payload

    async def wait_finished(self, run_id):
        while self.left() > -60:
            p = await self.http("get_run", "GET", f"/api/runs/{run_id}")
            if p is None:
                return None
            run = json.loads(p)
            if run["status"] not in ("queued", "running"):
                return run
            await asyncio.sleep(0.2)
        self.error(f"run {run_id} did not finish")
        return None

    async def stored_rows(self, run_id):
        p = await self.http("samples_json", "GET", f"/api/runs/{run_id}/samples")
        if p is None:
            return None
        s = json.loads(p)
        return s["indices"] if "indices" in s else list(range(len(s["rows"])))

    # -- the loops ------------------------------------------------------------------------------

    async def viewer(self, run_id, control):
        url = self.base.replace("http", "ws", 1) + f"/api/runs/{run_id}/stream"
        received, expected_first, end = 0, 0, None
        t = time.monotonic()
        async with websockets.connect(url, max_size=None, open_timeout=TIMEOUT) as ws:
            self.lat.setdefault("ws_connect", []).append(time.monotonic() - t)
            sent = set()
            while end is None:
                m = json.loads(await asyncio.wait_for(ws.recv(), TIMEOUT))
                kind = m["type"]
                if kind == "frames":
                    if m["first_index"] != expected_first:
                        self.error(f"viewer of {run_id}: frames at {m['first_index']}, "
                                   f"expected {expected_first} (a gap or a repeat)")
                        return None
                    expected_first += len(m["rows"])
                    received += len(m["rows"])
                    last_t = m["rows"][-1][0] if m["rows"] else 0
                    if control:
                        # A paused run sends no frames, so the resume follows the pause at once
                        # (after 0.3 s of wall time), not at a streamed time.
                        for at, cmds in ((0.5, [{"type": "pause"}, {"type": "resume"}]),
                                         (1.0, [{"type": "pace", "speed": 4}]),
                                         (1.5, [{"type": "disturb", "set": {"x": -10}}])):
                            if last_t >= at and at not in sent:
                                sent.add(at)
                                for cmd in cmds:
                                    await ws.send(json.dumps(cmd))
                                    if cmd["type"] == "pause":
                                        await asyncio.sleep(0.3)
                elif kind == "end":
                    end = m
                elif kind == "error":
                    self.error(f"viewer of {run_id}: error message {m}")
        return received

    async def live_loop(self):
        while self.left() > 10:
            p = await self.http("submit_live", "POST", "/api/runs",
                                {"scenario": "unicycle.straight", "params": {"t_f": 4},
                                 "mode": "live", "speed": 2, "label": "soak-live"},
                                expect=(202,))
            if p is None:
                await asyncio.sleep(1)
                continue
            run_id = json.loads(p)["id"]
            counts = await asyncio.gather(self.viewer(run_id, True), self.viewer(run_id, False),
                                          self.viewer(run_id, False), return_exceptions=True)
            run = await self.wait_finished(run_id)
            rows = await self.stored_rows(run_id) if run else None
            if run is None or rows is None:
                continue
            if run["status"] != "succeeded":
                self.error(f"live {run_id} ended {run['status']}: {run.get('error')}")
            bad = [c for c in counts if not isinstance(c, int) or c != run["samples"]]
            if bad or len(rows) != run["samples"] or rows != list(range(len(rows))):
                self.error(f"live {run_id}: viewers got {counts}, run says {run['samples']}, "
                           f"GET /samples has {len(rows)}")
            else:
                self.passed("live run: 3 viewers x every stored row once")

    async def batch_loop(self):
        while self.left() > 5:
            p = await self.http("submit_batch", "POST", "/api/runs",
                                {"scenario": "unicycle.canudas_de_wit", "label": "soak-batch"},
                                expect=(202,))
            if p is None:
                await asyncio.sleep(1)
                continue
            run_id = json.loads(p)["id"]
            run = await self.wait_finished(run_id)
            if run is None:
                continue
            rows = await self.stored_rows(run_id)
            if run["status"] != "succeeded" or rows is None or rows != list(range(run["samples"])):
                self.error(f"batch {run_id}: status {run['status']}, samples {run['samples']}, "
                           f"GET /samples {None if rows is None else len(rows)} rows")
            else:
                self.passed("batch run: stored rows = samples")
                self.finished_batch.append(run_id)

    async def history_loop(self):
        while self.left() > 1:
            seen, cursor, last_created = set(), None, None
            for _ in range(5):
                q = "/api/runs?limit=20" + (f"&cursor={cursor}" if cursor else "")
                p = await self.http("history_page", "GET", q)
                if p is None:
                    break
                page = json.loads(p)
                for r in page["runs"]:
                    if r["id"] in seen:
                        self.error(f"history: {r['id']} on two pages")
                    seen.add(r["id"])
                    created = int(r["id"].split("_")[1])  # r_<created ms>_<hex>
                    if last_created is not None and created > last_created + 1000:
                        self.error(f"history: {r['id']} out of order")
                    last_created = created if last_created is None else min(last_created, created)
                cursor = page["next_cursor"]
                if not cursor:
                    break
            self.passed("history: pages newest first, no id twice")
            await asyncio.sleep(0.5)

    async def delete_loop(self):
        while self.left() > 1:
            await asyncio.sleep(2)
            if len(self.finished_batch) < 5:
                continue
            run_id = self.finished_batch.pop(0)
            if await self.http("delete", "DELETE", f"/api/runs/{run_id}", expect=(204,)) is None:
                continue
            if await self.http("get_deleted", "GET", f"/api/runs/{run_id}", expect=(404,)) is not None:
                self.passed("delete: then 404")

    async def download_loop(self):
        p = await self.http("submit_large", "POST", "/api/runs",
                            {"scenario": "unicycle.straight", "duration": 20,
                             "params": {"output_dt": 2e-4}, "label": "soak-large"},
                            expect=(202,))
        if p is None:
            return
        run_id = json.loads(p)["id"]
        run = await self.wait_finished(run_id)
        if run is None:
            return
        print(f"soak: large run {run_id}: {run['samples']} rows", flush=True)
        while self.left() > 5:
            for fmt in ("csv", "json"):
                p = await self.http(f"download_{fmt}", "GET",
                                    f"/api/runs/{run_id}/samples?format={fmt}")
                if p is None:
                    continue
                self.bytes_downloaded += len(p)
                if fmt == "csv":
                    n = sum(1 for line in p.split(b"\n") if line and line[:1] not in (b"#", b"t"))
                else:
                    n = len(json.loads(p)["rows"])
                if n != run["samples"]:
                    self.error(f"download {fmt}: {n} rows, the run has {run['samples']}")
                else:
                    self.passed(f"download {fmt}: every row")
            await asyncio.sleep(1)

    async def health_loop(self):
        while self.left() > 0:
            await self.http("health", "GET", "/api/health")
            await asyncio.sleep(0.5)

    async def rss_loop(self):
        while self.left() > 0:
            with open(f"/proc/{self.pid}/status") as f:
                kb = int(re.search(r"VmRSS:\s+(\d+)", f.read()).group(1))
            self.rss.append((round(time.monotonic() - self.t0), round(kb / 1024, 1)))
            await asyncio.sleep(min(10, max(self.left(), 0.1)))


def percentile(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else float("nan")


async def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("server")
    ap.add_argument("--minutes", type=float, default=10)
    ap.add_argument("--out", default="")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="rollout_soak_")
    log = open(os.path.join(tmp, "server.log"), "w+")
    proc = subprocess.Popen([args.server, "--host", "127.0.0.1", "--port", "0",
                             "--db", os.path.join(tmp, "soak.db"), "--workers", "3"],
                            stdout=log, stderr=subprocess.STDOUT)
    try:
        port = None
        for _ in range(200):
            log.seek(0)
            m = re.search(r"listening on http://127\.0\.0\.1:(\d+)", log.read())
            if m:
                port = int(m.group(1))
                break
            time.sleep(0.05)
        if port is None:
            sys.exit("the server did not start")
        soak = Soak(f"http://127.0.0.1:{port}", proc.pid, time.monotonic() + args.minutes * 60)
        await asyncio.gather(soak.live_loop(), soak.batch_loop(), soak.history_loop(),
                             soak.delete_loop(), soak.download_loop(), soak.health_loop(),
                             soak.rss_loop())
        if proc.poll() is not None:
            soak.error(f"the server exited with {proc.returncode}")
        ops = {op: {"n": len(v), "p50_ms": round(percentile(v, 0.5) * 1e3, 1),
                    "p99_ms": round(percentile(v, 0.99) * 1e3, 1),
                    "max_ms": round(max(v) * 1e3, 1)} for op, v in sorted(soak.lat.items())}
        result = {"minutes": args.minutes, "ops": ops, "checks": soak.checks,
                  "errors": soak.errors, "rss_mb": soak.rss,
                  "downloaded_mb": round(soak.bytes_downloaded / 1e6, 1),
                  "db_mb": round(os.path.getsize(os.path.join(tmp, "soak.db")) / 1e6, 1)}
        print(f"{'operation':<16}{'n':>7}{'p50 ms':>10}{'p99 ms':>10}{'max ms':>10}")
        for op, s in ops.items():
            print(f"{op:<16}{s['n']:>7}{s['p50_ms']:>10}{s['p99_ms']:>10}{s['max_ms']:>10}")
        for name, n in sorted(soak.checks.items()):
            print(f"passed {n:5d} x {name}")
        rss = [mb for _, mb in soak.rss]
        print(f"RSS MB: start {rss[0]}, max {max(rss)}, end {rss[-1]}; every 60 s: "
              f"{[mb for t, mb in soak.rss if t % 60 < 10]}")
        print(f"downloaded {result['downloaded_mb']} MB; database {result['db_mb']} MB; "
              f"{len(soak.errors)} errors")
        if args.out:
            with open(args.out, "w") as f:
                json.dump(result, f, indent=1)
        return 1 if soak.errors or not soak.checks else 0
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
        subprocess.run(["rm", "-rf", tmp])


if __name__ == "__main__":
    sys.exit(asyncio.run(main()))
