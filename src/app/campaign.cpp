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
#include "epclutch/sim/bound.hpp"
#include "epclutch/sim/metrics.hpp"

namespace epclutch::app {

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
    it = cache.emplace(key, control::attraction_level(*dm).epsilon).first;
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
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  if (progress) {
    std::thread last(worker);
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

CampaignRow CampaignRunner::run(long task) const {
  const auto nc = static_cast<long>(c_.configurations.size());
  CampaignRow row;
  row.config = static_cast<int>(task % nc);
  row.run = task / nc;
  row.seed = c_.run_seed(row.run);
  row.values = sim::sample_run(c_.vary, c_.seed, row.run);
  // the plant probe and the budgets were the check's (here or where the campaign was read)
  io::Scenario s = c_.scenario(row.config, row.run, row.values);
  fill_epsilon(s, m_, epsilon_, epsilon_misses_);
  const sim::SimulationResult r = sim::simulate(s.config, {}, sim::Recording::MetricsOnly);
  if (r.status != Status::Ok) {
    row.status = "failed";
    row.reason = std::string(status_name(r.status)) + (r.fail_in_observer ? " in the observer" : " in the plant");
    row.metrics.emplace_back("fail_time_s", r.fail_time);
    return row;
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
  const sim::Metrics m = sim::run_metrics(s.config, r, floor);
  for (const auto& [name, v] : m.items) {
    if (wall_clock_metric(name)) continue;
    if (const auto* d = std::get_if<double>(&v)) row.metrics.emplace_back(name, *d);
    if (const auto* l = std::get_if<long>(&v)) row.metrics.emplace_back(name, static_cast<double>(*l));
    if (const auto* a = std::get_if<std::vector<double>>(&v)) {
      for (std::size_t i = 0; i < a->size(); ++i) row.metrics.emplace_back(fmt::format("{}_{}", name, i + 1), (*a)[i]);
    }
  }
  // per reference step: what wears the valves
  if (const auto* steps = m.find("steps"); steps != nullptr && m.number("steps") > 0.0) {
    row.metrics.emplace_back("valve_openings_per_step", m.number("valve_openings") / m.number("steps"));
    row.metrics.emplace_back("input_switches_per_step", m.number("input_switches") / m.number("steps"));
  }
  return row;
}

namespace {
bool row_before(const CampaignRow& a, const CampaignRow& b) { return a.run != b.run ? a.run < b.run : a.config < b.config; }
}  // namespace

std::vector<CampaignRow> run_campaign(const CampaignRunner& r, std::vector<CampaignRow> done, const CampaignRunOptions& o) {
  const long n = r.tasks();
  const auto nc = static_cast<long>(r.campaign().configurations.size());
  std::vector<char> have(static_cast<std::size_t>(n), 0);
  for (const auto& row : done) have[static_cast<std::size_t>(row.run * nc + row.config)] = 1;
  std::vector<long> todo;
  for (long t = 0; t < n; ++t) {
    if (have[static_cast<std::size_t>(t)] == 0) todo.push_back(t);
  }
  std::vector<std::optional<CampaignRow>> out(todo.size());
  std::atomic<long> next{0}, finished{0}, failed{0};
  std::atomic<bool> abort{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      if (abort.load() || (o.stop != nullptr && o.stop->load() != 0)) return;
      const long i = next.fetch_add(1);
      if (i >= static_cast<long>(todo.size())) return;
      try {
        out[static_cast<std::size_t>(i)] = r.run(todo[static_cast<std::size_t>(i)]);
        if (out[static_cast<std::size_t>(i)]->status != "ok") failed.fetch_add(1);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        abort.store(true);
        return;
      }
      finished.fetch_add(1);
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(std::max<std::size_t>(1, todo.size()))));
  long failed_before = 0;
  for (const auto& row : done) failed_before += row.status != "ok" ? 1 : 0;
  const long already = static_cast<long>(done.size());
  if (jobs == 1 && !o.progress) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
    if (o.progress) {
      // the calling thread reports; the workers run
      std::thread last(worker);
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

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number_text(double v) { return fmt::format("{}", v); }

//! Every metric name any row has, first seen in run order.
std::vector<std::string> metric_columns(const std::vector<CampaignRow>& rows) {
  std::vector<std::string> names;
  std::map<std::string, bool> seen;
  for (const auto& row : rows) {
    for (const auto& [name, v] : row.metrics) {
      if (seen.emplace(name, true).second) names.push_back(name);
    }
  }
  return names;
}

//! Splits one CSV line (quotes as runs_csv writes them).
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        f.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        f.back() += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      f.emplace_back();
    } else {
      f.back() += ch;
    }
  }
  return f;
}

const double* metric(const CampaignRow& r, const std::string& name) {
  for (const auto& [k, v] : r.metrics) {
    if (k == name) return &v;
  }
  return nullptr;
}

//! The linear-interpolation percentile of sorted values (numpy's default).
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

std::string runs_csv(const io::Campaign& c, std::vector<CampaignRow> rows) {
  std::sort(rows.begin(), rows.end(), row_before);
  const auto metrics = metric_columns(rows);
  std::string out = "run,configuration,seed";
  for (const auto& v : c.value_columns()) out += "," + csv_field(v);
  out += ",status,reason";
  for (const auto& m : metrics) out += "," + csv_field(m);
  out += "\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{}", r.run, csv_field(c.configurations.at(static_cast<std::size_t>(r.config)).name), r.seed);
    for (const auto& v : r.values) {
      for (double x : v) out += "," + number_text(x);
    }
    out += "," + r.status + "," + csv_field(r.reason);
    // a row's metrics come in the columns' order (the columns are their first-seen union): one
    // walk, with a search only where a row differs
    std::size_t j = 0;
    for (const auto& m : metrics) {
      out += ",";
      if (j < r.metrics.size() && r.metrics[j].first == m) {
        out += number_text(r.metrics[j++].second);
      } else if (const double* v = metric(r, m)) {
        out += number_text(*v);
      }
    }
    out += "\n";
  }
  return out;
}

