#!/usr/bin/env bash
# The demo: the paper's lemniscate case at N = 5 with the disturbance, through the neural
# identifier (trained first, about 2 s); results and figures in out/demo.
set -euo pipefail
build=${1:-build}
out=out/demo
"$build/anpc" track --scenario configs/lemniscate.yaml --horizon 5 --out "$out"
echo "figures: $out/figures/*.png (and .svg)"
