#!/usr/bin/env bash
# tests/interop/run.sh FILE.test.mjs: installs the readers (npm ci) on first use, then runs one
# test file with node's test runner. CTest sets ROLLOUT_INTEROP_FIXTURE, ROLLOUT_CLI and
# ROLLOUT_SERVER (tests/interop/CMakeLists.txt).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
test_file="${1:?usage: tests/interop/run.sh FILE.test.mjs}"
if [ ! -d "$here/node_modules/@mcap/core" ] || [ ! -d "$here/node_modules/apache-arrow" ] ||
   [ ! -d "$here/node_modules/@seriousme/openapi-schema-validator" ] ||
   [ ! -d "$here/node_modules/@foxglove/ws-protocol" ] || [ ! -d "$here/node_modules/@foxglove/schemas" ] ||
   [ ! -d "$here/node_modules/ws" ] || [ ! -d "$here/node_modules/parse-prometheus-text-format" ]; then
  (cd "$here" && { npm ci --no-audit --no-fund --loglevel=error || npm install --no-audit --no-fund --loglevel=error; })
fi
cd "$here"
exec "${ROLLOUT_NODE:-node}" --test --test-concurrency=1 "$test_file"
