// SPDX-License-Identifier: Apache-2.0
// The ECU program on the host, built with a header that `epclutch ecu-config` wrote
// (EPCLUTCH_ECU_CONFIG names it): it reads a simulate trace.csv, gives the ECU each sample's
// measurement and reference (the reference ahead as its preview, as in the simulation), and
// checks that its commands, its mode and its estimator's columns are those of the trace, bit for
// bit. Prints the first difference and exits 1 where one is; 0 where every sample agrees.
//   ecu_replay TRACE.csv
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "epclutch/io/csv.hpp"
#include EPCLUTCH_ECU_CONFIG

namespace {
namespace cfg = ::ecu_params;

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s TRACE.csv\n", argv[0]);
    return 2;
  }
  try {
    const epclutch::io::CsvTable t = epclutch::io::read_csv(argv[1]);
    const auto col = [&](const char* name) -> const std::vector<double>& { return t.columns[static_cast<std::size_t>(t.require(name))]; };
    const auto& time = col("t_s");
    const auto& ref = col("ref_m");
    const auto& y = col("y_meas_m");
    const int pa = t.index("p_a_meas_pa");
    const auto& u_supply = col("u_supply");
    const auto& u_exhaust = col("u_exhaust");
    const auto& mode = col("mode");
    const int u = t.index("u");

    cfg::Ecu<> ecu(cfg::kEstimator, cfg::kController, cfg::kSupervision, cfg::kInitialPosition);
    const char* names[epclutch::estimation::kMaxEstimatorColumns] = {};
    const int n_est = ecu.estimator().columns(names);
    std::vector<int> est(static_cast<std::size_t>(n_est));
    for (int i = 0; i < n_est; ++i) est[static_cast<std::size_t>(i)] = t.require(names[i]);
    double row[epclutch::estimation::kMaxEstimatorColumns] = {};

    const std::size_t n = t.rows();
    long compared = 0;
    for (std::size_t k = 0; k < n; ++k) {
      epclutch::Measurement m;
      m.t = time[k];
      m.y = y[k];
      if (pa >= 0) {
        m.has_pressure = true;
        m.p_a = t.columns[static_cast<std::size_t>(pa)][k];
      }
      // the ECU's stages (sim/ecu.hpp: step() is these four), the estimator's columns read
      // between estimate and decide, where the simulation records them
      const epclutch::ControlInput in = ecu.estimate(m, nullptr, ref[k], ref.data() + k, static_cast<int>(n - k));
      ecu.estimator().record(row);
      epclutch::ControlDecision d = ecu.decide(in);
      ecu.supervise(m, in, std::numeric_limits<double>::quiet_NaN(), d);
      const auto differs = [&](const char* what, double ours, double trace) {
        if (same(ours, trace)) return false;
        std::printf("sample %zu (t = %.17g s): %s is %.17g on the ECU, %.17g in the trace\n", k, time[k], what, ours, trace);
        return true;
      };
      if (differs("u_supply", d.duties.supply, u_supply[k]) || differs("u_exhaust", d.duties.exhaust, u_exhaust[k]) ||
          differs("mode", static_cast<double>(static_cast<int>(d.mode)), mode[k]) ||
          (u >= 0 && differs("u", static_cast<double>(d.u), t.columns[static_cast<std::size_t>(u)][k]))) {
        return 1;
      }
      for (int i = 0; i < n_est; ++i) {
        if (differs(names[i], row[i], t.columns[static_cast<std::size_t>(est[static_cast<std::size_t>(i)])][k])) return 1;
      }
      if (ecu.observe(m, d) != epclutch::Status::Ok) {
        std::printf("sample %zu: the estimator failed on the ECU\n", k);
        return 1;
      }
      ++compared;
    }
    std::printf("%s: %ld samples, the ECU's commands, mode and %d estimator columns the same as the trace's, bit for bit\n", cfg::kScenario,
                compared, n_est);
    return compared > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ecu_replay: %s\n", e.what());
    return 2;
  }
}
