#!/usr/bin/env bash
# Every gallery entry's claim against the real server: tests/gallery/run.sh PATH/TO/rollout-server
# No browser: the server harness of tests/e2e is reused (it loads playwright-core, installed with
# npm ci on first use as for the e2e tests).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
server="${1:?usage: tests/gallery/run.sh PATH/TO/rollout-server}"
server="$(cd "$(dirname "$server")" && pwd)/$(basename "$server")"

e2e="$root/tests/e2e"
[ -d "$e2e/node_modules/playwright-core" ] || (cd "$e2e" && { npm ci --no-audit --no-fund --loglevel=error || npm install --no-audit --no-fund --loglevel=error; })

export ROLLOUT_SERVER="$server"
cd "$here"
exec node --test --test-concurrency=1 "$here"/gallery.test.mjs
