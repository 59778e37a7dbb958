#!/usr/bin/env bash
# The report screenshots, produced by headless Chromium (1280 px wide, the top
# of the page), never by hand:
#   docs/images/report_busstop.png — the default experiment
#     (config/experiments/busstop.flags) with --exclusion_sweep --report into
#     out/busstop (the README's picture);
#   docs/images/report_hk_tst.png — the UrbanNav Hong Kong drive
#     (config/hk_tst_ublox.flags) with --report into out/hk_tst (docs/report.md);
#     skipped with a message when ../shared/data is absent.
# Needs a build (scripts/build.sh) and chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
mkdir -p docs/images
shoot() {  # shoot RUN_DIR PNG
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
    --disable-component-update --disable-sync --hide-scrollbars --user-data-dir="$profile" \
    --window-size=1280,"${REPORT_SCREENSHOT_HEIGHT:-1700}" --screenshot="$PWD/$2" \
    "file://$PWD/$1/report.html" > /dev/null 2>&1
  echo "$2 from $1/report.html"
}
./build/apps/skygraph_experiment --flagfile=config/experiments/busstop.flags --out=out/busstop --exclusion_sweep --report \
  --progress=off > /dev/null
shoot out/busstop docs/images/report_busstop.png
if [ -f ../shared/data/gnss/hk_tst_ublox_m8t_20190428/COM3_190428_124409.obs ]; then
  ./build/apps/skygraph_solve --flagfile=config/hk_tst_ublox.flags --out=out/hk_tst --report --progress=off > /dev/null
  shoot out/hk_tst docs/images/report_hk_tst.png
else
  echo "../shared/data absent: docs/images/report_hk_tst.png not made" >&2
fi
