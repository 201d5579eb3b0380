// SPDX-License-Identifier: Apache-2.0
// Plant benchmarks.
//  - BM_PlantEulerStep: one explicit Euler step of the 5-state plant (thesis-ch6: two-spline
//    load, normalized LuGre) including the valve driver's transport delays.
//  - BM_BareEulerLoop: the same equations written out by hand in one loop (no structs, no
//    dispatch, constant delays by index), the floor the library is measured against.
//  - BM_EulerStepRatio: both timed alternately in one benchmark; counter `ratio` = library / bare.
//  - BM_Replay150s: `epclutch replay` of 150 s of commands at 0.1 ms without file I/O (the
//    simulation loop plus formatting the trace CSV into memory); counter `realtime_factor`.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <sstream>

#include "epclutch/io/output.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"
#include "epclutch/plant/valves.hpp"
#include "epclutch/sim/simulation.hpp"

using namespace epclutch;

namespace {

// A command pattern that keeps the plant moving: 25 ms supply, 40 ms hold, 20 ms exhaust, ...
ValveCommand pattern(long step) {
  const long k = step % 1000;  // 100 ms cycle at 0.1 ms
  if (k < 250) return {1.0, 0.0};
  if (k < 650) return {0.0, 0.0};
  if (k < 850) return {0.0, 1.0};
  return {0.0, 0.0};
}

struct LibraryLoop {
  plant::Plant plant;
  plant::ValveDriver driver;
  long k = 0;
  LibraryLoop() : plant(*plant::plant_preset("thesis-ch6"), {plant::Integrator::Euler, 1e-4, {}}), driver(plant::ValveSetParams{}) {}
  void step() {
    const double t = static_cast<double>(k) * 1e-4;
    if (k % 10 == 0) driver.command(t, pattern(k));
    benchmark::DoNotOptimize(plant.step(driver.applied(t, 0.5e-4)));
    ++k;
  }
};

// The same model written out by hand, Table 6.1 constants, delays 20 / 35 steps.
struct BareLoop {
  double y = 0, v = 0, pa = 1e5, pb = 1e5, z = 0;
  double us_hist[64] = {}, ue_hist[64] = {};
  long k = 0;
  // Ch. 3 spline coefficients (knots 0, 0.5, 8 mm), theta = [3, 6]
  static constexpr double t2 = 0.5e-3, t3 = 8e-3;
  static constexpr double a1 = -400.0 / (t2 * t2), b1 = 800.0 / t2;
  static constexpr double a2 = -1e5 / (2 * (t3 - t2));
  void step() {
    constexpr double dt = 1e-4, M = 10, AA = 12.3e-3, AB = 11.848e-3, A0 = 4.52e-4, P0 = 1e5, PS = 9.5e5;
    constexpr double RT = 288.0 * 293.0, VA0 = 0.148e-3, VB0 = 0.012, D = 2500, Kz = 1e6, F = 200, rho = 1.185;
    constexpr double Cs = 17e-9, Ce = 32.5e-9, Cr = 5e-8, R0 = 0.07, R1 = 0.93;
    const ValveCommand c = pattern(k - k % 10);
    us_hist[k & 63] = c.supply;
    ue_hist[k & 63] = c.exhaust;
    const double us = k >= 20 ? us_hist[(k - 20) & 63] : 0.0;
    const double ue = k >= 35 ? ue_hist[(k - 35) & 63] : 0.0;
    const double os = std::clamp((us - R0) / (R1 - R0), 0.0, 1.0);
    const double oe = std::clamp((ue - R0) / (R1 - R0), 0.0, 1.0);
    double phi1, phi2;
    if (y < 0) {
      phi1 = phi2 = 0;
    } else if (y < t2) {
      phi1 = a1 * y * y + b1 * y;
      phi2 = 1e5 * y;
    } else if (y < t3) {
      phi1 = 400;
      const double s = y - t2;
      phi2 = 1e5 * t2 + 1e5 * s + a2 * s * s;
    } else {
      phi1 = 400;
      const double s = t3 - t2;
      phi2 = 1e5 * t2 + 1e5 * s + a2 * s * s;
    }
    const double fl = 3 * phi1 + 6 * phi2;
    const double zdot = Kz / F * (v - std::abs(v) * z);
    const double ff = F * z + D * v;
    const double ra = pa / PS, rae = P0 / pa;
    const double ws = os > 0 && ra < 1 ? rho * Cs * std::sqrt(1 - ra * ra) * PS : 0.0;
    const double we = oe > 0 && rae < 1 ? rho * Ce * std::sqrt(1 - rae * rae) * pa : 0.0;
    const double wv = ws * os - we * oe;
    const double rb = pb / P0, rbo = P0 / pb;
    const double wr = (rb < 1 ? rho * Cr * std::sqrt(1 - rb * rb) * P0 : 0.0) - (rbo < 1 ? rho * Cr * std::sqrt(1 - rbo * rbo) * pb : 0.0);
    const double va = VA0 + AA * y, vb = VB0 - AB * y;
    const double dv = (AA * pa - AB * pb - A0 * P0 - fl - ff) / M;
    const double dpa = (-AA * v * pa + RT * wv) / va;
    const double dpb = (AB * v * pb + RT * wr) / vb;
    y += dt * v;
    v += dt * dv;
    pa += dt * dpa;
    pb += dt * dpb;
    z += dt * zdot;
    if (y <= 0) {
      y = 0;
      if (v < 0) v = 0;
    } else if (y >= 0.025) {
      y = 0.025;
      if (v > 0) v = 0;
    }
    ++k;
  }
};

void BM_PlantEulerStep(benchmark::State& state) {
  LibraryLoop loop;
  for (auto _ : state) loop.step();
  benchmark::DoNotOptimize(loop.plant.state().y);
}
BENCHMARK(BM_PlantEulerStep);

void BM_BareEulerLoop(benchmark::State& state) {
  BareLoop loop;
  for (auto _ : state) {
    loop.step();
    benchmark::DoNotOptimize(loop.y);
  }
}
BENCHMARK(BM_BareEulerLoop);

void BM_EulerStepRatio(benchmark::State& state) {
  LibraryLoop lib;
  BareLoop bare;
  double t_lib = 0, t_bare = 0;
  constexpr int kBatch = 20000;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kBatch; ++i) lib.step();
    auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < kBatch; ++i) {
      bare.step();
      benchmark::DoNotOptimize(bare.y);
    }
    auto t2 = std::chrono::steady_clock::now();
    t_lib += std::chrono::duration<double>(t1 - t0).count();
    t_bare += std::chrono::duration<double>(t2 - t1).count();
  }
  const double steps = static_cast<double>(state.iterations()) * kBatch;
  state.counters["library_ns"] = 1e9 * t_lib / steps;
  state.counters["bare_ns"] = 1e9 * t_bare / steps;
  state.counters["ratio"] = t_lib / t_bare;
}
BENCHMARK(BM_EulerStepRatio)->Unit(benchmark::kMillisecond);

void BM_Replay150s(benchmark::State& state) {
  sim::SimulationConfig c;
  c.plant = *plant::plant_preset("thesis-ch6");
  control::OpenLoopParams ol;
  ol.commands.period = 1e-4;
  const long n = 1500000;
  ol.commands.times.resize(static_cast<std::size_t>(n));
  ol.commands.duties.resize(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    ol.commands.times[static_cast<std::size_t>(k)] = static_cast<double>(k) * 1e-4;
    ol.commands.duties[static_cast<std::size_t>(k)] = pattern(k);
  }
  c.duration = ol.commands.end();
  c.controller = std::move(ol);
  double wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = sim::simulate(c);
    std::ostringstream out;
    io::write_trace_csv(out, r.trace);
    benchmark::DoNotOptimize(out.tellp());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.counters["loop_realtime_factor"] = c.duration / r.wall_time;
  }
  state.counters["realtime_factor"] = c.duration * static_cast<double>(state.iterations()) / wall;
}
BENCHMARK(BM_Replay150s)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
