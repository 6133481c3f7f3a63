#!/usr/bin/env bash
# Installs the Debian packages the build, the tests, the demo and `make fuzz` need (clang and
# its libFuzzer and sanitizer runtimes, Debian 12's LLVM 14), only those missing, and
# the npm package of the report's browser test (tests/report, pinned by its package-lock.json).
# Runs `apt-get update` once, and only when something has to be installed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev googletest libbenchmark-dev
  libfccp-dev gnuplot-nox
  chromium
  clang libclang-rt-14-dev
)
# Node and npm drive Chromium in the report's test; a node installed from elsewhere is kept
# (Debian's npm package would conflict with it).
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -d tests/report/node_modules/playwright-core ]; then
  echo "installing: playwright-core (npm ci in tests/report)"
  (cd tests/report && npm ci --no-audit --no-fund --loglevel=error)
fi
