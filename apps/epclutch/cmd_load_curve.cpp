// SPDX-License-Identifier: Apache-2.0
// epclutch load-curve --basis NAME [--theta a,b,...] [--knots a,b,...] [--from M --to M --step M]
// Prints CSV y_m,phi_1..phi_n,f_l_N on a grid.

#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <memory>

#include "commands.hpp"
#include "run.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/app/commands.hpp"

namespace epclutch::cli {
namespace {
struct Args {
  std::string basis;
  std::string theta, knots, table;
  double from = 0.0, to = 0.025, step = 1e-4;
};

std::string num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}
}  // namespace

std::function<int()> register_load_curve(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("load-curve", "Print a clutch load basis and f_l(y) on a grid as CSV");
  c->add_option("--basis", a->basis, "thesis-ch3 (3.5), appendix-a (A.14-A.21) or exponential (4.2)")
      ->required()
      ->check(CLI::IsMember({"thesis-ch3", "appendix-a", "exponential"}));
  c->add_option("--theta", a->theta, "Weights a,b,... (default: the preset's)");
  c->add_option("--knots", a->knots, "The basis's knots a,b,... [m] (default: the thesis's; e.g. shifted, Figure 3.3)");
  c->add_option("--table", a->table, "A measured release-force table, CSV y_m,f_n: the weights fitted to it (the fit printed to stderr)");
  c->add_option("--from", a->from, "First position [m]");
  c->add_option("--to", a->to, "Last position [m]");
  c->add_option("--step", a->step, "Grid step [m]");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const std::vector<double> th = parse_numbers("--theta", a->theta);
    const auto curve = app::load_curve(a->basis, th, a->from, a->to, a->step, parse_numbers("--knots", a->knots), a->table);
    if (!curve.note.empty()) fmt::print(stderr, "epclutch: {}\n", curve.note);
    std::string out;
    for (std::size_t i = 0; i < curve.names.size(); ++i) {
      if (i > 0) out += ',';
      out += curve.names[i];
    }
    out += "\n";
    for (std::size_t k = 0; k < curve.columns.front().size(); ++k) {
      for (std::size_t i = 0; i < curve.columns.size(); ++i) {
        if (i > 0) out += ',';
        out += num(curve.columns[i][k]);
      }
      out += "\n";
    }
    fmt::print("{}", out);
    return 0;
  };
}

}  // namespace epclutch::cli
