#!/usr/bin/env bash
# Installs what is missing, builds, and starts the service on 127.0.0.1:8080 (SQLite file under
# ./data/). Extra arguments go to rollout-server (e.g. --port 9000).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/setup.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DROLLOUT_BUILD_TESTS=OFF -DROLLOUT_BUILD_BENCH=OFF > /dev/null
cmake --build build/release -j "$(nproc)"
mkdir -p data
if [ -x build/release/server/rollout-server ]; then
  exec build/release/server/rollout-server --db ./data/rollout.db --web ./web "$@"
else
  echo "rollout-server is not built yet; the command-line program is build/release/server/rollout" >&2
  exec build/release/server/rollout list
fi
