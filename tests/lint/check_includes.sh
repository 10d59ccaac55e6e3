#!/usr/bin/env bash
# Enforces the include rules (style.md A6, architecture.md §2) by exact path, internal/ folders
# included:
#   - common/ includes no Fast DDS, Fast CDR, SQLite or socket header, and no thread, clock or
#     process header (the core is pure: time comes in as a parameter, threads are the caller's);
#   - file headers (<fstream>, <filesystem>, <iostream>) only in common/io/;
#   - nlohmann-json only in common/io/ (and outside common/);
#   - FCL, libccd and Qhull only in common/geometry/internal/;
#   - common/geometry/internal/ and common/io/internal/ only from their own module (and its tests).
# Usage: check_includes.sh [ROOT]; exit 0 when clean, 1 with one line per violation.
set -u
root="${1:-$(dirname "$0")/../..}"
cd "$root" || exit 2
status=0
report() { echo "include rule violated: $1"; status=1; }

# Lines '#include <x>' or '#include "x"' of every C/C++ file under the given folders, as
# path:line:header.
includes() {
  find "$@" -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cc' -o -name '*.cpp' -o -name '*.c' \) \
    -not -path 'tests/lint/*' -print0 2>/dev/null |
    xargs -0 -r grep -nHE '^\s*#\s*include\s*[<"][^>"]+[>"]' |
    sed -E 's/^([^:]+):([0-9]+):\s*#\s*include\s*[<"]([^>"]+)[>"].*/\1:\2:\3/'
}

forbidden_in_core='^((fastdds|fastrtps|fastcdr|netinet|arpa)/.*|sqlite3\.h|sys/socket\.h|thread|mutex|shared_mutex|condition_variable|future|atomic|stop_token|semaphore|latch|barrier|chrono|ctime|time\.h|sys/time\.h|pthread\.h|unistd\.h|signal\.h|csignal)$'
file_headers='^(fstream|filesystem|iostream|fcntl\.h|sys/stat\.h)$'

while IFS=: read -r file line header; do
  [ -z "$file" ] && continue
  where="$file:$line: <$header>"
  case "$file" in
    common/*)
      if [[ "$header" =~ $forbidden_in_core ]]; then report "$where (DDS, SQLite, sockets, threads or clocks in the core)"; fi
      if [[ "$header" =~ $file_headers ]] && [[ "$file" != common/io/* ]]; then
        report "$where (file I/O in the core outside common/io/)"
      fi
      if [[ "$header" == nlohmann/* ]] && [[ "$file" != common/io/* ]]; then
        report "$where (nlohmann-json in the core outside common/io/)"
      fi
      ;;
  esac
  if [[ "$header" =~ ^(fcl/|ccd/|libqhull) ]] && [[ "$file" != common/geometry/internal/* ]]; then
    report "$where (FCL/libccd/Qhull outside common/geometry/internal/)"
  fi
  if [[ "$header" == common/geometry/internal/* ]] && [[ "$file" != common/geometry/* ]] &&
     [[ "$file" != tests/unit/common/geometry/* ]]; then
    report "$where (geometry/internal/ included from outside common/geometry/)"
  fi
  if [[ "$header" == common/io/internal/* ]] && [[ "$file" != common/io/* ]] &&
     [[ "$file" != tests/unit/common/io/* ]]; then
    report "$where (io/internal/ included from outside common/io/)"
  fi
done < <(includes common server client proto storage tests)
if [ "$status" -eq 0 ]; then echo "include rules: OK"; fi
exit "$status"
