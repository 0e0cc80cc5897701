#!/usr/bin/env bash
# run_layered.sh HOST PYTHON SOURCE_DIR WORK_DIR
#   runs the base of manifests/continuous-playworld.json (the paper's agent over imrl/grid-v1, 20 seeds,
#   its variants left out) and checks the claim of docs/layered.md (check_layered.py)
set -euo pipefail
host=$1 python=$2 src=$3 work=$4
rm -rf "$work"
"$host" run "$src/manifests/continuous-playworld.json" --out "$work" --set '/variants={}' --no-plot
"$python" "$src/tests/reproduction/check_layered.py" "$work"
rm -rf "$work"
