#!/bin/sh
# Regenerates the pictures in docs/ (shown in README.md, "Pictures") with the blendfit CLI.
# Usage: docs/make-pictures.sh [REAL_SCAN.ply]   (from the repository root; builds the release binary)
# The real scan defaults to the YCB tomato soup can of the shared data set; it is read, not copied.
set -eu
REAL=${1:-../shared/data/real/ycb_005_tomato_soup_can_full_2k.ply}
cargo build --release --quiet
B=${CARGO_TARGET_DIR:-target}/release/blendfit
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
# the demo: bullet (sphere + cylinder), 2000 points, 0.5 % noise
$B demo -o "$W/demo" > /dev/null
$B render "$W/demo/fit.json" --points "$W/demo/scan.ply" --views 3 --size 360x300 -o docs/demo-bullet.png --force
$B plot "$W/demo/fit.json" -o docs/demo-alpha.png --force
# the paper's torus experiment: the sequence of its stages (Figs. 7-9 style)
$B experiments -o "$W/exp" --real "$W/none" > /dev/null
$B render "$W/exp/torus.json" --points "$W/exp/torus.ply" --trace "$W/exp/torus.trace.jsonl" --size 260x220 -o docs/torus-stages.png --force
# one real scan, --model auto
if [ -f "$REAL" ]; then
  $B fit "$REAL" --model auto --save "$W/real.json" --quiet
  $B render "$W/real.json" --points "$REAL" --views 3 --size 360x300 -o docs/real-scan.png --force
else
  echo "skipped docs/real-scan.png: $REAL not found" >&2
fi
ls -l docs/*.png
