// SPDX-License-Identifier: Apache-2.0
// Valve delays, the opening restriction and wear counters; seeded sensor noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "epclutch/plant/sensors.hpp"
#include "epclutch/plant/valves.hpp"

using namespace epclutch;
using namespace epclutch::plant;

TEST(Valves, TransportDelaysPerValve) {
  ValveDriver d({2e-3, 3.5e-3, 0.0});
  const double dt = 1e-4, tol = 0.5 * dt;
  ASSERT_EQ(d.command(0.0, {1.0, 1.0}), Status::Ok);
  double supply_on = -1, exhaust_on = -1;
  for (int j = 0; j < 100; ++j) {
    const double t = j * dt;
    const auto a = d.applied(t, tol);
    if (a.supply > 0 && supply_on < 0) supply_on = t;
    if (a.exhaust > 0 && exhaust_on < 0) exhaust_on = t;
  }
  EXPECT_NEAR(supply_on, 2e-3, 1e-12);
  EXPECT_NEAR(exhaust_on, 3.5e-3, 1e-12);
}

TEST(Valves, NoDelayActsAtOnce) {
  ValveDriver d({0.0, 0.0, 0.0});
  d.command(0.0, {0.3, 0.0});
  EXPECT_EQ(d.applied(0.0, 0.0).supply, 0.3);
}

TEST(Valves, CountsSwitchesAndOpenings) {
  ValveDriver d({0.0, 0.0, 0.0});
  const int u[] = {0, 1, 1, 0, -1, -1, 1, 0, 0, 1};
  for (int k = 0; k < 10; ++k) d.command(k * 1e-3, ValveCommand::from_switched(u[k]));
  EXPECT_EQ(d.input_switches(), 6);   // 0>1, 1>0, 0>-1, -1>1, 1>0, 0>1
  EXPECT_EQ(d.valve_openings(), 4);   // supply 3 times, exhaust once
}

TEST(Valves, MinimumIntervalBetweenOpenings) {
  ValveDriver d({0.0, 0.0, 20e-3});
  // open for 2 ms every 5 ms: an opening within 20 ms of the last one is held back
  for (int k = 0; k < 100; ++k) {
    const bool want = (k % 5) < 2;
    d.command(k * 1e-3, {want ? 1.0 : 0.0, 0.0});
    if (k == 5 || k == 15) {
      EXPECT_EQ(d.commanded().supply, 0.0) << k;
    }
    if (k == 20) {
      EXPECT_EQ(d.commanded().supply, 1.0);
    }
  }
  EXPECT_EQ(d.valve_openings(), 5);  // at 0, 20, 40, 60, 80 ms
}

TEST(Sensors, SameSeedSameSamplesBitForBit) {
  SensorParams p;
  p.pressure = true;
  Sensors a(p, 42), b(p, 42), c(p, 43);
  bool differs = false;
  for (int i = 0; i < 10000; ++i) {
    const double ya = a.position(1e-3), yb = b.position(1e-3), yc = c.position(1e-3);
    ASSERT_EQ(ya, yb);
    ASSERT_EQ(a.pressure(2e5), b.pressure(2e5));
    c.pressure(2e5);
    differs = differs || ya != yc;
  }
  EXPECT_TRUE(differs);
}

namespace {
struct Moments {
  double mean, var, lag1;
};
Moments moments(Sensors& s, int n) {
  std::vector<double> e(static_cast<std::size_t>(n));
  for (auto& v : e) v = s.position(0.0);
  double m = 0;
  for (double v : e) m += v;
  m /= n;
  double var = 0, cov = 0;
  for (int i = 0; i < n; ++i) {
    var += (e[static_cast<std::size_t>(i)] - m) * (e[static_cast<std::size_t>(i)] - m);
    if (i > 0) cov += (e[static_cast<std::size_t>(i)] - m) * (e[static_cast<std::size_t>(i - 1)] - m);
  }
  return {m, var / n, cov / var};
}
}  // namespace

TEST(Sensors, WhiteNoiseHasTheProductionMoments) {
  SensorParams p;  // 2.2.4: mean -0.0183 mm, variance 9.72e-3 mm^2
  Sensors s(p, 7);
  const int n = 400000;
  const Moments m = moments(s, n);
  const double sd = std::sqrt(9.72e-9);
  EXPECT_NEAR(m.mean, -0.0183e-3, 5 * sd / std::sqrt(n));
  EXPECT_NEAR(m.var, 9.72e-9, 5 * 9.72e-9 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m.lag1, 0.0, 5 / std::sqrt(n));
}

