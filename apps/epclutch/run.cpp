#include "run.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <string_view>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::cli {

std::vector<double> parse_numbers(const std::string& option, const std::string& text) {
  std::vector<double> v;
  if (text.empty()) return v;
  std::string_view s(text);
  if (s.size() >= 2 && s.front() == '[' && s.back() == ']') s = s.substr(1, s.size() - 2);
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

int run_scenario(const io::Scenario& s, const RunOptions& o) {
  io::OutputDir out(o.out, o.force);  // a bad --out fails before the run
  const bool show_progress = !o.quiet && ::isatty(STDERR_FILENO) != 0;
  sim::ProgressFn progress;
  if (show_progress) {
    progress = [&](double f) { fmt::print(stderr, "\r{}: {:5.1f} %", o.command, 100.0 * f); };
  }
  const sim::SimulationResult r = app::run_checked(s, progress);
  if (show_progress) fmt::print(stderr, "\r{}: 100.0 %\n", o.command);
  const sim::Metrics m = app::write_run(s, r, out);
  if (!o.quiet) {
    fmt::print("{}: {} samples, {:.3g} s simulated in {:.3g} s (real-time factor {:.0f}) -> {}\n", o.command,
               r.trace.rows(), m.number("duration_s"), r.wall_time, m.number("realtime_factor"), o.out.string());
  }
  return 0;
}

}  // namespace epclutch::cli
