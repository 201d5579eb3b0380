// SPDX-License-Identifier: Apache-2.0
// `epclutch load-curve` and the curves of the figures: the load characteristic (3.5), the valves'
// flows over the pressure (3.17)-(3.21), the alpha ratio of (4.32).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/presets.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/physics/valve_flow.hpp"
#include "epclutch/plant/plant.hpp"
#include "epclutch/plant/presets.hpp"

namespace epclutch::app {

using namespace io;

LoadCurve load_curve(const std::string& basis, const std::vector<double>& theta, double from, double to, double step,
                     const std::vector<double>& knots, const std::filesystem::path& table) {
  const auto named = physics::LoadBasis::kind_of(basis);
  if (!named) throw InputError("--basis", 0, 0, basis, "expected thesis-ch3, appendix-a or exponential");
  const physics::LoadBasisKind kind = *named;
  physics::LoadModel m = plant::default_load(kind);
  if (!knots.empty()) {
    if (kind == physics::LoadBasisKind::Exponential) throw InputError("--knots", 0, 0, "knots", "the exponential load has no knots");
    if (const char* why = physics::LoadBasis::knots_problem(kind, knots)) throw InputError("--knots", 0, 0, "knots", why);
    m.basis = kind == physics::LoadBasisKind::AppendixA ? *physics::LoadBasis::appendix_a(knots) : *physics::LoadBasis::thesis_ch3(knots);
  }
  const int n = m.basis.size();
  if (!theta.empty()) {
    if (static_cast<int>(theta.size()) != n) {
      throw InputError("--theta", 0, 0, "theta", fmt::format("basis {} has {} functions, got {} weights", basis, n, theta.size()));
    }
    for (double v : theta) {
      if (!std::isfinite(v)) throw InputError("--theta", 0, 0, "theta", "weights must be finite");
    }
    std::copy(theta.begin(), theta.end(), m.theta.begin());
  }
  std::string note;
  if (!table.empty()) {
    if (!theta.empty()) throw InputError("--table", 0, 0, "theta", "the weights are fitted to the table: give --theta or --table, not both");
    const io::CsvTable t = io::read_csv(table);
    const auto& ys = t.columns[static_cast<std::size_t>(t.require("y_m"))];
    const auto& fs = t.columns[static_cast<std::size_t>(t.require("f_n"))];
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (!(ys[i] >= 0.0)) throw InputError(table.string(), t.lines[i], 0, "y_m", "positions must be >= 0");
      if (i > 0 && !(ys[i] > ys[i - 1])) throw InputError(table.string(), t.lines[i], 0, "y_m", "positions must increase strictly");
    }
    if (ys.size() < static_cast<std::size_t>(n)) {
      throw InputError(table.string(), 0, 0, "y_m", fmt::format("{} points for the {} weights of the basis {}: give at least as many", ys.size(), n, basis));
    }
    const io::LoadTableFit fit = io::fit_load_table(m.basis, ys, fs);
    m.theta = fit.theta;
    note = table.string() + ": " + io::load_table_note(m.basis, fit, ys.size());
  }
  if (!std::isfinite(from) || !std::isfinite(to) || !(to >= from)) throw InputError("--from/--to", 0, 0, "range", "need finite --from <= --to");
  if (!(step > 0.0) || (to - from) / step > 1e7) throw InputError("--step", 0, 0, "step", "must be > 0 and give at most 1e7 points");
  LoadCurve c;
  c.note = std::move(note);
  c.names.emplace_back("y_m");
  for (int i = 1; i <= n; ++i) c.names.push_back(fmt::format("phi_{}", i));
  c.names.emplace_back("f_l_N");
  const long points = std::lround(std::floor((to - from) / step + 1e-9)) + 1;
  c.columns.assign(c.names.size(), std::vector<double>(static_cast<std::size_t>(points)));
  double phi[physics::kMaxBasisFunctions];
  for (long k = 0; k < points; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const double y = from + static_cast<double>(k) * step;
    m.basis.evaluate(y, phi);
    c.columns[0][kk] = y;
    for (int i = 0; i < n; ++i) c.columns[static_cast<std::size_t>(i) + 1][kk] = phi[i];
    c.columns.back()[kk] = m.force(y);
  }
  return c;
}

LoadCurve flow_curves(const std::string& plant, const std::vector<double>& pressures) {
  const auto p = plant::plant_preset(plant);
  if (!p) throw InputError("--plant", 0, 0, plant, "unknown plant preset");
  LoadCurve c;
  c.names = {"p_pa", "w_v_supply_kg_s", "w_v_exhaust_kg_s", "w_r_kg_s"};
  c.columns.assign(4, {});
  const double p0 = p->chamber.ambient_pressure;
  for (double x : pressures) {
    if (!(x > 0.0) || !std::isfinite(x)) throw InputError("pressures", 0, 0, fmt::format("{}", x), "pressures must be finite and > 0");
    c.columns[0].push_back(x);
    c.columns[1].push_back(physics::valve_flow(p->flow, p0, x, 1.0, 0.0));
    c.columns[2].push_back(physics::valve_flow(p->flow, p0, x, 0.0, 1.0));
    c.columns[3].push_back(physics::restriction_flow(p->flow, p0, x));
  }
  return c;
}

std::vector<double> alpha_ratio_curve(const std::string& preset, const std::vector<double>& x1, double x1s) {
  const auto p = control::controller_preset(preset);
  if (!p) throw InputError("--preset", 0, 0, preset, "unknown controller preset (pre-prototype, prototype)");
  std::vector<double> out;
  out.reserve(x1.size());
  for (double x : x1) out.push_back(control::alpha_ratio_limit(p->model, x, x1s));
  return out;
}

}  // namespace epclutch::app
