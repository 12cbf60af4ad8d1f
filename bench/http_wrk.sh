#!/usr/bin/env bash
# Requests/s of rollout-server against the minimal Beast server returning the same bytes
# (target: rollout-server >= 50 % of the baseline), for GET /api/health and GET /api/runs/{id}.
# Needs `wrk` (measuring only: apt-get install wrk; it is not part of scripts/setup.sh).
# Usage: bench/http_wrk.sh BUILD_DIR [seconds=10] [connections=32] [threads=2]
set -euo pipefail
build="${1:?usage: bench/http_wrk.sh BUILD_DIR [seconds] [connections] [threads]}"
secs="${2:-10}"; conns="${3:-32}"; threads="${4:-2}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$tmp"' EXIT

"$build/server/rollout-server" --port 18080 --db "$tmp/bench.db" --web "$here/web" \
  --io-threads 2 --workers 1 > "$tmp/server.log" 2>&1 &
for _ in $(seq 100); do curl -sf localhost:18080/api/health > /dev/null && break; sleep 0.1; done
id="$(curl -sf -X POST -H 'Content-Type: application/json' \
      -d '{"scenario":"ball_plate.position","duration":1}' localhost:18080/api/runs |
      sed -E 's/.*"id":"([^"]+)".*/\1/')"
for _ in $(seq 200); do
  curl -sf "localhost:18080/api/runs/$id" | grep -q '"status":"succeeded"' && break; sleep 0.1
done
curl -sf localhost:18080/api/health > "$tmp/health.json"
curl -sf "localhost:18080/api/runs/$id" > "$tmp/run.json"
"$build/bench/minimal_http_server" 18081 2 "/api/health=$tmp/health.json" \
  "/api/runs/$id=$tmp/run.json" &
sleep 0.5

measure() {  # port path -> requests/s
  wrk -t"$threads" -c"$conns" -d"${secs}s" "http://127.0.0.1:$1$2" | awk '/Requests\/sec/ {print $2}'
}
for path in /api/health "/api/runs/$id"; do
  base="$(measure 18081 "$path")"
  ours="$(measure 18080 "$path")"
  printf '%-40s minimal %10s req/s   rollout-server %10s req/s   ratio %s\n' "$path" "$base" "$ours" \
    "$(awk -v a="$ours" -v b="$base" 'BEGIN { printf "%.0f %%", 100 * a / b }')"
done
