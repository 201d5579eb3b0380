// epclutch load-curve --basis NAME [--theta a,b,...] [--from M --to M --step M]
// Prints CSV y_m,phi_1..phi_n,f_l_N on a grid.

#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <memory>

#include "commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/plant/presets.hpp"

namespace epclutch::cli {
namespace {
struct Args {
  std::string basis;
  std::string theta;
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
  c->add_option("--from", a->from, "First position [m]");
  c->add_option("--to", a->to, "Last position [m]");
  c->add_option("--step", a->step, "Grid step [m]");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const auto kind = a->basis == "appendix-a" ? physics::LoadBasisKind::AppendixA
                      : a->basis == "exponential" ? physics::LoadBasisKind::Exponential
                                                  : physics::LoadBasisKind::ThesisCh3;
    physics::LoadModel m = plant::default_load(kind);
    const int n = m.basis.size();
    if (!a->theta.empty()) {
      std::vector<double> th;
      std::string_view s = a->theta;
      while (!s.empty()) {
        const auto comma = s.find(',');
        const std::string_view cell = s.substr(0, comma);
        double v = 0.0;
        const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
        if (cell.empty() || r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(v)) {
          throw io::InputError("--theta", 0, 0, "theta", "not a number: '" + std::string(cell) + "'");
        }
        th.push_back(v);
        s = comma == std::string_view::npos ? std::string_view{} : s.substr(comma + 1);
      }
      if (static_cast<int>(th.size()) != n) {
        throw io::InputError("--theta", 0, 0, "theta", fmt::format("basis {} has {} functions, got {} weights", a->basis, n, th.size()));
      }
      std::copy(th.begin(), th.end(), m.theta.begin());
    }
    if (!std::isfinite(a->from) || !std::isfinite(a->to) || !(a->to >= a->from)) {
      throw io::InputError("--from/--to", 0, 0, "range", "need finite --from <= --to");
    }
    if (!(a->step > 0.0) || (a->to - a->from) / a->step > 1e7) {
      throw io::InputError("--step", 0, 0, "step", "must be > 0 and give at most 1e7 points");
    }
    std::string out = "y_m";
    for (int i = 1; i <= n; ++i) out += fmt::format(",phi_{}", i);
    out += ",f_l_N\n";
    const long points = std::lround(std::floor((a->to - a->from) / a->step + 1e-9)) + 1;
    double phi[physics::kMaxBasisFunctions];
    for (long k = 0; k < points; ++k) {
      const double y = a->from + static_cast<double>(k) * a->step;
      m.basis.evaluate(y, phi);
      out += num(y);
      for (int i = 0; i < n; ++i) out += "," + num(phi[i]);
      out += "," + num(m.force(y)) + "\n";
    }
    fmt::print("{}", out);
    return 0;
  };
}

}  // namespace epclutch::cli
