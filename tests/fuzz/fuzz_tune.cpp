// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the tune file reader (parse, validate the objectives, senses, method,
// parameters and constraints), then what a tuning computes from the file alone: each parameter's
// value across its search space, each constraint's violation, the fingerprint. A tune spec or an
// io::InputError are the two allowed outcomes; anything else (another exception, a crash, a
// sanitizer report) is a finding. The campaign it names is not read (relative to scenarios/tuning/).
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/tune.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto t = epclutch::io::read_tune_text(text, EPCLUTCH_SCENARIOS_DIR "/tuning/fuzz.toml", {"budget=8", "controller.kp=1000"});
    for (const auto& p : t.parameters) {
      for (const double u : {0.0, 1e-300, 0.25, 0.5, 0.999999, 1.0, -1.0, 2.0, std::nan("")}) {
        const std::string kv = p.value_at(u);
        if (kv.rfind(p.key + "=", 0) != 0) __builtin_trap();  // KEY=VALUE of that key, always
      }
    }
    for (const auto& c : t.constraints) {
      for (const double v : {0.0, c.bound, -1e300, 1e300, std::numeric_limits<double>::infinity(), std::nan("")}) {
        if (!(c.violation(v) >= 0.0)) __builtin_trap();  // never negative, never NaN
      }
      (void)c.text();
    }
    if (t.objectives.empty() || t.parameters.empty()) __builtin_trap();  // both required
    (void)t.fingerprint();
  } catch (const epclutch::io::InputError&) {
  }
  return 0;
}
