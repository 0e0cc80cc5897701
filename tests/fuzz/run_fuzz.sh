#!/usr/bin/env bash
# Runs the manifest fuzz target of a sanitizer build (scripts/quickstart.sh sanitize builds it and
# runs this for 60 s). For a longer run on your own machine:
#   bash tests/fuzz/run_fuzz.sh build-sanitize 3600
# The corpus it grows is kept in BUILD_DIR/fuzz-corpus between runs. An input that breaks the
# manifest code is written to BUILD_DIR/fuzz-artifacts/; see tests/fuzz/regressions/README.txt.
set -euo pipefail
build=${1:?usage: run_fuzz.sh BUILD_DIR [SECONDS]}
seconds=${2:-60}
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
mkdir -p "$build/fuzz-corpus" "$build/fuzz-artifacts"
# IMRL_FUZZ_SEED fixes libFuzzer's random seed (CI sets it, so that a run can be repeated); by
# default each run explores differently.
seed=${IMRL_FUZZ_SEED:-0}
"$build/bin/imrl_manifest_fuzz" -max_total_time="$seconds" -seed="$seed" -timeout=10 -rss_limit_mb=2048 \
  -dict="$top/tests/fuzz/manifest.dict" -artifact_prefix="$build/fuzz-artifacts/" -print_final_stats=1 \
  "$build/fuzz-corpus" "$top/manifests" "$top/tests/e2e/data" "$top/tests/fuzz/regressions"
