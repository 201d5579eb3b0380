// SPDX-License-Identifier: Apache-2.0
// Whose interval `identify --fit` reports for each key (identify_parts::trust): the bootstrap's
// where it is trusted, else a profile's that does not agree with the Jacobian's, else the
// Jacobian's; and the load's 95 % band of load.csv from the weights' covariance.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "app/identify_parts.hpp"
#include "epclutch/app/commands.hpp"

using namespace epclutch;

namespace {

//! A fit of two keys whose residuals are white unless `explained` is false.
app::ModelIdentifyOutput two_keys(bool explained) {
  app::ModelIdentifyOutput r;
  r.fit.parameters = {{"plant.theta_1", 9e5, 9e5, 0.0, 9e6, 1e3, false}, {"plant.coulomb_friction_n", 250.0, 200.0, 0.0, 800.0, 0.5, false}};
  r.fit.correlation = {{1.0, 0.2}, {0.2, 1.0}};
  r.fit.residuals.explained = explained;
  return r;
}

identification::CostProfile profile_of(const std::string& key, double value, double low, double high, bool agrees) {
  identification::CostProfile c;
  c.key = key;
  c.value = value;
  c.low = low;
  c.high = high;
  c.agrees = agrees;
  return c;
}

}  // namespace

TEST(IdentifyIntervals, TheBootstrapThenAProfileThatDisagreesThenTheJacobian) {
  // white residuals, no profile: the Jacobian's
  auto r = two_keys(true);
  auto t = app::identify_parts::trust(r);
  EXPECT_EQ(t.source, (std::vector<std::string>{"jacobian", "jacobian"}));
  // a profile of the friction that agrees keeps them, and says so
  r.profiles = {profile_of("plant.coulomb_friction_n", 250.0, 249.0, 251.0, true)};
  t = app::identify_parts::trust(r);
  EXPECT_EQ(t.source, (std::vector<std::string>{"jacobian", "jacobian"}));
  EXPECT_NE(t.why.find("the profile of plant.coulomb_friction_n agrees"), std::string::npos) << t.why;
  // one that does not replaces the Jacobian's for that key only, in fit.json too
  r.profiles = {profile_of("plant.coulomb_friction_n", 250.0, 247.0, 251.0, false)};
  t = app::identify_parts::trust(r);
  EXPECT_EQ(t.source, (std::vector<std::string>{"jacobian", "profile"}));
  EXPECT_NE(t.why.find("not quadratic"), std::string::npos) << t.why;
  app::Record j;
  app::identify_parts::add_parameters(j, r);
  ASSERT_EQ(r.intervals.size(), 2u);
  EXPECT_EQ(r.intervals[1].from, "profile");
  EXPECT_EQ(r.intervals[1].low, 247.0);
  EXPECT_EQ(r.intervals[1].high, 251.0);
  EXPECT_NEAR(r.intervals[0].low, 9e5 - 1.96e3, 1e-6);
  EXPECT_NE(app::to_json(j).find("\"intervals\": \"mixed\""), std::string::npos);
  // a bootstrap that is trusted outranks the profile
  identification::BootstrapResult b;
  b.trusted = "bootstrap";
  b.why = "the residuals carry structure";
  b.intervals = {{"plant.theta_1", 8.9e5, 9.1e5, 5e3}, {"plant.coulomb_friction_n", 248.0, 252.0, 1.0}};
  r.bootstrap = b;
  t = app::identify_parts::trust(r);
  EXPECT_EQ(t.source, (std::vector<std::string>{"bootstrap", "bootstrap"}));
  // residuals that are not white and no bootstrap: the Jacobian's, said not to hold
  r = two_keys(false);
  r.profiles = {profile_of("plant.coulomb_friction_n", 250.0, 247.0, 251.0, false)};
  t = app::identify_parts::trust(r);
  EXPECT_EQ(t.source, (std::vector<std::string>{"jacobian", "jacobian"}));
  EXPECT_NE(t.why.find("--bootstrap"), std::string::npos) << t.why;
}

// With one weight fitted the band's half-width is 1.96 |phi_1(y)| times its standard error; the
// fitted curve lies in the middle of it; the start's curve is the model's.
TEST(IdentifyIntervals, TheLoadBandIsTheWeightsCovarianceThroughTheBasis) {
  const auto model = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-appendix-a-log.toml", {}).config.plant;
  plant::PlantParams fitted = model;
  fitted.load.theta[0] *= 1.1;
  app::ModelIdentifyOutput r;
  r.fit.parameters = {{"plant.theta_1", fitted.load.theta[0], model.load.theta[0], 0.0, 1e7, 2e3, false}};
  r.fit.correlation = {{1.0}};
  r.fit.residuals.explained = true;
  const std::string csv = app::identify_parts::load_band_csv(model, fitted, r);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "y_m,f_fit_n,f_low_n,f_high_n,f_start_n");
  int rows = 0;
  double widest = 0.0;
  while (std::getline(in, line)) {
    double y, f, lo, hi, start;
    char c;
    std::istringstream row(line);
    row >> y >> c >> f >> c >> lo >> c >> hi >> c >> start;
    std::array<double, physics::kMaxBasisFunctions> phi{};
    model.load.basis.evaluate(y, phi.data());
    EXPECT_NEAR(0.5 * (hi - lo), 1.96 * 2e3 * std::abs(phi[0]), 1e-9 * (1.0 + std::abs(f))) << y;
    EXPECT_NEAR(0.5 * (hi + lo), f, 1e-9 * (1.0 + std::abs(f))) << y;
    EXPECT_NEAR(f, fitted.load.force(y), 1e-9 * (1.0 + std::abs(f)));
    EXPECT_NEAR(start, model.load.force(y), 1e-9 * (1.0 + std::abs(f)));
    widest = std::max(widest, hi - lo);
    ++rows;
  }
  EXPECT_EQ(rows, 101);
  EXPECT_GT(widest, 0.0);
  // no weight fitted: no band
  r.fit.parameters[0].key = "plant.coulomb_friction_n";
  EXPECT_EQ(app::identify_parts::load_band_csv(model, fitted, r), "");
}
