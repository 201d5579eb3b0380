// SPDX-License-Identifier: Apache-2.0
// Identification benchmarks (off-line load estimation, Appendix A).
//  - BM_FitSimulation/<seconds>: one simulation of the fit's model over a log (the cost evaluation).
//  - BM_FitSensitivities/<seconds>: the same with the Jacobian dy/dtheta (ceres::Jet), one per
//    Gauss-Newton iteration; counter jet_over_double in the text of docs/performance.md.
//  - BM_FitBallistic/<seconds>: the whole two-stage ballistic fit of theta from the Appendix A
//    ballistic start; the target is 150 s under 5 s. Counter iterations.
//  - BM_FitModel/<seconds>: identify --fit of six keys of the model (the weights, friction,
//    damping, the exhaust conductance) and the sensor offset of a worn clutch from the nominal
//    model, both stages; the target is 150 s under 30 s on this machine. Counters iterations and
//    the largest relative error of the six.
//  - BM_IntervalCoverage: ten worn clutches (friction, damping, the exhaust conductance and the
//    load each 10-35 % off the nominal, up or down, drawn with a fixed seed), 30 s and 60 s logs each, the
//    six keys and the offset fitted from the nominal model: counters the share of (clutch, key)
//    whose 95 % interval (value +- 1.96 standard errors) covers the truth, the clutches whose
//    every interval does, and the largest relative error.

#include <benchmark/benchmark.h>

#include <fmt/core.h>

#include <cstdlib>
#include <map>
#include <random>

#include "epclutch/identification/load_fit.hpp"
#include "epclutch/identification/model_fit.hpp"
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

void BM_FitModel(benchmark::State& state) {
  const int seconds = static_cast<int>(state.range(0));
  const auto nominal = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml",
                                          {"simulation.duration_s=" + std::to_string(seconds)});
  const auto worn = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml",
                                       {"simulation.duration_s=" + std::to_string(seconds), "plant.coulomb_friction_n=254", "plant.viscous_damping=4350",
                                        "plant.conductance_exhaust=2.568e-8", "plant.theta=[1079275.0,-66895.5,44953.5]"});
  const auto run = sim::simulate(worn.config);
  const std::vector<Log> logs = {app::log_from_columns(run.trace.names, run.trace.columns, "trace")};
  identification::ModelFitSettings s;
  for (const char* k : {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n", "plant.viscous_damping", "plant.conductance_exhaust",
                        "sensor.offset_m"}) {
    s.parameters.push_back(identification::default_parameter(nominal.config.plant, k));
  }
  s.threads = 2;
  int iterations = 0;
  double worst = 0.0;
  for (auto _ : state) {
    const auto r = identification::fit_model(nominal.config.plant, nominal.config.valves, logs, s);
    iterations = r.iterations;
    worst = 0.0;
    for (const auto& p : r.parameters) {
      if (p.key == "sensor.offset_m") continue;
      const double want = identification::model_value(worn.config.plant, p.key);
      worst = std::max(worst, std::abs(p.value - want) / std::abs(want));
    }
  }
  state.counters["iterations"] = iterations;
  state.counters["worst_relative_error"] = worst;
}
BENCHMARK(BM_FitModel)->Arg(150)->Unit(benchmark::kSecond)->Iterations(1);

void BM_IntervalCoverage(benchmark::State& state) {
  const std::string scenario = std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml";
  const std::string duration = "simulation.duration_s=" + std::to_string(state.range(0));
  const auto nominal = app::load_scenario(scenario, {duration});
  const auto& p0 = nominal.config.plant;
  const std::vector<std::string> keys = {"plant.theta_1", "plant.theta_2", "plant.theta_3", "plant.coulomb_friction_n", "plant.viscous_damping",
                                         "plant.conductance_exhaust", "sensor.offset_m"};
  double covered = 0.0, pairs = 0.0, all_covered = 0.0, worst = 0.0;
  std::map<std::string, int> clutches_covered;  // per key
  for (auto _ : state) {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> size(0.10, 0.35);
    std::bernoulli_distribution up(0.5);
    auto factor = [&] { return 1.0 + (up(rng) ? 1.0 : -1.0) * size(rng); };
    for (int clutch = 0; clutch < 10; ++clutch) {
      const double ff = factor(), fd = factor(), fc = factor(), fl = factor();
      auto num = [](double v) { return fmt::format("{}", v); };
      const auto worn = app::load_scenario(scenario, {duration, "simulation.seed=" + std::to_string(clutch + 1),
                                                      "plant.coulomb_friction_n=" + num(ff * p0.friction.coulomb), "plant.viscous_damping=" + num(fd * p0.friction.viscous),
                                                      "plant.conductance_exhaust=" + num(fc * p0.flow.conductance_exhaust),
                                                      "plant.theta=[" + num(fl * p0.load.theta[0]) + "," + num(fl * p0.load.theta[1]) + "," + num(fl * p0.load.theta[2]) + "]"});
      const auto run = sim::simulate(worn.config);
      const std::vector<Log> logs = {app::log_from_columns(run.trace.names, run.trace.columns, "trace")};
      identification::ModelFitSettings s;
      for (const auto& k : keys) s.parameters.push_back(identification::default_parameter(p0, k));
      const auto r = identification::fit_model(p0, nominal.config.valves, logs, s);
      bool every = true;
      for (const auto& p : r.parameters) {
        const double want = p.key == "sensor.offset_m" ? worn.config.sensors.position_noise_mean : identification::model_value(worn.config.plant, p.key);
        const bool in = std::abs(p.value - want) <= 1.96 * p.std_error;
        covered += in ? 1.0 : 0.0;
        pairs += 1.0;
        clutches_covered[p.key] += in ? 1 : 0;
        every = every && in;
        if (p.key != "sensor.offset_m") worst = std::max(worst, std::abs(p.value - want) / std::abs(want));
        if (std::getenv("EPCLUTCH_BENCH_VERBOSE") != nullptr) fmt::print(stderr, "clutch {} {} {:.4g} truth {:.4g} +- {:.2g} {}\n", clutch, p.key, p.value, want, p.std_error, in ? "" : "MISS");
      }
      all_covered += every ? 1.0 : 0.0;
    }
  }
  state.counters["key_coverage"] = covered / pairs;
  state.counters["clutches_all_covered"] = all_covered;
  int least = 10;
  for (const auto& [key, n] : clutches_covered) least = std::min(least, n);
  state.counters["least_clutches_covered_per_key"] = least;
  state.counters["worst_relative_error"] = worst;
}
BENCHMARK(BM_IntervalCoverage)->Arg(30)->Arg(60)->Arg(150)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
