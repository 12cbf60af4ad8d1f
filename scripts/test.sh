#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, runs the whole suite, then runs it
# once more under ASan+UBSan. Usage: scripts/test.sh [--quick]  (--quick: skip the sanitizer pass)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/setup.sh
jobs="$(nproc)"

echo "== build (Release, -Werror) =="
cmake -S . -B build/ci -DCMAKE_BUILD_TYPE=Release -DROLLOUT_WERROR=ON > build-ci-configure.log 2>&1 || { cat build-ci-configure.log; exit 1; }
rm -f build-ci-configure.log
cmake --build build/ci -j "$jobs"
echo "== tests =="
ctest --test-dir build/ci -j "$jobs" --output-on-failure

if [ "${1:-}" != "--quick" ]; then
  echo "== build (ASan+UBSan) =="
  # The sanitizer pass covers the numerical core and the codec (the server's own ASan/TSan pass
  # is a follow-up: see the service issue's notes).
  cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=Debug -DROLLOUT_WERROR=ON \
        -DROLLOUT_SANITIZE=address,undefined -DROLLOUT_BUILD_BENCH=OFF -DROLLOUT_BUILD_SERVER=OFF \
        -DROLLOUT_E2E=OFF > /dev/null
  cmake --build build/asan -j "$jobs" --target rollout_core_tests rollout_api_tests
  echo "== tests under ASan+UBSan =="
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan -j "$jobs" --output-on-failure
fi
