// SPDX-License-Identifier: Apache-2.0
// epclutch campaign CAMPAIGN.toml --out DIR [--jobs N] [--batch N] [--set KEY=VALUE]... [--resume] [--keep-traces N]

#include <fmt/core.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "epclutch/io/terminal.hpp"
#include "commands.hpp"
#include "epclutch/app/campaign.hpp"
#include "epclutch/app/compare.hpp"
#include "epclutch/io/campaign_journal.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "run.hpp"

namespace epclutch::cli {
namespace {

struct CampaignArgs {
  std::string campaign, requirements;
  std::filesystem::path out;
  std::vector<std::string> sets;
  int jobs = 0, batch = 1;
  int keep_traces = 0;
  bool force = false, resume = false, quiet = false;
};

std::vector<app::CampaignRow> folder_rows(const io::Campaign& c, const std::filesystem::path& summary, const std::filesystem::path& runs,
                                          const std::filesystem::path& out);

//! The rows a stopped campaign left in `out` (--resume): its runs.csv and its journal (what a
//! killed campaign finished), each checked to be this campaign's.
std::vector<app::CampaignRow> resumed_rows(const io::Campaign& c, const std::filesystem::path& out) {
  std::error_code ec;
  const auto summary = out / "summary.json";
  const auto runs = out / "runs.csv";
  const auto journal = io::CampaignJournal::path_of(out);
  std::vector<app::CampaignRow> rows;
  if (std::filesystem::exists(journal, ec)) rows = io::CampaignJournal::read(c, c.fingerprint(), journal);
  if (!std::filesystem::exists(summary, ec) || !std::filesystem::exists(runs, ec)) {
    if (std::filesystem::exists(journal, ec)) return rows;
    throw io::InputError("--resume", 0, 0, out.string(), "holds no campaign to resume (no summary.json and runs.csv, no journal)");
  }
  std::vector<app::CampaignRow> written = folder_rows(c, summary, runs, out);
  // the folder's rows, then the journal's that it lacks (a run is in one or both)
  const auto nc = static_cast<long>(c.configurations.size());
  std::vector<char> have(static_cast<std::size_t>(c.runs * nc), 0);
  for (const auto& r : written) have[static_cast<std::size_t>(r.run * nc + r.config)] = 1;
  for (auto& r : rows) {
    if (have[static_cast<std::size_t>(r.run * nc + r.config)] == 0) written.push_back(std::move(r));
  }
  return written;
}

std::vector<app::CampaignRow> folder_rows(const io::Campaign& c, const std::filesystem::path& summary, const std::filesystem::path& runs,
                                          const std::filesystem::path& out) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(app::read_text(summary));
  } catch (const nlohmann::json::exception&) {
    throw io::InputError(summary.string(), 0, 0, "", "is not a campaign summary (not JSON)");
  }
  if (!j.contains("fingerprint") || !j["fingerprint"].is_string() || j["fingerprint"].get<std::string>() != c.fingerprint()) {
    throw io::InputError("--resume", 0, 0, out.string(),
                         "holds another campaign (its campaign file, base scenario, runs, seed or --set differ): resume it with "
                         "what started it, or start this one in a new folder");
  }
  return app::parse_runs_csv(c, app::read_text(runs), runs.string());
}

}  // namespace

