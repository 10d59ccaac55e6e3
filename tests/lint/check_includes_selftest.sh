#!/usr/bin/env bash
# The include lint catches what it promises: each planted include in a copy of the tree makes
# it fail, and the unmodified copy passes. Usage: check_includes_selftest.sh ROOT
set -u
root="$1"
lint="$root/tests/lint/check_includes.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for d in common server client proto storage tests; do
  [ -d "$root/$d" ] && cp -r "$root/$d" "$work/"
done
bash "$lint" "$work" >/dev/null || { echo "selftest: the clean tree fails the lint"; bash "$lint" "$work"; exit 1; }
failures=0
plant() {  # file header
  local file="$work/$1" backup
  mkdir -p "$(dirname "$file")"
  backup="$(mktemp)"
  [ -f "$file" ] && cp "$file" "$backup"
  echo "#include $2" >> "$file"
  if bash "$lint" "$work" >/dev/null; then echo "selftest: not caught: $2 in $1"; failures=$((failures + 1)); fi
  if [ -s "$backup" ]; then cp "$backup" "$file"; else rm -f "$file"; fi
  rm -f "$backup"
}
plant common/dlo/internal/planted.cc '<fcl/narrowphase/distance.h>'
plant common/teach/planted.cc '<thread>'
plant common/teach/planted.cc '<fstream>'
plant common/contact/planted.h '<chrono>'
plant common/base/planted.h '<mutex>'
plant common/world/planted.cc '<sqlite3.h>'
plant common/teach/planted.cc '<fastdds/dds/domain/DomainParticipant.hpp>'
plant common/dlo/internal/planted.cc '<nlohmann/json.hpp>'
plant storage/planted.cc '"common/geometry/internal/fcl_bridge.h"'
plant client/planted.cc '"common/io/internal/json_util.h"'
plant server/planted.cc '<libqhull_r/qhull_ra.h>'
if [ "$failures" -gt 0 ]; then exit 1; fi
echo "include lint selftest: OK"
