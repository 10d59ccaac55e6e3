#!/usr/bin/env bash
# Enforces the core's include rules (style.md A6): common/ includes no Fast DDS, Fast CDR or
# SQLite; only common/io/ includes nlohmann-json; only common/geometry/internal/ includes FCL,
# libccd or Qhull.
set -u
root="${1:-$(dirname "$0")/../..}"
cd "$root" || exit 2
status=0
report() { echo "include rule violated: $1"; status=1; }

while IFS= read -r hit; do report "$hit (DDS/SQLite in common/)"; done < <(
  grep -rnE '#\s*include\s*[<"](fastdds/|fastrtps/|fastcdr/|sqlite3\.h)' common || true)
while IFS= read -r hit; do report "$hit (nlohmann-json outside common/io/)"; done < <(
  grep -rnE '#\s*include\s*[<"]nlohmann/' common --exclude-dir=io || true)
while IFS= read -r hit; do report "$hit (FCL/libccd/Qhull outside common/geometry/internal/)"; done < <(
  grep -rnE '#\s*include\s*[<"](fcl/|ccd/|libqhull)' common server client proto storage tests \
    --exclude-dir=internal --exclude-dir=lint || true)
while IFS= read -r hit; do report "$hit (geometry/internal/ included from outside geometry/)"; done < <(
  grep -rnE '#\s*include\s*"common/geometry/internal/' common server client proto storage tests \
    --exclude-dir=geometry --exclude-dir=lint | grep -v '^tests/unit/common/geometry/' || true)
while IFS= read -r hit; do report "$hit (io/internal/ included from outside common/io/)"; done < <(
  grep -rnE '#\s*include\s*"common/io/internal/' common server client proto storage tests \
    --exclude-dir=io --exclude-dir=lint || true)
if [ "$status" -eq 0 ]; then echo "include rules: OK"; fi
exit "$status"
