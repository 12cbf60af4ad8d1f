#!/usr/bin/python3
"""A study through a real rollout-server on 127.0.0.1, from POST to the WebSocket `end` message.

    bench/study_bench.py --server-bin build/release/server/rollout-server [--members 1000]
        [--keep summary] [--workers 2]

Starts the server on a fresh database in a temporary folder, submits a unicycle.circle_start
grid (t_f x start angle) of --members members, waits for `end` on /api/studies/{id}/stream and
prints wall time, members per second, the server's CPU time over the study (utime + stime from
/proc), the progress message rate and the database bytes per member. Bounded: 600 s at most.
"""
import argparse, asyncio, json, os, subprocess, sys, tempfile, time, urllib.request

import websockets


def cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


async def run_study(port, spec):
    body = json.dumps(spec).encode()
    t0 = time.monotonic()
    req = urllib.request.Request(f"http://127.0.0.1:{port}/api/studies", data=body,
                                 headers={"Content-Type": "application/json"})
    study = json.load(urllib.request.urlopen(req))
    progress = 0
    first_progress = last_progress = None
    async with websockets.connect(f"ws://127.0.0.1:{port}/api/studies/{study['id']}/stream",
                                  max_size=None) as ws:
        while True:
            m = json.loads(await asyncio.wait_for(ws.recv(), 600))
            if m["type"] == "progress":
                progress += 1
                now = time.monotonic()
                first_progress = first_progress or now
                last_progress = now
            if m["type"] == "end":
                return time.monotonic() - t0, m["study"], progress, first_progress, last_progress


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server-bin", required=True)
    ap.add_argument("--members", type=int, default=1000)
    ap.add_argument("--keep", default="summary")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    steps_a = 25
    steps_t = a.members // steps_a
    spec = {"scenario": "unicycle.circle_start", "keep": a.keep,
            "vary": {"grid": [{"param": "t_f", "range": {"from": 1, "to": 3, "steps": steps_t}},
                              {"param": "start_angle_deg",
                               "range": {"from": 1, "to": 359, "steps": steps_a}}]}}
    with tempfile.TemporaryDirectory() as d:
        proc = subprocess.Popen([a.server_bin, "--host", "127.0.0.1", "--port", "0", "--db",
                                 os.path.join(d, "rollout.db"), "--web", d, "--workers",
                                 str(a.workers)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                text=True)
        try:
            port = int(proc.stdout.readline().strip().rsplit(":", 1)[1])
            before_used = 0  # a fresh database: measured against zero, schema included
            c0 = cpu_s(proc.pid)
            wall, study, progress, p0, p1 = asyncio.run(run_study(port, spec))
            c1 = cpu_s(proc.pid)
            n = study["members"]
            rate = (progress - 1) / (p1 - p0) if progress > 1 and p1 > p0 else float("nan")
            proc.terminate()
            proc.wait(10)
            # Pages in use after the server's final checkpoint (the WAL file keeps its size).
            import sqlite3
            con = sqlite3.connect(os.path.join(d, "rollout.db"))
            used = (con.execute("PRAGMA page_count").fetchone()[0] -
                    con.execute("PRAGMA freelist_count").fetchone()[0]) * \
                con.execute("PRAGMA page_size").fetchone()[0]
            con.close()
            grown = used - before_used
            print(json.dumps({"members": n, "keep": a.keep, "status": study["status"],
                              "wall_s": round(wall, 3), "members_per_s": round(n / wall, 1),
                              "server_cpu_s": round(c1 - c0, 3),
                              "server_cpu_ms_per_member": round(1000 * (c1 - c0) / n, 3),
                              "progress_msgs": progress, "progress_hz": round(rate, 1),
                              "db_bytes_per_member": round(grown / n)}))
        finally:
            if proc.poll() is None:
                proc.terminate()
                proc.wait(10)


if __name__ == "__main__":
    sys.exit(main())
