#!/usr/bin/env bash
# The demo: the paper's lemniscate case, results and plots in out/demo.
set -euo pipefail
build=${1:-build}
out=out/demo
mkdir -p "$out"
"$build/anpc" simulate --scenario configs/lemniscate.yaml --prbs --seed 1 --out "$out"
echo "wrote $out"