std::vector<CampaignRow> parse_runs_csv(const io::Campaign& c, const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(file, 1, 0, "", "empty: not the runs.csv of a campaign");
  const auto header = split_csv(line);
  const auto values = c.value_columns();
  const std::size_t fixed = 3 + values.size() + 2;
  bool ok = header.size() >= fixed && header[0] == "run" && header[1] == "configuration" && header[2] == "seed";
  for (std::size_t i = 0; ok && i < values.size(); ++i) ok = header[3 + i] == values[i];
  ok = ok && header[3 + values.size()] == "status" && header[4 + values.size()] == "reason";
  if (!ok) throw InputError(file, 1, 0, "", "its columns are not this campaign's ([vary] keys differ): resume only the campaign that wrote it");
  std::vector<CampaignRow> rows;
  long ln = 1;
  std::vector<char> seen(static_cast<std::size_t>(c.runs) * c.configurations.size(), 0);
  while (std::getline(in, line)) {
    ++ln;
    if (line.empty()) continue;
    const auto f = split_csv(line);
    auto bad = [&](const std::string& why) { throw InputError(file, ln, 0, "", why + ": resume only the campaign that wrote it, as it wrote it"); };
    if (f.size() != header.size()) bad(fmt::format("{} fields where the header has {}", f.size(), header.size()));
    CampaignRow r;
    char* end = nullptr;
    r.run = std::strtol(f[0].c_str(), &end, 10);
    if (f[0].empty() || *end != '\0' || r.run < 0 || r.run >= c.runs) bad("run \"" + io::echo(f[0]) + "\" is not a run of this campaign");
    r.config = -1;
    for (std::size_t k = 0; k < c.configurations.size(); ++k) {
      if (c.configurations[k].name == f[1]) r.config = static_cast<int>(k);
    }
    if (r.config < 0) bad("configuration \"" + io::echo(f[1]) + "\" is not one of this campaign's");
    r.seed = std::strtoull(f[2].c_str(), &end, 10);
    if (r.seed != c.run_seed(r.run)) bad("the seed of run " + std::to_string(r.run) + " is not this campaign's (another seed)");
    auto& s = seen[static_cast<std::size_t>(r.run) * c.configurations.size() + static_cast<std::size_t>(r.config)];
    if (s != 0) bad("run " + std::to_string(r.run) + " of \"" + f[1] + "\" appears twice");
    s = 1;
    // the sampled values are the campaign's own (sampled again: the same numbers)
    r.values = sim::sample_run(c.vary, c.seed, r.run);
    std::size_t col = 3;
    for (const auto& v : r.values) {
      for (double x : v) {
        if (f[col] != number_text(x)) bad("the sampled values of run " + std::to_string(r.run) + " are not this campaign's");
        ++col;
      }
    }
    r.status = f[col];
    r.reason = f[col + 1];
    if (r.status != "ok" && r.status != "failed") bad("status \"" + io::echo(r.status) + "\" is neither ok nor failed");
    for (std::size_t k = fixed; k < header.size(); ++k) {
      if (f[k].empty()) continue;
      const double v = std::strtod(f[k].c_str(), &end);
      if (*end != '\0') bad("\"" + io::echo(f[k]) + "\" in column " + header[k] + " is not a number");
      r.metrics.emplace_back(header[k], v);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<const CampaignRow*> worst_rows(const std::vector<CampaignRow>& rows, int config, int n) {
  std::vector<std::pair<double, const CampaignRow*>> v;
  for (const auto& r : rows) {
    if (r.config != config || r.status != "ok") continue;
    const double* x = metric(r, "floor_ratio");
    if (x == nullptr) x = metric(r, "mean_abs_position_error_m");
    if (x != nullptr) v.emplace_back(*x, &r);
  }
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<const CampaignRow*> out;
  for (std::size_t i = 0; i < v.size() && static_cast<int>(i) < n; ++i) out.push_back(v[i].second);
  return out;
}

bool lost_track(const CampaignRow& r) {
  const double* fr = metric(r, "floor_ratio");
  const double* loss = metric(r, "longest_estimate_loss_s");
  return (fr != nullptr && !(*fr <= kLostFloorRatio)) || (loss != nullptr && *loss >= kLostEstimateTime);
}

std::string summary_json(const io::Campaign& c, const std::vector<CampaignRow>& rows, bool complete, int worst, double wall_time) {
  nlohmann::ordered_json j;
  j["campaign"] = c.file;
  j["runs"] = c.runs;
  j["seed"] = c.seed;
  j["complete"] = complete;
  j["tasks_done"] = rows.size();
  j["tasks"] = c.runs * static_cast<long>(c.configurations.size());
  j["fingerprint"] = c.fingerprint();
  j["wall_time_s"] = wall_time;
  nlohmann::ordered_json confs = nlohmann::ordered_json::array();
  const auto columns = metric_columns(rows);
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    const auto& conf = c.configurations[k];
    nlohmann::ordered_json cj;
    cj["name"] = conf.name;
    cj["base"] = conf.base.string();
    cj["set"] = conf.sets;
    long done = 0, failed = 0, meeting = 0, with_steps = 0, lost = 0;
    double steps_share = 0.0, steps_share_finished = 0.0;
    long steps_runs = 0, steps_finished = 0;
    nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
    nlohmann::ordered_json failed_runs = nlohmann::ordered_json::array();
    nlohmann::ordered_json lost_runs = nlohmann::ordered_json::array();
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k)) continue;
      ++done;
      // the share of engagement steps meeting 2.2.1: a failed run, or one that lost track,
      // meets none (the headline); the finished runs' own figure beside it
      const double* steps = metric(r, "engagement_steps_meeting_requirement");
      if (r.status == "ok" && steps != nullptr) {
        steps_share_finished += *steps;
        ++steps_finished;
      }
      const bool is_lost = r.status == "ok" && lost_track(r);
      if (r.status != "ok" || steps != nullptr) {
        steps_share += (r.status == "ok" && !is_lost && steps != nullptr) ? *steps : 0.0;
        ++steps_runs;
      }
      if (is_lost) {
        ++lost;
        if (lost_runs.size() < 20) {
          const double* fr = metric(r, "floor_ratio");
          const double* loss = metric(r, "longest_estimate_loss_s");
          lost_runs.push_back({{"run", r.run}, {"floor_ratio", fr != nullptr ? nlohmann::ordered_json(*fr) : nlohmann::ordered_json(nullptr)},
                               {"longest_estimate_loss_s", loss != nullptr ? nlohmann::ordered_json(*loss) : nlohmann::ordered_json(0.0)},
                               {"command", c.reproduce_command(static_cast<int>(k), r.run, r.values, fmt::format("run-{}-{}", conf.name, r.run))}});
        }
      }
      if (r.status != "ok") {
        ++failed;
        reasons[r.reason] = reasons.value(r.reason, 0L) + 1;
        if (failed_runs.size() < 20) {
          failed_runs.push_back({{"run", r.run}, {"reason", r.reason},
                                 {"command", c.reproduce_command(static_cast<int>(k), r.run, r.values, fmt::format("run-{}-{}", conf.name, r.run))}});
        }
        ++with_steps;  // a failed run meets nothing
        continue;
      }
      if (const double* share = metric(r, "engagement_steps_meeting_requirement")) {
        ++with_steps;
        if (*share >= 1.0 && !is_lost) ++meeting;
      }
    }
    cj["runs"] = done;
    cj["finished"] = done - failed;
    cj["failed"] = failed;
    cj["lost_track"] = lost;
    cj["failures_by_reason"] = reasons;
    const auto share_or_null = [](double sum, long n) { return n > 0 ? nlohmann::ordered_json(sum / static_cast<double>(n)) : nlohmann::ordered_json(nullptr); };
    cj["engagement_steps_meeting_2_2_1"] = share_or_null(steps_share, steps_runs);
    cj["engagement_steps_meeting_2_2_1_finished_only"] = share_or_null(steps_share_finished, steps_finished);
    if (with_steps > 0) {
      cj["share_meeting_2_2_1_on_every_engagement_step"] = static_cast<double>(meeting) / static_cast<double>(with_steps);
    } else {
      cj["share_meeting_2_2_1_on_every_engagement_step"] = nullptr;
    }
    // every metric's values over the finished runs, in one pass over the rows
    std::map<std::string, std::vector<double>> values;
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k) || r.status != "ok") continue;
      for (const auto& [name, x] : r.metrics) values[name].push_back(x);
    }
    nlohmann::ordered_json mj = nlohmann::ordered_json::object();
    for (const auto& name : columns) {
      const auto it = values.find(name);
      if (it == values.end()) continue;
      auto& v = it->second;
      std::sort(v.begin(), v.end());
      double sum = 0.0;
      for (double x : v) sum += x;
      mj[name] = {{"mean", sum / static_cast<double>(v.size())}, {"min", v.front()}, {"p5", percentile(v, 0.05)}, {"p50", percentile(v, 0.5)},
                  {"p95", percentile(v, 0.95)}, {"max", v.back()}, {"n", v.size()}};
    }
    cj["metrics"] = mj;
    nlohmann::ordered_json wj = nlohmann::ordered_json::array();
    for (const CampaignRow* r : worst_rows(rows, static_cast<int>(k), worst)) {
      const double* fr = metric(*r, "floor_ratio");
      wj.push_back({{"run", r->run},
                    {"seed", r->seed},
                    {"floor_ratio", fr != nullptr ? nlohmann::ordered_json(*fr) : nlohmann::ordered_json(nullptr)},
                    {"values", c.value_overrides(r->values)},
                    {"command", c.reproduce_command(static_cast<int>(k), r->run, r->values, fmt::format("run-{}-{}", conf.name, r->run))}});
    }
    cj["worst"] = wj;
    cj["failed_runs"] = failed_runs;
    cj["lost_runs"] = lost_runs;
    confs.push_back(cj);
  }
  j["configurations"] = confs;
  return j.dump(2) + "\n";
}

