#!/usr/bin/env bash
# The pipeline benchmark (the README's `make bench`): Release build, every dataset with 1
# and 2 threads, results in bench/results/<git short sha>.json, compared with the previous
# result. With --against REV the other commit is built in a git worktree under /tmp (with
# this checkout's benchmark sources, so both run the same harness) and the two builds run
# alternately, dataset by dataset, in this one invocation.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

usage() {
  cat <<'EOF'
Usage: scripts/bench.sh [options] [-- extra form_pipeline_bench options]

  --datasets LIST   comma-separated datasets or all (default: all)
  --threads LIST    thread counts (default: 1,2)
  --scans N         at most N scans per dataset (default: all)
  --repeat N        runs per dataset and thread count, fastest kept (default: 1)
  --long            also the 3000-scan sequence (ms/scan at scan 100 vs 3000; not with --against)
  --compare FILE    compare with FILE (default: bench/results/latest.json when present)
  --against REV     build REV (e.g. HEAD~1) in /tmp and compare both in this invocation
  --micro           also run the kernel microbenchmarks (form_bench)
  --baseline        also save the result as bench/results/baseline.json
  --no-build        use the existing build
  Environment: BUILD_DIR (default: build), JOBS (default: nproc).

Examples:
  scripts/bench.sh                               # all datasets, 1 and 2 threads
  scripts/bench.sh --datasets kitti,sim-vlp16 --threads 2
  scripts/bench.sh --against HEAD~1 --datasets kitti,sim-vlp16
  scripts/bench.sh --compare bench/results/baseline.json
EOF
}

DATASETS=all THREADS=1,2 SCANS=0 REPEAT=1 LONG="" COMPARE="" AGAINST="" MICRO=0 BASELINE=0 BUILD=1
EXTRA=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --datasets) DATASETS=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --scans) SCANS=$2; shift 2 ;;
    --repeat) REPEAT=$2; shift 2 ;;
    --long) LONG=--long; shift ;;
    --compare) COMPARE=$2; shift 2 ;;
    --against) AGAINST=$2; shift 2 ;;
    --micro) MICRO=1; shift ;;
    --baseline) BASELINE=1; shift ;;
    --no-build) BUILD=0; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; EXTRA=("$@"); break ;;
    *) echo "bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
RESULTS=$ROOT/bench/results
mkdir -p "$RESULTS"

# Configures and builds the benchmark targets of the source tree $1 into $2.
build_tree() {
  local src=$1 dir=$2 targets=$3
  cmake -S "$src" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DFORM_BUILD_TESTS=OFF -DFORM_BUILD_PYTHON=OFF \
    -DFORM_BUILD_BENCH=ON -DFORM_BENCH_SHARED_DIR="$ROOT/../shared" >/dev/null
  # shellcheck disable=SC2086
  cmake --build "$dir" --target $targets -j "$JOBS"
}

LABEL=$(git rev-parse --short HEAD)
if [[ -n "$(git status --porcelain --untracked-files=no -- cpp apps bench CMakeLists.txt)" ]]; then
  LABEL="$LABEL-dirty"
fi
NEW_BIN=$BUILD_DIR/bin/form_pipeline_bench
if [[ $BUILD -eq 1 ]]; then
  targets=form_pipeline_bench
  [[ $MICRO -eq 1 ]] && targets="$targets form_bench"
  build_tree "$ROOT" "$BUILD_DIR" "$targets"
fi
[[ -x $NEW_BIN ]] || { echo "bench.sh: $NEW_BIN not built" >&2; exit 1; }

COMMON=(--threads "$THREADS" --scans "$SCANS" --repeat "$REPEAT" "${EXTRA[@]}")
OUT=$RESULTS/$LABEL.json

if [[ -n $AGAINST ]]; then
  OLD_SHA=$(git rev-parse --short "$AGAINST^{commit}")
  WT=/tmp/form-bench-$OLD_SHA
  if [[ ! -d $WT ]]; then
    git worktree prune
    git worktree add --detach "$WT" "$OLD_SHA" >/dev/null
  fi
  # The same harness on both sides: this checkout's bench/ over the other commit's.
  rm -rf "$WT/bench"
  cp -rp "$ROOT/bench" "$WT/bench"
  rm -rf "$WT/bench/results"
  echo "bench.sh: building $AGAINST ($OLD_SHA) in $WT" >&2
  if [[ $BUILD -eq 1 || ! -x $WT/build/bin/form_pipeline_bench ]]; then
    build_tree "$WT" "$WT/build" form_pipeline_bench
  fi
  OLD_BIN=$WT/build/bin/form_pipeline_bench
  TMP=$(mktemp -d /tmp/form-bench-run.XXXXXX)
  names=$DATASETS
  [[ $names == all ]] && names=$("$NEW_BIN" --list-datasets)
  NEW_PARTS="" OLD_PARTS=""
  IFS=',' read -ra LIST <<<"$names"
  for d in "${LIST[@]}"; do
    # Alternate old and new per dataset so machine load hits both alike.
    "$OLD_BIN" --datasets "$d" "${COMMON[@]}" --label "$OLD_SHA" --json "$TMP/old-$d.json" -q >/dev/null
    "$NEW_BIN" --datasets "$d" "${COMMON[@]}" --label "$LABEL" --json "$TMP/new-$d.json" -q >/dev/null
    [[ -f $TMP/old-$d.json ]] && OLD_PARTS="$OLD_PARTS${OLD_PARTS:+,}$TMP/old-$d.json"
    [[ -f $TMP/new-$d.json ]] && NEW_PARTS="$NEW_PARTS${NEW_PARTS:+,}$TMP/new-$d.json"
  done
  "$OLD_BIN" --merge "$OLD_PARTS" --label "$OLD_SHA" --json "$TMP/old.json" >/dev/null
  echo "== $AGAINST ($OLD_SHA)"
  "$NEW_BIN" --merge "$TMP/old.json"
  echo "== this checkout ($LABEL)"
  "$NEW_BIN" --merge "$NEW_PARTS" --label "$LABEL" --json "$OUT" --compare "$TMP/old.json"
  rm -rf "$TMP"
else
  if [[ -z $COMPARE && -f $RESULTS/latest.json ]]; then COMPARE=$RESULTS/latest.json; fi
  if [[ -z $COMPARE && -f $RESULTS/baseline.json ]]; then COMPARE=$RESULTS/baseline.json; fi
  "$NEW_BIN" --datasets "$DATASETS" "${COMMON[@]}" $LONG --label "$LABEL" --json "$OUT" \
    ${COMPARE:+--compare "$COMPARE"}
fi
cp "$OUT" "$RESULTS/latest.json"
[[ $BASELINE -eq 1 ]] && cp "$OUT" "$RESULTS/baseline.json"
echo "bench.sh: results in ${OUT#"$ROOT"/} (also bench/results/latest.json)"

if [[ $MICRO -eq 1 ]]; then
  "$BUILD_DIR/bin/form_bench" --benchmark_out="$RESULTS/$LABEL-micro.json" --benchmark_out_format=json
fi
