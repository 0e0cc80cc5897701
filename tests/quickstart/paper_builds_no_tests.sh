#!/usr/bin/env bash
# Configures the build of `scripts/quickstart.sh paper` in a temporary folder and checks what it
# would build (the target paper): the host, the plugins manifests/playworld.json names and the figure
# scripts, and nothing else: no other plugin, no Python package, no test or benchmark. The folder
# stays a full configuration: its default target still builds every in-tree plugin.
set -euo pipefail
top=$1
build=$(mktemp -d "${TMPDIR:-/tmp}/imrl-quickstart-paper.XXXXXX")
trap 'rm -rf "$build"' EXIT

IMRL_QUICKSTART_BUILD_DIR=$build IMRL_QUICKSTART_CONFIGURE_ONLY=1 bash "$top/scripts/quickstart.sh" paper >/dev/null
grep -qE -- '--target paper( |$)' "$top/scripts/quickstart.sh" || { echo "the paper job does not build the target paper"; exit 1; }
# What `cmake --build --target paper` builds: the commands of that target, and the files they write.
commands=$(ninja -C "$build" -t commands paper)
outputs=$(grep -oE -- ' -o [^ ]+' <<<"$commands" | sed 's/^ -o //')
all_outputs=$(ninja -C "$build" -t commands all | grep -oE -- ' -o [^ ]+' | sed 's/^ -o //')
fail=0
expect() { grep -qxF -- "$1" <<<"$outputs" || { echo "the paper job does not build $1"; fail=1; }; }
expect bin/imrl

# The plugin folder of each plugin id the manifest names: the one whose sources declare that id.
plugin_name() { sed -n 's/.*imrl_add_plugin(NAME \([a-z_0-9]*\).*/\1/p' "$1/CMakeLists.txt" | head -1; }
needed=()
needed_dirs=()
for id in $(python3 -c '
import json, sys
def ids(v):
    if isinstance(v, dict):
        if isinstance(v.get("plugin"), str): yield v["plugin"]
        for x in v.values(): yield from ids(x)
    elif isinstance(v, list):
        for x in v: yield from ids(x)
print("\n".join(sorted(set(ids(json.load(open(sys.argv[1])))))))' "$top/manifests/playworld.json"); do
  dir=$(grep -lF -- "p.id = \"$id\"" "$top"/plugins/*/*/*.cpp | head -1 | xargs -r dirname)
  [[ -n $dir ]] || { echo "no in-tree plugin declares $id"; fail=1; continue; }
  needed+=("$(plugin_name "$dir")")
  needed_dirs+=("${dir#"$top"/}")
done
((${#needed[@]} == 3)) || { echo "expected the manifest's 3 plugins, found ${needed[*]}"; fail=1; }
for plugin in "$top"/plugins/*/*/CMakeLists.txt; do
  name=$(plugin_name "$(dirname "$plugin")")
  [[ -n $name ]] || continue
  file=lib/imrl/plugins/imrl_$name.so
  grep -qxF -- "$file" <<<"$all_outputs" || { echo "the build folder's default target does not build $file"; fail=1; }
  if [[ " ${needed[*]} " == *" $name "* ]]; then
    expect "$file"
  elif grep -qxF -- "$file" <<<"$outputs"; then
    echo "the paper job builds $file, which the paper's manifest does not use"
    fail=1
  fi
done
# Nor does it compile anything of the other plugins.
unused=$(grep '^plugins/' <<<"$outputs" | grep -vE "^($(IFS='|'; echo "${needed_dirs[*]}"))/" || true)
[[ -z $unused ]] || { echo "the paper job builds files of plugins the manifest does not use:"; echo "$unused"; fail=1; }
for script in imrl_plot.py imrl_compare.py imrl_results.py imrl_option_use.py; do
  grep -qF "share/imrl/$script" <<<"$commands" || { echo "the paper job does not copy $script"; fail=1; }
done
# No program but the host (test programs, fixtures, benchmarks), no Python package, and no test
# registered.
if grep -E '^bin/|_tests$|conformance_fixture|bench|^python/' <<<"$outputs" | grep -vxF bin/imrl; then
  echo "the paper job builds the files above, which belong to tests, benchmarks or the Python package"
  fail=1
fi
if grep -rqs --include=CTestTestfile.cmake add_test "$build"; then
  echo "the paper job registers tests"
  fail=1
fi
exit $fail
