#!/usr/bin/env bash
# The demo: the paper's lemniscate case at N = 5 with the disturbance, through the neural
# identifier (trained first, about 2 s); prints the table of our MSE beside the paper's; the
# results, the figures and the report (one self-contained page with an animation of the robot)
# in out/demo.
set -euo pipefail
build=${1:-build}
out=out/demo
"$build/anpc" track --scenario configs/lemniscate.yaml --horizon 5 --out "$out"
echo "figures: $out/figures/*.png (and .svg)"
echo "report:  $out/report.html (open it in a browser; it needs no network)"