TEST(Sensors, ColouredNoiseKeepsVarianceAndHasItsCorrelation) {
  SensorParams p;
  p.position_noise_correlation = 10e-3;
  Sensors s(p, 9);
  const Moments m = moments(s, 2000000);
  EXPECT_NEAR(m.var, 9.72e-9, 0.05 * 9.72e-9);
  EXPECT_NEAR(m.lag1, std::exp(-1e-3 / 10e-3), 0.01);
}

// Independent noise streams: every (seed, stream) pair starts its own generator. With the former
// XOR seeding (seed ^ 0x5eed0001 / 0x5eed0002) seed 0's position noise was seed 3's pressure
// noise, sample for sample; a Monte Carlo campaign over seeds would have reused noise unknowingly.
TEST(Sensors, NoTwoSeedStreamPairsShareNoise) {
  std::vector<std::vector<std::uint64_t>> heads;
  for (std::uint64_t seed = 0; seed < 64; ++seed) {
    for (auto stream : {NoiseStream::Position, NoiseStream::Pressure, NoiseStream::FaultPosition}) {
      Rng r(seed, static_cast<std::uint64_t>(stream));
      std::vector<std::uint64_t> h;
      for (int i = 0; i < 4; ++i) h.push_back(r.next());
      heads.push_back(h);
    }
  }
  for (std::size_t a = 0; a < heads.size(); ++a) {
    for (std::size_t b = a + 1; b < heads.size(); ++b) {
      for (std::uint64_t x : heads[a]) {
        for (std::uint64_t y : heads[b]) ASSERT_NE(x, y) << "pairs " << a << " and " << b;  // not even shifted copies
      }
    }
  }
  // the case of the former seeding, through the sensors
  SensorParams p;
  p.pressure = true;
  p.pressure_noise_std = p.position_noise_std;  // the same std: equal streams would give equal samples
  Sensors s0(p, 0), s3(p, 3);
  int equal = 0;
  for (int k = 0; k < 1000; ++k) equal += (s0.position(0.0) - p.position_noise_mean) == s3.pressure(0.0);
  EXPECT_EQ(equal, 0);
}

// The one seed sequence (plant/seeds.hpp): the generators of the runs of two populations, of
// each run's noise streams and of its sampled keys are distinct and uncorrelated, and a run's
// seed is what `simulate --seed` takes (below 2^63).
TEST(Seeds, GeneratorsOfRunsStreamsAndKeysAreIndependent) {
  const std::uint64_t noise[] = {static_cast<std::uint64_t>(NoiseStream::Position), static_cast<std::uint64_t>(NoiseStream::Pressure),
                                 static_cast<std::uint64_t>(NoiseStream::FaultPosition)};
  const char* keys[] = {"plant.mass_kg", "plant.temperature_k", "valves.supply_delay_s"};
  constexpr int kRuns = 20, kDraws = 4000;
  std::vector<std::vector<double>> draws;
  std::vector<std::uint64_t> first;
  auto draw = [&](Rng r) {
    first.push_back(r.next());
    std::vector<double> x(kDraws);
    for (double& v : x) v = r.normal();
    draws.push_back(std::move(x));
  };
  for (std::uint64_t seed : {1ULL, 2ULL}) {
    for (std::uint64_t run = 0; run < kRuns; ++run) {
      const std::uint64_t rs = run_seed(seed, run);
      EXPECT_LT(rs, std::uint64_t{1} << 63);
      for (std::uint64_t stream : noise) draw(Rng(rs, stream));
      for (const char* key : keys) draw(Rng(seed, key_stream(key, run)));
    }
  }
  std::sort(first.begin(), first.end());
  EXPECT_EQ(std::adjacent_find(first.begin(), first.end()), first.end()) << "two generators start alike";
  // pairwise correlation: 240 streams of 4000 normals, |r| ~ 1/sqrt(4000) = 0.016 each; the
  // largest of 28 680 pairs stays under 0.085 (5.4 standard errors)
  double worst = 0.0;
  for (std::size_t a = 0; a < draws.size(); ++a) {
    for (std::size_t b = a + 1; b < draws.size(); ++b) {
      double sab = 0.0, saa = 0.0, sbb = 0.0;
      for (int i = 0; i < kDraws; ++i) {
        sab += draws[a][i] * draws[b][i];
        saa += draws[a][i] * draws[a][i];
        sbb += draws[b][i] * draws[b][i];
      }
      worst = std::max(worst, std::abs(sab) / std::sqrt(saa * sbb));
    }
  }
  EXPECT_LT(worst, 0.085);
  // neighbouring runs and populations get unrelated seeds
  EXPECT_NE(run_seed(1, 0), run_seed(0, 1));
  EXPECT_NE(run_seed(1, 1), run_seed(2, 0));
  EXPECT_NE(key_stream("a", 0), key_stream("b", 0));
  EXPECT_NE(key_stream("a", 0), key_stream("a", 1));
}
