#!/usr/bin/env bash
# Runs each fuzz target in turn for SECONDS_PER_TARGET (default 600) under nice, one at a
# time, on corpus/<target> (ignored by git), into which the seeds/<target> are copied first.
# Keyword dictionaries come from dicts/<target>.dict. A crash is saved to
# artifacts/<target>/ and the target is restarted for the time left.
# Build first:  RUSTC_BOOTSTRAP=1 cargo fuzz build -s none -a --target-dir "$FUZZ_TARGET_DIR"
# Logs: $LOG_DIR/<target>.log (stat::number_of_executed_units is the exec count).
set -u
cd "$(dirname "$0")"
SECS=${SECONDS_PER_TARGET:-600}
BIN=${FUZZ_TARGET_DIR:-target}/x86_64-unknown-linux-gnu/release
LOG_DIR=${LOG_DIR:-logs}
mkdir -p "$LOG_DIR"
for t in ${TARGETS:-ply pcd xyz obj stl las model_file trace}; do
  mkdir -p "corpus/$t" "artifacts/$t"
  # libFuzzer adds and replaces files in the corpus dirs it is given, so the hand-made seeds
  # are copied in, never passed directly.
  cp -n "seeds/$t"/* "corpus/$t"/
  start=$(date +%s)
  : > "$LOG_DIR/$t.log"
  echo "== $t start $(date -u +%FT%TZ) for ${SECS}s" >> "$LOG_DIR/$t.log"
  while :; do
    left=$(( SECS - ($(date +%s) - start) ))
    [ "$left" -le 5 ] && break
    nice -n 15 "$BIN/$t" "corpus/$t" -max_total_time="$left" -timeout=10 \
      -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
      -artifact_prefix="artifacts/$t/" -dict="dicts/$t.dict" >> "$LOG_DIR/$t.log" 2>&1
    rc=$?
    echo "== $t exit $rc at $(date -u +%FT%TZ)" >> "$LOG_DIR/$t.log"
    [ "$rc" -eq 0 ] && break
  done
  echo "== $t done $(date -u +%FT%TZ)" >> "$LOG_DIR/$t.log"
done
