// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the scenario TOML loader (parse + validate, no run). A valid scenario or an
// io::InputError are the two allowed outcomes; anything else (another exception, a crash, a
// sanitizer report) is a finding.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // the reader alone (io): the checks that need dynamics (the plant-step probe, the attraction
  // analysis of epsilon = "auto", about a second) are the application floor's, not a parser's
  try {
    const auto s = epclutch::io::read_scenario_text(text, "fuzz.toml");
    (void)s;
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
