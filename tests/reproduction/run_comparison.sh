#!/usr/bin/env bash
# run_comparison.sh HOST PYTHON SOURCE_DIR WORK_DIR noisy-tv|playroom
#   runs manifests/<name>.json as it is, which ends with `imrl compare`, then checks the results
#   docs/comparisons.md reports (check_comparisons.py)
set -euo pipefail
host=$1 python=$2 src=$3 work=$4 name=$5
rm -rf "$work"
export IMRL_PYTHON=$python
"$host" run "$src/manifests/$name.json" --out "$work"
"$python" "$src/tests/reproduction/check_comparisons.py" "$name" "$work"
rm -rf "$work"
