#!/usr/bin/env bash
# Runs every parser fuzz target for SECONDS each (default 60), seeded with the files in
# tests/data/good and tests/data/bad. Needs a nightly toolchain and cargo-fuzz
# (`cargo install cargo-fuzz`). Findings land in fuzz/artifacts/<target>/; keep each
# one as a regression file in tests/data/bad/ with its expected error.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
declare -A exts=([obj]="obj" [off]="off" [ply]="ply" [stl]="stl" [gltf]="gltf glb")
for t in obj off ply stl gltf; do
  mkdir -p "fuzz/corpus/$t"
  for e in ${exts[$t]}; do
    cp -n tests/data/good/*."$e" tests/data/bad/*."$e" "fuzz/corpus/$t/" 2>/dev/null || true
  done
  echo "== fuzz $t for ${secs}s"
  cargo +nightly fuzz run "$t" "fuzz/corpus/$t" -- -max_total_time="$secs" -max_len=65536 -rss_limit_mb=2048 2>&1 |
    grep -E "^#[0-9]+ +(DONE|pulse)|ERROR|panicked|SUMMARY|Done" | tail -3
done
