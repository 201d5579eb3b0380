#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The tuning of the PD-PWM baseline (scenarios/thesis-ch4-pd-pwm.toml): a grid over k_p and
# k_d on the same two clutch sequences, seed 1; the choice is the lowest mean absolute position
# error among the settings where every step settles, preferring moderate gains (noise).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/epclutch
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%6s %5s %12s %10s %10s %9s\n" kp kd mean_abs_mm settle_ms unsettled switches
for kp in 250 500 1000 2000 4000; do
  for kd in 0 3 10 30; do
    "$bin" simulate scenarios/thesis-ch4-pd-pwm.toml --out "$tmp/r" --force --quiet --set controller.kp=$kp --set controller.kd=$kd
    /usr/bin/python3 - "$tmp/r/metrics.json" "$kp" "$kd" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print("%6s %5s %12.4f %10.1f %10d %9d" % (sys.argv[2], sys.argv[3], 1e3 * m["mean_abs_position_error_m"],
      1e3 * m.get("settle_time_mean_s", float("nan")), m["unsettled_steps"], m["input_switches"]))
PY
  done
done
