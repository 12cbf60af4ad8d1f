#!/usr/bin/env bash
# The Dockerfile must install every apt package scripts/setup.sh installs (the two lists are kept
# in step by hand; no docker engine runs in CI, so this is the check that they are).
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
packages="$(sed -n '/^PACKAGES=(/,/^)/p' "$src/scripts/setup.sh" | grep -v '^PACKAGES=(\|^)' | tr -s ' \n' '\n' | grep -v '^$')"
[ "$(echo "$packages" | wc -l)" -ge 10 ] || { echo "could not read the package list of setup.sh"; exit 1; }
installed="$(sed -n '/apt-get install/,/rm -rf \/var\/lib\/apt/p' "$src/Dockerfile" | tr -s ' \\\n' '\n')"
missing=0
for p in $packages; do
  echo "$installed" | grep -qx -- "$p" || { echo "Dockerfile does not install $p"; missing=1; }
done
grep -q 'npm ci' "$src/Dockerfile" || { echo "Dockerfile does not install the viewer's npm libraries"; missing=1; }
[ "$missing" -eq 0 ] && echo "ok: the Dockerfile installs all $(echo "$packages" | wc -l) packages of setup.sh"
exit "$missing"
