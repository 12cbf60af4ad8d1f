#!/usr/bin/env bash
# Runs the README's tour (the block between <!-- tour:begin --> and <!-- tour:end -->) against a
# real rollout-server on 127.0.0.1 with an OS-chosen port and a temporary SQLite file, then checks
# what it printed: the README cannot drift from the service without this test failing.
# With --postgres, the server keeps its runs in a new database on the PostgreSQL server whose URI
# ROLLOUT_TEST_PG holds (the CTest fixture's, tests/CMakeLists.txt), dropped afterwards.
# Usage: tests/tour/readme_tour.sh PATH/TO/rollout-server [--postgres]
set -euo pipefail
server="${1:?usage: readme_tour.sh PATH/TO/rollout-server [--postgres]}"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tmp="$(mktemp -d)"
pid=""
pg_db=""
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null || true; rm -rf "$tmp"
  [ -z "$pg_db" ] || psql -q "$ROLLOUT_TEST_PG" -c "DROP DATABASE IF EXISTS $pg_db WITH (FORCE)" >/dev/null 2>&1 || true
}
trap cleanup EXIT

db="$tmp/tour.db"
if [ "${2:-}" = "--postgres" ]; then
  [ -n "${ROLLOUT_TEST_PG:-}" ] || { echo "--postgres needs ROLLOUT_TEST_PG (the tests' PostgreSQL server)"; exit 1; }
  pg_db="tour_$$"
  psql -q "$ROLLOUT_TEST_PG" -c "CREATE DATABASE $pg_db" || { echo "cannot create database $pg_db"; exit 1; }
  db="${ROLLOUT_TEST_PG/\/rollout_test\?//$pg_db?}"
fi

"$server" --port 0 --db "$db" --web "$src/web" > "$tmp/server.log" 2>&1 &
pid=$!
port=""
for _ in $(seq 200); do
  port="$(sed -nE 's|.*listening on http://127\.0\.0\.1:([0-9]+).*|\1|p' "$tmp/server.log" | head -1)"
  [ -n "$port" ] && break
  sleep 0.05
done
[ -n "$port" ] || { echo "server did not start:"; cat "$tmp/server.log"; exit 1; }

# The tour's commands, pointed at this server.
sed -n '/<!-- tour:begin -->/,/<!-- tour:end -->/p' "$src/README.md" | grep -v '^<!--' | grep -v '^```' |
  sed "s|127\.0\.0\.1:8080|127.0.0.1:$port|g" > "$tmp/tour.sh"
[ -s "$tmp/tour.sh" ] || { echo "README has no tour block"; exit 1; }
(cd "$src" && ROLLOUT_SERVER="http://127.0.0.1:$port" bash -euo pipefail "$tmp/tour.sh") > "$tmp/out.txt" 2>&1 || {
  echo "the tour failed:"; cat "$tmp/out.txt"; exit 1; }
cat "$tmp/out.txt"

fail=0
expect() {  # description, extended regex that some line of the output must match
  if grep -Eq -- "$2" "$tmp/out.txt"; then echo "ok: $1"; else echo "MISSING: $1 (/$2/)"; fail=1; fi
}
expect "the scenario list names the paper's figures" '^ball_plate\.position - Fig'
expect "all 14 scenarios are listed" '^unicycle\.disturbance - '
expect "the scenario's schema shows t_f with its default, unit and bounds" '^t_f = 1\.0 s in \[0\.001, 100\] s - '
expect "the run was submitted" '^submitted r_[0-9]+_[0-9a-f]+$'
expect "the stream starts with meta" '^unicycle\.straight \(live, (queued|running)\): channels t, '
expect "the disturbance was acknowledged" '^ack: .*"status": "running"'
expect "the disturbance is an event of the run" '^event at t=1\.[5-9][0-9]*: disturbance'
expect "the run still reaches t_f" '^event at t=4\.000: t_f_reached'
expect "the stream ends with the summary" '^end: succeeded  summary \{"arrival_error": [0-9.e-]+, "disturbance_count": 1\.0'
expect "the bad request names the field" '"pointer":"/params/t_f"'
expect "and is a 422 problem" '"status":422'
expect "the history lists both runs" '^r_[0-9a-f_]+ unicycle\.canudas_de_wit succeeded '
expect "the history lists the watched run" '^r_[0-9a-f_]+ unicycle\.straight succeeded '
expect "the CSV has its metadata preamble" '^# scenario: unicycle\.straight$'
expect "the CSV header holds the chosen channels" '^t,x,y,v$'

# Real numbers from the CSV: the disturbance shows (x pushed back from about -8 m to -12 m makes
# the law drive faster than the undisturbed run's peak of 6.98 m/s) and the TBG law arrives anyway
# (|x| < 1e-6 m at and after t_f).
awk -F, '/^[0-9]/ { if ($4 > vmax) vmax = $4; last = $2 }
         END { if (vmax < 7.5) { print "MISSING: a speed above 7.5 m/s after the disturbance, max " vmax; exit 1 }
               if (last > 1e-6 || last < -1e-6) { print "MISSING: arrival, final x = " last; exit 1 }
               print "ok: the disturbance shows (max v " vmax " m/s) and the run still arrived, final x = " last }' \
  "$tmp/out.txt" || fail=1

# The server stops in order on SIGTERM (server/main.cc) and exits 0: a crash after the tour's
# last request, or a sanitizer's report at exit, fails the test instead of vanishing with the
# process in cleanup.
kill -TERM "$pid"
server_rc=0
wait "$pid" || server_rc=$?
pid=""
if [ "$server_rc" -eq 0 ]; then
  echo "ok: the server stopped cleanly"
else
  echo "MISSING: a clean stop, the server exited with status $server_rc:"; cat "$tmp/server.log"; fail=1
fi
exit "$fail"
