// SPDX-License-Identifier: Apache-2.0
// The campaign sampler: distributions checked statistically (seeded), grids exact, bounds kept,
// and a run's values independent of which other runs are drawn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "epclutch/sim/sampler.hpp"

using namespace epclutch;
using sim::VariedKey;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
VariedKey random_key(VariedKey::Kind kind, std::vector<double> a, std::vector<double> b, std::vector<double> low = {},
                     std::vector<double> high = {}) {
  VariedKey k;
  k.key = "x";
  k.kind = kind;
  if (kind == VariedKey::Kind::Uniform) {
    k.low = std::move(a);
    k.high = std::move(b);
  } else {
    k.mean = std::move(a);
    k.std = std::move(b);
    k.low = low.empty() ? std::vector<double>(k.mean.size(), -kInf) : low;
    k.high = high.empty() ? std::vector<double>(k.mean.size(), kInf) : high;
  }
  return k;
}
VariedKey list_key(std::vector<std::vector<double>> values, bool grid) {
  VariedKey k;
  k.key = "l";
  k.kind = VariedKey::Kind::List;
  k.values = std::move(values);
  k.grid = grid;
  return k;
}
std::vector<double> draws(const std::vector<VariedKey>& keys, std::size_t key, std::size_t element, long n, std::uint64_t seed = 7) {
  std::vector<double> x;
  for (long r = 0; r < n; ++r) x.push_back(sim::sample_run(keys, seed, r)[key][element]);
  return x;
}
double mean_of(const std::vector<double>& x) { return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size()); }
double std_of(const std::vector<double>& x) {
  const double m = mean_of(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}
constexpr long kN = 20000;
}  // namespace

TEST(Sampler, UniformElementsStayInTheirIntervalsWithTheRightMoments) {
  const std::vector<VariedKey> keys = {random_key(VariedKey::Kind::Uniform, {2.4, 5.0}, {4.0, 7.5})};
  for (std::size_t e = 0; e < 2; ++e) {
    const double lo = keys[0].low[e], hi = keys[0].high[e];
    const auto x = draws(keys, 0, e, kN);
    for (double v : x) ASSERT_TRUE(v >= lo && v < hi) << v;
    const double sd = (hi - lo) / std::sqrt(12.0);
    EXPECT_NEAR(mean_of(x), 0.5 * (lo + hi), 4.0 * sd / std::sqrt(static_cast<double>(kN)));
    EXPECT_NEAR(std_of(x), sd, 0.02 * sd);
    // the share in each quarter of the interval: 1/4 within 4 binomial sigmas
    for (int q = 0; q < 4; ++q) {
      const double a = lo + (hi - lo) * q / 4.0, b = lo + (hi - lo) * (q + 1) / 4.0;
      const double share = static_cast<double>(std::count_if(x.begin(), x.end(), [&](double v) { return v >= a && v < b; })) / kN;
      EXPECT_NEAR(share, 0.25, 4.0 * std::sqrt(0.25 * 0.75 / kN));
    }
  }
}

TEST(Sampler, NormalAndItsTruncationMatchTheirMoments) {
  const std::vector<VariedKey> free = {random_key(VariedKey::Kind::Normal, {9.0e5}, {0.3e5})};
  const auto x = draws(free, 0, 0, kN);
  EXPECT_NEAR(mean_of(x), 9.0e5, 4.0 * 0.3e5 / std::sqrt(static_cast<double>(kN)));
  EXPECT_NEAR(std_of(x), 0.3e5, 0.03 * 0.3e5);
  // truncated to [8.5e5, 9.2e5]: inside, with the mean of the truncated normal
  const double lo = 8.5e5, hi = 9.2e5, m = 9.0e5, s = 0.3e5;
  const std::vector<VariedKey> cut = {random_key(VariedKey::Kind::Normal, {m}, {s}, {lo}, {hi})};
  const auto y = draws(cut, 0, 0, kN);
  for (double v : y) ASSERT_TRUE(v >= lo && v <= hi) << v;
  const double a = (lo - m) / s, b = (hi - m) / s;
  const auto pdf = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); };
  const double mass = sim::normal_mass(m, s, lo, hi);
  const double expected = m + s * (pdf(a) - pdf(b)) / mass;
  EXPECT_NEAR(mean_of(y), expected, 4.0 * s / std::sqrt(static_cast<double>(kN)));
  // the mass the validation uses, against the share of free draws inside
  const double inside = static_cast<double>(std::count_if(x.begin(), x.end(), [&](double v) { return v >= lo && v <= hi; })) / kN;
  EXPECT_NEAR(inside, mass, 4.0 * std::sqrt(mass * (1 - mass) / kN));
}

