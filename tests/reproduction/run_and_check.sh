#!/usr/bin/env bash
# run_and_check.sh HOST PYTHON SOURCE_DIR WORK_DIR full|short
#   full:  runs manifests/playworld.json as it is and checks the paper's claims (check_playworld.py)
#   short: runs it for 2,000 steps and 2 seeds and checks that every result file and figure is written
set -euo pipefail
host=$1 python=$2 src=$3 work=$4 mode=$5
rm -rf "$work"
export IMRL_PYTHON=$python
if [[ $mode == full ]]; then
  "$host" run "$src/manifests/playworld.json" --out "$work" --no-plot
  "$python" "$src/tests/reproduction/check_playworld.py" "$work"
else
  "$host" run "$src/manifests/playworld.json" --out "$work" --set /steps=2000 --seeds 2
  missing=0
  for f in manifest.resolved.json provenance.json episodes.csv intrinsic.csv.gz intrinsic_bins.json evaluation.csv \
           runs.csv summary.json \
           figures/fig2-intrinsic-first5000.png figures/fig2-intrinsic-first5000.svg figures/fig2-intrinsic.png \
           figures/fig2-intrinsic.svg figures/fig3-steps-to-event.png figures/fig3-steps-to-event.svg; do
    if [[ ! -s $work/$f ]]; then echo "missing or empty: $f"; missing=1; fi
  done
  rows=$(($(wc -l < "$work/evaluation.csv") - 1))
  if [[ $rows -ne $((2 * 8 * 5)) ]]; then echo "evaluation.csv has $rows rows, expected 2 seeds x 8 evaluations x 5 events"; missing=1; fi
  exit $missing
fi
rm -rf "$work"
