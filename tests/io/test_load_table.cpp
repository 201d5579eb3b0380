// SPDX-License-Identifier: Apache-2.0
// A measured release-force table fitted to the load basis (plant.load_table): the weights of a
// table drawn from the basis come back; otherwise the fit is the non-negative least-squares one
// (its KKT conditions hold), monotone over the stroke as the basis is (3.22)/(3.23); a scenario
// takes it inline or from a CSV, says how well it fits, refuses what it cannot use, and runs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/simulation.hpp"
#include "scenario_error.hpp"

using namespace epclutch;

namespace {
std::vector<double> forces(const physics::LoadBasis& b, const std::array<double, physics::kMaxBasisFunctions>& th, const std::vector<double>& y) {
  std::vector<double> f;
  for (const double v : y) f.push_back(physics::load_force(b, v, th.data()));
  return f;
}
std::vector<double> grid(double to, int n) {
  std::vector<double> y;
  for (int i = 0; i < n; ++i) y.push_back(to * i / (n - 1));
  return y;
}
}  // namespace

TEST(LoadTable, ATableDrawnFromTheBasisGivesItsWeightsBack) {
  for (const auto& b : {physics::LoadBasis::thesis_ch3(), physics::LoadBasis::appendix_a()}) {
    SCOPED_TRACE(std::string(b.name()));
    const std::array<double, physics::kMaxBasisFunctions> truth = b.size() == 2 ? std::array<double, 4>{3.0, 6.0, 0.0, 0.0}
                                                                                  : std::array<double, 4>{1.5, 4.0, 2.5, 0.0};
    const auto y = grid(0.02, 41);
    const auto fit = io::fit_load_table(b, y, forces(b, truth, y));
    for (int k = 0; k < b.size(); ++k) EXPECT_NEAR(fit.theta[static_cast<std::size_t>(k)], truth[static_cast<std::size_t>(k)], 1e-9);
    EXPECT_LT(fit.rms, 1e-6);
  }
}

TEST(LoadTable, TheFitIsTheNonNegativeLeastSquaresOneAndMonotone) {
  // a release force that no basis reproduces: a steep rise, then a fall (a diaphragm spring),
  // with noise; the KKT conditions of min |Phi theta - F|^2 over theta >= 0 hold at the fit, for
  // either spline basis; the splines of 3.5 are monotone (3.22)/(3.23), and so is their fit
  for (const auto& b : {physics::LoadBasis::thesis_ch3(), physics::LoadBasis::appendix_a()}) {
  SCOPED_TRACE(std::string(b.name()));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 30.0);
  const auto y = grid(0.02, 81);
  std::vector<double> f;
  for (const double v : y) f.push_back(4000.0 * std::tanh(400.0 * v) - 1.5e5 * std::max(0.0, v - 0.012) + noise(rng));
  const auto fit = io::fit_load_table(b, y, f);
  std::array<double, 4> gradient{};
  for (std::size_t i = 0; i < y.size(); ++i) {
    std::array<double, 4> phi{};
    b.evaluate(y[i], phi.data());
    double r = -f[i];
    for (int k = 0; k < b.size(); ++k) r += phi[static_cast<std::size_t>(k)] * fit.theta[static_cast<std::size_t>(k)];
    for (int k = 0; k < b.size(); ++k) gradient[static_cast<std::size_t>(k)] += phi[static_cast<std::size_t>(k)] * r;
  }
  double scale = 0.0;
  for (const double v : f) scale += v * v;
  for (int k = 0; k < b.size(); ++k) {
    const auto kk = static_cast<std::size_t>(k);
    EXPECT_GE(fit.theta[kk], 0.0);
    if (fit.theta[kk] > 0.0) {
      EXPECT_LT(std::abs(gradient[kk]), 1e-9 * scale) << k;  // stationary in a free weight
    } else {
      EXPECT_GE(gradient[kk], -1e-9 * scale) << k;  // no descent into theta_k > 0
    }
  }
  EXPECT_GE(fit.max_error, fit.rms);
  EXPECT_GT(fit.rms, 100.0) << "the basis cannot follow the fall: the error says so";
  if (b.kind() != physics::LoadBasisKind::ThesisCh3) continue;
  // monotone over the stroke, though the data fall
  double last = -1e300;
  for (const double v : grid(0.025, 501)) {
    const double fl = physics::load_force(b, v, fit.theta.data());
    EXPECT_GE(fl, last - 1e-9) << v;
    last = fl;
  }
  }
}

