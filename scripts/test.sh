#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, runs the whole suite, then builds the
# core, the codec, the server and the libFuzzer targets again with clang under ASan+UBSan and runs
# their tests (and the README tour) once more, builds the server under ThreadSanitizer and runs the
# server tests, and fuzzes every input parser for a fixed total time with the sanitizer build's
# targets (scripts/fuzz.sh; ROLLOUT_FUZZ_SECONDS, default 60), and builds the container image and
# runs the README tour inside it (scripts/image-check.sh).
# Usage: scripts/test.sh [--quick]  (--quick: skip the sanitizer, fuzzing and image passes)
# Each stage prints the time it starts at; the total must stay under 50 minutes on 2 cores.
#
# All three builds are unity builds (CMAKE_UNITY_BUILD): on a 2-core CI machine they take about half
# the time, because Boost.Beast/Asio and Eigen headers and their templates are compiled once per
# batch of files instead of once per file. Day-to-day builds (scripts/run.sh, your own build
# folders) are not unity builds, so a missing #include still shows there.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
jobs="$(nproc)"
stage() { echo "== [$(date +%T), ${SECONDS} s] $* =="; }

stage "set-up"
bash scripts/setup.sh

stage "build (Release, -Werror)"
cmake -S . -B build/ci -DCMAKE_BUILD_TYPE=Release -DROLLOUT_WERROR=ON -DCMAKE_UNITY_BUILD=ON \
      > build-ci-configure.log 2>&1 || { cat build-ci-configure.log; exit 1; }
rm -f build-ci-configure.log
cmake --build build/ci -j "$jobs"
stage "tests"
ctest --test-dir build/ci -j "$jobs" --output-on-failure

if [ "${1:-}" != "--quick" ]; then
  stage "build (ASan+UBSan, clang, with the fuzz targets)"
  # One build serves the sanitizer pass and the fuzzing stage below: clang 14 with
  # -fsanitize=fuzzer-no-link,address,undefined (ROLLOUT_FUZZ), so the libFuzzer targets link the
  # same objects the tests ran, instead of a second whole build of the server. -O1 -g1: line
  # tables are all the sanitizers' stack traces need, and -O1 keeps tests and fuzzing fast.
  clangxx="$(command -v clang++-14 || command -v clang++)"
  cmake -S . -B build/asan -DCMAKE_CXX_COMPILER="$clangxx" -DCMAKE_BUILD_TYPE=Debug \
        "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DROLLOUT_WERROR=ON -DROLLOUT_SANITIZE=address,undefined \
        -DROLLOUT_FUZZ=ON -DROLLOUT_BUILD_BENCH=OFF -DROLLOUT_E2E=OFF \
        -DCMAKE_UNITY_BUILD=ON > /dev/null
  cmake --build build/asan -j "$jobs" \
        --target rollout_core_tests rollout_api_tests rollout_server_tests rollout-server \
                 rollout rollout_interop_fixture \
                 fuzz_http_request fuzz_run_request fuzz_ws_command fuzz_query
  stage "tests under ASan+UBSan"
  # Left out here (they ran in the Release pass above): the determinism tests and the multi-seed
  # noise tests repeat whole runs that other tests already take through the same code, and at
  # -O0 with the sanitizers they alone would cost ~5 of the pass's ~12 CPU minutes. The two
  # full-disk tests run the real server on a 4 MB tmpfs and wait a bounded time for the disk to
  # fill: at -O0 with the sanitizers that wait ran out once in two runs (the Release pass runs them).
  # The two 159 MB downloads against a health deadline are a test of volume and pace whose bounds
  # are Release figures (left out of the TSan pass below for the same reason): under ASan on a
  # loaded machine the download outlasted the client's timeout.
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan -j "$jobs" --output-on-failure \
          -E "^packaging:|^core:determinism:|^core:every scenario is deterministic|^core:robustness: noise|^server:regression: a full disk|^server:regression: SIGTERM stops a server whose disk is full|^server:samples: two large downloads do not delay"

  stage "build (TSan)"
  # Only the server, its tests and what they start: the core and the codec are single-threaded
  # (their code runs here too, inside the server). -O1, as ThreadSanitizer's documentation advises.
  cmake -S . -B build/tsan -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
        -DROLLOUT_WERROR=ON -DROLLOUT_SANITIZE=thread -DROLLOUT_BUILD_BENCH=OFF -DROLLOUT_E2E=OFF \
        -DCMAKE_UNITY_BUILD=ON > /dev/null
  cmake --build build/tsan -j "$jobs" --target rollout_server_tests rollout-server rollout
  stage "server tests under TSan"
  # Left out (all ran in the Release pass): the full-disk tests, for the reason given for the ASan
  # pass; three tests of volume and pace, not of concurrency, whose bounds are Release figures
  # (two 159 MB downloads against a health deadline, 60 batches per second of a paced run, and a
  # byte-for-byte comparison of 2.4 M streamed rows, 75 s alone under TSan).
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
    ctest --test-dir build/tsan -j "$jobs" --output-on-failure -R "^server:" \
          -E "^server:regression: a full disk|^server:regression: SIGTERM stops a server whose disk is full|^server:samples: two large downloads do not delay|^server:run sink: a live run with 100 Hz rows publishes 60 batches|^server:streamed samples are byte for byte"

  stage "fuzzing (${ROLLOUT_FUZZ_SECONDS:-60} s in total)"
  ROLLOUT_FUZZ_BUILD=build/asan bash scripts/fuzz.sh "${ROLLOUT_FUZZ_SECONDS:-60}"

  stage "container image (build with Buildah, size, user, the README tour inside)"
  # Last: it builds the Dockerfile's two stages from this tree (a Release build of the server in
  # the build stage) and runs the tour against the server in the runtime image.
  bash scripts/image-check.sh
fi
stage "done"
