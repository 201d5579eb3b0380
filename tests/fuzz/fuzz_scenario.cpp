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
  // epsilon = "auto" (also the default of a dual-mode controller) runs the attraction analysis,
  // about a second, 17 s under ASan: out of scope for fuzzing, it is validated before it
  if (text.find("auto") != std::string::npos) return 0;
  if (text.find("dual-mode") != std::string::npos && text.find("epsilon") == std::string::npos) return 0;
  try {
    const auto s = epclutch::io::parse_scenario(text, "fuzz.toml");
    (void)s;
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
