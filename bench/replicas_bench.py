#!/usr/bin/python3
"""Replicas on one PostgreSQL database against one SQLite server, in one sitting.

    bench/replicas_bench.py --server-bin build/ci/server/rollout-server [--members 1000]
        [--workers 2] [--repeats 3]

Starts a throwaway PostgreSQL 15 (tests/support/pg_temp.sh) and, in turn, one SQLite server,
one replica and two replicas on a fresh PostgreSQL database, and measures for each:
  - runs per second: a --members-member unicycle.circle_start study (keep: summary), from POST
    to the study's `end` message (members spread over the replicas);
  - claim latency: for the study's members, claimed_ms - created_ms from run_claims (queue wait
    included), median and p95;
and once, on PostgreSQL:
  - ingest: a stored unicycle.straight run of 30 001 rows (30 s, output_dt 1 ms), the store's
    write time for it (the sum of its append_batch and finish latencies, from /metrics);
  - cross-replica frame latency: a live run executing on replica B watched on A and on B; for
    each frames message, its arrival on A minus its arrival on B (B publishes a batch right
    after its commit, so this is commit to visible on A, plus B's own publishing);
  - command latency: a pace command sent to A's WebSocket until B's viewer gets the status with
    the new speed.
Bounded: every wait has a deadline.
"""
import argparse, asyncio, json, os, statistics, subprocess, sys, tempfile, time, urllib.request

import websockets

HERE = os.path.dirname(os.path.abspath(__file__))
PG_TEMP = os.path.join(HERE, "..", "tests", "support", "pg_temp.sh")


def post(port, path, body):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    return json.load(urllib.request.urlopen(req, timeout=30))


def get_text(port, path):
    return urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=30).read().decode()


def start_server(binary, db, replica, workers, web):
    args = [binary, "--host", "127.0.0.1", "--port", "0", "--db", db, "--web", web,
            "--workers", str(workers), "--replica-id", replica]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    line = proc.stdout.readline()
    if "listening" not in line:
        proc.kill()
        sys.exit(f"server did not start: {line!r}")
    return proc, int(line.rsplit(":", 1)[1])


