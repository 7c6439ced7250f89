#!/usr/bin/env bash
# Issue 20's time bound: each real 2k scan fitted with the default (one part) and with
# `--parts auto` by the same binary, one after the other, and the ratio of the fits' own
# `seconds` (the `--json` field). Run it on a quiet machine: the ratio is what it measures.
#
# Usage: bash examples/parts_time.sh BLENDFIT_BINARY
# Prints per scan: one-part seconds, parts kept, object seconds, ratio; then the means.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
real="${BLENDFIT_REAL:-$here/../../shared/data/real}"
bin="$(realpath "$1")"
shopt -s nullglob
scans=("$real"/*_2k.ply)
if [ ${#scans[@]} -eq 0 ]; then echo "no *_2k.ply scans in $real" >&2; exit 1; fi
seconds() { python3 -c "import json,sys; d=json.load(sys.stdin); print(d['seconds'], d.get('object', {}).get('parts', 1))"; }
for f in "${scans[@]}"; do
  read -r one _ < <("$bin" fit "$f" --json 2>/dev/null | seconds)
  read -r obj parts < <("$bin" fit "$f" --parts auto --json 2>/dev/null | seconds)
  echo "$(basename "$f" _2k.ply) $one $parts $obj"
done | awk '{r = $4 / $2; printf "%-46s %6.2f s  %d part(s) %6.2f s  %5.2fx\n", $1, $2, $3, $4, r
            s1 += $2; s2 += $4; if (r > worst) worst = r
            if ($3 > 1) { m1 += $2; m2 += $4; n++ } }
     END { printf "mean %.2f -> %.2f s (%.2fx), worst %.2fx", s1 / NR, s2 / NR, s2 / s1, worst
           if (n) printf "; the %d scans kept as several parts %.2f -> %.2f s (%.2fx)", n, m1 / n, m2 / n, m2 / m1
           printf "\n" }'
