// SPDX-License-Identifier: Apache-2.0
// A measured release-force table (y, F) fitted to a load basis: the weights theta >= 0 of the
// least-squares fit phi(y)^T theta ~ F (3.24). With theta >= 0 the fit is monotone wherever
// every basis function is, (3.22)/(3.23). Off-line: the reading of a scenario's
// plant.load_table / load_table_file.
#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "observer_table.hpp"

namespace epclutch::io {
namespace {

constexpr int kMax = physics::kMaxBasisFunctions;

//! Solves the n x n system a x = b (partial pivoting); false if singular.
bool solve(std::array<std::array<double, kMax>, kMax> a, std::array<double, kMax> b, int n, std::array<double, kMax>& x) {
  for (int c = 0; c < n; ++c) {
    int p = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    }
    double scale = 0.0;
    for (int r = 0; r < n; ++r) scale = std::max(scale, std::abs(a[r][c]));
    if (!(std::abs(a[p][c]) > 1e-13 * scale) || scale == 0.0) return false;
    std::swap(a[c], a[p]);
    std::swap(b[c], b[p]);
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    double s = b[c];
    for (int k = c + 1; k < n; ++k) s -= a[c][k] * x[k];
    x[c] = s / a[c][c];
  }
  return true;
}

}  // namespace

LoadTableFit fit_load_table(const physics::LoadBasis& basis, const std::vector<double>& y, const std::vector<double>& f) {
  const int n = basis.size();
  std::vector<std::array<double, kMax>> phi(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    phi[i] = {};
    basis.evaluate(y[i], phi[i].data());
  }
  auto residual = [&](const std::array<double, kMax>& th) {
    double s = 0.0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      double v = -f[i];
      for (int k = 0; k < n; ++k) v += phi[i][k] * th[k];
      s += v * v;
    }
    return s;
  };
  // non-negative least squares, exactly: the optimum is the least-squares fit over its free
  // weights (the others 0) that is feasible and smallest, so every free set is tried (n <= 4)
  LoadTableFit best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1U << n); ++mask) {
    std::array<int, kMax> free{};
    int m = 0;
    for (int k = 0; k < n; ++k) {
      if ((mask >> k) & 1U) free[m++] = k;
    }
    std::array<double, kMax> th{};
    if (m > 0) {
      std::array<std::array<double, kMax>, kMax> a{};
      std::array<double, kMax> b{}, x{};
      for (std::size_t i = 0; i < y.size(); ++i) {
        for (int r = 0; r < m; ++r) {
          b[r] += phi[i][free[r]] * f[i];
          for (int c = 0; c < m; ++c) a[r][c] += phi[i][free[r]] * phi[i][free[c]];
        }
      }
      if (!solve(a, b, m, x)) continue;
      bool feasible = true;
      for (int r = 0; r < m; ++r) feasible = feasible && x[r] >= 0.0;
      if (!feasible) continue;
      for (int r = 0; r < m; ++r) th[free[r]] = x[r];
    }
    const double cost = residual(th);
    if (cost < best_cost) {
      best_cost = cost;
      best.theta = th;
    }
  }
  for (std::size_t i = 0; i < y.size(); ++i) {
    double v = -f[i];
    for (int k = 0; k < n; ++k) v += phi[i][k] * best.theta[k];
    best.rms += v * v;
    if (std::abs(v) > best.max_error) {
      best.max_error = std::abs(v);
      best.at = y[i];
    }
  }
  best.rms = y.empty() ? 0.0 : std::sqrt(best.rms / static_cast<double>(y.size()));
  return best;
}

std::string load_table_note(const physics::LoadBasis& basis, const LoadTableFit& fit, std::size_t points) {
  std::string th;
  for (int k = 0; k < basis.size(); ++k) th += fmt::format("{}{:.6g}", k == 0 ? "" : ", ", fit.theta[static_cast<std::size_t>(k)]);
  return fmt::format("plant.load_table: {} points fitted to the load basis {} (theta >= 0, monotone as the basis): theta = [{}], "
                     "rms error {:.4g} N, largest {:.4g} N at y = {:.4g} mm",
                     points, basis.name(), th, fit.rms, fit.max_error, 1e3 * fit.at);
}

using namespace detail;

//! plant.load_table = [[y_m, f_n], ...] or load_table_file = "FILE.csv" (y_m,f_n): a measured
//! release-force table fitted to the basis in force, its weights replacing theta (a note says how well).
void detail::read_load_table(Reader& r, Scenario& s, plant::PlantParams& p) {
  const bool inline_table = r.has("load_table"), file = r.has("load_table_file");
  if (!inline_table && !file) return;
  const char* key = inline_table ? "load_table" : "load_table_file";
  if (inline_table && file) r.fail("load_table_file", "give load_table or load_table_file, not both");
  if (r.has("theta")) r.fail(key, "the weights are fitted to the table: give theta or a load table, not both");
  std::vector<double> ys, fs;
  std::vector<long> lines;
  std::string where = r.context().file;
  if (inline_table) {
    const toml::node* n = r.get("load_table");
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) r.fail(n, "load_table", "must be a non-empty array of [y_m, f_n] pairs");
    for (const auto& el : *a) {
      const toml::array* pair = el.as_array();
      const toml::node* y = pair != nullptr && pair->size() == 2 ? pair->get(0) : nullptr;
      const toml::node* f = pair != nullptr && pair->size() == 2 ? pair->get(1) : nullptr;
      if (y == nullptr || f == nullptr) r.fail(&el, "load_table", "each point must be [y_m, f_n]");
      ys.push_back(r.to_number(y, "load_table", kNonNegative));
      fs.push_back(r.to_number(f, "load_table", Range{-kInf, kInf, false, false}));
      if (ys.size() > 1 && !(ys.back() > ys[ys.size() - 2])) r.fail(&el, "load_table", "positions must increase strictly");
      if (ys.back() > p.stroke) r.fail(&el, "load_table", "position " + show(ys.back()) + " m beyond the stroke " + show(p.stroke) + " m");
    }
  } else {
    const auto name = r.string("load_table_file");
    const std::filesystem::path path = r.context().dir / *name;
    if (!std::filesystem::exists(path)) r.fail("load_table_file", "file not found: " + path.string());
    const CsvTable t = read_csv(path);
    where = path.string();
    const auto& y = t.columns[static_cast<std::size_t>(t.require("y_m"))];
    const auto& f = t.columns[static_cast<std::size_t>(t.require("f_n"))];
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (y[i] < 0.0 || y[i] > p.stroke) throw InputError(path.string(), t.lines[i], 0, "y_m", "position " + show(y[i]) + " m outside the stroke [0, " + show(p.stroke) + "] m");
      if (i > 0 && !(y[i] > y[i - 1])) throw InputError(path.string(), t.lines[i], 0, "y_m", "positions must increase strictly");
    }
    ys = y;
    fs = f;
  }
  if (ys.size() < static_cast<std::size_t>(p.load.basis.size())) {
    r.fail(key, fmt::format("{} points for the {} weights of the basis {}: give at least as many", ys.size(), p.load.basis.size(),
                            p.load.basis.name()));
  }
  const LoadTableFit fit = fit_load_table(p.load.basis, ys, fs);
  p.load.theta = fit.theta;
  s.notes.push_back(where + ": " + load_table_note(p.load.basis, fit, ys.size()));
}

}  // namespace epclutch::io
