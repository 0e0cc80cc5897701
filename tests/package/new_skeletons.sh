#!/usr/bin/env bash
# `imrl new` against an installed package: for each kind, write a skeleton, build it with
# find_package(imrl) from PREFIX alone, run its conformance test through CTest and check it with
# the installed host; and see that an existing folder is not written over.
#   new_skeletons.sh PREFIX WORK_DIR CMAKE_ARGS...
set -euo pipefail
prefix=$1 work=$2
shift 2
rm -rf "$work"
mkdir -p "$work"
imrl="$prefix/bin/imrl"
for kind in environment learner motivation representation; do
  dir="$work/$kind"
  "$imrl" new "$kind" "ci/new-$kind" "$dir"
  cmake -S "$dir" -B "$dir/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build "$dir/build"
  ctest --test-dir "$dir/build" --output-on-failure
  "$imrl" check "$dir/build/imrl_new_$kind.so"
done
if "$imrl" new motivation ci/again "$work/motivation" 2>"$work/again.err"; then
  echo "imrl new wrote over a folder that was not empty"; exit 1
fi
grep -q "already exists and is not an empty folder" "$work/again.err"
echo "imrl new: a skeleton of each kind builds and passes the conformance suite against $prefix"
