// SPDX-License-Identifier: Apache-2.0
// epclutch analyze --preset NAME [--json] | analyze SCENARIO.toml [--set KEY=VALUE]... [--json]:
// the stability analysis of Chapter 4 for a controller preset or a scenario's switched
// controller: epsilon (Remark 4.2.3), the alpha_2/lambda_2 bound (4.32), the M_l bound (4.27).

#include <fmt/core.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::cli {

std::function<int()> register_analyze(CLI::App& app) {
  struct Args {
    std::string preset, scenario;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("analyze", "Stability analysis of Chapter 4 for a controller preset or a scenario's controller");
  auto* sc = c->add_option("scenario", a->scenario, "Scenario TOML file with a local, global or dual-mode controller");
  auto* pr = c->add_option("--preset", a->preset, "Controller preset: pre-prototype or prototype (Table 4.3)");
  sc->excludes(pr);
  c->add_option("-s,--set", a->sets, "Override a scenario key: KEY=VALUE (TOML value), repeatable")->needs(sc);
  c->add_flag("--json", a->json, "Print JSON");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    if (a->scenario.empty() && a->preset.empty()) {
      throw io::InputError("analyze", 0, 0, "--preset", "give a scenario file or --preset pre-prototype|prototype");
    }
    // epsilon "auto" would run the same analysis twice: the scenario is read with a given one
    app::Analysis r;
    if (a->scenario.empty()) {
      r = app::analyze(a->preset);
    } else {
      auto sets = a->sets;
      sets.insert(sets.begin(), "controller.epsilon=1.0");
      io::Scenario s;
      try {
        s = app::load_scenario(a->scenario, sets);
      } catch (const io::InputError& e) {
        if (e.key() != "controller.epsilon") throw;
        s = app::load_scenario(a->scenario, a->sets);  // a kind without epsilon: read as written
      }
      r = app::analyze(s);
    }
    if (a->json) {
      fmt::print("{}\n", app::to_json(r.record()));
      return 0;
    }
    const double eps = r.attraction.epsilon, ratio = r.alpha_ratio, bound = r.alpha_bound.bound;
    if (a->scenario.empty()) {
      fmt::print("stability analysis, controller preset {} (Table 4.3, model Table 4.2)\n", a->preset);
    } else {
      fmt::print("stability analysis, the controller of {} (its gains and model as resolved)\n", a->scenario);
    }
    if (std::isfinite(r.attraction_thesis)) {
      fmt::print("  attraction level epsilon (Remark 4.2.3): {:.4g} (thesis {:.2g}); with the printed beta_1 = {}: {:.4g}\n", eps,
                 r.attraction_thesis, r.beta1_printed, r.attraction_with_printed_beta1);
    } else {
      fmt::print("  attraction level epsilon (Remark 4.2.3): {:.4g}\n", eps);
    }
    fmt::print("    worst reference x1* = {:.4g} mm, limiting boundary point xi = ({:.3g}, {:.3g}, {:.3g})\n",
               1e3 * r.attraction.x1s_worst, r.attraction.xi_worst.xi1, r.attraction.xi_worst.xi2, r.attraction.xi_worst.xi3);
    fmt::print("  alpha_2/lambda_2 bound (4.32): {:.6g} at x1 = {:.3g} mm, x1* = {:.3g} mm; preset {:.4g}: {}\n", bound,
               1e3 * r.alpha_bound.x1, 1e3 * r.alpha_bound.x1s, ratio, ratio < bound ? "satisfied" : "VIOLATED");
    if (std::isfinite(r.ml)) {
      fmt::print("  M_l bound (4.27): {:.6g} N/m at x_max = 25 mm (tightest over the stroke {:.6g}); M_l = {:.6g}: {}\n",
                 r.ml_bound.at_x_max, r.ml_bound.worst, r.ml, r.ml < r.ml_bound.worst ? "satisfied" : "VIOLATED");
    } else {
      fmt::print("  M_l bound (4.27): {:.6g} N/m at x_max = 25 mm (tightest over the stroke {:.6g}); it is for the exponential load (4.2): "
                 "this spline load has no M_l (its steepest slope is {:.4g} N/m)\n",
                 r.ml_bound.at_x_max, r.ml_bound.worst, r.load_slope_max);
    }
    if (!r.alpha1_equals_beta1_k2 && !a->scenario.empty()) {
      fmt::print("  note: alpha_1 is not beta_1 k^2 (beta_1 = {:.6g}): the backstepping design needs alpha_1 = beta_1 k^2\n", r.beta1_used);
    } else if (!r.alpha1_equals_beta1_k2) {
      fmt::print("  note: Table 4.3 prints beta_1 = {} but the backstepping design needs alpha_1 = beta_1 k^2; beta_1 = {:.6g} is used\n",
                 r.beta1_printed, r.beta1_used);
    }
    fmt::print("  method: {}\n", r.method);
    return 0;
  };
}

}  // namespace epclutch::cli