TEST(Sampler, LognormalHasTheGivenMeanAndStdOfTheValue) {
  const std::vector<VariedKey> keys = {random_key(VariedKey::Kind::LogNormal, {2500.0}, {800.0}, {0.0}, {kInf})};
  const auto x = draws(keys, 0, 0, kN);
  for (double v : x) ASSERT_GT(v, 0.0);
  EXPECT_NEAR(mean_of(x), 2500.0, 4.0 * 800.0 / std::sqrt(static_cast<double>(kN)));
  EXPECT_NEAR(std_of(x), 800.0, 0.05 * 800.0);
  EXPECT_NEAR(sim::lognormal_mass(2500.0, 800.0, 0.0, kInf), 1.0, 1e-12);
  const double med = [&] {
    auto s = x;
    std::nth_element(s.begin(), s.begin() + kN / 2, s.end());
    return s[kN / 2];
  }();
  EXPECT_LT(med, 2500.0);  // skewed to the right: the median below the mean
}

TEST(Sampler, GridsAreTheExactCrossProductAndListsCycle) {
  const std::vector<VariedKey> keys = {list_key({{0.002}, {0.003}}, true), list_key({{1}, {2}, {3}}, true),
                                       list_key({{10}, {20}, {30}, {40}}, false)};
  EXPECT_EQ(sim::grid_points(keys), 6);
  std::set<std::pair<double, double>> seen;
  for (long r = 0; r < 6; ++r) {
    const auto v = sim::sample_run(keys, 1, r);
    seen.insert({v[0][0], v[1][0]});
    EXPECT_EQ(v[0][0], r < 3 ? 0.002 : 0.003) << "the first grid key varies slowest";
    EXPECT_EQ(v[2][0], 10.0 * static_cast<double>(r % 4 + 1)) << "a plain list cycles";
  }
  EXPECT_EQ(seen.size(), 6u);
  EXPECT_EQ(sim::sample_run(keys, 1, 6)[0], sim::sample_run(keys, 1, 0)[0]);
  EXPECT_EQ(sim::sample_run(keys, 1, 6)[1], sim::sample_run(keys, 1, 0)[1]);
}

TEST(Sampler, ARunIsTheSameDrawnAloneOrInTheCampaign) {
  std::vector<VariedKey> keys = {random_key(VariedKey::Kind::Uniform, {0.0}, {1.0}),
                                 random_key(VariedKey::Kind::Uniform, {0.0}, {1.0}),
                                 random_key(VariedKey::Kind::Normal, {0.0, 0.0}, {1.0, 1.0})};
  keys[0].key = "plant.mass_kg";
  keys[1].key = "plant.temperature_k";
  keys[2].key = "plant.theta";
  std::vector<std::vector<std::vector<double>>> in_order;
  for (long r = 0; r < 50; ++r) in_order.push_back(sim::sample_run(keys, 3, r));
  for (long r = 49; r >= 0; --r) EXPECT_EQ(sim::sample_run(keys, 3, r), in_order[static_cast<std::size_t>(r)]);
  // two keys with the same distribution draw different values; so do two seeds
  EXPECT_NE(in_order[0][0], in_order[0][1]);
  EXPECT_NE(sim::sample_run(keys, 4, 0), in_order[0]);
  EXPECT_NE(in_order[0][2][0], in_order[0][2][1]);
  // a key's values depend on its name, not on its place or on the other keys
  const std::vector<VariedKey> alone = {keys[1]};
  const std::vector<VariedKey> reordered = {keys[2], keys[1], keys[0]};
  for (long r = 0; r < 50; ++r) {
    EXPECT_EQ(sim::sample_run(alone, 3, r)[0], in_order[static_cast<std::size_t>(r)][1]);
    EXPECT_EQ(sim::sample_run(reordered, 3, r)[2], in_order[static_cast<std::size_t>(r)][0]);
  }
}