std::string summary_text(const io::Campaign& c, const std::vector<CampaignRow>& rows) {
  std::string out;
  for (std::size_t k = 0; k < c.configurations.size(); ++k) {
    long done = 0, failed = 0, lost = 0, with_steps = 0;
    double meeting = 0.0;
    std::vector<double> fr, op;
    for (const auto& r : rows) {
      if (r.config != static_cast<int>(k)) continue;
      ++done;
      if (r.status != "ok") {
        ++failed;
        ++with_steps;
        continue;
      }
      const bool is_lost = lost_track(r);
      lost += is_lost ? 1 : 0;
      if (const double* s = metric(r, "engagement_steps_meeting_requirement")) {
        ++with_steps;
        meeting += is_lost ? 0.0 : *s;
      }
      if (const double* x = metric(r, "floor_ratio")) fr.push_back(*x);
      if (const double* x = metric(r, "valve_openings_per_step")) op.push_back(*x);
    }
    std::sort(fr.begin(), fr.end());
    std::sort(op.begin(), op.end());
    out += fmt::format("  {:<14} {} runs, {} failed, {} lost track", c.configurations[k].name, done, failed, lost);
    if (with_steps > 0) out += fmt::format("; engagement steps meeting 2.2.1: {:.1f} %", 100.0 * meeting / static_cast<double>(with_steps));
    if (!fr.empty()) out += fmt::format("; floor ratio P50 {:.3f}, P95 {:.3f}", percentile(fr, 0.5), percentile(fr, 0.95));
    if (!op.empty()) out += fmt::format("; openings per step P50 {:.2f}, P95 {:.2f}", percentile(op, 0.5), percentile(op, 0.95));
    out += "\n";
  }
  return out;
}

void write_campaign(const CampaignRunner& r, const std::vector<CampaignRow>& rows, bool complete, int keep_traces, double wall_time,
                    io::OutputDir& out) {
  const io::Campaign& c = r.campaign();
  io::write_text_file(out.path() / "runs.csv", runs_csv(c, rows));
  io::write_text_file(out.path() / "summary.json", summary_json(c, rows, complete, std::max(keep_traces, 5), wall_time));
  io::write_text_file(out.path() / "campaign.toml", c.text);
  if (complete && keep_traces > 0) {
    const auto nc = static_cast<long>(c.configurations.size());
    for (std::size_t k = 0; k < c.configurations.size(); ++k) {
      for (const CampaignRow* w : worst_rows(rows, static_cast<int>(k), keep_traces)) {
        const io::Scenario s = r.scenario(w->run * nc + static_cast<long>(k));
        const sim::SimulationResult res = sim::simulate(s.config, {}, sim::Recording::Trace);
        const auto dir = out.path() / "worst" / fmt::format("{}-run-{}", c.configurations[k].name, w->run);
        std::filesystem::create_directories(dir);
        write_run_files(s, res, dir, true);
      }
    }
  }
  out.commit();
}

}  // namespace epclutch::app
