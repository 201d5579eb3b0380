// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the CSV reader, the LOG.csv validation and its plausibility (observe, identify).
#include <cstdint>
#include <string>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // strict (a CSV of the project) and as a log (unusable signals skipped), mapped and scaled
  for (const bool as_log : {false, true}) {
    try {
      auto t = epclutch::io::parse_csv(text, "fuzz.csv", as_log);
      if (as_log) {
        const auto o = epclutch::io::parse_log_options({"t_s=a,y_m=\"b,c\""}, {"y_m=1e-3"}, {"p_a_pa=5"}, {"p_a_pa"});
        if (t.index("a") >= 0) epclutch::io::apply_log_options(t, o);
      }
      const auto log = epclutch::io::log_from_csv(t);
      const epclutch::plant::PlantParams model{};
      epclutch::io::check_log_plausible(log, "fuzz.csv", &model);
    } catch (const epclutch::io::InputError&) {
    }
  }
  return 0;
}
