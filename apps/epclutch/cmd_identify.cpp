// epclutch identify LOG.csv --method ballistic|partitioned [--partitions N] [--basis NAME] --out DIR
// Off-line estimation of the clutch load (Appendix A): fits the load weights theta to a log by
// nonlinear least squares on simulated positions; writes fit.json and trace.csv (the fitted
// simulation and the pressure estimate (A.26) beside the log).

#include <fmt/core.h>
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "epclutch/identification/load_fit.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"

namespace epclutch::cli {
namespace {

//! "a,b,c" into doubles; InputError naming the option otherwise.
std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> v;
  std::string_view s(text);
  if (!s.empty() && s.front() == '[' && s.back() == ']') s = s.substr(1, s.size() - 2);
  while (true) {
    const auto comma = s.find(',');
    const std::string_view item = s.substr(0, comma);
    double x = 0.0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), x);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(x)) {
      throw io::InputError(option, 0, 0, text, "expected a comma-separated list of finite numbers");
    }
    v.push_back(x);
    if (comma == std::string_view::npos) break;
    s = s.substr(comma + 1);
  }
  return v;
}

void set_weights(const std::string& option, const std::string& text, int n, std::array<double, 4>& dst) {
  const auto v = parse_list(option, text);
  if (static_cast<int>(v.size()) != n) {
    throw io::InputError(option, 0, 0, text, fmt::format("the basis has {} weights, {} were given", n, v.size()));
  }
  for (int i = 0; i < n; ++i) dst[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i)];
}

}  // namespace

