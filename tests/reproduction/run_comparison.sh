#!/usr/bin/env bash
# run_comparison.sh HOST PYTHON SOURCE_DIR WORK_DIR NAME [VARIANT...]
#   runs manifests/NAME.json as it is, which ends with `imrl compare`, then checks the results
#   docs/comparisons.md reports (check_comparisons.py). Given VARIANTs, runs only those (the
#   manifest's other variants are written up elsewhere and checked by their own tests).
set -euo pipefail
host=$1 python=$2 src=$3 work=$4 name=$5
shift 5
rm -rf "$work" "$work.json"
export IMRL_PYTHON=$python
manifest=$src/manifests/$name.json
if (($#)); then
  "$python" - "$manifest" "$work.json" "$@" <<'PY'
import json, sys
source, target, keep = sys.argv[1], sys.argv[2], set(sys.argv[3:])
manifest = json.load(open(source))
manifest["variants"] = {name: patch for name, patch in manifest["variants"].items() if name in keep}
json.dump(manifest, open(target, "w"), indent=2)
PY
  manifest=$work.json
fi
"$host" run "$manifest" --out "$work"
"$python" "$src/tests/reproduction/check_comparisons.py" "$name" "$work"
rm -rf "$work" "$work.json"
