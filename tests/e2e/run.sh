#!/usr/bin/env bash
# End-to-end tests of the viewer: tests/e2e/run.sh PATH/TO/rollout-server
# Installs playwright-core (npm ci) and the viewer's libraries on first use, then runs the tests
# with node's test runner. Screenshots land in build/e2e-artifacts/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
server="${1:?usage: tests/e2e/run.sh PATH/TO/rollout-server}"
server="$(cd "$(dirname "$server")" && pwd)/$(basename "$server")"

npm_install() {
  (cd "$1" && { npm ci --no-audit --no-fund --loglevel=error || npm install --no-audit --no-fund --loglevel=error; })
}
[ -d "$here/node_modules/playwright-core" ] || npm_install "$here"
[ -d "$root/web/node_modules/uplot" ] && [ -d "$root/web/node_modules/three" ] && [ -d "$root/web/node_modules/apache-arrow" ] || npm_install "$root/web"

export ROLLOUT_SERVER="$server"
export ROLLOUT_E2E_ARTIFACTS="${ROLLOUT_E2E_ARTIFACTS:-$root/build/e2e-artifacts}"
cd "$here"
exec node --test --test-concurrency=1 "$here"/*.test.mjs
