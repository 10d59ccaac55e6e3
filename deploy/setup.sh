#!/usr/bin/env bash
# Sets up a Debian 12 machine for ViRep and builds it. Idempotent: packages already installed
# are skipped, and the build is incremental (ccache when present).
#
#   deploy/setup.sh              install packages, build everything (tests and bench included)
#   deploy/setup.sh --no-tests   install packages, build the libraries and the CLI only
#   Environment: BUILD_DIR (default build), VIREP_CMAKE_ARGS (extra CMake arguments),
#                CI=true turns warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."

tests=ON
for arg in "$@"; do
  case "$arg" in
    --no-tests) tests=OFF ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown argument $arg" >&2; exit 2 ;;
  esac
done

packages=(build-essential cmake ninja-build ccache pkg-config
          libeigen3-dev libfcl-dev libccd-dev liboctomap-dev libqhull-dev
          nlohmann-json3-dev libsqlite3-dev libgtest-dev libgmock-dev libbenchmark-dev
          libfastrtps-dev fastddsgen libspdlog-dev libcli11-dev libcpp-httplib-dev cyclonedds-dev cyclonedds-tools
          libspnav-dev)
# The 3D view is bundled with npm at build time; the browser tests run Debian's Chromium.
# (Node.js from another source, e.g. NodeSource, brings its own npm: keep it.)
command -v npm >/dev/null || packages+=(nodejs npm)
if [ "$tests" = ON ]; then packages+=(chromium); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "setup.sh: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir="${BUILD_DIR:-build}"
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVIREP_BUILD_TESTS="$tests" -DVIREP_BUILD_BENCH="$tests" -DVIREP_WERROR="$werror" \
  ${VIREP_CMAKE_ARGS:-} > "$build_dir.configure.log" 2>&1 || { cat "$build_dir.configure.log"; exit 1; }
cmake --build "$build_dir" -j2
