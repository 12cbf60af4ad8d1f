#!/usr/bin/env bash
# Builds the container image from the Dockerfile with Buildah (no Docker engine needed) and checks
# it: smaller than 250 MB, runs as an unprivileged user, the CLI runs, and the README tour
# (tests/tour/readme_tour.sh) passes against the rollout-server inside the image, serving the
# image's own web root and API document. Usage: scripts/image-check.sh   (as root)
#
# The base `debian:12` is made here when the local container storage lacks it: debootstrap
# --variant=minbase bookworm from the machine's own apt mirror, imported with Podman and tagged
# docker.io/library/debian:12 so that `FROM debian:12` resolves without a registry (--pull=false).
# The image is written in Docker format (OCI has no HEALTHCHECK).
# npm in the build stage gets the machine's CA bundle as npm_config_cafile (registries may be
# reached through a TLS-inspecting proxy); it is mounted read-only at a path of its own, because
# mounting it over the image's bundle would break the ca-certificates package.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
stage() { echo "== [$(date +%T), ${SECONDS} s] image: $* =="; }
image="localhost/rollout:check"
max_mb=250

stage "set-up"
bash scripts/setup.sh --image

if ! buildah inspect --type image docker.io/library/debian:12 > /dev/null 2>&1; then
  stage "base image debian:12 (debootstrap minbase)"
  mirror="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | grep -v security | head -1)"
  [ -n "$mirror" ] || mirror="$(awk '$1 == "deb" && $3 == "bookworm" {print $2; exit}' /etc/apt/sources.list 2>/dev/null)"
  [ -n "$mirror" ] || { echo "image: no Debian mirror in the apt sources"; exit 1; }
  rootfs="$(mktemp -d /var/tmp/rollout-debian12.XXXXXX)"
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" > "$rootfs.log" 2>&1 ||
    { tail -20 "$rootfs.log"; exit 1; }
  # As the official image is made: without the downloaded .debs and the package lists (80 MB;
  # every stage runs apt-get update first).
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
  tar -C "$rootfs" -c . | podman import - debian:12 > /dev/null
  buildah tag localhost/debian:12 docker.io/library/debian:12
  rm -rf "$rootfs" "$rootfs.log"
fi

stage "build (buildah bud, two stages)"
ca=/etc/ssl/certs/ca-certificates.crt
buildah bud --format docker --layers --pull=false --isolation chroot --ulimit nofile=1024:1024 \
  --ulimit nproc=4096:4096 --network host -v "$ca:/run/build-ca.crt:ro" \
  --build-arg npm_config_cafile=/run/build-ca.crt -t "$image" -f Dockerfile .

stage "checks"
bytes="$(podman image inspect --format '{{.Size}}' "$image")"
mb=$(( bytes / 1000000 ))
echo "image: $image is $mb MB"
fail=0
[ "$mb" -lt "$max_mb" ] || { echo "FAIL: the image is $mb MB (limit $max_mb MB)"; fail=1; }
ctr="$(buildah from --pull=false "$image")"
wrapper="$(mktemp)"
cleanup() { buildah rm "$ctr" > /dev/null 2>&1 || true; rm -f "$wrapper"; rm -rf "${piddir:-}"; }
trap cleanup EXIT
run_in() { buildah run --isolation chroot --network host "$ctr" -- "$@"; }
user="$(run_in id -un)"
[ "$user" != root ] || { echo "FAIL: the image runs as root"; fail=1; }
echo "image: runs as $user"
run_in rollout --help > /dev/null || { echo "FAIL: the CLI does not run"; fail=1; }

stage "README tour against the server in the image"
# readme_tour.sh starts "$server --port 0 --db HOST_TMP/tour.db --web HOST/web": this stand-in
# runs the image's server instead, on the host's loopback (--network host), with its database in
# the container and the image's web root and API document (ROLLOUT_WEB, ROLLOUT_OPENAPI).
# buildah run answers a SIGTERM by killing its process, so the stand-in forwards the tour's
# SIGTERM to the server itself (chroot isolation shares the host's PID namespace): the shell that
# becomes the server writes its PID to a folder mounted from the host.
piddir="$(mktemp -d)"
chmod 1777 "$piddir"
cat > "$wrapper" <<EOF
#!/usr/bin/env bash
rm -f "$piddir/pid"
buildah run --isolation chroot --network host -v "$piddir:/run/rollout-pid" "$ctr" -- \
  sh -c 'echo \$\$ > /run/rollout-pid/pid; exec /usr/local/bin/rollout-server --host 127.0.0.1 --port 0 --db /tmp/tour.db' &
child=\$!
forward() { [ -s "$piddir/pid" ] && kill -TERM "\$(cat "$piddir/pid")"; }
trap forward TERM INT
rc=0
while kill -0 "\$child" 2>/dev/null; do wait "\$child"; rc=\$?; done
exit "\$rc"
EOF
chmod +x "$wrapper"
bash tests/tour/readme_tour.sh "$wrapper" || fail=1

stage "the viewer and the API document from the image"
log="$(mktemp)"
"$wrapper" > "$log" 2>&1 &
server_pid=$!
port=""
for _ in $(seq 200); do
  port="$(sed -nE 's|.*listening on http://127\.0\.0\.1:([0-9]+).*|\1|p' "$log" | head -1)"
  [ -n "$port" ] && break
  sleep 0.05
done
if [ -z "$port" ]; then
  echo "FAIL: the server in the image did not start:"; cat "$log"; fail=1
else
  for path in / /styles.css /src/app.js /node_modules/three/build/three.module.js \
              /node_modules/uplot/dist/uPlot.esm.js /api/openapi.json /api/health; do
    code="$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$port$path")"
    if [ "$code" = 200 ]; then echo "ok: GET $path"; else echo "FAIL: GET $path -> $code"; fail=1; fi
  done
  curl -s "http://127.0.0.1:$port/api/openapi.json" | python3 -c 'import json,sys; assert json.load(sys.stdin)["openapi"].startswith("3.")' ||
    { echo "FAIL: /api/openapi.json is not the API document"; fail=1; }
fi
kill "$server_pid" 2>/dev/null || true
wait "$server_pid" 2>/dev/null || true
rm -f "$log"
stage "done"
exit "$fail"