std::function<int()> register_identify(CLI::App& app) {
  struct Args {
    std::string log, method = "ballistic", basis, plant = "thesis-appendix-a", theta0, lower, upper;
    std::vector<std::string> sets;
    int partitions = 0;
    double pressure_weight = 0.0, step = 1e-4;
    bool single_stage = false, force = false, quiet = false;
    std::filesystem::path out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("identify", "Fit the clutch load weights theta to a log (Appendix A)");
  c->add_option("log", a->log, "LOG.csv: t_s, y_m (or y_meas_m), u_supply,u_exhaust (or u); p_a_pa (or p_a_meas_pa) for the pressure error")
      ->required();
  c->add_option("--method", a->method, "ballistic (one run over the log) or partitioned (re-initialised from the measured position)")
      ->check(CLI::IsMember({"ballistic", "partitioned"}));
  c->add_option("--partitions", a->partitions, "N of the partitioned method (>= 2)");
  c->add_option("--basis", a->basis, "load basis: appendix-a (three splines, A.14-A.21) or thesis-ch3 (two splines, 3.5); default: the plant's");
  c->add_option("--plant", a->plant, "plant preset of the model inside the fit (default thesis-appendix-a)");
  c->add_option("--set", a->sets, "plant.KEY=VALUE or valves.KEY=VALUE overrides of the model");
  c->add_option("--theta0", a->theta0, "start weights a,b[,c] (default: Appendix A Table 1 ballistic, or [4,5] for thesis-ch3)");
  c->add_option("--lower", a->lower, "lower bounds of the weights");
  c->add_option("--upper", a->upper, "upper bounds of the weights");
  c->add_option("--pressure-weight", a->pressure_weight, "> 0 adds pressure residuals (p_A,sim - p_A,log) * W [m/Pa] to the cost")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--step", a->step, "Euler step of the simulation inside the fit [s] (default 1e-4)")->check(CLI::PositiveNumber);
  c->add_flag("--single-stage", a->single_stage, "skip the coarse stage");
  c->add_option("--out", a->out, "Output folder")->required();
  c->add_flag("--force", a->force, "Replace an existing output folder");
  c->add_flag("--quiet", a->quiet, "No summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const bool partitioned = a->method == "partitioned";
    if (partitioned && a->partitions < 2) {
      throw io::InputError("--partitions", 0, 0, std::to_string(a->partitions), "the partitioned method needs --partitions N with N >= 2");
    }
    if (!partitioned && a->partitions > 1) {
      throw io::InputError("--partitions", 0, 0, std::to_string(a->partitions), "--partitions applies to --method partitioned only");
    }
    for (const auto& kv : a->sets) {
      if (kv.rfind("plant.", 0) != 0 && kv.rfind("valves.", 0) != 0) {
        throw io::InputError("--set", 0, 0, kv, "identify takes plant.KEY=VALUE and valves.KEY=VALUE overrides only");
      }
    }
    // the model of the fit: the plant preset and valves with the overrides; the simulation
    // table is not used (its duration only satisfies the scenario's own checks)
    std::vector<std::string> sets = a->sets;
    sets.emplace_back("simulation.duration_s=1");
    io::Scenario sc = io::scenario_from_plant_preset(a->plant, sets);
    plant::PlantParams model = sc.config.plant;
    if (!a->basis.empty()) {
      if (a->basis == "appendix-a") {
        model.load.basis = physics::LoadBasis::appendix_a();
      } else if (a->basis == "thesis-ch3") {
        model.load.basis = physics::LoadBasis::thesis_ch3();
      } else {
        throw io::InputError("--basis", 0, 0, a->basis, "expected appendix-a or thesis-ch3 (the exponential load has no weights to fit)");
      }
    }
    if (model.load.basis.kind() == physics::LoadBasisKind::Exponential) {
      throw io::InputError("--basis", 0, 0, "exponential", "the exponential load has no weights to fit: choose appendix-a or thesis-ch3");
    }
    const int n = model.load.basis.size();
    identification::FitSettings s = identification::default_settings(model.load.basis);
    if (!a->theta0.empty()) set_weights("--theta0", a->theta0, n, s.theta0);
    if (!a->lower.empty()) set_weights("--lower", a->lower, n, s.lower);
    if (!a->upper.empty()) set_weights("--upper", a->upper, n, s.upper);
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!(s.lower[k] < s.upper[k])) {
        throw io::InputError("--lower", 0, 0, a->lower, fmt::format("the lower bound of theta_{} is not below its upper bound", i + 1));
      }
    }
    s.method = partitioned ? identification::Method::Partitioned : identification::Method::Ballistic;
    s.partitions = partitioned ? a->partitions : 1;
    s.pressure_weight = a->pressure_weight;
    s.step = a->step;
    s.two_stage = !a->single_stage;

    const sim::Log log = io::read_log(a->log);
    if (const std::string why = identification::check_log(log, model); !why.empty()) {
      throw io::InputError(a->log, 0, 0, "", why);
    }
    if (s.pressure_weight > 0.0 && log.p_a.empty()) {
      throw io::InputError("--pressure-weight", 0, 0, fmt::format("{}", s.pressure_weight),
                           a->log + " has no p_a_pa (or p_a_meas_pa) column to fit pressures to");
    }
    identification::FitResult r;
    try {
      r = identification::fit_load(model, sc.config.valves, log, s);
    } catch (const std::invalid_argument& e) {
      throw io::InputError(a->log, 0, 0, "", e.what());
    }
    io::OutputDir out(a->out, a->force);
    nlohmann::ordered_json j;
    j["theta"] = std::vector<double>(r.theta.begin(), r.theta.begin() + n);
    j["method"] = a->method;
    j["partitions"] = s.partitions;
    j["position_error"] = r.position_error;
    j["pressure_error"] = r.pressure_error >= 0.0 ? nlohmann::ordered_json(r.pressure_error) : nlohmann::ordered_json(nullptr);
    j["iterations"] = r.iterations;
    j["wall_time_s"] = r.wall_time;
    auto first_n = [n](const std::array<double, 4>& v) { return std::vector<double>(v.begin(), v.begin() + n); };
    j["theta_std"] = first_n(r.theta_std);
    j["converged"] = r.converged;
    j["basis"] = std::string(model.load.basis.name());
    j["plant"] = a->plant;
    j["log"] = a->log;
    j["samples"] = log.t.size();
    j["position_rms_m"] = r.position_rms;
    j["pressure_rms_pa"] = r.pressure_rms >= 0.0 ? nlohmann::ordered_json(r.pressure_rms) : nlohmann::ordered_json(nullptr);
    j["pressure_error_a26"] = r.pressure_error_a26 >= 0.0 ? nlohmann::ordered_json(r.pressure_error_a26) : nlohmann::ordered_json(nullptr);
    j["pressure_rms_a26_pa"] = r.pressure_rms_a26 >= 0.0 ? nlohmann::ordered_json(r.pressure_rms_a26) : nlohmann::ordered_json(nullptr);
    j["jacobian_condition"] = r.condition;
    j["cost"] = r.cost;
    j["two_stage"] = s.two_stage;
    if (s.two_stage) {
      j["theta_coarse"] = first_n(r.theta_coarse);
      j["regressor_condition"] = r.regressor_condition;
    }
    j["start"] = r.start;
    j["theta_start"] = first_n(r.theta_start);
    j["step_s"] = s.step;
    j["pressure_weight"] = s.pressure_weight;
    j["theta0"] = std::vector<double>(s.theta0.begin(), s.theta0.begin() + n);
    j["solver_report"] = r.report;
    {
      std::ofstream f(out.path() / "fit.json", std::ios::binary);
      f << j.dump(2) << '\n';
      if (!f) throw std::runtime_error("cannot write fit.json");
    }
    {
      std::ofstream f(out.path() / "trace.csv", std::ios::binary);
      f << "t_s,y_meas_m,y_sim_m,p_a_sim_pa,p_a_est_pa" << (log.p_a.empty() ? "" : ",p_a_meas_pa") << '\n';
      fmt::memory_buffer line;
      for (std::size_t k = 0; k < log.t.size(); ++k) {
        line.clear();
        fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", log.t[k], log.y[k], r.y_sim[k], r.p_a_sim[k], r.p_a_est[k]);
        if (!log.p_a.empty()) fmt::format_to(std::back_inserter(line), ",{}", log.p_a[k]);
        line.push_back('\n');
        f.write(line.data(), static_cast<std::streamsize>(line.size()));
      }
      if (!f) throw std::runtime_error("cannot write trace.csv");
    }
    out.commit();
    if (!a->quiet) {
      std::string th;
      for (int i = 0; i < n; ++i) {
        th += fmt::format("{}{:.5g} +- {:.2g}", i > 0 ? ", " : "", r.theta[static_cast<std::size_t>(i)], r.theta_std[static_cast<std::size_t>(i)]);
      }
      fmt::print("identify: theta = [{}], position rms {:.3g} mm", th, 1e3 * r.position_rms);
      if (r.pressure_rms >= 0.0) {
        fmt::print(", pressure rms {:.2f} kPa simulated / {:.2f} kPa (A.26)", 1e-3 * r.pressure_rms, 1e-3 * r.pressure_rms_a26);
      }
      fmt::print(", {} iterations in {:.2f} s -> {}\n", r.iterations, r.wall_time, a->out.string());
    }
    if (!r.converged) {
      fmt::print(stderr, "epclutch: identify: the fit did not converge ({}; Jacobian condition {:.3g}); {} holds the last iterate\n",
                 r.report, r.condition, (a->out / "fit.json").string());
      return 1;
    }
    return 0;
  };
}

}  // namespace epclutch::cli
