#!/usr/bin/env bash
# Runs every fuzz target in turn: 10 minutes or 10^6 executions, whichever first.
# Logs go to fuzz/logs/<target>.log (not committed); numbers in docs/reliability.md.
set -uo pipefail
cd "$(dirname "$0")"
mkdir -p logs
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(import_json import_obj import_treeqsm import_mtg scene)
for t in "${targets[@]}"; do
  start=$(date +%s)
  cargo +nightly fuzz run "$t" -- -runs=1000000 -max_total_time=600 -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 >"logs/$t.log" 2>&1
  rc=$?
  echo "$t rc=$rc wall=$(( $(date +%s) - start ))s corpus=$(ls corpus/$t | wc -l)" | tee -a logs/summary.txt
done
