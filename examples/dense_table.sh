#!/usr/bin/env bash
# The real-scan table on the dense scans: every real scan that is not a 2k subsample (the full
# YCB surfaces of 50 000 points, the one-view YCB scans of 6 000–32 000 and the sensor captures
# of 4 900–16 000), fitted and scored by ../shared/tools/real_table.py as the 2k table is (YCB
# scans against the object's full true surface).
#
# Usage: bash examples/dense_table.sh BLENDFIT_BINARY [--out rows.jsonl] [-- FIT FLAGS...]
# e.g.   bash examples/dense_table.sh target/release/blendfit --out dense.jsonl -- --model se+se
#
# real_table.py fits the files named `*_2k.ply` in a folder; this script links each dense scan
# into a temporary folder under such a name (`ycb_X_full_50k.ply` as `ycb_X_full_2k.ply`, so
# that the truth is found as before), and removes the folder afterwards.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
real="${BLENDFIT_REAL:-$here/../../shared/data/real}"
bin="$(realpath "$1")"; shift
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
for f in "$real"/*.ply; do
  b="$(basename "$f" .ply)"
  case "$b" in
    *_2k) ;;
    *_full_50k) ln -s "$f" "$tmp/$b.ply"; ln -s "$f" "$tmp/${b%_50k}_2k.ply" ;;
    *) ln -s "$f" "$tmp/${b}_2k.ply" ;;
  esac
done
python3 "$real/../../tools/real_table.py" "$bin" --data "$tmp" "$@"
