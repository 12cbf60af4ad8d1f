#!/usr/bin/env python3
"""Peak server memory while a large run's samples are downloaded in each binary format.

Usage: bench/export_rss.py SERVER_BINARY [FORMAT ...]   (default formats: arrow mcap)

Starts the server on a fresh database, stores a unicycle.straight run of 1 200 001 rows x 14
channels (output_dt 4e-6 s, under the 20 M-value cap), then downloads its samples in each format
one after the other and prints the body size, the time and the server's VmHWM / VmRSS (kB) after
each download.
"""
import json, re, subprocess, sys, tempfile, time, urllib.request

binary = sys.argv[1]
formats = sys.argv[2:] or ["arrow", "mcap"]
folder = tempfile.mkdtemp()
server = subprocess.Popen([binary, "--host", "127.0.0.1", "--port", "0", "--db", folder + "/x.db",
                           "--web", folder], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
port = None
while port is None:
    match = re.search(r"listening on http://127\.0\.0\.1:(\d+)", server.stdout.readline())
    if match:
        port = match.group(1)
base = f"http://127.0.0.1:{port}"


def memory_kb():
    fields = dict(line.split(":", 1) for line in open(f"/proc/{server.pid}/status"))
    return {k: int(fields[k].split()[0]) for k in ("VmHWM", "VmRSS")}


body = json.dumps({"scenario": "unicycle.straight", "params": {"t_f": 4, "output_dt": 4e-6}})
request = urllib.request.Request(base + "/api/runs", body.encode(), {"Content-Type": "application/json"})
run_id = json.load(urllib.request.urlopen(request))["id"]
while json.load(urllib.request.urlopen(f"{base}/api/runs/{run_id}"))["status"] != "succeeded":
    time.sleep(0.2)
rows = json.load(urllib.request.urlopen(f"{base}/api/runs/{run_id}"))["samples"]
print(json.dumps({"rows": rows, "before_kB": memory_kb()}))
for fmt in formats:
    start = time.time()
    size = len(urllib.request.urlopen(f"{base}/api/runs/{run_id}/samples?format={fmt}").read())
    print(json.dumps({"format": fmt, "bytes": size, "s": round(time.time() - start, 2),
                      "after_kB": memory_kb()}))
server.terminate()
server.wait()
