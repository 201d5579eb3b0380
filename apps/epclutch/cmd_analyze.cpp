// epclutch analyze --preset NAME [--json]: the stability analysis of Chapter 4 for a controller
// preset: epsilon (Remark 4.2.3), the alpha_2/lambda_2 bound (4.32), the M_l bound (4.27).

#include <fmt/core.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "epclutch/io/commands.hpp"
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
    const std::string text = io::analyze_json(a->preset);
    const auto j = nlohmann::json::parse(text);
    if (a->json) {
      fmt::print("{}\n", text);
      return 0;
    }
    const double eps = j["attraction_level"], ratio = j["alpha_ratio"], bound = j["alpha_ratio_bound"];
    const double ml = j["ml"], ml_worst = j["ml_bound_worst"], beta1_printed = j["beta1_printed"];
    fmt::print("stability analysis, controller preset {} (Table 4.3, model Table 4.2)\n", a->preset);
    fmt::print("  attraction level epsilon (Remark 4.2.3): {:.4g} (thesis {:.2g}); with the printed beta_1 = {}: {:.4g}\n", eps,
               j["attraction_level_thesis"].get<double>(), beta1_printed, j["attraction_level_with_printed_beta1"].get<double>());
    fmt::print("    worst reference x1* = {:.4g} mm, limiting boundary point xi = ({:.3g}, {:.3g}, {:.3g})\n",
               1e3 * j["attraction_reference_worst_m"].get<double>(), j["attraction_boundary_xi"][0].get<double>(),
               j["attraction_boundary_xi"][1].get<double>(), j["attraction_boundary_xi"][2].get<double>());
    fmt::print("  alpha_2/lambda_2 bound (4.32): {:.6g} at x1 = {:.3g} mm, x1* = {:.3g} mm; preset {:.4g}: {}\n", bound,
               1e3 * j["alpha_ratio_bound_at_m"][0].get<double>(), 1e3 * j["alpha_ratio_bound_at_m"][1].get<double>(), ratio,
               ratio < bound ? "satisfied" : "VIOLATED");
    fmt::print("  M_l bound (4.27): {:.6g} N/m at x_max = 25 mm (tightest over the stroke {:.6g}); M_l = {:.6g}: {}\n",
               j["ml_bound"].get<double>(), ml_worst, ml, ml < ml_worst ? "satisfied" : "VIOLATED");
    if (!j["alpha1_equals_beta1_k2"].get<bool>()) {
      fmt::print("  note: Table 4.3 prints beta_1 = {} but the backstepping design needs alpha_1 = beta_1 k^2; beta_1 = {:.6g} is used\n",
                 beta1_printed, j["beta1_used"].get<double>());
    }
    fmt::print("  method: {}\n", j["method"].get<std::string>());
    return 0;
  };
}

}  // namespace epclutch::cli
