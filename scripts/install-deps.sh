#!/usr/bin/env bash
# Installs the Debian packages the build, the tests and the demo need, only those missing.
# Runs `apt-get update` once, and only when something has to be installed.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev googletest libbenchmark-dev
  libfccp-dev gnuplot-nox
)
if [ "${ANPC_WITH_BROWSER:-0}" = "1" ]; then
  packages+=(chromium nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
