#!/usr/bin/env bash
# Runs fuzz targets for a given time each, one after the other, niced.
# Usage: bash scripts/fuzz_run.sh SECONDS [target ...]
#   SECONDS  -max_total_time of each target (0: only replay the committed inputs)
#   target   names without the fuzz_ prefix (default: every target)
# Environment:
#   FUZZ_BUILD  build directory of scripts/fuzz_build.sh (default build-fuzz)
#   FUZZ_RUNS   also stop a target after this many executions (the long runs
#               of docs/robustness.md: FUZZ_RUNS=10000000 with SECONDS=1800)
#   FUZZ_TIMEOUT  seconds one input may take before libFuzzer calls it a
#               timeout (default 10; wall time, so a long run beside other
#               work at nice 19 needs more: the long runs used 120)
#   FUZZ_WORK   where the working corpora, artifacts and logs go (default
#               /tmp/skygraph_fuzz; never inside the repository). A corpus
#               made by scripts/fuzz_corpus.sh in $FUZZ_WORK/seeds/fuzz_<name>
#               is used as well when present.
# The committed folder test/fuzz/fuzz_<name>/ is read (seeds and regression
# inputs), never written. Prints one line per target:
#   fuzz_<name>: runs <N> cov <C> ft <F> corpus <K> time <S> s result <ok|FAILED>
# and exits non-zero when any target found a crash, leak, UB or timeout
# (the input is in $FUZZ_WORK/artifacts/fuzz_<name>/).
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: fuzz_run.sh SECONDS [target ...]}
shift
build=${FUZZ_BUILD:-build-fuzz}
work=${FUZZ_WORK:-/tmp/skygraph_fuzz}
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for d in test/fuzz/fuzz_*/; do targets+=("$(basename "$d" | sed 's/^fuzz_//')"); done
fi

# -max_len per format: a few records of each (longer inputs only slow a run).
max_len() {
  case "$1" in
    rinex_obs|rinex_nav|sp3|pcd) echo 65536 ;;
    rinex_clock|pipeline|scenario|rtklib_pos) echo 16384 ;;
    *) echo 4096 ;;
  esac
}

failed=0
for t in "${targets[@]}"; do
  exe="$build/test/fuzz/fuzz_$t"
  if [ ! -x "$exe" ]; then
    echo "fuzz_$t: $exe not built (bash scripts/fuzz_build.sh)" >&2
    failed=1
    continue
  fi
  corpus="$work/corpus/fuzz_$t"
  artifacts="$work/artifacts/fuzz_$t/"
  log="$work/logs/fuzz_$t.log"
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  dirs=("$corpus" "test/fuzz/fuzz_$t")
  [ -d "$work/seeds/fuzz_$t" ] && dirs+=("$work/seeds/fuzz_$t")
  if [ "$seconds" = 0 ]; then
    args=(-runs=0)
  else
    args=(-max_total_time="$seconds" -print_final_stats=1)
    [ -n "${FUZZ_RUNS:-}" ] && args+=(-runs="$FUZZ_RUNS")
  fi
  start=$(date +%s)
  nice -n 10 "$exe" "${args[@]}" -max_len="$(max_len "$t")" -rss_limit_mb=2048 -timeout="${FUZZ_TIMEOUT:-10}" \
    -artifact_prefix="$artifacts" "${dirs[@]}" >"$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  stat=$(grep -E '^#[0-9]+' "$log" | tail -1)
  runs=$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')
  [ -z "$runs" ] && runs=$(echo "$stat" | sed -E 's/^#([0-9]+).*/\1/')
  cov=$(echo "$stat" | grep -oE 'cov: [0-9]+' | awk '{print $2}')
  ft=$(echo "$stat" | grep -oE 'ft: [0-9]+' | awk '{print $2}')
  nfiles=$(ls "$corpus" | wc -l)
  result=ok
  if [ $rc -ne 0 ]; then
    result=FAILED
    failed=1
  fi
  echo "fuzz_$t: runs ${runs:-0} cov ${cov:-?} ft ${ft:-?} corpus $nfiles time $elapsed s result $result"
  if [ $rc -ne 0 ]; then
    grep -E 'ERROR|SUMMARY|fuzz check failed|runtime error|Test unit written' "$log" | head -20 >&2
  fi
done
exit $failed
