// SPDX-License-Identifier: Apache-2.0
// Example 1: run the main job (observer-based dual-mode control, Chapter 6) and print its
// headline metrics. Usage: 01_simulate_main_job [SCENARIO.toml]
#include <cstdio>
#include <exception>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

int main(int argc, char** argv) {
  using namespace epclutch;
  const char* path = argc > 1 ? argv[1] : EPCLUTCH_SOURCE_DIR "/scenarios/thesis-ch6-observer-dual-mode.toml";
  try {
    const io::Scenario s = app::load_scenario(path);
    const sim::SimulationResult r = app::run_checked(s);
    const sim::RunMetrics m = sim::run_metrics(s.config, r);
    std::printf("%s: %zu samples\n", path, r.trace.rows());
    std::printf("  mean |y - ref|        %.4f mm (floor ratio %.2f)\n", 1e3 * m.mean_abs_position_error_m.value(), m.floor_ratio.value());
    std::printf("  pressure estimate     %.2f kPa mean error\n", 1e-3 * m.mean_abs_pressure_error_pa.value());
    std::printf("  real-time factor      %.0f\n", m.realtime_factor);
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
