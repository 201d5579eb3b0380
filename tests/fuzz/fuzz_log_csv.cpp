// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the CSV reader, the LOG.csv validation and its plausibility (observe, identify).
#include <cstdint>
#include <string>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto t = epclutch::io::parse_csv(text, "fuzz.csv");
    const auto log = epclutch::io::log_from_csv(t);
    const epclutch::plant::PlantParams model{};
    epclutch::io::check_log_plausible(log, "fuzz.csv", &model);
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
