// Identification benchmarks (off-line load estimation, Appendix A).
//  - BM_FitSimulation/<seconds>: one simulation of the fit's model over a log (the cost evaluation).
//  - BM_FitSensitivities/<seconds>: the same with the Jacobian dy/dtheta (ceres::Jet), one per
//    Gauss-Newton iteration; counter jet_over_double in the text of docs/performance.md.
//  - BM_FitBallistic/<seconds>: the whole two-stage ballistic fit of theta from the Appendix A
//    ballistic start; the target is 150 s under 5 s. Counter iterations.

#include <benchmark/benchmark.h>

#include <map>

#include "epclutch/identification/load_fit.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

struct LogFixture {
  io::Scenario s;
  Log log;
};

const LogFixture& appendix_a_log(int seconds) {
  static std::map<int, LogFixture> cache;
  auto it = cache.find(seconds);
  if (it != cache.end()) return it->second;
  LogFixture f;
  f.s = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml",
                          {"simulation.duration_s=" + std::to_string(seconds)});
  const auto run = sim::simulate(f.s.config);
  f.log = app::log_from_columns(run.trace.names, run.trace.columns, "trace");
  return cache.emplace(seconds, std::move(f)).first->second;
}

void BM_FitSimulation(benchmark::State& state) {
  const auto& f = appendix_a_log(static_cast<int>(state.range(0)));
  std::vector<double> y, pa;
  for (auto _ : state) {
    identification::simulate_log(f.s.config.plant, f.s.config.valves, f.log, 1e-4, 1, f.s.config.plant.load.theta.data(), y, pa);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(f.log.t.size()) * 10.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FitSimulation)->Arg(20)->Arg(150)->Unit(benchmark::kMillisecond);

void BM_FitSensitivities(benchmark::State& state) {
  const auto& f = appendix_a_log(static_cast<int>(state.range(0)));
  std::vector<double> y, dy;
  for (auto _ : state) {
    identification::position_sensitivities(f.s.config.plant, f.s.config.valves, f.log, 1e-4, 1, f.s.config.plant.load.theta.data(), y, dy);
    benchmark::DoNotOptimize(dy.data());
  }
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(f.log.t.size()) * 10.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FitSensitivities)->Arg(20)->Arg(150)->Unit(benchmark::kMillisecond);

void BM_FitBallistic(benchmark::State& state) {
  const auto& f = appendix_a_log(static_cast<int>(state.range(0)));
  const auto settings = identification::default_settings(f.s.config.plant.load.basis);
  int iterations = 0;
  for (auto _ : state) {
    const auto r = identification::fit_load(f.s.config.plant, f.s.config.valves, f.log, settings);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.theta.data());
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_FitBallistic)->Arg(20)->Arg(150)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
