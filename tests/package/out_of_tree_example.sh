#!/usr/bin/env bash
# The out-of-tree example against an installed package: configure and build it with
# find_package(imrl) from PREFIX alone, run its conformance test through CTest, check it with the
# installed host, and run its comparison manifest briefly (both variants must succeed, and the
# example's signal must reward the events it sees).
#   out_of_tree_example.sh PREFIX EXAMPLE_DIR WORK_DIR CMAKE_ARGS...
set -euo pipefail
prefix=$1 source=$2 work=$3
shift 3
rm -rf "$work"
cmake -S "$source" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$work/build"
ctest --test-dir "$work/build" --output-on-failure
library="$work/build/imrl_event_state_novelty.so"
"$prefix/bin/imrl" check "$library"

"$prefix/bin/imrl" run "$source/comparison.json" --out "$work/run" --seeds 1 --set /steps=3000 \
  --set "/plugin_path=[\"$work/build\"]" --no-plot
for variant in base event-state-novelty; do
  grep -q "^$variant,0,ok," "$work/run/runs.csv" || { echo "variant $variant did not run:"; cat "$work/run/runs.csv"; exit 1; }
done
# intrinsic.csv.gz: variant,seed,step,event,reward; the first bell of the variant earns beta = 1 or more.
gzip -dc "$work/run/intrinsic.csv.gz" | awk -F, '$1 == "event-state-novelty" && $5 + 0 > 0 { found = 1 } END { exit !found }' ||
  { echo "the example's signal gave no intrinsic reward"; exit 1; }
echo "out-of-tree example: built, conformant, and run in a manifest against $prefix"
