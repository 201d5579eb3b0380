#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The fixed-length libFuzzer campaign: builds the fuzz preset (clang,
# ASan + UBSan) and runs each parser target for SECONDS (default 60) on a scratch copy of its
# seed corpus (tests/fuzz/corpus/<target>). A crash, a sanitizer report or an exception other
# than io::InputError stops the target and fails the script; the input that did it is left in
# build/fuzz/findings/<target>/ to become a regression input in the corpus.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
status=0
for t in scenario log_csv set options campaign tune; do
  work=build/fuzz/work/$t
  findings=build/fuzz/findings/$t
  rm -rf "$work" && mkdir -p "$work" "$findings"
  cp tests/fuzz/corpus/$t/* "$work/"
  dict=()
  if build/fuzz/tests/fuzz/fuzz_$t "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$findings/" -print_final_stats=1 > "build/fuzz/$t.log" 2>&1; then
    echo "fuzz $t: $(grep -E 'stat::number_of_executed_units' build/fuzz/$t.log | awk '{print $2}') inputs in ${seconds} s, no finding"
  else
    echo "fuzz $t: FINDING (see build/fuzz/$t.log and $findings)"
    tail -30 "build/fuzz/$t.log"
    status=1
  fi
done
exit $status