TEST(LoadTable, AScenarioFitsItsTableSaysHowWellAndRuns) {
  const std::string base = "[plant]\npreset = \"thesis-ch6\"\n";
  // a bench measurement of the Table 6.1 clutch (theta = [3, 6]), rounded to 0.1 N
  const auto b = physics::LoadBasis::thesis_ch3();
  const std::vector<double> y = {0.0, 0.001, 0.002, 0.004, 0.006, 0.008, 0.012, 0.02};
  const auto f = forces(b, {3.0, 6.0, 0.0, 0.0}, y);
  std::string table = "load_table = [";
  std::string csv = "y_m,f_n\nmm,N\n";
  for (std::size_t i = 0; i < y.size(); ++i) {
    table += (i == 0 ? "[" : ", [") + std::to_string(y[i]) + ", " + std::to_string(std::round(10.0 * f[i]) / 10.0) + "]";
    csv += std::to_string(1e3 * y[i]) + "," + std::to_string(std::round(10.0 * f[i]) / 10.0) + "\n";
  }
  table += "]\n";
  const auto s = app::parse_scenario(base + table + "[simulation]\nduration_s = 0.5\n", "s.toml");
  EXPECT_NEAR(s.config.plant.load.theta[0], 3.0, 1e-3);
  EXPECT_NEAR(s.config.plant.load.theta[1], 6.0, 1e-3);
  ASSERT_FALSE(s.notes.empty());
  EXPECT_NE(s.notes.back().find("8 points fitted to the load basis thesis-ch3"), std::string::npos) << s.notes.back();
  EXPECT_NE(s.notes.back().find("rms error"), std::string::npos);
  const auto r = sim::simulate(s.config);
  EXPECT_EQ(r.status, Status::Ok);
  // the same table as a CSV beside the scenario, with a units row
  const auto d = std::filesystem::temp_directory_path() / "epclutch-load-table";
  std::filesystem::create_directories(d);
  std::ofstream(d / "load.csv") << csv;
  std::ofstream(d / "s.toml") << base << "load_table_file = \"load.csv\"\n[simulation]\nduration_s = 0.5\n";
  const auto from_file = app::load_scenario(d / "s.toml");
  for (std::size_t k = 0; k < 2; ++k) EXPECT_NEAR(from_file.config.plant.load.theta[k], s.config.plant.load.theta[k], 1e-6);
  // refused: with theta, unsorted, beyond the stroke, too few points, both forms, a file's bad row
  EXPECT_EQ(scenario_error(base + table + "theta = [3.0, 6.0]\n").key(), "plant.load_table");
  auto e = scenario_error(base + "load_table = [[0.004, 1.0], [0.002, 2.0]]\n");
  EXPECT_EQ(e.key(), "plant.load_table");
  EXPECT_NE(std::string(e.what()).find("increase"), std::string::npos);
  EXPECT_NE(std::string(scenario_error(base + "load_table = [[0.0, 1.0], [0.03, 2.0]]\n").what()).find("beyond the stroke"), std::string::npos);
  EXPECT_NE(std::string(scenario_error(base + "load_table = [[0.01, 1.0]]\n").what()).find("at least"), std::string::npos);
  EXPECT_EQ(scenario_error(base + table + "load_table_file = \"x.csv\"\n").key(), "plant.load_table_file");
  std::ofstream(d / "bad.csv") << "y_m,f_n\n0.004,1\n0.002,2\n";
  std::ofstream(d / "bad.toml") << base << "load_table_file = \"bad.csv\"\n";
  try {
    (void)app::load_scenario(d / "bad.toml");
    ADD_FAILURE() << "an unsorted table file was taken";
  } catch (const io::InputError& err) {
    EXPECT_NE(std::string(err.what()).find("bad.csv:3"), std::string::npos) << err.what();
  }
  std::filesystem::remove_all(d);
}
