#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Cross-builds epclutch::core and the ECU step loop for a Cortex-M4F (preset cortex-m4; needs
# Debian's gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib, libnewlib-arm-none-eabi) and
# reports the flash the full-order observer with the dual-mode controller (and with the predictive
# one; and the extended Kalman filter with each) takes: .text/.data of the step loop minus those of the same loop without them. Fails above
# 64 KiB.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset cortex-m4 >/dev/null
cmake --build --preset cortex-m4
base=build/cortex-m4/ecu/ecu_baseline.elf
arm-none-eabi-size build/cortex-m4/ecu/*.elf
read -r btext bdata _ < <(arm-none-eabi-size "$base" | awk 'NR == 2 {print $1, $2}')
status=0
# controller, scalar, elf, limit: every ECU step within 64 KiB of flash
for row in "dual-mode double ecu_step_loop 65536" "dual-mode float ecu_step_loop_float 65536" \
           "predictive double ecu_step_loop_predictive 65536" "predictive float ecu_step_loop_predictive_float 65536" \
           "dual-mode+ekf double ecu_step_loop_ekf 65536" "dual-mode+ekf float ecu_step_loop_ekf_float 65536" \
           "predictive+ekf float ecu_step_loop_predictive_ekf_float 65536" \
           "ecu-config(recommended,monitor) float ecu_step_loop_config_float 65536"; do
  read -r ctrl scalar name limit <<<"$row"
  elf=build/cortex-m4/ecu/$name.elf
  read -r text data bss _ < <(arm-none-eabi-size "$elf" | awk 'NR == 2 {print $1, $2, $3}')
  flash=$(( text + data - btext - bdata ))
  echo "ecu ($ctrl, $scalar): controller + observer step (its construction included): .text $(( text - btext )) B, .data $(( data - bdata )) B, flash $flash B (target < $limit), .bss $bss B"
  [ "$flash" -lt "$limit" ] || status=1
done
exit $status
