// epclutch analyze --preset NAME [--json]: the stability analysis of Chapter 4 for a controller
// preset: epsilon (Remark 4.2.3), the alpha_2/lambda_2 bound (4.32), the M_l bound (4.27).

#include <fmt/core.h>

#include <memory>

#include "commands.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::cli {

std::function<int()> register_analyze(CLI::App& app) {
  struct Args {
    std::string preset;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("analyze", "Stability analysis of Chapter 4 for a controller preset");
  c->add_option("--preset", a->preset, "Controller preset: pre-prototype or prototype (Table 4.3)")->required();
  c->add_flag("--json", a->json, "Print JSON");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const app::Analysis r = app::analyze(a->preset);
    if (a->json) {
      fmt::print("{}\n", app::to_json(r.record()));
      return 0;
    }
    const double eps = r.attraction.epsilon, ratio = r.alpha_ratio, bound = r.alpha_bound.bound;
    fmt::print("stability analysis, controller preset {} (Table 4.3, model Table 4.2)\n", a->preset);
    fmt::print("  attraction level epsilon (Remark 4.2.3): {:.4g} (thesis {:.2g}); with the printed beta_1 = {}: {:.4g}\n", eps,
               r.attraction_thesis, r.beta1_printed, r.attraction_with_printed_beta1);
    fmt::print("    worst reference x1* = {:.4g} mm, limiting boundary point xi = ({:.3g}, {:.3g}, {:.3g})\n",
               1e3 * r.attraction.x1s_worst, r.attraction.xi_worst.xi1, r.attraction.xi_worst.xi2, r.attraction.xi_worst.xi3);
    fmt::print("  alpha_2/lambda_2 bound (4.32): {:.6g} at x1 = {:.3g} mm, x1* = {:.3g} mm; preset {:.4g}: {}\n", bound,
               1e3 * r.alpha_bound.x1, 1e3 * r.alpha_bound.x1s, ratio, ratio < bound ? "satisfied" : "VIOLATED");
    fmt::print("  M_l bound (4.27): {:.6g} N/m at x_max = 25 mm (tightest over the stroke {:.6g}); M_l = {:.6g}: {}\n",
               r.ml_bound.at_x_max, r.ml_bound.worst, r.ml, r.ml < r.ml_bound.worst ? "satisfied" : "VIOLATED");
    if (!r.alpha1_equals_beta1_k2) {
      fmt::print("  note: Table 4.3 prints beta_1 = {} but the backstepping design needs alpha_1 = beta_1 k^2; beta_1 = {:.6g} is used\n",
                 r.beta1_printed, r.beta1_used);
    }
    fmt::print("  method: {}\n", r.method);
    return 0;
  };
}

}  // namespace epclutch::cli
