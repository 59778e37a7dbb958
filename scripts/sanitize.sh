#!/usr/bin/env bash
# The test suite built with AddressSanitizer + UndefinedBehaviorSanitizer
# (LeakSanitizer included) in its own build directory, and run.
# Usage: bash scripts/sanitize.sh [--all] [--fuzz]
#   default  every test but the slow ones of SLOW_TESTS below
#   --all    every test
#   --fuzz   clang-14 and SKYGRAPH_FUZZ=ON in the same build: the suite and
#            the libFuzzer targets fuzz_<name> from one sanitized build (what
#            .ci/run does, to build the code once instead of twice), and the
#            committed fuzz inputs replayed by ctest (fuzz_replay_<name>)
# Environment: SANITIZE_BUILD (default build-asan), CC/CXX (default the
# system gcc; clang works too). Uses ccache when present.
# A sanitizer report aborts the test (-fno-sanitize-recover=all), so ctest
# fails it; docs/robustness.md lists what was trimmed and why.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SANITIZE_BUILD:-build-asan}
# Tests taking minutes under the sanitizers (a 1,760-epoch real drive
# through the graph solvers, whole simulated experiments, RTKLIB runs on full
# days, a 2 GiB file read through); their code paths are run by the fast
# tests on shorter inputs. The second line: the slowest of the 2026-12-17 CI
# run under the sanitizers (79, 52, 40, 36, 35 and 23 s): a 30-minute log
# solved twice, Chromium rendering, a 400-epoch batch solved three times,
# whole experiments behind the report, a Monte-Carlo experiment; the same
# code runs in the streaming readers' tests, Report.TableTwoEqualsSummaryJson,
# the other BatchSolver.Segments* tests and MonteCarlo's smaller ones.
SLOW_TESTS='GraphHkDrive|Experiment\.|RtklibParity|OpenSky|SimulatedScans\.BusesInTraffic|Determinism\.(Solve|Simulate)|Faults\.TwoGigabyteFileOfZeros'
SLOW_TESTS+='|LongLog\.|Report\.(Chromium|TableThree|SelfContained)|BatchSolver\.SegmentsJoinedAtMarginalPriors|MonteCarlo\.FewScenes'
# The third: in the CI runs of main c1fd878 and e68da71 (24 min 12 s and
# 25 min 28 s) the slowest left but the last report test: two segmented
# batches (23 and 14 s) and the sweep's GNU parallel and Slurm engines (16
# and 16 s); BatchSolver.OneSegmentLongerThanTheLogIsTheBatch, NoPrior... and
# the SweepLocal tests keep that code under the sanitizers.
SLOW_TESTS+='|BatchSolver\.Segments(HoldOneSegment|WithoutOverlap)|SweepEngines\.(LocalAndParallel|SlurmArray)'
# The fourth: the CI run of main 3bc183b took 25 min 14 s; its slowest
# sanitized test was the last experiment report test (65 s: a 60 s bus-stop
# experiment with the exclusion sweep under ASan). The report library's
# charts and page helpers stay under the sanitizers in the SweepReport tests;
# the experiment page's own tables are tested in the Release run only.
SLOW_TESTS+='|Report\.TableTwoEqualsSummaryJson'
# The fifth: the CI run of main 13727de took 24 min 48 s; its slowest
# sanitized test was LidarNlos.SolveRunMarksFromLaterScansWithTheLag (35 s:
# a 20 s scene simulated and solved twice with LiDAR marks). The solve run's
# lag buffer runs under the sanitizers in every solve test with LiDAR marks
# (Programs.*, ImportTest.*), the backward pass in
# LidarNlos.BackwardPassMarksABusSeenOnlyAfterTheEpoch.
SLOW_TESTS+='|LidarNlos\.SolveRunMarksFromLaterScansWithTheLag'
# The sixth: the CI run of main 6b63f7e, its compiler cache cold, took
# 27 min 59 s; its slowest sanitized tests were the end-to-end runs of the
# possible buses (69, 43 and 34 s: scenes simulated and solved, or detected,
# with and without the pseudorange check). The possible-bus decision stays
# under the sanitizers in Skyplot.PossibleBus* (the C/N0 drop, the
# pseudorange check) and in every solve and detect test with LiDAR marks.
SLOW_TESTS+='|Programs\.DetectTestsThePossibleBusMarksAgainstThePseudorange'
SLOW_TESTS+='|LidarNlos\.(PossibleBusMarksNeedALatePseudorange|PossibleBusesLearnTheCn0OfTheEpochsReadAhead)'
exclude=(-E "$SLOW_TESTS")
options=()
for arg in "$@"; do
  case "$arg" in
    --all) exclude=() ;;
    --fuzz) options=(-DSKYGRAPH_FUZZ=ON -DSKYGRAPH_BUILD_TESTS=ON)
            export CC=clang-14 CXX=clang++-14 ;;
    *) echo "usage: bash scripts/sanitize.sh [--all] [--fuzz]" >&2; exit 2 ;;
  esac
done
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # ccache caches with precompiled headers (SKYGRAPH_PCH) only with these.
  export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros}
fi
# -O1 and line tables: symbolised reports at ~30 % less compile time than -O2 -g.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DSKYGRAPH_SANITIZE=ON -DSKYGRAPH_BUILD_BENCH=OFF \
  "${options[@]}" "${launcher[@]}"
cmake --build "$build" -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "${exclude[@]}"