def psql(uri, sql):
    out = subprocess.run(["psql", uri, "-At", "-c", sql], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def pct(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


async def study_wall(port, members):
    steps_a = 25
    spec = {"scenario": "unicycle.circle_start", "keep": "summary",
            "vary": {"grid": [{"param": "t_f", "range": {"from": 1, "to": 3,
                                                          "steps": members // steps_a}},
                              {"param": "start_angle_deg",
                               "range": {"from": 1, "to": 359, "steps": steps_a}}]}}
    t0 = time.monotonic()
    study = post(port, "/api/studies", spec)
    async with websockets.connect(f"ws://127.0.0.1:{port}/api/studies/{study['id']}/stream",
                                  max_size=None) as ws:
        while True:
            m = json.loads(await asyncio.wait_for(ws.recv(), 600))
            if m["type"] == "end":
                return time.monotonic() - t0, study["id"]


def store_write_sum(port):
    total = 0.0
    for line in get_text(port, "/metrics").splitlines():
        if line.startswith("rollout_store_write_seconds_sum") and (
                'op="append_batch"' in line or 'op="finish"' in line):
            total += float(line.rsplit(" ", 1)[1])
    return total


async def cross_replica(port_a, port_b):
    run = post(port_b, "/api/runs", {"scenario": "ball_plate.position", "mode": "live",
                                      "speed": 1, "duration": 60})
    arrivals = {"a": {}, "b": {}}
    pace_sent = [None]
    pace_seen = [None]

    async def watch(name, port, seconds):
        async with websockets.connect(f"ws://127.0.0.1:{port}/api/runs/{run['id']}/stream",
                                      max_size=None) as ws:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                try:
                    m = json.loads(await asyncio.wait_for(ws.recv(), 1))
                except asyncio.TimeoutError:
                    continue
                now = time.monotonic()
                if m["type"] == "frames":
                    arrivals[name].setdefault(m["first_index"], now)
                if (name == "b" and m["type"] == "status" and m.get("speed") == 2.0 and
                        pace_sent[0] is not None and pace_seen[0] is None):
                    pace_seen[0] = now
                if name == "a" and now > end - 2 and pace_sent[0] is None:
                    pace_sent[0] = time.monotonic()
                    await ws.send(json.dumps({"type": "pace", "speed": 2}))

    await asyncio.gather(watch("a", port_a, 8), watch("b", port_b, 8.5))
    urllib.request.urlopen(urllib.request.Request(
        f"http://127.0.0.1:{port_b}/api/runs/{run['id']}/cancel", data=b"", method="POST"))
    lags = [(arrivals["a"][k] - t) * 1000 for k, t in arrivals["b"].items() if k in arrivals["a"]]
    command_ms = (pace_seen[0] - pace_sent[0]) * 1000 if pace_seen[0] and pace_sent[0] else None
    return lags, command_ms


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server-bin", required=True)
    ap.add_argument("--members", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(dir="/tmp") as d:
        # Not under d: the PostgreSQL server runs as the user postgres when this runs as root,
        # and d is readable by its owner only.
        pg_dir = f"/tmp/rollout-bench-pg-{os.getpid()}"
        uri = subprocess.run(["bash", PG_TEMP, "start", pg_dir], capture_output=True, text=True,
                             check=True).stdout.strip()
        try:
            setups = [("sqlite, 1 server", None, 1), ("postgresql, 1 replica", "pg", 1),
                      ("postgresql, 2 replicas", "pg", 2)]
            for rep in range(a.repeats):
                for name, kind, count in setups:
                    dbname = f"b{rep}_{count}_{kind or 'sqlite'}"
                    if kind:
                        psql(uri, f"CREATE DATABASE {dbname}")
                        db = uri.replace("/rollout_test", "/" + dbname)
                    else:
                        db = os.path.join(d, dbname + ".db")
                    procs = [start_server(a.server_bin, db, f"r{i}", a.workers, d)
                             for i in range(count)]
                    try:
                        wall, study = asyncio.run(study_wall(procs[0][1], a.members))
                        line = f"{name:24s} {a.members / wall:7.0f} runs/s ({wall:.2f} s)"
                        if kind and psql(db, "SELECT to_regclass('run_claims') IS NOT NULL") == "t":
                            lat = [float(x) for x in psql(db, "SELECT c.claimed_ms - r.created_ms "
                                   "FROM run_claims c JOIN runs r ON r.seq = c.run_seq").split()]
                            owners = psql(db, "SELECT owner || ':' || COUNT(*) FROM runs GROUP BY "
                                          "owner ORDER BY owner").replace("\n", " ")
                            line += (f"  claim latency median {statistics.median(lat):.0f} ms "
                                     f"p95 {pct(lat, 0.95):.0f} ms  members by replica {owners}")
                        print(line, flush=True)
                    finally:
                        for p, _ in procs:
                            p.terminate()
                            p.wait(timeout=30)
            # Ingest and cross-replica latency, on PostgreSQL.
            psql(uri, "CREATE DATABASE live")
            db = uri.replace("/rollout_test", "/live")
            procs = [start_server(a.server_bin, db, n, a.workers, d) for n in ("a", "b")]
            try:
                port_a, port_b = procs[0][1], procs[1][1]
                before = store_write_sum(port_a)
                run = post(port_a, "/api/runs", {"scenario": "unicycle.straight", "duration": 30,
                                                  "params": {"output_dt": 0.001}})
                deadline = time.monotonic() + 60
                while json.loads(get_text(port_a, f"/api/runs/{run['id']}"))["status"] != "succeeded":
                    if time.monotonic() > deadline:
                        sys.exit("ingest run did not finish")
                    time.sleep(0.02)
                rows = json.loads(get_text(port_a, f"/api/runs/{run['id']}"))["samples"]
                print(f"ingest: {rows} rows, store writes {1000 * (store_write_sum(port_a) - before):.1f} ms")
                lags, command_ms = asyncio.run(cross_replica(port_a, port_b))
                print(f"cross-replica frames: {len(lags)} batches, A after B median "
                      f"{statistics.median(lags):.1f} ms p95 {pct(lags, 0.95):.1f} ms max {max(lags):.1f} ms")
                print(f"command (pace sent to A, status from B seen): {command_ms:.1f} ms"
                      if command_ms is not None else "command: not seen")
            finally:
                for p, _ in procs:
                    p.terminate()
                    p.wait(timeout=30)
        finally:
            subprocess.run(["bash", PG_TEMP, "stop", pg_dir], check=False)


if __name__ == "__main__":
    main()
