#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Instructions per ECU step (full-order observer update + dual-mode decision; with the argument
# `predictive`, + the predictive decision; `ekf` or `ukf`, that filter + the dual-mode decision),
# machine independent: callgrind totals of 1000 and 11000 steps, difference / 10000.
#   bash tools/callgrind_step.sh [predictive|ekf|ukf]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=build/release/bench/ecu_step_count
kind=${1:-dual-mode}
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" "$1" "$kind" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
a=$(count 1000)
b=$(count 11000)
echo "instructions per ECU step ($kind): $(( (b - a) / 10000 )) (callgrind, $exe; totals $a and $b)"
