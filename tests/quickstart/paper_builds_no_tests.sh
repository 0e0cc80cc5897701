#!/usr/bin/env bash
# Configures the build of `scripts/quickstart.sh paper` in a temporary folder and checks what it
# would build: the host, every in-tree plugin and the figure scripts, and no test or benchmark.
set -euo pipefail
top=$1
build=$(mktemp -d "${TMPDIR:-/tmp}/imrl-quickstart-paper.XXXXXX")
trap 'rm -rf "$build"' EXIT

IMRL_QUICKSTART_BUILD_DIR=$build IMRL_QUICKSTART_CONFIGURE_ONLY=1 bash "$top/scripts/quickstart.sh" paper >/dev/null
# What `cmake --build` builds: the commands of the default target, and the files they write.
commands=$(ninja -C "$build" -t commands all)
outputs=$(grep -oE -- ' -o [^ ]+' <<<"$commands" | sed 's/^ -o //')
fail=0
expect() { grep -qxF -- "$1" <<<"$outputs" || { echo "the paper job does not build $1"; fail=1; }; }
expect bin/imrl
for plugin in "$top"/plugins/*/*/CMakeLists.txt; do
  name=$(sed -n 's/.*imrl_add_plugin(NAME \([a-z_0-9]*\).*/\1/p' "$plugin" | head -1)
  [[ -n $name ]] && expect "lib/imrl/plugins/imrl_$name.so"
done
for script in imrl_plot.py imrl_compare.py; do
  grep -qF "share/imrl/$script" <<<"$commands" || { echo "the paper job does not copy $script"; fail=1; }
done
# No program but the host (test programs, fixtures, benchmarks), and no test registered.
if grep -E '^bin/|_tests$|conformance_fixture|bench' <<<"$outputs" | grep -vxF bin/imrl; then
  echo "the paper job builds the files above, which belong to tests or benchmarks"
  fail=1
fi
if grep -rqs --include=CTestTestfile.cmake add_test "$build"; then
  echo "the paper job registers tests"
  fail=1
fi
exit $fail
