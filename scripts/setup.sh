#!/usr/bin/env bash
# Installs every system package rollout needs on a fresh Debian 12 machine (run as root),
# and the viewer's npm libraries. Idempotent: skips what is already there.
# Usage: scripts/setup.sh [--image]  (--image: only what scripts/image-check.sh needs)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# What building the shipped programs (rollout-server, rollout, the viewer's libraries) needs: the
# Dockerfile's build stage installs exactly these (tests/packaging/docker_packages.sh checks it).
BUILD_PACKAGES=(
  build-essential cmake pkg-config ca-certificates
  libeigen3-dev libboost1.81-dev nlohmann-json3-dev
  libsqlite3-dev libsqlitecpp-dev zlib1g-dev
  libspdlog-dev libcli11-dev libpqxx-dev
)
# What only the tests, benchmarks and CI need: git, the sqlite3 shell, Catch2, Google Benchmark,
# Chromium (viewer tests), curl and python3-websockets (the README tour), clang with its runtime
# libraries (libFuzzer and the sanitizers' runtimes for scripts/fuzz.sh), PostgreSQL 15 (the
# store tests start a throwaway server of their own: tests/support/pg_temp.sh).
TEST_PACKAGES=(
  git sqlite3 catch2 libbenchmark-dev postgresql
  chromium curl python3 python3-websockets
  clang-14 libclang-rt-14-dev
)
# What only scripts/image-check.sh needs (setup.sh --image): a Debian base made by debootstrap,
# imported and built with Podman/Buildah (no Docker engine runs on these machines).
IMAGE_PACKAGES=(debootstrap buildah podman)
PACKAGES=("${BUILD_PACKAGES[@]}" "${TEST_PACKAGES[@]}")
[ "${1:-}" = "--image" ] && PACKAGES=("${IMAGE_PACKAGES[@]}")
# Node.js and npm: the machine image ships them (nodesource build, npm bundled); Debian's
# separate npm package conflicts with that build, so only add Debian's when node is absent.
if [ "${1:-}" != "--image" ]; then
  command -v node >/dev/null 2>&1 || PACKAGES+=(nodejs)
  command -v npm >/dev/null 2>&1 || PACKAGES+=(npm)
fi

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

[ "${1:-}" = "--image" ] && exit 0
# The viewer's libraries (plain ES modules served from web/node_modules), when any that
# web/package.json lists is missing.
if [ -f "$here/web/package.json" ] && ! (cd "$here/web" && npm ls --depth=0 >/dev/null 2>&1) ; then
  (cd "$here/web" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
fi
# The interop tests' readers and clients from npm (@mcap/core, apache-arrow,
# @seriousme/openapi-schema-validator, @foxglove/ws-protocol with ws, @foxglove/schemas).
if [ -f "$here/tests/interop/package.json" ] && ! (cd "$here/tests/interop" && npm ls --depth=0 >/dev/null 2>&1) ; then
  (cd "$here/tests/interop" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
fi
# The deployment tests' YAML parser (npm's yaml), which reads deploy/compose.yaml and deploy/k8s/.
if [ -f "$here/tests/deploy/package.json" ] && ! (cd "$here/tests/deploy" && npm ls --depth=0 >/dev/null 2>&1) ; then
  (cd "$here/tests/deploy" && npm ci --no-audit --no-fund --loglevel=error 2>/dev/null || npm install --no-audit --no-fund --loglevel=error)
fi
