#!/usr/bin/env bash
# Installs the Debian packages the build, the tests, the demo and `make fuzz` need (clang and
# its libFuzzer and sanitizer runtimes, Debian 12's LLVM 14), only those missing, and
# the npm package of the report's browser test (tests/report, pinned by its package-lock.json).
# Runs `apt-get update` once, and only when something has to be installed.
#
#   scripts/install-deps.sh        everything (`make test`, `make fuzz`, `make bench`, with Ceres
#                                  and Ipopt for the benchmarks' other solvers, and pybind11,
#                                  numpy and pytest for the Python module)
#   scripts/install-deps.sh tool   only what the command-line tool needs to build and run
#                                  (`make demo`, `make reproduce`): no test or fuzz tools
set -euo pipefail
cd "$(dirname "$0")/.."
scope=${1:-all}
case "$scope" in
  all | tool) ;;
  *)
    echo "install-deps: unknown scope '$scope' (all or tool)" >&2
    exit 2
    ;;
esac

# The tool: compiler, its libraries, gnuplot for the figures, MuJoCo for the physics-engine plant
# (its CMake package names the qhull headers), OSMesa for rendering its frames offscreen and
# libpng for writing them.
packages=(
  cmake g++ make pkg-config
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libcsv-dev
  gnuplot-nox
  libmujoco-dev libqhull-dev libosmesa6-dev libpng-dev
)
if [ "$scope" = all ]; then
  # Tests, benchmarks, the report's browser test and the fuzzers.
  packages+=(libgtest-dev googletest libbenchmark-dev chromium clang libclang-rt-14-dev)
  # The Python module (python/), its tests and the examples' plots; pip, setuptools and wheel
  # for `pip install --no-build-isolation .` (pyproject.toml, setup.py) and its test.
  packages+=(python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib)
  packages+=(python3-pip python3-setuptools python3-wheel python3-venv)
  # The study's test on a single-node Slurm cluster (tests/slurm).
  packages+=(slurm-wlm munge)
  # The other solvers the benchmarks and tests/peers compare ours with (bench/peers/).
  packages+=(libceres-dev coinor-libipopt-dev)
  # Node and npm drive Chromium in the report's test; a node installed from elsewhere is kept
  # (Debian's npm package would conflict with it).
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    packages+=(nodejs npm)
  fi
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# The installers' own output goes to a log, shown only when they fail.
log=${TMPDIR:-/tmp}/anpc-install-deps.log
: >"$log"
quietly() {
  if ! "$@" >>"$log" 2>&1; then
    cat "$log" >&2
    echo "install-deps: '$*' failed; its output is above and in $log" >&2
    exit 1
  fi
}

if [ ${#missing[@]} -gt 0 ]; then
  what="compiler, libraries, gnuplot"
  if [ "$scope" = all ]; then what+=", test tools"; fi
  echo "installing ${#missing[@]} Debian packages ($what): ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  quietly $sudo apt-get update -qq
  quietly $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ "$scope" = all ] && [ ! -d tests/report/node_modules/playwright-core ]; then
  echo "installing playwright-core for the report's browser test (npm ci in tests/report)"
  (cd tests/report && quietly npm ci --no-audit --no-fund --loglevel=error)
fi
