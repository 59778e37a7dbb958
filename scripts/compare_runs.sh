#!/usr/bin/env bash
# Compares the outputs of two builds on the two reference jobs (issue 9: the
# structure changes, not the numbers):
#   - the real Hong Kong drive: skygraph_solve --flagfile=config/hk_tst_ublox.flags
#     (skipped with a message when ../shared/data is absent);
#   - the default bus-stop experiment: skygraph_experiment --flagfile=config/experiments/busstop.flags.
# Every .pos and .csv must be byte-identical, summary.json and experiment.json
# equal as parsed JSON: the same keys (the later build may add a top-level
# "settings"), integers equal, every other number equal at the precision the
# earlier build wrote it; run times ("solver_time_s", "time_s") are not compared.
#
# Usage: bash scripts/compare_runs.sh BEFORE_BIN_DIR AFTER_BIN_DIR
#        bash scripts/compare_runs.sh            # builds both: the merge-base with main, and this tree
# BIN_DIR holds skygraph_solve and skygraph_experiment (e.g. build/apps). Both
# run from this repository's root with its flag files; each job writes to the
# same directory (its path is in the .pos headers), moved aside afterwards.
# Needs python3 (the JSON comparison). Exit 0: identical; 1: a difference.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
work=$(mktemp -d /tmp/skygraph_compare_XXXXXX)

build() {  # build SOURCE_DIR -> prints its bin dir
  local src=$1
  export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros}  # ccache with SKYGRAPH_PCH
  cmake -S "$src" -B "$src/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
    -DCMAKE_C_COMPILER_LAUNCHER=ccache > "$work/cmake_$(basename "$src").log"
  nice cmake --build "$src/build" -j2 --target skygraph_solve skygraph_experiment > "$work/build_$(basename "$src").log"
  echo "$src/build/apps"
}

if [ $# -eq 2 ]; then
  before_bin=$(cd "$1" && pwd)
  after_bin=$(cd "$2" && pwd)
elif [ $# -eq 0 ]; then
  base=$(git merge-base HEAD main)
  echo "compare_runs: before = $base (merge-base with main), after = this tree"
  git worktree add --detach "$work/base" "$base" > /dev/null
  trap 'git -C "$root" worktree remove --force "$work/base"' EXIT
  ln -sfn "$root/../shared" "$work/shared"  # the base's ../shared
  before_bin=$(build "$work/base")
  after_bin=$(build "$root")
else
  echo "usage: bash scripts/compare_runs.sh [BEFORE_BIN_DIR AFTER_BIN_DIR]" >&2
  exit 2
fi

run_jobs() {  # run_jobs BIN_DIR NAME
  local bin=$1 name=$2
  mkdir -p "$work/$name"
  if [ -d ../shared/data/gnss/hk_tst_ublox_m8t_20190428 ]; then
    rm -rf "$work/run"
    "$bin/skygraph_solve" --flagfile=config/hk_tst_ublox.flags --out="$work/run" --quiet
    mv "$work/run" "$work/$name/hk_tst"
  fi
  rm -rf "$work/run"
  "$bin/skygraph_experiment" --flagfile=config/experiments/busstop.flags --out="$work/run" > "$work/$name/busstop.txt"
  mv "$work/run" "$work/$name/busstop"
}

echo "compare_runs: running $before_bin"
run_jobs "$before_bin" before
echo "compare_runs: running $after_bin"
run_jobs "$after_bin" after
[ -d "$work/before/hk_tst" ] || echo "compare_runs: ../shared/data/gnss/hk_tst_ublox_m8t_20190428 not found: Hong Kong drive skipped"

status=0
python3 - "$work/before" "$work/after" <<'EOF' || status=$?
import json, os, sys

before, after = sys.argv[1], sys.argv[2]
TIMES = {"solver_time_s", "time_s"}
failures = []

def files(top, exts):
    out = set()
    for d, _, names in os.walk(top):
        for n in names:
            if n.endswith(exts):
                out.add(os.path.relpath(os.path.join(d, n), top))
    return out

# Byte-identical .pos and .csv files (the simulated logs' tables included).
b, a = files(before, (".pos", ".csv")), files(after, (".pos", ".csv"))
for f in sorted(b ^ a):
    failures.append("%s: only in %s" % (f, "before" if f in b else "after"))
same = 0
for f in sorted(b & a):
    with open(os.path.join(before, f), "rb") as x, open(os.path.join(after, f), "rb") as y:
        if x.read() != y.read():
            failures.append("%s: bytes differ" % f)
        else:
            same += 1

# JSON equal at the precision written before: numbers of the earlier file kept as text.
def compare(path, old, new, top):
    if isinstance(old, dict):
        if not isinstance(new, dict):
            failures.append("%s: not an object" % path)
            return
        extra = set(new) - set(old) - ({"settings"} if top else set())
        for k in sorted(extra):
            failures.append("%s.%s: new key" % (path, k))
        for k, v in old.items():
            if k in TIMES:
                continue
            if k not in new:
                failures.append("%s.%s: missing" % (path, k))
            else:
                compare(path + "." + k, v, new[k], False)
    elif isinstance(old, list):
        if not isinstance(new, list) or len(new) != len(old):
            failures.append("%s: list differs" % path)
            return
        for i, (o, n) in enumerate(zip(old, new)):
            compare("%s[%d]" % (path, i), o, n, False)
    elif isinstance(old, tuple):  # a number as written: ("int"|"float", text)
        kind, text = old
        if isinstance(new, bool) or not isinstance(new, (int, float)):
            failures.append("%s: %s is not a number" % (path, new))
        elif kind == "int":
            if new != int(text):
                failures.append("%s: %s != %s" % (path, new, text))
        else:
            decimals = len(text.split(".")[1]) if "." in text else 0
            if "%.*f" % (decimals, new) != text:
                failures.append("%s: %r != %s" % (path, new, text))
    elif old != new:
        failures.append("%s: %r != %r" % (path, new, old))

jsons = 0
for f in sorted(files(before, (".json",))):
    with open(os.path.join(before, f)) as x:
        old = json.load(x, parse_float=lambda t: ("float", t), parse_int=lambda t: ("int", t))
    if not os.path.exists(os.path.join(after, f)):
        failures.append("%s: missing after" % f)
        continue
    with open(os.path.join(after, f)) as y:
        new = json.load(y)
    compare(f, old, new, True)
    jsons += 1

for m in failures:
    print("DIFFERENT " + m)
print("compare_runs: %d .pos/.csv files byte-identical, %d JSON files compared, %d difference(s)"
      % (same, jsons, len(failures)))
sys.exit(1 if failures else 0)
EOF
echo "compare_runs: outputs kept in $work"
exit $status
