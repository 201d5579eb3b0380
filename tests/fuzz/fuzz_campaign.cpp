// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the campaign file reader (parse, validate, read every configuration's base),
// then the sampler and the scenario of a few runs with their sampled values. A campaign or an
// io::InputError are the two allowed outcomes; anything else (another exception, a crash, a
// sanitizer report) is a finding. Relative bases resolve from scenarios/campaigns/.
#include <cstdint>
#include <string>

#include "epclutch/io/campaign.hpp"
#include "epclutch/io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = epclutch::io::read_campaign_text(text, EPCLUTCH_SCENARIOS_DIR "/campaigns/fuzz.toml");
    for (long run = 0; run < c.runs && run < 3; ++run) {
      const auto values = epclutch::sim::sample_run(c.vary, c.seed, run);
      for (int k = 0; k < static_cast<int>(c.configurations.size()) && k < 3; ++k) {
        try {
          (void)c.scenario(k, run, values);  // a sampled value the scenario refuses: an InputError
        } catch (const epclutch::io::InputError&) {
        }
      }
      (void)c.reproduce_command(0, run, values, "out");
    }
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
