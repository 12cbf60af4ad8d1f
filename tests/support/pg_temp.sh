#!/usr/bin/env bash
# A throwaway PostgreSQL 15 server for the tests: initdb into a folder, pg_ctl start listening only
# on a Unix socket in that folder (no TCP port, so parallel test runs cannot collide), one database
# `rollout_test`, superuser `rollout` trusted on the socket and every other role by password
# (scram-sha-256, so a test can check a wrong password). Durability is off (fsync, synchronous
# commit, full-page writes): the data is thrown away anyway.
# PostgreSQL refuses to run as root: as root, the server runs as the system user `postgres` (the
# Debian package creates it; setup.sh installs the package), the folder chowned to it.
#
# Usage: pg_temp.sh start DIR   starts a server in DIR (emptied first, stopping a server left
#                               there); prints the database's URI on stdout, the reason on stderr
#                               and exit status 1 if it cannot
#        pg_temp.sh stop DIR    stops it (immediate shutdown) and removes DIR
#        pg_temp.sh halt DIR    stops it (immediate shutdown: a crash), keeping its data
#        pg_temp.sh resume DIR  starts a halted server again
set -euo pipefail
bin="${ROLLOUT_PG_BIN:-/usr/lib/postgresql/15/bin}"
cmd="${1:-}"
dir="${2:-}"
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: pg_temp.sh start|stop DIR" >&2; exit 2; }
case "$dir" in /*) ;; *) echo "pg_temp.sh: DIR must be absolute, got '$dir'" >&2; exit 2;; esac

as_owner=()
if [ "$(id -u)" -eq 0 ]; then
  getent passwd postgres >/dev/null ||
    { echo "pg_temp.sh: running as root and there is no user 'postgres' (scripts/setup.sh installs postgresql)" >&2; exit 1; }
  as_owner=(runuser -u postgres --)
fi

stop() {
  if [ -f "$dir/data/postmaster.pid" ]; then
    "${as_owner[@]}" "$bin/pg_ctl" -D "$dir/data" -m immediate -w -t 20 stop >/dev/null 2>&1 || true
  fi
  rm -rf "$dir"
}

case "$cmd" in
  stop) stop; exit 0;;
  halt)
    "${as_owner[@]}" "$bin/pg_ctl" -D "$dir/data" -m immediate -w -t 20 stop >/dev/null
    exit 0;;
  resume)
    "${as_owner[@]}" "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 start >/dev/null
    exit 0;;
  start) ;;
  *) echo "pg_temp.sh: unknown command '$cmd'" >&2; exit 2;;
esac

[ -x "$bin/initdb" ] || { echo "pg_temp.sh: no $bin/initdb (scripts/setup.sh installs postgresql)" >&2; exit 1; }
# A Unix socket path holds at most 107 bytes: DIR/.s.PGSQL.5432 must fit.
[ "${#dir}" -le 90 ] || { echo "pg_temp.sh: DIR is too long for a socket path ($dir)" >&2; exit 1; }
stop
mkdir -p "$dir"
chmod 700 "$dir"
[ "${#as_owner[@]}" -eq 0 ] || chown postgres: "$dir"
fail() {
  echo "pg_temp.sh: $1 failed:" >&2
  cat "$dir/$2" >&2 2>/dev/null || true
  stop
  exit 1
}
"${as_owner[@]}" "$bin/initdb" -D "$dir/data" -U rollout --auth-local=trust --auth-host=reject \
  -E UTF8 --locale=C.UTF-8 --no-sync >"$dir/initdb.log" 2>&1 || fail initdb initdb.log
{
  echo "local all rollout trust"
  echo "local all all scram-sha-256"
} >"$dir/data/pg_hba.conf"
{
  echo "listen_addresses = ''"
  echo "unix_socket_directories = '$dir'"
  echo "fsync = off"
  echo "synchronous_commit = off"
  echo "full_page_writes = off"
  echo "max_connections = 200"
  echo "shared_buffers = 32MB"
} >>"$dir/data/postgresql.conf"
"${as_owner[@]}" "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 start \
  >"$dir/pg_ctl.log" 2>&1 || { cat "$dir/server.log" >>"$dir/pg_ctl.log" 2>/dev/null; fail "pg_ctl start" pg_ctl.log; }
"${as_owner[@]}" "$bin/createdb" -h "$dir" -U rollout rollout_test >"$dir/createdb.log" 2>&1 ||
  fail createdb createdb.log
# The host of a socket goes in the query (libpq URI, section 34.1.1.2).
echo "postgresql://rollout@/rollout_test?host=$dir"
