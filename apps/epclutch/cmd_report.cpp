// SPDX-License-Identifier: Apache-2.0
// epclutch report RUN... --out report.html [--force] [--points N]: one self-contained HTML page
// with the runs' zoomable plots overlaid, their metrics and steps (plotly.js inlined); or the page
// of one campaign folder.

#include <fmt/core.h>

#include <memory>

#include "commands.hpp"
#include "epclutch/app/report.hpp"

namespace epclutch::cli {

std::function<int()> register_report(CLI::App& app) {
  struct Args {
    std::vector<std::filesystem::path> runs;
    std::filesystem::path out;
    bool force = false, quiet = false;
    std::size_t points = 6000;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("report", "One self-contained HTML page of runs (zoomable plots overlaid, metrics, each step's verdict, "
                                              "scenario diff) or of a campaign folder (distributions, sensitivity, worst runs)");
  c->add_option("runs", a->runs, "Run folders (the --out of simulate, replay, observe or identify), or one campaign folder")->required();
  c->add_option("-o,--out", a->out, "The HTML file to write")->required();
  c->add_option("--points", a->points, "Most points drawn per series (longer runs become min/max envelopes)")->check(CLI::Range(100, 1000000));
  c->add_flag("-f,--force", a->force, "Replace an existing file");
  c->add_flag("-q,--quiet", a->quiet, "No summary");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    app::write_report(a->runs, a->out, a->force, a->points);
    if (!a->quiet) fmt::print("report: {} folder{} -> {}\n", a->runs.size(), a->runs.size() == 1 ? "" : "s", a->out.string());
    return 0;
  };
}

}  // namespace epclutch::cli
