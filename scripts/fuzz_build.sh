#!/usr/bin/env bash
# Builds the libFuzzer targets fuzz_<reader> (test/fuzz/, docs/robustness.md)
# with clang-14, AddressSanitizer and UndefinedBehaviorSanitizer.
# Usage: bash scripts/fuzz_build.sh [build-dir]   (default build-fuzz/)
# Needs the optional package group of scripts/install_deps.sh --fuzz
# (clang-14, libclang-rt-14-dev). Uses ccache when present.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-fuzz}
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  # ccache caches with precompiled headers (SKYGRAPH_PCH) only with these.
  export CCACHE_SLOPPINESS=${CCACHE_SLOPPINESS:-pch_defines,time_macros}
fi
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DSKYGRAPH_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}"
cmake --build "$build" -j"$(nproc)" --target fuzz_all
