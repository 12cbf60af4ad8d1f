#!/usr/bin/env bash
# Installs every system package rollout needs on a fresh Debian 12 machine (run as root),
# and the viewer's npm libraries. Idempotent: skips what is already there.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# Keep this list in step with the Dockerfile.
PACKAGES=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libboost1.81-dev nlohmann-json3-dev
  libsqlite3-dev libsqlitecpp-dev sqlite3 zlib1g-dev
  catch2 libspdlog-dev libcli11-dev libbenchmark-dev
  chromium curl python3 python3-websockets
)
# Node.js and npm: the machine image ships them (nodesource build, npm bundled); Debian's
# separate npm package conflicts with that build, so only add Debian's when node is absent.
command -v node >/dev/null 2>&1 || PACKAGES+=(nodejs)
command -v npm >/dev/null 2>&1 || PACKAGES+=(npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The viewer's libraries (plain ES modules served from web/node_modules), when any that
# web/package.json lists is missing.
if [ -f "$here/web/package.json" ] && ! (cd "$here/web" && npm ls --depth=0 >/dev/null 2>&1) ; then
  (cd "$here/web" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
fi
# The interop tests' readers from npm (@mcap/core, apache-arrow, @seriousme/openapi-schema-validator).
if [ -f "$here/tests/interop/package.json" ] && [ ! -d "$here/tests/interop/node_modules" ] ; then
  (cd "$here/tests/interop" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
fi
