// SPDX-License-Identifier: Apache-2.0
#include "epclutch/app/campaign.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/sim/batch.hpp"
#include "epclutch/sim/bound.hpp"
#include "epclutch/sim/metrics.hpp"

namespace epclutch::app {
namespace {
//! Up to `count` threads of `worker` into `threads`, as many as the system starts (the workers
//! share the tasks: fewer threads only take longer); never std::terminate for a thread refused.
template <class W>
void start_threads(std::vector<std::thread>& threads, int count, W& worker) {
  try {
    threads.reserve(static_cast<std::size_t>(std::max(0, count)));
    for (int j = 0; j < count; ++j) threads.emplace_back(worker);
  } catch (const std::exception&) {
  }
}
//! One thread of `worker` into `t`; false where the system does not start it.
template <class W>
bool start_threads(std::thread& t, W& worker) {
  try {
    t = std::thread(worker);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace


using io::InputError;

bool wall_clock_metric(const std::string& name) noexcept { return name == "wall_time_s" || name == "realtime_factor"; }

namespace {

std::string values_text(const io::Campaign& c, const std::vector<std::vector<double>>& values) {
  std::string s;
  for (const auto& kv : c.value_overrides(values)) s += (s.empty() ? "" : ", ") + kv;
  return s;
}

//! The epsilon = "auto" of a dual-mode controller, computed once per distinct controller.
void fill_epsilon(io::Scenario& s, std::mutex& m, std::map<std::string, double>& cache, long& misses) {
  auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller);
  if (dm == nullptr || !s.epsilon_auto) return;
  const std::string key = io::controller_key(s);
  const std::lock_guard<std::mutex> lock(m);  // held while computing: the others wait for the same value
  auto it = cache.find(key);
  if (it == cache.end()) {
    it = cache.emplace(key, auto_epsilon(s, *dm)).first;
    ++misses;
  }
  dm->epsilon = it->second;
}

}  // namespace

CampaignRunner::CampaignRunner(io::Campaign c, bool check, const std::function<void(long, long)>& progress, int jobs_wanted)
    : c_(std::move(c)) {
  // a dual-mode epsilon = "auto" is the calibration of the configuration, made once on its base
  // scenario, unless the campaign varies the controller itself (then per distinct controller)
  const bool varies_controller =
      std::any_of(c_.vary.begin(), c_.vary.end(), [](const sim::VariedKey& k) { return k.key.rfind("controller.", 0) == 0; });
  // the ECU's models are the configuration's nominal clutch, resolved before [vary] (unless it
  // asks for model = "plant"); made once per configuration, as the epsilon
  for (std::size_t k = 0; k < c_.configurations.size(); ++k) {
    auto& conf = c_.configurations[k];
    if (!conf.resolved.empty()) continue;  // resolved where the campaign was read (a rebuilt worker's copy)
    io::Scenario s = c_.templates[k].read();
    for (const auto& note : s.notes) notes_.push_back("configuration \"" + conf.name + "\": " + note);
    auto sets = conf.sets;
    sets.insert(sets.end(), c_.overrides.begin(), c_.overrides.end());
    conf.resolved = io::nominal_ecu_overrides(s, sets);
    if (varies_controller) continue;
    auto* dm = std::get_if<control::DualModeControllerParams>(&s.config.controller);
    if (dm == nullptr || !s.epsilon_auto) continue;
    complete_scenario(s, true);
    conf.resolved.push_back("controller.epsilon=" + fmt::format("{}", std::get<control::DualModeControllerParams>(s.config.controller).epsilon));
  }
  if (!check) return;
  const long n = tasks();
  const auto nc = static_cast<long>(c_.configurations.size());
  // every task's scenario read and probed, on the machine's cores; the error reported is the
  // first task's that fails (every task before it is checked), whatever the threads' order
  std::atomic<long> next{0}, done{0}, first_bad{n};
  std::mutex m;
  std::exception_ptr error;
  auto check_task = [&](long t) {
    const long run = t / nc;
    const int config = static_cast<int>(t % nc);
    const auto values = sim::sample_run(c_.vary, c_.seed, run);
    try {
      io::Scenario s = c_.scenario(config, run, values);
      complete_scenario(s, false);
      if (run == 0) check_budget(s, sim::Recording::MetricsOnly, available_memory());
    } catch (const InputError& e) {
      // the sampled values made the scenario invalid: name the campaign, the run and its values
      const std::string where = e.file() == "--set" ? "" : fmt::format(" ({}{}{})", e.file(), e.line() > 0 ? fmt::format(":{}", e.line()) : "",
                                                                           e.key().empty() ? "" : ": " + e.key());
      long line = c_.vary_lines.empty() ? 0 : c_.vary_lines.front();
      for (std::size_t i = 0; i < c_.vary.size(); ++i) {
        if (c_.vary[i].key == e.key()) line = c_.vary_lines[i];
      }
      throw InputError(c_.file, line, 0, e.key().empty() ? "vary" : e.key(),
                       fmt::format("run {} (configuration \"{}\") samples {}: {}{}; narrow the [vary] range{} so that every run is valid",
                                   run, c_.configurations[static_cast<std::size_t>(config)].name, values_text(c_, values), e.message(), where,
                                   c_.vary.size() > 1 ? "s" : ""));
    }
  };
  auto worker = [&] {
    for (long t; (t = next.fetch_add(1)) < std::min(n, first_bad.load());) {
      try {
        check_task(t);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(m);
        if (t < first_bad.load()) {
          first_bad.store(t);
          error = std::current_exception();
        }
      }
      done.fetch_add(1);
    }
  };
  const long cores = jobs_wanted > 0 ? jobs_wanted : static_cast<long>(std::thread::hardware_concurrency());
  const int jobs = static_cast<int>(std::clamp<long>(cores, 1, std::max(1L, n / 16)));
  std::vector<std::thread> threads;
  start_threads(threads, jobs - 1, worker);
  std::thread last;
  if (progress && start_threads(last, worker)) {
    while (done.load() < n && next.load() < std::min(n, first_bad.load())) {
      progress(done.load(), n);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    last.join();
  } else {
    worker();
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(n, n);
}

io::Scenario CampaignRunner::scenario(long task) const {
  const auto nc = static_cast<long>(c_.configurations.size());
  const long run = task / nc;
  const auto values = sim::sample_run(c_.vary, c_.seed, run);
  io::Scenario s = c_.scenario(static_cast<int>(task % nc), run, values);
  complete_scenario(s, false);
  fill_epsilon(s, m_, epsilon_, epsilon_misses_);
  return s;
}

std::pair<long, long> CampaignRunner::cache_misses() const {
  const std::lock_guard<std::mutex> lock(m_);
  return {floor_misses_, epsilon_misses_};
}

io::Scenario CampaignRunner::prepare(long task, CampaignRow& row) const {
  const auto nc = static_cast<long>(c_.configurations.size());
  row.config = static_cast<int>(task % nc);
  row.run = task / nc;
  row.seed = c_.run_seed(row.run);
  row.values = sim::sample_run(c_.vary, c_.seed, row.run);
  // the plant probe and the budgets were the check's (here or where the campaign was read)
  io::Scenario s = c_.scenario(row.config, row.run, row.values);
  fill_epsilon(s, m_, epsilon_, epsilon_misses_);
  return s;
}

void CampaignRunner::finish(const io::Scenario& s, const sim::SimulationResult& r, CampaignRow& row) const {
  if (r.status != Status::Ok) {
    row.status = "failed";
    row.reason = std::string(status_name(r.status)) + (r.fail_in_observer ? " in the observer" : " in the plant");
    row.metrics.emplace_back("fail_time_s", r.fail_time);
    return;
  }
  double floor = 0.0;
  if (s.config.reference) {
    const std::string key = io::floor_key(s);
    std::optional<double> cached;
    {
      const std::lock_guard<std::mutex> lock(m_);
      if (auto it = floor_.find(key); it != floor_.end()) cached = it->second;
    }
    if (!cached) {
      cached = sim::physical_floor(s.config).floor_mean_abs_error;
      const std::lock_guard<std::mutex> lock(m_);
      if (floor_.emplace(key, *cached).second) ++floor_misses_;
    }
    floor = *cached;
  }
  const sim::RunMetrics m = sim::run_metrics(s.config, r, floor);
  m.walk([&](const std::string& name, const sim::MetricValue* present) {
    if (present == nullptr || wall_clock_metric(name)) return;
    const sim::MetricValue& v = *present;
    if (const auto* d = std::get_if<double>(&v)) row.metrics.emplace_back(name, *d);
    if (const auto* l = std::get_if<long>(&v)) row.metrics.emplace_back(name, static_cast<double>(*l));
    if (const auto* a = std::get_if<std::vector<double>>(&v)) {
      for (std::size_t i = 0; i < a->size(); ++i) row.metrics.emplace_back(fmt::format("{}_{}", name, i + 1), (*a)[i]);
    }
  });
  // per reference step: what wears the valves
  if (m.steps && *m.steps > 0) {
    const auto steps = static_cast<double>(*m.steps);
    row.metrics.emplace_back("valve_openings_per_step", static_cast<double>(m.valve_openings) / steps);
    row.metrics.emplace_back("input_switches_per_step", static_cast<double>(m.input_switches) / steps);
  }
}

CampaignRow CampaignRunner::run(long task) const {
  CampaignRow row;
  const io::Scenario s = prepare(task, row);
  finish(s, sim::simulate(s.config, {}, sim::Recording::MetricsOnly), row);
  return row;
}

std::vector<CampaignRow> CampaignRunner::run_batch(std::span<const long> tasks) const {
  std::vector<CampaignRow> rows(tasks.size());
  std::vector<io::Scenario> scenarios;
  std::vector<sim::SimulationConfig> configs;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    scenarios.push_back(prepare(tasks[i], rows[i]));
    configs.push_back(scenarios.back().config);
  }
  // simulate_batch runs them alone where they cannot share a batch: the rows are the same
  const std::vector<sim::SimulationResult> results = sim::simulate_batch(configs, sim::Recording::MetricsOnly);
  for (std::size_t i = 0; i < tasks.size(); ++i) finish(scenarios[i], results[i], rows[i]);
  return rows;
}

std::vector<CampaignRow> run_campaign(const CampaignRunner& r, std::vector<CampaignRow> done, const CampaignRunOptions& o) {
  const long n = r.tasks();
  const auto nc = static_cast<long>(r.campaign().configurations.size());
  std::vector<char> have(static_cast<std::size_t>(n), 0);
  for (const auto& row : done) have[static_cast<std::size_t>(row.run * nc + row.config)] = 1;
  std::vector<long> todo;
  for (long t = 0; t < n; ++t) {
    if (have[static_cast<std::size_t>(t)] == 0) todo.push_back(t);
  }
  // the work items: single tasks, or runs of one configuration `batch` at a time
  std::vector<std::vector<std::size_t>> items;
  const auto width = static_cast<std::size_t>(std::clamp(o.batch, 1, sim::BatchPlant::kMaxLanes));
  for (long conf = 0; conf < (width > 1 ? nc : 1); ++conf) {
    for (std::size_t i = 0; i < todo.size(); ++i) {
      if (width > 1 && todo[i] % nc != conf) continue;
      if (items.empty() || items.back().size() == width || (width > 1 && todo[items.back().back()] % nc != conf)) items.emplace_back();
      items.back().push_back(i);
    }
  }
  std::vector<std::optional<CampaignRow>> out(todo.size());
  std::atomic<long> next{0}, finished{0}, failed{0};
  std::atomic<bool> abort{false};
  std::exception_ptr error;
  std::mutex error_mutex, row_mutex;
  auto worker = [&] {
    for (;;) {
      if (abort.load() || (o.stop != nullptr && o.stop->load() != 0)) return;
      const long k = next.fetch_add(1);
      if (k >= static_cast<long>(items.size())) return;
      const std::vector<std::size_t>& item = items[static_cast<std::size_t>(k)];
      try {
        if (item.size() == 1) {
          out[item[0]] = r.run(todo[item[0]]);
        } else {
          std::vector<long> tasks;
          for (const std::size_t i : item) tasks.push_back(todo[i]);
          std::vector<CampaignRow> rows = r.run_batch(tasks);
          for (std::size_t j = 0; j < item.size(); ++j) out[item[j]] = std::move(rows[j]);
        }
        for (const std::size_t i : item) failed.fetch_add(out[i]->status != "ok" ? 1 : 0);
        if (o.on_row) {
          const std::lock_guard<std::mutex> lock(row_mutex);
          for (const std::size_t i : item) o.on_row(*out[i]);
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        abort.store(true);
        return;
      }
      finished.fetch_add(static_cast<long>(item.size()));
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(std::max<std::size_t>(1, items.size()))));
  long failed_before = 0;
  for (const auto& row : done) failed_before += row.status != "ok" ? 1 : 0;
  const long already = static_cast<long>(done.size());
  if (jobs == 1 && !o.progress) {
    worker();
  } else {
    std::vector<std::thread> threads;
    start_threads(threads, jobs - 1, worker);
    std::thread last;
    if (o.progress && start_threads(last, worker)) {
      // the calling thread reports; the workers run
      while (finished.load() < static_cast<long>(todo.size()) && !abort.load() && !(o.stop != nullptr && o.stop->load() != 0)) {
        o.progress(already + finished.load(), n, failed_before + failed.load());
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      last.join();
    } else {
      worker();
    }
    for (auto& t : threads) t.join();
    if (o.progress && !error) o.progress(already + finished.load(), n, failed_before + failed.load());
  }
  if (error) std::rethrow_exception(error);
  for (auto& row : out) {
    if (row) done.push_back(std::move(*row));
  }
  std::sort(done.begin(), done.end(), row_before);
  return done;
}

}  // namespace epclutch::app
