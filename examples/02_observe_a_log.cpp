// SPDX-License-Identifier: Apache-2.0
// Example 2: run the full-order adaptive observer over a log (a LOG.csv or a simulate trace)
// from a poor start and print its pressure error over the last 10 s.
// Usage: 02_observe_a_log LOG.csv
#include <cstdio>
#include <exception>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

int main(int argc, char** argv) {
  using namespace epclutch;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s LOG.csv\n", argv[0]);
    return 2;
  }
  try {
    const Log log = io::read_log(argv[1]);
    const double end = log.t.back();
    const auto o = app::observe_log(log, argv[1], "full-order", {"observer.theta0=[10,10]", "observer.d0=50"}, end - 10.0, end);
    std::printf("%s: full-order observer, pressure error over the last 10 s: mean %.2f kPa, max %.2f kPa\n", argv[1],
                1e-3 * o.metrics.mean_abs_pressure_error_pa.value(), 1e-3 * o.metrics.max_abs_pressure_error_pa.value());
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
