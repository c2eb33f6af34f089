#!/usr/bin/env bash
# ASan + UBSan build of the whole test suite (build-asan/) and a CTest run of it.
#   scripts/sanitize.sh            # configure, build, run every test
#   scripts/sanitize.sh -R io      # extra arguments go to ctest
# Any sanitizer report aborts the test that triggered it (halt_on_error, no UBSan recovery),
# so a green run means no memory error, leak or undefined behaviour was seen.
# Takes ~40 min from scratch on 2 cores (most of it compiling); reruns only rebuild what changed.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install_deps.sh
BUILD=${BUILD_DIR:-build-asan}
# gcc 12 false positives inside std headers under -O1 -fsanitize, errors with -Werror:
# -Wstringop-overflow / -Warray-bounds on vector resize + memset (tests/io/test_kitti_reader.cpp),
# -Wmaybe-uninitialized in std::regex (tests/eval/test_report_html_svg.cpp).
FLAGS="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
FLAGS="$FLAGS -Wno-stringop-overflow -Wno-array-bounds -Wno-maybe-uninitialized"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$FLAGS" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFORM_BUILD_TESTS=ON -DFORM_BUILD_BENCH=OFF -DFORM_BUILD_PYTHON=OFF >/dev/null
cmake --build "$BUILD" -j "${JOBS:-$(nproc)}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Tests doing heavy work get the sanitizers' ~3x slowdown: a generous timeout.
ctest --test-dir "$BUILD" --output-on-failure -j "${JOBS:-$(nproc)}" --timeout 1800 "$@"
