// SPDX-License-Identifier: Apache-2.0
// Example 3: fit the clutch load weights (Appendix A) to a log by ballistic and partitioned
// simulation and print them. Usage: 03_fit_the_load LOG.csv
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
    for (int n : {1, 8}) {
      app::IdentifyOptions o;
      o.method = n == 1 ? "ballistic" : "partitioned";
      o.partitions = n == 1 ? 0 : n;
      const auto r = app::identify_log(log, argv[1], o);
      std::printf("%-11s N = %d: theta = [%.5g, %.5g, %.5g], position rms %.4f mm, %d iterations, %.2f s\n", o.method.c_str(), n,
                  r.fit.theta[0], r.fit.theta[1], r.fit.theta[2], 1e3 * r.fit.position_rms, r.fit.iterations, r.fit.wall_time);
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
