// SPDX-License-Identifier: Apache-2.0
// Example 4: the switched controllers of Chapter 4 and the production PD-PWM on the same
// clutch sequence with full-state feedback: mean error, reach time, valve switches.
#include <cstdio>
#include <exception>
#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

int main() {
  using namespace epclutch;
  try {
    for (const char* name : {"thesis-ch4-local-pre-prototype", "thesis-ch4-global-pre-prototype",
                             "thesis-ch4-dual-mode-pre-prototype-relaxed", "thesis-ch4-pd-pwm"}) {
      const auto s = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/" + name + ".toml", {"reference.repeat=4"});
      const auto r = app::run_checked(s);
      const auto m = sim::run_metrics(s.config, r);
      std::printf("%-44s mean |e| %.3f mm, reach %.0f ms mean, %ld switches\n", name, 1e3 * m.mean_abs_position_error_m.value(),
                  1e3 * m.reach_time_mean_s.value(), m.input_switches);
    }
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
