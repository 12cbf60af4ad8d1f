#!/usr/bin/env bash
# Two concurrent large GET /samples downloads against one rollout-server on 127.0.0.1, with
# /api/health probed meanwhile: the server's peak RSS (VmHWM) and the health latencies.
#   bash bench/samples_download.sh SERVER_BINARY [OUTPUT_DT]
# The run is unicycle.straight with t_f = 4 s (4.8 s simulated) sampled every OUTPUT_DT seconds
# (default 5e-6: 960 001 rows x 14 columns, ~13.4 M values, a ~134 MB JSON body).
set -euo pipefail
server=$1
dt=${2:-5e-6}
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
port=$((20000 + RANDOM % 20000))
"$server" --port "$port" --db "$dir/bench.db" --web "$dir" \
  > "$dir/server.log" 2>&1 &
pid=$!
base=http://127.0.0.1:$port
for _ in $(seq 100); do curl -sf "$base/api/health" > /dev/null && break; sleep 0.1; done
id=$(curl -sf -X POST "$base/api/runs" -H 'Content-Type: application/json' \
       -d "{\"scenario\":\"unicycle.straight\",\"params\":{\"t_f\":4,\"output_dt\":$dt}}" |
     python3 -c 'import json, sys; print(json.load(sys.stdin)["id"])')
for _ in $(seq 600); do
  curl -sf "$base/api/runs/$id" | grep -q '"status":"succeeded"' && break
  sleep 0.2
done
rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$pid/status"; }
echo "run $id stored; server RSS before downloads: $(rss_kb) kB"
: > "$dir/health.txt"
start=$(date +%s.%N)
curl -s -o /dev/null -w '%{size_download} B in %{time_total} s\n' "$base/api/runs/$id/samples" > "$dir/d1.txt" &
d1=$!
curl -s -o /dev/null -w '%{size_download} B in %{time_total} s\n' "$base/api/runs/$id/samples" > "$dir/d2.txt" &
d2=$!
sleep 0.2
for _ in $(seq 20); do
  curl -s -o /dev/null -w '%{time_total}\n' "$base/api/health" >> "$dir/health.txt"
  sleep 0.05
done
wait $d1 $d2
echo "downloads: $(cat "$dir/d1.txt"); $(cat "$dir/d2.txt") (both done $(echo "$(date +%s.%N) - $start" | bc) s after start)"
echo "server peak RSS (VmHWM): $(awk '/VmHWM/ {print $2}' "/proc/$pid/status") kB"
sort -n "$dir/health.txt" | awk '{a[NR]=$1*1000} END {printf "health during downloads: median %.1f ms, p95 %.1f ms, max %.1f ms (%d tries)\n", a[int(NR/2)+1], a[int(NR*0.95)], a[NR], NR}'
