// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: --set KEY=VALUE overrides, one per input line, applied to the main scenario.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"

namespace {
const char* kBase = R"(
[plant]
preset = "thesis-ch6"
[observer]
kind = "full-order"
theta0 = [3.0, 6.0]
d0 = 2500.0
[controller]
kind = "dual-mode"
preset = "pre-prototype"
load_basis = "thesis-ch3"
epsilon = 1.2e-6
[reference]
kind = "clutch-sequence"
repeat = 2
)";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) sets.push_back(line);
  try {
    const auto s = epclutch::io::read_scenario_text(kBase, "fuzz-base.toml", sets);
    (void)s;
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
