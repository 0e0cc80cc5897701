#!/usr/bin/env bash
# Sets everything up on a Debian 12 machine and runs one job:
#   scripts/quickstart.sh paper   build, then run the paper's playworld experiment with its figures
#   scripts/quickstart.sh test    build with warnings as errors, then run the whole test suite
#   scripts/quickstart.sh sanitize build the whole test suite with AddressSanitizer (leaks checked) and
#                                  UndefinedBehaviorSanitizer, run it, then fuzz the manifest code for 60 s
# Re-running is cheap: installed packages and an existing build are reused.
# IMRL_QUICKSTART_BUILD_DIR (default build) and IMRL_QUICKSTART_CONFIGURE_ONLY=1 (stop once the
# paper's build is configured) let the test suite check what the paper job builds.
set -euo pipefail

job=${1:-}
case "$job" in
  paper|test|sanitize) ;;
  *) echo "usage: $0 paper|test|sanitize" >&2; exit 2 ;;
esac

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

packages=(cmake ninja-build g++ git pkg-config libboost-dev libeigen3-dev libfmt-dev nlohmann-json3-dev
          libcli11-dev zlib1g-dev python3 python3-matplotlib python3-numpy)
# The figure scripts need matplotlib and numpy only; pandas and scipy are the tests'.
[[ $job != paper ]] && packages+=(libgtest-dev python3-dev pybind11-dev python3-pytest python3-pandas python3-scipy)
# The cluster tests start a single-node Slurm of their own (tests/cluster/slurm.sh).
[[ $job == test || $job == sanitize ]] && packages+=(slurmctld slurmd slurm-client munge)
[[ $job == sanitize ]] && packages+=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "quickstart: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
if [[ $job == paper ]]; then
  # Only what the paper's experiment runs (the target paper: the host, the plugins its manifest names
  # and the figure scripts); the tests and benchmarks are the test job's. A later plain
  # `cmake --build build` builds the other plugins and the Python package.
  build=${IMRL_QUICKSTART_BUILD_DIR:-build}
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DIMRL_BUILD_TESTS=OFF -DIMRL_BUILD_BENCH=OFF
  [[ ${IMRL_QUICKSTART_CONFIGURE_ONLY:-} == 1 ]] && exit 0
  cmake --build "$build" -j "$jobs" --target paper
  "$build"/bin/imrl run manifests/playworld.json --out runs/playworld --force
elif [[ $job == test ]]; then
  cmake -S . -B build-test -G Ninja -DCMAKE_BUILD_TYPE=Release -DIMRL_WARNINGS_AS_ERRORS=ON
  cmake --build build-test -j "$jobs"
  ctest --test-dir build-test --output-on-failure -j "$jobs"
else
  # clang, for libFuzzer. Plugins are linked with --no-undefined, so everything links the shared
  # sanitizer runtime, which the programs find through their run path. Warnings are the g++ job's.
  runtime_dir=$(dirname "$(clang++-14 -print-file-name="libclang_rt.asan-$(uname -m).so")")
  link_flags="-shared-libsan -Wl,-rpath,$runtime_dir"
  cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
    -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="$link_flags" -DCMAKE_SHARED_LINKER_FLAGS="$link_flags" \
    -DCMAKE_MODULE_LINKER_FLAGS="$link_flags" -DIMRL_CHECK_TIMEOUT=60
  cmake --build build-sanitize -j "$jobs"
  # Leak checking runs at each test program's exit and, in the plugin lifetime test, right after
  # plugins are unloaded. Under the sanitizers MiniGrid's solvability search is about 50 times
  # slower, so it checks 100 layouts of each family here; the test job checks 1,000.
  IMRL_MINIGRID_LAYOUTS=100 ASAN_OPTIONS=detect_leaks=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-sanitize --output-on-failure -j "$jobs"
  IMRL_FUZZ_SEED=1 bash tests/fuzz/run_fuzz.sh build-sanitize 60
fi
