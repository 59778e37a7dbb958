#!/usr/bin/env bash
# Builds the seed corpora of the fuzz targets from the real data of
# ../shared/data and a short simulated log, into $FUZZ_WORK/seeds/fuzz_<name>/
# (default /tmp/skygraph_fuzz; outside the repository: those files are not
# ours to commit). scripts/fuzz_run.sh uses them beside the committed seeds.
# Each file is cut to the first records (a fuzz input stays short), as a
# truncated file the readers must handle anyway; SP3 cuts get their EOF line
# back, PCD scans are rewritten with their first 256 points.
# Usage: bash scripts/fuzz_corpus.sh   (needs python3, and build/apps/skygraph_simulate
#        from the normal build for the simulated log)
set -euo pipefail
cd "$(dirname "$0")/.."
data=${SKYGRAPH_SHARED_DATA:-../shared/data}
work=${FUZZ_WORK:-/tmp/skygraph_fuzz}
seeds="$work/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"
if [ ! -d "$data" ]; then
  echo "fuzz_corpus: $data not found (it comes with ../shared/data)" >&2
  exit 1
fi

# A short simulated log (the project's own data): every CSV of the log layout.
sim=""
if [ -x build/apps/skygraph_simulate ]; then
  sim="$work/sim_log"
  rm -rf "$sim"
  build/apps/skygraph_simulate --scenario=config/scenarios/street_dynamic.flags --set="duration_s=5" --out="$sim" \
    >"$work/sim.log" 2>&1 || { echo "fuzz_corpus: simulation failed, see $work/sim.log" >&2; sim=""; }
fi

python3 - "$data" "$seeds" "$sim" <<'PY'
import gzip, hashlib, os, struct, sys

data, seeds, sim = sys.argv[1], sys.argv[2], sys.argv[3]
count = {}

def put(target, name, content):
    d = os.path.join(seeds, "fuzz_" + target)
    os.makedirs(d, exist_ok=True)
    h = hashlib.sha1(content).hexdigest()[:10]
    with open(os.path.join(d, "%s_%s" % (h, os.path.basename(name)[:40])), "wb") as f:
        f.write(content)
    count[target] = count.get(target, 0) + 1

def read(path):
    if path.endswith((".Z", ".zip", ".bz2", ".crx", ".crx.bz2")) or path.endswith("d") and "hatanaka" in path:
        return None
    with open(path, "rb") as f:
        raw = f.read()
    if path.endswith(".gz"):
        try:
            raw = gzip.decompress(raw)
        except Exception:
            return None
    return raw

def head(raw, lines):
    return b"".join(raw.splitlines(True)[:lines])

def pcd_small(raw, n):
    """The PCD with its first n points (header counts rewritten)."""
    end = raw.find(b"\nDATA ")
    if end < 0:
        return None
    body_at = raw.find(b"\n", end + 1) + 1
    header = raw[:body_at].decode("latin-1").splitlines()
    kv = {l.split()[0]: l.split()[1:] for l in header if l and not l.startswith("#")}
    mode = kv["DATA"][0]
    points = int(kv["POINTS"][0])
    n = min(n, points)
    out = []
    for l in header:
        key = l.split()[0] if l.split() else ""
        if key in ("WIDTH", "POINTS"):
            l = "%s %d" % (key, n)
        elif key == "HEIGHT":
            l = "HEIGHT 1"
        out.append(l)
    new_header = ("\n".join(out) + "\n").encode()
    if mode == "ascii":
        return new_header + b"".join(raw[body_at:].splitlines(True)[:n])
    if mode == "binary":
        size = sum(int(s) * int(c) for s, c in zip(kv["SIZE"], kv.get("COUNT", ["1"] * len(kv["SIZE"]))))
        return new_header + raw[body_at:body_at + n * size]
    return None

for root, _, files in os.walk(os.path.join(data, "gnss")):
    for name in sorted(files):
        path = os.path.join(root, name)
        raw = read(path)
        if not raw:
            continue
        first = raw.splitlines()[0] if raw.splitlines() else b""
        if first.startswith(b"#") and len(first) > 1 and first[1:2] in b"abcd":
            lines = raw.splitlines(True)
            put("sp3", name, b"".join(lines[:200]) + (b"EOF\n" if len(lines) > 200 else b""))
        elif b"RINEX VERSION / TYPE" in first:
            kind = first[20:21]
            if kind == b"O":
                put("rinex_obs", name, head(raw, 400))
            elif kind in (b"N", b"G", b"H", b"B", b"L", b"E", b"J", b"C") and b"NAV" in first.upper():
                put("rinex_nav", name, head(raw, 300))
            elif kind == b"C":
                put("rinex_clock", name, head(raw, 300))
        elif name.endswith(".pos"):
            put("rtklib_pos", name, head(raw, 60))
        elif name.endswith(".csv"):
            put("truth", name, head(raw, 40))

for root, _, files in os.walk(os.path.join(data, "lidar")):
    for name in sorted(files):
        if name.endswith(".pcd"):
            small = pcd_small(read(os.path.join(root, name)), 256)
            if small:
                put("pcd", name, small)

if sim:
    for rel, target, lines in (("gnss/obs.rnx", "rinex_obs", 200), ("gnss/nav.rnx", "rinex_nav", 200),
                               ("lidar/index.csv", "lidar_index", 30), ("pose.csv", "pose", 30),
                               ("truth.csv", "truth", 30), ("blocked.csv", "los_marks", 60),
                               ("rig.flags", "rig_flags", 40), ("scenario.flags", "scenario", 200)):
        path = os.path.join(sim, rel)
        if os.path.exists(path):
            put(target, "sim_" + os.path.basename(rel), head(read(path), lines))
    lidar = os.path.join(sim, "lidar")
    if os.path.isdir(lidar):
        for name in sorted(os.listdir(lidar))[:2]:
            if name.endswith(".pcd"):
                small = pcd_small(read(os.path.join(lidar, name)), 256)
                if small:
                    put("pcd", "sim_" + name, small)

for t in sorted(count):
    print("fuzz_corpus: fuzz_%s: %d files" % (t, count[t]))
PY
echo "fuzz_corpus: seeds in $seeds"
