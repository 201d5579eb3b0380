// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/campaign.hpp"
#include "epclutch/plant/seeds.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <toml++/toml.h>

#include "epclutch/io/errors.hpp"
#include "schema.hpp"
#include "campaign_vary.hpp"
#include "toml_reader.hpp"

namespace epclutch::io {

using namespace detail;

namespace {

std::string read_bounded(const std::filesystem::path& path, const std::string& what, const std::string& blame_file, long line,
                         const std::string& key) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(blame_file, line, 0, key, what + " " + path.string() + " is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(blame_file, line, 0, key, what + " not found: " + path.string());
  std::string text;
  if (!read_bounded_file(in, kMaxScenarioBytes, text)) throw InputError(blame_file, line, 0, key, what + " " + path.string() + " is larger than 16 MiB");
  return text;
}

[[noreturn]] void fail_in(const std::string& file, const toml::node* n, const std::string& key, const std::string& msg) {
  throw InputError(file, n != nullptr ? line_of(*n) : 0, n != nullptr ? column_of(*n) : 0, key, msg);
}

std::string shell_quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-") == std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

//! The key of a KEY=VALUE override ("" when there is no '=').
std::string key_of(const std::string& kv) {
  const auto eq = kv.find('=');
  return eq == std::string::npos ? std::string() : kv.substr(0, eq);
}

}  // namespace

std::uint64_t Campaign::run_seed(long run) const noexcept { return plant::run_seed(seed, static_cast<std::uint64_t>(run)); }

std::vector<std::string> Campaign::value_overrides(const std::vector<std::vector<double>>& values) const {
  std::vector<std::string> o;
  o.reserve(vary.size());
  for (std::size_t i = 0; i < vary.size() && i < values.size(); ++i) {
    std::string s = vary[i].key + "=";
    if (vary[i].array) {
      s += "[";
      for (std::size_t e = 0; e < values[i].size(); ++e) s += (e ? ", " : "") + schema::toml_number(values[i][e]);
      s += "]";
    } else {
      s += schema::toml_number(values[i].at(0));
    }
    o.push_back(std::move(s));
  }
  return o;
}

Scenario Campaign::scenario(int config, long run, const std::vector<std::vector<double>>& values) const {
  auto o = value_overrides(values);
  const auto& r = configurations.at(static_cast<std::size_t>(config)).resolved;
  o.insert(o.end(), r.begin(), r.end());
  return templates.at(static_cast<std::size_t>(config)).read(o, run_seed(run));
}

std::string Campaign::reproduce_command(int config, long run, const std::vector<std::vector<double>>& values, const std::string& out) const {
  std::string cmd = "epclutch simulate " + shell_quoted(configurations.at(static_cast<std::size_t>(config)).base.string());
  auto add = [&](const std::string& kv) { cmd += " --set " + shell_quoted(kv); };
  for (const auto& kv : configurations.at(static_cast<std::size_t>(config)).sets) add(kv);
  for (const auto& kv : overrides) add(kv);
  for (const auto& kv : value_overrides(values)) add(kv);
  for (const auto& kv : configurations.at(static_cast<std::size_t>(config)).resolved) add(kv);
  cmd += fmt::format(" --seed {} --out {}", run_seed(run), shell_quoted(out));
  return cmd;
}

std::vector<std::string> Campaign::value_columns() const {
  std::vector<std::string> names;
  for (const auto& k : vary) {
    if (!k.array) {
      names.push_back(k.key);
      continue;
    }
    for (std::size_t e = 0; e < k.dimension(); ++e) names.push_back(fmt::format("{}_{}", k.key, e + 1));
  }
  return names;
}

std::string Campaign::fingerprint() const {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv1a(h, text);
  for (const auto& conf : configurations) {
    h = fnv1a(h, std::string_view("\0", 1));
    h = fnv1a(h, conf.base.string());
    h = fnv1a(h, std::string_view("\0", 1));
    h = fnv1a(h, conf.base_text);
  }
  for (const auto& o : overrides) {
    h = fnv1a(h, std::string_view("\0", 1));
    h = fnv1a(h, o);
  }
  h = fnv1a(h, fmt::format("|{}|{}", runs, seed));
  return fmt::format("{:016x}", h);
}

Campaign read_campaign_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
                            const std::map<std::string, std::string>* base_texts) {
  Campaign c;
  c.file = file;
  c.text = text;
  toml::table doc = parse_toml(text, file);
  for (const auto& [k, v] : doc) {
    static const std::set<std::string, std::less<>> known = {"base", "runs", "seed", "description", "vary", "compare"};
    if (known.count(k.str()) == 0) {
      throw InputError(file, line_of(v), column_of(v), std::string(k.str()),
                       "unknown campaign key; expected base, runs, seed, description, [vary], [[compare]]");
    }
  }
  // a base scenario (the campaign's, or a [[compare]] entry's own), relative to this file
  auto read_base = [&](const toml::node* bn, const std::string& key, CampaignConfiguration& conf) {
    if (!bn->is_string()) fail_in(file, bn, key, std::string("must be a string (a scenario file), got ") + Reader::type_name(*bn));
    conf.base = (std::filesystem::path(file).parent_path() / *bn->value<std::string>()).lexically_normal();
    if (base_texts != nullptr) {
      const auto it = base_texts->find(conf.base.string());
      if (it == base_texts->end()) fail_in(file, bn, key, "the base scenario " + conf.base.string() + " was not given with the campaign");
      conf.base_text = it->second;
    } else {
      conf.base_text = read_bounded(conf.base, "base scenario", file, line_of(*bn), key);
    }
  };
  CampaignConfiguration base_conf{"base", {}, {}, {}, 0, {}};
  const toml::node* bn = doc.get("base");
  if (bn != nullptr) {
    read_base(bn, "base", base_conf);
    c.base = base_conf.base;
  }
  // runs, seed (and their --set)
  std::vector<std::string> scenario_sets;
  std::optional<long> runs_set;
  std::optional<std::uint64_t> seed_set;
  for (const auto& kv : overrides) {
    const std::string key = key_of(kv);
    if (key.empty()) throw InputError("--set", 0, 0, kv, "expected KEY=VALUE");
    if (key == "runs" || key == "seed") {
      const std::string v = kv.substr(key.size() + 1);
      char* end = nullptr;
      errno = 0;
      const long long n = std::strtoll(v.c_str(), &end, 10);
      const long long hi = key == "runs" ? kMaxCampaignRuns : std::numeric_limits<long long>::max();
      if (v.empty() || *end != '\0' || errno != 0 || n < (key == "runs" ? 1 : 0) || n > hi) {
        throw InputError("--set", 0, 0, key, fmt::format("must be an integer in [{}, {}], got \"{}\"", key == "runs" ? 1 : 0, hi, echo(v)));
      }
      if (key == "runs") runs_set = static_cast<long>(n);
      else seed_set = static_cast<std::uint64_t>(n);
    } else if (key.find('.') == std::string::npos) {
      throw InputError("--set", 0, 0, key, "unknown campaign key; --set takes runs=N, seed=N or a scenario key TABLE.KEY=VALUE");
    } else {
      scenario_sets.push_back(kv);
    }
  }
  c.overrides = scenario_sets;
  const toml::node* rn = doc.get("runs");
  if (rn == nullptr && !runs_set) fail_in(file, nullptr, "runs", "required: the number of runs (runs = 500)");
  if (rn != nullptr) {
    if (!rn->is_integer()) fail_in(file, rn, "runs", std::string("must be an integer, got ") + Reader::type_name(*rn));
    const auto n = *rn->value<std::int64_t>();
    if (n < 1 || n > kMaxCampaignRuns) fail_in(file, rn, "runs", fmt::format("must be in [1, {}], got {}", kMaxCampaignRuns, n));
    c.runs = static_cast<long>(n);
  }
  if (runs_set) c.runs = *runs_set;
  if (const toml::node* sn = doc.get("seed")) {
    if (!sn->is_integer()) fail_in(file, sn, "seed", std::string("must be an integer, got ") + Reader::type_name(*sn));
    const auto n = *sn->value<std::int64_t>();
    if (n < 0) fail_in(file, sn, "seed", fmt::format("must be >= 0, got {}", n));
    c.seed = static_cast<std::uint64_t>(n);
  }
  if (seed_set) c.seed = *seed_set;
  if (const toml::node* dn = doc.get("description"); dn != nullptr && !dn->is_string()) {
    fail_in(file, dn, "description", std::string("must be a string, got ") + Reader::type_name(*dn));
  }
  // [vary]
  if (const toml::node* vn = doc.get("vary")) {
    const toml::table* vt = vn->as_table();
    if (vt == nullptr) fail_in(file, vn, "vary", std::string("must be a table [vary], got ") + Reader::type_name(*vn));
    // in the order of the file (toml++ keeps a table sorted by name)
    std::vector<std::pair<std::string, const toml::node*>> entries;
    for (const auto& [k, v] : *vt) entries.emplace_back(std::string(k.str()), &v);
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
      const auto& x = a.second->source().begin;
      const auto& y = b.second->source().begin;
      return x.line != y.line ? x.line < y.line : x.column < y.column;
    });
    for (const auto& [key, vp] : entries) {
      const toml::node& v = *vp;
      const auto dot = key.find('.');
      if (v.is_table() && dot == std::string::npos) {
        fail_in(file, &v, "vary." + key, "write the scenario key in quotes, \"" + key + ".KEY\" = { ... }: a bare dotted key makes nested tables");
      }
      if (dot == std::string::npos || !scenario_key_described(key.substr(0, dot), key.substr(dot + 1))) {
        fail_in(file, &v, "vary." + key, "unknown scenario key \"" + echo(key) + "\" (epclutch keys lists them; write it as \"table.key\")");
      }
      if (key == "simulation.seed") fail_in(file, &v, "vary." + key, "the noise seed of each run comes from the campaign's seed (run_seed in docs/campaigns.md)");
      for (const auto& kv : scenario_sets) {
        if (key_of(kv) == key) throw InputError("--set", 0, 0, key, "is varied by the campaign ([vary] at line " + std::to_string(line_of(v)) + "); remove one");
      }
      c.vary.push_back(read_varied(file, key, v));
      c.vary_lines.push_back(line_of(v));
    }
  }
  if (sim::grid_points(c.vary) > kMaxCampaignRuns) fail_in(file, doc.get("vary"), "vary", "the grid has more points than a campaign may have runs");
  // [[compare]]
  if (const toml::node* cn = doc.get("compare")) {
    const toml::array* ca = cn->as_array();
    if (ca == nullptr || !ca->is_array_of_tables() || ca->empty()) fail_in(file, cn, "compare", "must be [[compare]] tables, each with name and set");
    std::set<std::string> names;
    for (const auto& e : *ca) {
      const toml::table& t = *e.as_table();
      CampaignConfiguration conf;
      conf.line = line_of(t);
      for (const auto& [k, v] : t) {
        if (k.str() != "name" && k.str() != "set" && k.str() != "description" && k.str() != "base") {
          fail_in(file, &v, "compare." + std::string(k.str()), "unknown key; a [[compare]] entry takes name, base, set and description");
        }
      }
      if (const toml::node* own = t.get("base")) {
        read_base(own, "compare.base", conf);
      } else if (bn == nullptr) {
        fail_in(file, &t, "base", "required: the base scenario, relative to this file (base = \"../scenario.toml\"), or a base in every [[compare]]");
      } else {
        conf.base = base_conf.base;
        conf.base_text = base_conf.base_text;
      }
      const toml::node* nn = t.get("name");
      if (nn == nullptr || !nn->is_string()) fail_in(file, nn != nullptr ? nn : &t, "compare.name", "every [[compare]] needs name = \"...\"");
      conf.name = *nn->value<std::string>();
      if (conf.name.empty() || conf.name.size() > 64 ||
          conf.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") != std::string::npos ||
          conf.name.front() == '.') {
        fail_in(file, nn, "compare.name", "\"" + echo(conf.name) + "\" must be 1 to 64 letters, digits, '_', '-' or '.' (it names files), not starting with '.'");
      }
      if (!names.insert(conf.name).second) fail_in(file, nn, "compare.name", "\"" + conf.name + "\" is used twice");
      if (const toml::node* sn = t.get("set")) {
        const toml::array* sa = sn->as_array();
        if (sa == nullptr) fail_in(file, sn, "compare.set", "must be an array of \"KEY=VALUE\" strings");
        for (const auto& s : *sa) {
          if (!s.is_string()) fail_in(file, sn, "compare.set", std::string("must hold \"KEY=VALUE\" strings, got ") + Reader::type_name(s));
          const std::string kv = *s.value<std::string>();
          const std::string key = key_of(kv);
          if (key.empty() || key.find('.') == std::string::npos) {
            fail_in(file, sn, "compare.set", "\"" + echo(kv) + "\" must be TABLE.KEY=VALUE");
          }
          for (const auto& v : c.vary) {
            if (v.key == key) fail_in(file, sn, "compare.set", "\"" + key + "\" is varied by [vary]; a configuration cannot also set it");
          }
          conf.sets.push_back(kv);
        }
      }
      c.configurations.push_back(std::move(conf));
    }
  } else {
    if (bn == nullptr) fail_in(file, nullptr, "base", "required: the base scenario, relative to this file (base = \"../scenario.toml\")");
    c.configurations.push_back(base_conf);
  }
  // each configuration's scenario, read once here with the base and its sets (no sampled values)
  for (const auto& conf : c.configurations) {
    std::vector<std::string> sets = conf.sets;
    sets.insert(sets.end(), scenario_sets.begin(), scenario_sets.end());
    try {
      c.templates.emplace_back(conf.base_text, conf.base.string(), sets);
      (void)c.templates.back().read();
    } catch (const InputError& e) {
      if (e.file() == "--set") {
        const bool own = std::any_of(conf.sets.begin(), conf.sets.end(), [&](const std::string& kv) { return key_of(kv) == e.key(); });
        if (own) throw InputError(file, conf.line, 0, "compare." + conf.name + ".set", e.key() + ": " + e.message());
      }
      throw;
    }
  }
  return c;
}

