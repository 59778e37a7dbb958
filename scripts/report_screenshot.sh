#!/usr/bin/env bash
# The README's picture: the default experiment (config/experiments/busstop.flags)
# with --exclusion_sweep --report into out/busstop, then headless Chromium
# takes a 1280 px wide screenshot of the top of report.html into
# docs/images/report_busstop.png. Needs a build (scripts/build.sh) and chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/busstop
./build/apps/skygraph_experiment --flagfile=config/experiments/busstop.flags --out="$out" --exclusion_sweep --report \
  --progress=off > /dev/null
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
mkdir -p docs/images
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
  --disable-component-update --disable-sync --hide-scrollbars --user-data-dir="$profile" \
  --window-size=1280,"${REPORT_SCREENSHOT_HEIGHT:-1700}" --screenshot="$PWD/docs/images/report_busstop.png" \
  "file://$PWD/$out/report.html" > /dev/null 2>&1
echo "docs/images/report_busstop.png from $out/report.html"
