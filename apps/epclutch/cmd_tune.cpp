// epclutch tune TUNE.toml --out DIR [--jobs N] [--set KEY=VALUE]...: a design tuned on a fleet
// (docs/tuning.md).

#include <fmt/core.h>
#include <unistd.h>

#include <memory>
#include <thread>

#include "commands.hpp"
#include "epclutch/app/tune.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/tune.hpp"

namespace epclutch::cli {

std::function<int()> register_tune(CLI::App& app) {
  struct Args {
    std::string tune, requirements;
    std::filesystem::path out;
    std::vector<std::string> sets;
    int jobs = 0;
    bool force = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("tune", "Tune a campaign configuration's keys on a fleet against an objective and constraints (docs/tuning.md)");
  c->add_option("tune", a->tune, "Tune TOML file")->required();
  c->add_option("-o,--out", a->out, "Output folder: history.csv, summary.json, best.toml (created; replaced only with --force)")->required();
  c->add_option("-j,--jobs", a->jobs, "Threads of each fleet run (default: the machine's cores)")->check(CLI::Range(1, 1024));
  c->add_option("-s,--set", a->sets, "runs=N, seed=N, budget=N, or a scenario key of the tuned configuration: KEY=VALUE, repeatable");
  add_requirements_option(c, a->requirements);
  c->add_flag("-f,--force", a->force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a->quiet, "No progress or summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const io::TuneSpec spec = io::read_tune(a->tune, with_requirements(a->requirements, a->sets));
    io::OutputDir out(a->out, a->force, {a->tune, spec.campaign});  // a bad --out fails before the runs
    app::TuneOptions o;
    o.jobs = a->jobs > 0 ? a->jobs : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    const bool tty = !a->quiet && ::isatty(STDERR_FILENO) != 0;
    if (tty) {
      o.progress = [](long done, long budget, double best) {
        fmt::print(stderr, "\rtune: {}/{} candidates, best objective {}   ", done, budget, std::isfinite(best) ? fmt::format("{:.6g}", best) : "-");
      };
    }
    const app::TuneResult r = app::tune(spec, o);
    if (tty) fmt::print(stderr, "\n");
    app::write_tune(spec, r, out);
    if (!a->quiet) {
      fmt::print("tune: {} candidates of {} on {} runs in {:.1f} s -> {}\n", r.history.size(), r.configuration, r.runs, r.wall_time, a->out.string());
      if (r.best < 0) {
        fmt::print("  no feasible candidate: {}\n", r.infeasible);
      } else {
        const auto& b = r.history[static_cast<std::size_t>(r.best)];
        std::string sets;
        for (const auto& s : b.sets) sets += " " + s;
        fmt::print("  best (candidate {}):{}\n", b.index, sets);
        fmt::print("  {}: tuning fleet {:.6g} (default {:.6g}), holdout fleet {:.6g} (default {:.6g})\n", spec.objective.text(), r.best_tuning.objective,
                   r.default_tuning.objective, r.best_holdout.objective, r.default_holdout.objective);
      }
    }
    return r.best >= 0 ? 0 : 1;
  };
}

}  // namespace epclutch::cli