Campaign read_campaign(const std::filesystem::path& given, const std::vector<std::string>& overrides) {
  const std::filesystem::path path = find_input_file(given);
  const std::string text = read_bounded(path, "campaign file", path.string(), 0, "");
  return read_campaign_text(text, path.string(), overrides);
}

std::vector<std::string> nominal_ecu_overrides(const Scenario& s, const std::vector<std::string>& sets) {
  const auto set = [&](std::string_view key) {
    return std::any_of(sets.begin(), sets.end(), [&](const std::string& kv) {
      return kv.size() > key.size() && kv.compare(0, key.size(), key) == 0 && (kv[key.size()] == '=' || kv[key.size()] == '.');
    });
  };
  std::vector<std::string> o;
  const auto delay = [&](const char* key, double v) {
    if (!set(key)) o.push_back(std::string(key) + "=" + schema::toml_number(v));
  };
  if (const estimation::ObserverModel* observer = estimation::observer_model(s.config.estimator)) {
    // a model named by a preset or a table is the calibration already; "" follows the plant
    if (!set("observer.model") && s.observer_model.empty()) o.push_back("observer.model=" + model_inline_table(s.plant_preset, observer->model));
    delay("observer.supply_delay_s", observer->valves.supply_delay);
    delay("observer.exhaust_delay_s", observer->valves.exhaust_delay);
  } else if (const auto* p = std::get_if<control::PredictiveControllerParams>(&s.config.controller)) {
    if (!set("controller.model") && s.controller_model.empty()) {
      o.push_back("controller.model=" + model_inline_table(s.plant_preset, p->prediction_model));
    }
    delay("controller.supply_delay_s", p->prediction_valves.supply_delay);
    delay("controller.exhaust_delay_s", p->prediction_valves.exhaust_delay);
  }
  // a switched controller's spline load model takes the plant's theta unless it has its own
  std::visit(
      [&](const auto& c) {
        if constexpr (requires { c.model.load; }) {
          const auto& load = c.model.load;
          if (load.basis.kind() == physics::LoadBasisKind::Exponential || set("controller.theta")) return;
          std::string v = "controller.theta=[";
          for (int i = 0; i < load.basis.size(); ++i) v += (i > 0 ? ", " : "") + schema::toml_number(load.theta[static_cast<std::size_t>(i)]);
          o.push_back(v + "]");
        }
      },
      s.config.controller);
  return o;
}

}  // namespace epclutch::io
