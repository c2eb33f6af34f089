#!/usr/bin/env bash
# `make fuzz`: builds the libFuzzer targets (fuzz/, clang + ASan + UBSan) in build-fuzz/ and runs
# each for FUZZ_SECONDS (default 60) from seeds: fuzz/corpus/<target> (committed, tiny), files
# written by form_fuzz_seeds from the reader tests' writers and ../shared captures, and
# fuzz/regressions/<target> (past findings). New crash inputs land in build-fuzz/fuzz/artifacts/.
#   scripts/fuzz.sh                 # every target, 60 s each
#   FUZZ_SECONDS=10 scripts/fuzz.sh pcd ply   # some targets (names without the fuzz_ prefix)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${BUILD_DIR:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-60}
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
./scripts/install_deps.sh
FLAGS="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
cmake -S . -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$FLAGS" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFORM_FUZZ=ON -DFORM_BUILD_TESTS=OFF -DFORM_BUILD_BENCH=OFF -DFORM_BUILD_PYTHON=OFF >/dev/null
targets=()
if [ $# -gt 0 ]; then for t in "$@"; do targets+=("fuzz_$t"); done
else for f in fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done; fi
cmake --build "$BUILD" -j "${JOBS:-$(nproc)}" --target form_fuzz_seeds "${targets[@]}"
OUT=$BUILD/fuzz
rm -rf "$OUT/seeds" && "$OUT/form_fuzz_seeds" "$OUT/seeds" "$ROOT/../shared" >/dev/null
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
failed=()
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  corpus=$OUT/corpus/$name
  mkdir -p "$corpus" "$OUT/artifacts/$name"
  for seeds in "fuzz/corpus/$name" "$OUT/seeds/$name" "fuzz/regressions/$name"; do
    [ -d "$seeds" ] && cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
  done
  echo "== $t: ${SECONDS_EACH}s from $(ls "$corpus" | wc -l) inputs"
  if "$OUT/$t" "$corpus" -max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -timeout=20 -max_len=65536 \
       -artifact_prefix="$OUT/artifacts/$name/" -print_final_stats=1 >"$OUT/$name.log" 2>&1; then
    grep -E "stat::number_of_executed_units|cov:" "$OUT/$name.log" | tail -2
  else
    echo "!! $t found a problem: $(ls "$OUT/artifacts/$name")  (log: $OUT/$name.log)"
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]}; copy the inputs to fuzz/regressions/<target>/ once fixed"
  exit 1
fi
echo "fuzz: no findings"
