// epclutch analyze --preset NAME [--json]: the stability analysis of Chapter 4 for a controller
// preset: epsilon (Remark 4.2.3), the alpha_2/lambda_2 bound (4.32), the M_l bound (4.27).

#include <fmt/core.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "epclutch/control/analysis.hpp"
#include "epclutch/control/presets.hpp"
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
    const auto p = control::controller_preset(a->preset);
    if (!p) throw io::InputError("--preset", 0, 0, a->preset, "unknown controller preset (pre-prototype, prototype)");
    double beta1_printed = 0.0;
    for (const auto& info : control::controller_presets()) {
      if (info.name == a->preset) beta1_printed = info.beta1_printed;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto eps = control::attraction_level(*p);
    auto printed = *p;
    printed.local.beta1 = beta1_printed;
    const auto eps_printed = control::attraction_level(printed);
    const auto ab = control::alpha_ratio_bound(p->model);
    const auto ml = control::ml_bound(p->model);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double ratio = p->global.alpha2 / p->global.lambda2;
    const auto& e = p->model.load.basis.exponential_params();
    const bool consistent = std::abs(p->local.alpha1 - beta1_printed * p->local.k * p->local.k) <= 1e-9 * p->local.alpha1;
    nlohmann::ordered_json j;
    j["preset"] = a->preset;
    j["attraction_level"] = eps.epsilon;
    j["attraction_level_thesis"] = a->preset == "pre-prototype" ? 9.7e-7 : 4.5e-7;
    j["attraction_level_with_printed_beta1"] = eps_printed.epsilon;
    j["attraction_reference_worst_m"] = eps.x1s_worst;
    j["attraction_boundary_xi"] = {eps.xi_worst.xi1, eps.xi_worst.xi2, eps.xi_worst.xi3};
    j["attraction_evaluations"] = eps.evaluations + eps_printed.evaluations;
    j["alpha_ratio_bound"] = ab.bound;
    j["alpha_ratio_bound_at_m"] = {ab.x1, ab.x1s};
    j["alpha_ratio"] = ratio;
    j["alpha_ratio_ok"] = ratio < ab.bound;
    j["ml_bound"] = ml.at_x_max;
    j["ml_bound_worst"] = ml.worst;
    j["ml"] = e.m;
    j["ml_ok"] = e.m < ml.worst;
    j["beta1_used"] = p->local.beta1;
    j["beta1_printed"] = beta1_printed;
    j["alpha1_equals_beta1_k2"] = consistent;
    j["method"] =
        "epsilon: min of V1 on the boundary |a(xi)| = R T0 Umax over rays from xi = 0 (first crossing by march + "
        "bisection), multistart (400 directions x 26 references) + Nelder-Mead over (direction, x1*); alpha bound: min of "
        "the right-hand side of (4.32) on a 201 x 201 grid of (x1, x1*) in [0, 25 mm]^2 refined by Nelder-Mead, L'Hospital "
        "limit on the diagonal";
    j["wall_time_s"] = wall;
    if (a->json) {
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("stability analysis, controller preset {} (Table 4.3, model Table 4.2)\n", a->preset);
    fmt::print("  attraction level epsilon (Remark 4.2.3): {:.4g} (thesis {:.2g}); with the printed beta_1 = {}: {:.4g}\n",
               eps.epsilon, j["attraction_level_thesis"].get<double>(), beta1_printed, eps_printed.epsilon);
    fmt::print("    worst reference x1* = {:.4g} mm, limiting boundary point xi = ({:.3g}, {:.3g}, {:.3g})\n", 1e3 * eps.x1s_worst,
               eps.xi_worst.xi1, eps.xi_worst.xi2, eps.xi_worst.xi3);
    fmt::print("  alpha_2/lambda_2 bound (4.32): {:.6g} at x1 = {:.3g} mm, x1* = {:.3g} mm; preset {:.4g}: {}\n", ab.bound,
               1e3 * ab.x1, 1e3 * ab.x1s, ratio, ratio < ab.bound ? "satisfied" : "VIOLATED");
    fmt::print("  M_l bound (4.27): {:.6g} N/m at x_max = 25 mm (tightest over the stroke {:.6g}); M_l = {:.6g}: {}\n", ml.at_x_max,
               ml.worst, e.m, e.m < ml.worst ? "satisfied" : "VIOLATED");
    if (!consistent) {
      fmt::print("  note: Table 4.3 prints beta_1 = {} but the backstepping design needs alpha_1 = beta_1 k^2; beta_1 = {:.6g} is used\n",
                 beta1_printed, p->local.beta1);
    }
    fmt::print("  method: {}\n", j["method"].get<std::string>());
    return 0;
  };
}

}  // namespace epclutch::cli
