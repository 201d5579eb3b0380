#!/usr/bin/env bash
# Cross-builds epclutch::core and the ECU step loop for a Cortex-M4F (preset cortex-m4; needs
# Debian's gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib, libnewlib-arm-none-eabi) and
# reports the flash the dual-mode controller and the full-order observer take: .text/.data of
# the step loop minus those of the same loop without them. Fails above 32 KiB.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset cortex-m4 >/dev/null
cmake --build --preset cortex-m4
base=build/cortex-m4/ecu/ecu_baseline.elf
arm-none-eabi-size build/cortex-m4/ecu/*.elf
read -r btext bdata _ < <(arm-none-eabi-size "$base" | awk 'NR == 2 {print $1, $2}')
status=0
for scalar in double float; do
  elf=build/cortex-m4/ecu/ecu_step_loop.elf
  [ "$scalar" = float ] && elf=build/cortex-m4/ecu/ecu_step_loop_float.elf
  read -r text data _ < <(arm-none-eabi-size "$elf" | awk 'NR == 2 {print $1, $2}')
  flash=$(( text + data - btext - bdata ))
  echo "ecu ($scalar): controller + observer step (construction from the presets included): .text $(( text - btext )) B, .data $(( data - bdata )) B, flash $flash B (target < 32768)"
  [ "$flash" -lt 32768 ] || status=1
done
exit $status
