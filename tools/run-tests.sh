#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Sets up, builds and runs every test: the release build (unit, property and CLI acceptance
# tests) and the unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
jobs=$(nproc)
cmake --preset release
cmake --build --preset release -j "$jobs"
ctest --preset release
# the real-time core for a Cortex-M4F, where the cross toolchain is installed (it is not part of
# the default setup: about 2.4 GB; apt-get install gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib)
if command -v arm-none-eabi-g++ >/dev/null 2>&1; then
  bash tools/ecu-size.sh
else
  echo "run-tests: arm-none-eabi-g++ not installed: the Cortex-M4 cross build is skipped"
fi
# the libFuzzer campaign of the parsers, 35 s per target (clang from Debian)
if [ "${EPCLUTCH_SKIP_FUZZ:-0}" != "1" ]; then
  bash tools/fuzz.sh "${EPCLUTCH_FUZZ_SECONDS:-35}"
fi
if [ "${EPCLUTCH_SKIP_ASAN:-0}" != "1" ]; then
  cmake --preset asan
  cmake --build --preset asan -j "$jobs"
  ctest --preset asan
fi
