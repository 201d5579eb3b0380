// SPDX-License-Identifier: Apache-2.0
// epclutch tune TUNE.toml --out DIR [--jobs N] [--batch N] [--resume] [--set KEY=VALUE]...: a design tuned on a
// fleet (docs/tuning.md).

#include <fmt/core.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "commands.hpp"
#include "epclutch/app/tune.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/tune.hpp"
#include "run.hpp"

namespace epclutch::cli {
namespace {

void print_result(const io::TuneSpec& spec, const app::TuneResult& r, const std::filesystem::path& out) {
  fmt::print("tune: {} candidates of {} on {} runs in {} -> {}\n", r.history.size(), r.configuration, r.runs, duration_text(r.wall_time), out.string());
  if (r.best < 0) {
    if (r.complete) fmt::print("  no feasible candidate: {}\n", r.infeasible);
    return;
  }
  const auto& b = r.history[static_cast<std::size_t>(r.best)];
  std::string sets;
  for (const auto& s : b.sets) sets += " " + s;
  fmt::print("  best (candidate {}{}):{}\n", b.index, spec.objectives.size() > 1 ? ", the Pareto point best in the first objective" : "", sets);
  if (!r.complete) return;
  for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
    fmt::print("  {}: tuning fleet {:.6g} (default {:.6g}), holdout fleet {:.6g} (default {:.6g})\n", spec.objectives[i].stat.text(),
               r.best_tuning.objectives[i], r.default_tuning.objectives[i], r.best_holdout.objectives[i], r.default_holdout.objectives[i]);
  }
  if (spec.objectives.size() > 1) fmt::print("  Pareto front: {} candidates (pareto.csv)\n", r.pareto.size());
}

}  // namespace

std::function<int()> register_tune(CLI::App& app) {
  struct Args {
    std::string tune, requirements;
    std::filesystem::path out;
    std::vector<std::string> sets;
    int jobs = 0, batch = 1;
    bool force = false, quiet = false, resume = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("tune", "Tune a campaign configuration's keys on a fleet against objectives and constraints (docs/tuning.md)");
  c->add_option("tune", a->tune, "Tune TOML file")->required();
  c->add_option("-o,--out", a->out, "Output folder: history.csv, summary.json, best.toml (created; replaced only with --force)")->required();
  c->add_option("-j,--jobs", a->jobs, "Threads of each fleet run (default: the machine's cores)")->check(CLI::Range(1, 1024));
  c->add_option("--batch", a->batch, "Clutches of a fleet stepped together, 1-8 (the same results; docs/performance.md)")->check(CLI::Range(1, 8));
  c->add_option("-s,--set", a->sets, "runs=N, seed=N, budget=N, or a scenario key of the tuned configuration: KEY=VALUE, repeatable");
  add_requirements_option(c, a->requirements);
  c->add_flag("--resume", a->resume, "Continue the stopped tuning in --out without running its candidates again");
  c->add_flag("-f,--force", a->force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a->quiet, "No progress or summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const io::TuneSpec spec = io::read_tune(a->tune, with_requirements(a->requirements, a->sets));
    app::TuneOptions o;
    if (a->resume) o.resumed = app::resumed_tune_history(spec, a->out);
    io::OutputDir out(a->out, a->force || a->resume, {a->tune, spec.campaign});  // a bad --out fails before the runs
    o.jobs = a->jobs > 0 ? a->jobs : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    o.batch = a->batch;
    std::atomic<int> stop{0};
    io::defer_interrupts(&stop);  // from here a signal stops the tuning and keeps what is done
    o.stop = &stop;
    const bool tty = !a->quiet && ::isatty(STDERR_FILENO) != 0;
    const auto start = std::chrono::steady_clock::now();
    const long before = static_cast<long>(o.resumed.size());
    if (tty) {
      o.progress = [&](long done, long budget, double best) {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double f = budget > before ? static_cast<double>(std::max(0L, done - before)) / static_cast<double>(budget - before) : 1.0;
        fmt::print(stderr, "\rtune: {} ({}/{} candidates, best {})  ", progress_bar(std::min(1.0, f), t), done, budget,
                   std::isfinite(best) ? fmt::format("{:.6g}", best) : "-");
      };
    }
    const app::TuneResult r = app::tune(spec, o);
    if (tty) fmt::print(stderr, "\n");
    io::defer_interrupts(nullptr);  // writing: a signal now removes the unfinished folder
    app::write_tune(spec, r, out);
    if (!a->quiet) print_result(spec, r, a->out);
    if (!r.complete) {
      fmt::print(stderr, "epclutch: tuning stopped after {} of {} candidates; the history is in {}; continue with --resume\n", r.history.size(),
                 spec.budget, a->out.string());
      return 128 + stop.load();
    }
    return r.best >= 0 ? 0 : 1;
  };
}

}  // namespace epclutch::cli
