#!/usr/bin/env bash
# The two-stage Dockerfile against scripts/setup.sh and against the real binaries (no container
# engine runs in the C++ suite; scripts/image-check.sh builds the image itself):
#  - the build stage installs every package of setup.sh's BUILD_PACKAGES (the list the shipped
#    programs need to build), and the viewer's npm libraries;
#  - the runtime stage (the last one, the image) installs no -dev package and no compiler, copies
#    from the build stage, and runs as a user other than root;
#  - given the built rollout-server (and rollout), every shared library they link belongs to a
#    Debian package that the runtime stage installs or that every Debian base has (libc6, and
#    libstdc++6 and libgcc-s1, which apt depends on), so the image cannot lack a library the
#    build linked.
# Usage: docker_packages.sh [PATH/TO/rollout-server [PATH/TO/rollout]]
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
dockerfile="$src/Dockerfile"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
# grep that reads all of its input: with pipefail, `echo "$text" | grep -q` (or `| head -1`) can
# fail when grep exits at its first match while echo is still writing (SIGPIPE to echo).
has() { grep "$@" > /dev/null; }

list_of() {  # NAME: the words of NAME=( ... ) in setup.sh
  sed -n "/^$1=(/,/)/p" "$src/scripts/setup.sh" | sed "s/^$1=(//; s/)//; s/#.*//" | tr -s ' \n' '\n' |
    grep -v '^$' || true
}
build_packages="$(list_of BUILD_PACKAGES)"
[ "$(echo "$build_packages" | wc -l)" -ge 8 ] || { echo "could not read BUILD_PACKAGES of setup.sh"; exit 1; }

# The stages: the lines from one FROM up to the next.
stage() {  # N (1-based) -> the stage's text
  awk -v n="$1" '/^FROM /{i++} i==n' "$dockerfile"
}
stages="$(grep -c '^FROM ' "$dockerfile")"
[ "$stages" -ge 2 ] || bad "the Dockerfile has $stages stage(s); the image must not carry the build tools"
build_stage="$(stage 1)"
runtime_stage="$(stage "$stages")"
echo "$build_stage" | sed -n 1p | has ' AS build$' || bad "the first stage is not 'AS build'"
apt_words() { sed -n '/apt-get install/,/rm -rf \/var\/lib\/apt/p' | tr -s ' \\\n' '\n'; }
build_installs="$(echo "$build_stage" | apt_words)"
runtime_installs="$(echo "$runtime_stage" | apt_words | grep -v '^-' | grep -v '^apt-get$\|^install$\|^&&$\|^rm$\|^/' || true)"

for p in $build_packages; do
  echo "$build_installs" | has -x -- "$p" || bad "the build stage does not install $p (BUILD_PACKAGES of setup.sh)"
done
echo "$build_stage" | has 'npm ci' || bad "the build stage does not install the viewer's npm libraries"
for p in $runtime_installs; do
  case "$p" in
    *-dev|build-essential|cmake|gcc*|g++*|clang*|make|nodejs|npm) bad "the runtime stage installs $p";;
  esac
done
echo "$runtime_stage" | has '^COPY --from=build ' || bad "the runtime stage copies nothing from the build stage"
user="$(echo "$runtime_stage" | sed -n 's/^USER  *//p' | tail -1)"
[ -n "$user" ] && [ "$user" != root ] && [ "$user" != 0 ] || bad "the image runs as root (USER '$user')"
echo "$runtime_stage" | has '^ENTRYPOINT \["/usr/local/bin/rollout-server"\]' ||
  bad "the image does not start rollout-server"

# The linked libraries' packages, from the real binaries.
checked=0
for binary in "$@"; do
  [ -x "$binary" ] || { bad "$binary is not built (build rollout and rollout-server first)"; continue; }
  for lib in $(ldd "$binary" | awk '/=>/ {print $3}'); do
    pkg="$(dpkg -S "$(readlink -f "$lib")" 2>/dev/null || dpkg -S "$lib" 2>/dev/null || true)"
    pkg="${pkg%%:*}"
    [ -n "$pkg" ] || { bad "$(basename "$binary") links $lib, which no Debian package owns"; continue; }
    case "$pkg" in libc6|libstdc++6|libgcc-s1) checked=$((checked + 1)); continue;; esac
    if ! echo "$runtime_installs" | has -x -- "$pkg"; then
      bad "$(basename "$binary") links $lib (package $pkg), which the runtime stage does not install"
    fi
    checked=$((checked + 1))
  done
done

[ "$fail" -eq 0 ] && echo "ok: the build stage installs all $(echo "$build_packages" | wc -l) build" \
  "packages of setup.sh; the runtime stage installs $(echo "$runtime_installs" | wc -w) runtime" \
  "packages and runs as $user; $checked linked libraries of $# binaries are covered"
exit "$fail"