std::function<int()> register_campaign(CLI::App& app) {
  auto a = std::make_shared<CampaignArgs>();
  CLI::App* c = app.add_subcommand("campaign", "Run a population of clutches (Monte Carlo, sweeps), comparing configurations on the same runs");
  c->add_option("campaign", a->campaign, "Campaign TOML file (docs/campaigns.md)")->required();
  c->add_option("-o,--out", a->out, "Output folder: runs.csv, summary.json (created; replaced only with --force)")->required();
  c->add_option("-j,--jobs", a->jobs, "Threads (default: the machine's cores)")->check(CLI::Range(1, 1024));
  c->add_option("--batch", a->batch, "Runs of one configuration stepped together, 1-8 (the same rows; docs/performance.md)")->check(CLI::Range(1, 8));
  c->add_option("-s,--set", a->sets, "runs=N, seed=N, or a scenario key of every configuration: KEY=VALUE (TOML value), repeatable");
  c->add_option("--keep-traces", a->keep_traces, "Run the N worst runs of each configuration again with their trace (worst/)")
      ->check(CLI::Range(0, 1000));
  add_requirements_option(c, a->requirements);
  c->add_flag("--resume", a->resume, "Continue the stopped campaign in --out without repeating its runs");
  c->add_flag("-f,--force", a->force, "Replace an existing output folder");
  c->add_flag("-q,--quiet", a->quiet, "No progress or summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const auto start = std::chrono::steady_clock::now();
    io::Campaign campaign = io::read_campaign(a->campaign, with_requirements(a->requirements, a->sets));
    std::vector<app::CampaignRow> done;
    const auto journal_path = io::CampaignJournal::path_of(a->out);
    std::error_code jec;
    if (a->resume) {
      done = resumed_rows(campaign, a->out);
    } else if (std::filesystem::exists(journal_path, jec) && !a->force) {
      throw io::InputError("--out", 0, 0, a->out.string(),
                           "has the journal of a stopped campaign (" + journal_path.string() +
                               "): continue it with --resume, or pass --force to start again");
    }
    std::vector<std::filesystem::path> inputs = {a->campaign};
    for (const auto& conf : campaign.configurations) inputs.push_back(conf.base);
    io::OutputDir out(a->out, a->force || a->resume, inputs);  // a bad --out fails before the runs
    if (!a->resume) std::filesystem::remove(journal_path, jec);   // --force: a stopped campaign's journal goes
    const bool tty = !a->quiet && ::isatty(STDERR_FILENO) != 0;
    const long tasks = campaign.runs * static_cast<long>(campaign.configurations.size());
    std::atomic<int> stop{0};
    io::defer_interrupts(&stop);  // from here a signal stops the campaign and keeps what is done
    auto check_progress = [&](long k, long n) {
      if (tty && n > 200) fmt::print(stderr, "\rcampaign: checking the runs' scenarios {}/{}  ", k, n);
    };
    const int jobs = a->jobs > 0 ? a->jobs : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    const app::CampaignRunner runner(std::move(campaign), true, check_progress, jobs);
    if (tty && tasks > 200) fmt::print(stderr, "\r{:60}\r", "");
    for (const auto& note : runner.notes()) fmt::print(stderr, "epclutch: warning: {}\n", epclutch::io::terminal_safe(note));
    app::CampaignRunOptions o;
    o.jobs = jobs;
    o.batch = a->batch;
    o.stop = &stop;
    // every finished row into the journal at once: a campaign killed keeps what it finished
    io::CampaignJournal journal(runner.campaign(), runner.campaign().fingerprint(), journal_path, done);
    o.on_row = [&journal](const app::CampaignRow& r) { journal.append(r); };
    const long before = static_cast<long>(done.size());
    bool shown = false;
    const auto run_start = std::chrono::steady_clock::now();  // the time left from the runs' own pace
    if (tty) {
      o.progress = [&](long k, long n, long failed) {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        const double f = n > before ? static_cast<double>(k - before) / static_cast<double>(n - before) : 1.0;
        shown = true;
        fmt::print(stderr, "\rcampaign: {} ({}/{} runs, {} failed)  ", progress_bar(f, t), k, n, failed);
      };
    }
    std::vector<app::CampaignRow> rows = app::run_campaign(runner, std::move(done), o);
    if (shown) fmt::print(stderr, "\n");
    const bool complete = static_cast<long>(rows.size()) == runner.tasks();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    io::defer_interrupts(nullptr);  // writing: a signal now removes the unfinished folder
    app::write_campaign(runner, rows, complete, complete ? a->keep_traces : 0, wall, out);
    journal.remove();  // the folder has every row now
    const io::Campaign& cp = runner.campaign();
    if (!a->quiet) {
      fmt::print("campaign: {} of {} runs x {} configurations done in {} -> {}\n", rows.size() / cp.configurations.size(), cp.runs,
                 cp.configurations.size(), duration_text(wall), a->out.string());
      fmt::print("{}", app::summary_text(cp, rows));
      for (std::size_t k = 0; k < cp.configurations.size(); ++k) {
        const auto worst = app::worst_rows(rows, static_cast<int>(k), 1);
        if (worst.empty()) continue;
        fmt::print("  worst run of {}: {}\n", cp.configurations[k].name,
                   cp.reproduce_command(static_cast<int>(k), worst[0]->run, worst[0]->values,
                                        fmt::format("run-{}-{}", cp.configurations[k].name, worst[0]->run)));
      }
    }
    if (!complete) {
      fmt::print(stderr, "epclutch: campaign stopped after {} of {} tasks; the rows done are in {}; continue with --resume\n", rows.size(),
                 runner.tasks(), a->out.string());
      return 128 + stop.load();
    }
    return 0;
  };
}

}  // namespace epclutch::cli
