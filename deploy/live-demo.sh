#!/usr/bin/env bash
# The live version of the paper's experiment on one host: virep-server (a SQLite archive file,
# DDS on loopback only) and virep-teach replaying deploy/demos/paper-fig4.csv in real time
# (about 15 s, the live contact state printed as it changes); then the demonstration's Table 1
# and its program as stored in the archive, and its review page in 3D (one HTML file). Stops
# the server at the end.
#
#   deploy/live-demo.sh            Environment: BUILD_DIR (default build), VIREP_DEMO_DB (archive
#                                  file; default a fresh one under /tmp), VIREP_DOMAIN (DDS domain, 42),
#                                  VIREP_VIEW_PORT (the station's live 3D view; default any free port),
#                                  VIREP_WAIT_FOR_VIEW (seconds to wait for the view to be opened; 0)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
db="${VIREP_DEMO_DB:-$(mktemp -d /tmp/virep-demo.XXXXXX)/archive.db}"
domain="${VIREP_DOMAIN:-42}"
for exe in "$build/server/virep-server" "$build/client/virep-teach" "$build/client/virep"; do
  [ -x "$exe" ] || { echo "live-demo: $exe is missing: run deploy/setup.sh first" >&2; exit 1; }
done
# Loopback only, whatever the environment says (dds-practice.md §1.1).
unset ROS_DISCOVERY_SERVER FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1
log="$(dirname "$db")/server.log"
"$build/server/virep-server" --db "$db" --domain "$domain" > "$log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
for _ in $(seq 1 200); do
  grep -q "virep-server ready" "$log" 2>/dev/null && break
  kill -0 "$server" 2>/dev/null || { cat "$log" >&2; exit 1; }
  sleep 0.1
done
echo "== virep-server on DDS domain $domain (loopback), archive $db"
out="$(dirname "$db")/teach.out"
"$build/client/virep-teach" --device replay:deploy/demos/paper-fig4.csv --scene deploy/scenes/paper-fig4.json \
  --domain "$domain" --operator demo --view-port "${VIREP_VIEW_PORT:-0}" \
  --wait-for-view "${VIREP_WAIT_FOR_VIEW:-0}" | tee "$out"
kill -INT "$server"
wait "$server" || true
trap - EXIT
demo="$(sed -n 's/^virep-teach: demonstration \([0-9]*\) stored.*/\1/p' "$out")"
program="$(sed -n 's/^virep-teach: demonstration [0-9]* stored.*, program \([0-9]*\)$/\1/p' "$out")"
echo
echo "== as stored in the archive: demonstration $demo"
"$build/client/virep" archive show "$demo" --db "$db"
echo
echo "== program $program (virep-program/1)"
"$build/client/virep" program show "$program" --db "$db"
echo
review="$(dirname "$db")/review-$demo.html"
"$build/client/virep" archive view "$demo" --db "$db" --report "$review"
echo "== the demonstration in 3D (scene, cable, contacts, force, runs and skills on a timeline):"
echo "   open file://$(realpath "$review")   (or: $build/client/virep archive view $demo --db $db   to serve it on 127.0.0.1)"
