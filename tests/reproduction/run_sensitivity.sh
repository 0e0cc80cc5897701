#!/usr/bin/env bash
# run_sensitivity.sh HOST PYTHON SOURCE_DIR WORK_DIR
#   the short form of manifests/sensitivity.json (every point, 2 seeds, 2,500 steps) through the
#   host, then `imrl compare`: the sweep's 16 points are compared and their sensitivity reported
set -euo pipefail
host=$1 python=$2 src=$3 work=$4
rm -rf "$work"
export IMRL_PYTHON=$python
"$host" validate "$src/manifests/sensitivity.json" | grep -q "valid: 16 point(s) x 1 variant(s) swept = 16 variant(s) x 20 seed(s) = 320 run(s)"
"$host" run "$src/manifests/sensitivity.json" --seeds 2 --set /steps=2500 --no-plot --out "$work"
"$host" compare "$work" > /dev/null
"$python" - "$work" <<'CHECK'
import json, os, sys
work = sys.argv[1]
with open(os.path.join(work, "comparison.json"), encoding="utf-8") as stream:
    (sweep,) = json.load(stream)["sensitivity"]
assert sweep["over"] == "base", sweep["over"]
assert sweep["parameters"] == ["/learner/params/gamma", "/motivation/0/params/tau"], sweep["parameters"]
points = {(p["values"]["/learner/params/gamma"], p["values"]["/motivation/0/params/tau"]) for p in sweep["points"]}
assert points == {(g, t) for g in (0.8, 0.9, 0.95, 0.99) for t in (0.25, 0.5, 1.0, 2.0)}, points
for stem in ("sensitivity-acquisition-step", "sensitivity-achievement-rate"):
    assert os.path.isfile(os.path.join(work, "figures", stem + ".png")), stem
CHECK
rm -rf "$work"
