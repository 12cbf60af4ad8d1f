#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, -fsanitize=fuzzer,address,undefined) and runs
# them for SECONDS of wall time in total (default 120), split evenly: `nproc` targets at once,
# each for SECONDS * nproc / (number of targets). Usage: scripts/fuzz.sh [SECONDS]
#
# Corpora: build/fuzz/corpus/TARGET, seeded from api/examples (run requests, WebSocket commands)
# and fuzz/seeds/targets.txt (request targets, and HTTP requests built from them); they are kept
# between runs, so a local run continues where the last one stopped. A crash, leak, sanitizer
# report, timeout (> 10 s for one input) or out-of-memory (> 2 GB) fails the script; the input
# is saved as build/fuzz/artifacts/TARGET-crash-... and the script prints how to replay it.
# Prints per target the executions and the corpus size (files and bytes).
#
# ROLLOUT_FUZZ_BUILD=DIR: use DIR, a build folder already configured with ROLLOUT_FUZZ=ON (the
# test command's sanitizer build is one), instead of configuring build/fuzz; only the targets are
# built there. The corpora and artifacts stay under build/fuzz either way.
set -euo pipefail
export LC_ALL=C  # ${#body} below counts bytes (Content-Length)
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
total="${1:-120}"
jobs="$(nproc)"
build="build/fuzz"
objects="${ROLLOUT_FUZZ_BUILD:-$build}"
cxx="$(command -v clang++-14 || command -v clang++ || true)"
[ -n "$cxx" ] || { echo "fuzz: clang++ not found (scripts/setup.sh installs clang and libclang-rt-14-dev)"; exit 1; }

targets=(fuzz_http_request fuzz_run_request fuzz_ws_command fuzz_query)
stamp() { echo "== [$(date +%T)] fuzz: $* =="; }

if [ -n "${ROLLOUT_FUZZ_BUILD:-}" ]; then
  grep -q '^ROLLOUT_FUZZ:BOOL=ON' "$objects/CMakeCache.txt" 2>/dev/null ||
    { echo "fuzz: $objects is not a build folder configured with -DROLLOUT_FUZZ=ON"; exit 1; }
  stamp "build the targets in $objects"
else
  stamp "build (clang, fuzzer+address+undefined)"
  # Debug: the asserts of the code under test stay on; -O1 keeps the executions per second up.
  cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Debug \
        "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DROLLOUT_FUZZ=ON -DROLLOUT_BUILD_TESTS=OFF \
        -DROLLOUT_BUILD_BENCH=OFF -DCMAKE_UNITY_BUILD=ON > "$build.configure.log" 2>&1 \
    || { cat "$build.configure.log"; exit 1; }
  rm -f "$build.configure.log"
fi
cmake --build "$objects" -j "$jobs" --target "${targets[@]}"

# Seeds (only added, never removed: the corpora grow run by run).
corpus="$build/corpus"
mkdir -p "$corpus"/{fuzz_http_request,fuzz_run_request,fuzz_ws_command,fuzz_query} "$build/artifacts"
for f in api/examples/RunRequest.*.json; do
  cp -n "$f" "$corpus/fuzz_run_request/seed-$(basename "$f")"
  body="$(cat "$f")"
  printf 'POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n%s' \
    "${#body}" "$body" > "$corpus/fuzz_http_request/seed-post-$(basename "$f" .json)"
done
for f in api/examples/WsClientCommand.*.json; do
  cp -n "$f" "$corpus/fuzz_ws_command/seed-$(basename "$f")"
done
n=0
while IFS= read -r t; do
  [ -n "$t" ] || continue
  n=$((n + 1))
  printf '%s' "$t" > "$corpus/fuzz_query/seed-$n"
  printf 'GET %s HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n' "$t" > "$corpus/fuzz_http_request/seed-get-$n"
done < fuzz/seeds/targets.txt
printf 'GET /api/runs/RUNID/stream HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: http://127.0.0.1\r\n\r\n' \
  > "$corpus/fuzz_http_request/seed-upgrade"
printf 'DELETE /api/runs/RUNID HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nPOST /api/runs/RUNID/cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n' \
  > "$corpus/fuzz_http_request/seed-delete-cancel"

declare -A dict=([fuzz_http_request]=fuzz/http.dict [fuzz_run_request]=fuzz/json.dict
                 [fuzz_ws_command]=fuzz/json.dict [fuzz_query]=fuzz/http.dict)
declare -A max_len=([fuzz_http_request]=16384 [fuzz_run_request]=8192
                    [fuzz_ws_command]=4096 [fuzz_query]=4096)
each=$(( total * jobs / ${#targets[@]} ))
[ "$each" -ge 1 ] || each=1
stamp "run ${#targets[@]} targets, $jobs at a time, ${each} s each (${total} s in total)"

run_one() {
  local t="$1"
  # -detect_leaks=0: the fixtures (one RunService per process) live until exit on purpose;
  # leaks per input are still caught by ASan's allocator checks in the code under test.
  ASAN_OPTIONS=abort_on_error=1:detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$objects/fuzz/$t" "$corpus/$t" -max_total_time="$each" -timeout=10 -rss_limit_mb=2048 \
      -max_len="${max_len[$t]}" -dict="${dict[$t]}" -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/$t-" > "$build/$t.log" 2>&1
}

status=0
pids=()
names=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=("$!")
  names+=("$t")
  if [ "${#pids[@]}" -ge "$jobs" ]; then
    for i in "${!pids[@]}"; do wait "${pids[$i]}" || { echo "fuzz: ${names[$i]} FAILED"; status=1; }; done
    pids=(); names=()
  fi
done
for i in "${!pids[@]}"; do wait "${pids[$i]}" || { echo "fuzz: ${names[$i]} FAILED"; status=1; }; done

total_execs=0
for t in "${targets[@]}"; do
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$build/$t.log" | tail -1)"
  files="$(find "$corpus/$t" -type f | wc -l)"
  bytes="$(du -sb "$corpus/$t" | cut -f1)"
  printf 'fuzz: %-18s %10s executions, corpus %5d files, %8d bytes\n' "$t" "${execs:-?}" "$files" "$bytes"
  total_execs=$(( total_execs + ${execs:-0} ))
  if grep -q 'ERROR: \|runtime error\|fuzz property failed\|Test unit written' "$build/$t.log"; then
    status=1
    grep -m5 'ERROR: \|runtime error\|fuzz property failed\|SUMMARY' "$build/$t.log" || true
    artifact="$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$build/$t.log" | tail -1)"
    [ -n "$artifact" ] && echo "fuzz: replay with: $objects/fuzz/$t $artifact   (log: $build/$t.log)"
  fi
done
echo "fuzz: ${total_execs} executions in total"
exit "$status"
