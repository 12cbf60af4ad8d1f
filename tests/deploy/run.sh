#!/usr/bin/env bash
# tests/deploy/run.sh FILE.test.mjs: installs the YAML parser (npm ci) on first use, then runs one
# test file with node's test runner. CTest sets ROLLOUT_SERVER (tests/deploy/CMakeLists.txt).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
test_file="${1:?usage: tests/deploy/run.sh FILE.test.mjs}"
if [ ! -d "$here/node_modules/yaml" ]; then
  (cd "$here" && { npm ci --no-audit --no-fund --loglevel=error || npm install --no-audit --no-fund --loglevel=error; })
fi
cd "$here"
exec "${ROLLOUT_NODE:-node}" --test --test-concurrency=1 "$test_file"
