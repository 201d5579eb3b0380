// SPDX-License-Identifier: Apache-2.0
// Tune files (io/tune.hpp): read and validated, every message naming the file, line and key.
#include "epclutch/io/tune.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <toml++/toml.h>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "campaign_vary.hpp"
#include "toml_reader.hpp"

namespace epclutch::io {

using namespace detail;

namespace {
[[noreturn]] void fail_at(const std::string& file, const toml::node& n, const std::string& key, const std::string& msg) {
  throw InputError(file, line_of(n), column_of(n), key, msg);
}

std::string key_of(const std::string& kv) {
  const auto eq = kv.find('=');
  return eq == std::string::npos ? std::string() : kv.substr(0, eq);
}

//! A TOML value as it is written on the right of KEY=VALUE.
std::string value_text(const toml::node& n) {
  if (n.is_string()) return toml_quoted(*n.value<std::string>());
  if (n.is_integer()) return std::to_string(*n.value<std::int64_t>());
  if (n.is_floating_point()) return fmt::format("{}", *n.value<double>());
  if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
  return {};
}

//! objective = "STAT(METRIC)" or a list of them; sense = "minimize" | "maximize", or one per objective.
void read_objectives(const std::string& file, const toml::table& doc, TuneSpec& t) {
  const toml::node* on = doc.get("objective");
  const char* example = "required: STAT(METRIC), e.g. \"mean(floor_ratio)\" or \"p5(steps_meeting_requirement)\", or a list of them";
  if (on == nullptr) throw InputError(file, 0, 0, "objective", example);
  std::vector<const toml::node*> items;
  if (const toml::array* a = on->as_array()) {
    for (const auto& e : *a) items.push_back(&e);
    if (items.empty() || items.size() > 4) fail_at(file, *on, "objective", "a list of one to four STAT(METRIC)");
  } else {
    items.push_back(on);
  }
  for (const toml::node* n : items) {
    if (!n->is_string()) fail_at(file, *n, "objective", std::string("must be a string STAT(METRIC), got ") + Reader::type_name(*n));
    TuneObjective o;
    o.line = line_of(*n);
    o.stat = parse_statistic(*n->value<std::string>(), file, o.line, "objective");
    for (const auto& other : t.objectives) {
      if (other.stat.text() == o.stat.text()) fail_at(file, *n, "objective", "\"" + o.stat.text() + "\" is given twice");
    }
    t.objectives.push_back(o);
  }
  const toml::node* sn = doc.get("sense");
  if (sn == nullptr) return;
  std::vector<const toml::node*> senses;
  if (const toml::array* a = sn->as_array()) {
    for (const auto& e : *a) senses.push_back(&e);
    if (senses.size() != t.objectives.size()) {
      fail_at(file, *sn, "sense", fmt::format("one sense per objective: {} objectives, {} senses", t.objectives.size(), senses.size()));
    }
  } else {
    senses.assign(t.objectives.size(), sn);
  }
  for (std::size_t i = 0; i < senses.size(); ++i) {
    const auto v = senses[i]->value<std::string>();
    if (!v || (*v != "minimize" && *v != "maximize")) fail_at(file, *senses[i], "sense", "must be \"minimize\" or \"maximize\" (or a list of them, one per objective)");
    t.objectives[i].maximize = *v == "maximize";
  }
}

TuneParameter read_parameter(const std::string& file, const std::string& key, const toml::node& node) {
  TuneParameter p;
  p.key = key;
  p.line = line_of(node);
  const std::string at = "parameters." + key;
  if (key.find('.') == std::string::npos) fail_at(file, node, at, "must be a scenario key TABLE.KEY, e.g. \"controller.kp\"");
  const toml::table* t = node.as_table();
  if (t == nullptr) fail_at(file, node, at, "must be a table: { low = ..., high = ... [, scale = \"log\"] [, integer = true] } or { choices = [...] }");
  for (const auto& [k, v] : *t) {
    static const std::set<std::string, std::less<>> known = {"low", "high", "scale", "integer", "choices"};
    if (known.count(k.str()) == 0) fail_at(file, v, at + "." + std::string(k.str()), "unknown key; expected low, high, scale, integer or choices");
  }
  if (const toml::node* c = t->get("choices")) {
    const toml::array* a = c->as_array();
    if (a == nullptr || a->size() < 2) fail_at(file, *c, at + ".choices", "must be an array of at least two values");
    for (const auto& v : *a) {
      const std::string text = value_text(v);
      if (text.empty()) fail_at(file, v, at + ".choices", "each choice must be a name, a number or true/false");
      p.choices.push_back(text);
    }
    for (const char* other : {"low", "high", "scale", "integer"}) {
      if (const toml::node* o = t->get(other)) fail_at(file, *o, at + "." + other, "does not apply to a parameter with choices");
    }
    return p;
  }
  auto number = [&](const char* name) {
    const toml::node* n = t->get(name);
    if (n == nullptr) fail_at(file, node, at + "." + name, "required (or choices = [...])");
    if (!n->is_number()) fail_at(file, *n, at + "." + name, std::string("must be a number, got ") + Reader::type_name(*n));
    const double v = n->is_integer() ? static_cast<double>(*n->value<std::int64_t>()) : *n->value<double>();
    if (!std::isfinite(v)) fail_at(file, *n, at + "." + name, "must be finite");
    return v;
  };
  p.low = number("low");
  p.high = number("high");
  if (!(p.high > p.low)) fail_at(file, *t->get("high"), at + ".high", fmt::format("must be above low = {}", p.low));
  if (const toml::node* s = t->get("scale")) {
    const auto v = s->value<std::string>();
    if (!v || (*v != "linear" && *v != "log")) fail_at(file, *s, at + ".scale", "must be \"linear\" or \"log\"");
    p.log = *v == "log";
    if (p.log && !(p.low > 0.0)) fail_at(file, *s, at + ".scale", fmt::format("a log scale needs low > 0 (low = {})", p.low));
  }
  if (const toml::node* i = t->get("integer")) {
    if (!i->is_boolean()) fail_at(file, *i, at + ".integer", "must be true or false");
    p.integer = *i->value<bool>();
    if (p.integer && std::ceil(p.low) > std::floor(p.high)) fail_at(file, *i, at + ".integer", "no integer lies in [low, high]");
  }
  return p;
}
}  // namespace

std::string TuneParameter::value_at(double u) const {
  u = std::isnan(u) ? 0.0 : std::clamp(u, 0.0, 1.0);  // an optimiser's NaN: the low end, never a cast of NaN
  if (!choices.empty()) {
    const auto n = choices.size();
    return key + "=" + choices[std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)))];
  }
  double v = log ? std::exp(std::log(low) + u * (std::log(high) - std::log(low))) : low + u * (high - low);
  if (u == 0.0) v = low;  // the ends exactly
  if (u == 1.0) v = high;
  if (integer) return key + "=" + std::to_string(std::clamp(std::llround(v), static_cast<long long>(std::ceil(low)), static_cast<long long>(std::floor(high))));
  return key + "=" + fmt::format("{}", std::clamp(v, low, high));
}

std::string TuneConstraint::text() const { return lhs.text() + " " + op + " " + fmt::format("{}", bound); }

double TuneConstraint::violation(double value) const noexcept {
  if (std::isnan(value)) return std::numeric_limits<double>::infinity();
  const double excess = op[0] == '<' ? value - bound : bound - value;
  if (excess > 0.0) return excess;
  // a strict inequality met with equality: violated, by the least amount there is
  return op.size() == 1 && excess == 0.0 ? std::numeric_limits<double>::min() : 0.0;
}

FleetStatistic parse_statistic(const std::string& text, const std::string& file, long line, const std::string& key) {
  const auto open = text.find('('), close = text.rfind(')');
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  if (open == std::string::npos || close == std::string::npos || close < open || !trim(text.substr(close + 1)).empty()) {
    throw InputError(file, line, 0, key, "\"" + text + "\": expected STAT(METRIC), STAT one of mean, p5, p50, p95, min, max, share");
  }
  FleetStatistic s{trim(text.substr(0, open)), trim(text.substr(open + 1, close - open - 1))};
  if (std::find(kFleetStatistics.begin(), kFleetStatistics.end(), s.stat) == kFleetStatistics.end()) {
    throw InputError(file, line, 0, key, "\"" + s.stat + "\": not a statistic; one of mean, p5, p50, p95, min, max, share");
  }
  if (s.metric.empty() || s.metric.find_first_of(" ()") != std::string::npos) {
    throw InputError(file, line, 0, key, "\"" + text + "\": the metric must be one runs.csv column, e.g. mean(floor_ratio)");
  }
  return s;
}

TuneSpec read_tune_text(const std::string& text, const std::string& file, const std::vector<std::string>& overrides) {
  TuneSpec t;
  t.file = file;
  t.text = text;
  toml::table doc = parse_toml(text, file);
  static const std::set<std::string, std::less<>> known = {"campaign", "configuration", "runs", "seed", "holdout_seed", "objective", "sense",
                                                           "method", "budget", "optimizer_seed", "description", "parameters", "constraint"};
  for (const auto& [k, v] : doc) {
    if (known.count(k.str()) == 0) {
      fail_at(file, v, std::string(k.str()),
              "unknown tune key; expected campaign, configuration, runs, seed, holdout_seed, objective, sense, method, budget, "
              "optimizer_seed, description, [parameters], [[constraint]]");
    }
  }
  Context ctx;
  ctx.file = file;
  ctx.dir = std::filesystem::path(file).parent_path();
  Reader r(doc, "", ctx);
  const auto campaign = r.string("campaign");
  if (!campaign) r.fail("campaign", "required: the campaign file whose fleet and configuration are tuned");
  t.campaign = (ctx.dir / *campaign).lexically_normal();
  t.configuration = r.string("configuration").value_or("");
  if (auto v = r.integer("runs", 1, 1'000'000)) t.runs = static_cast<long>(*v);
  if (auto v = r.integer("seed", 0, std::numeric_limits<std::int64_t>::max())) t.seed = static_cast<std::uint64_t>(*v);
  if (auto v = r.integer("holdout_seed", 0, std::numeric_limits<std::int64_t>::max())) t.holdout_seed = static_cast<std::uint64_t>(*v);
  read_objectives(file, doc, t);
  (void)r.get("objective");
  (void)r.get("sense");
  t.method = r.string("method", {"cmaes", "nelder-mead", "nsga2"}).value_or(t.objectives.size() > 1 ? "nsga2" : "cmaes");
  if (t.objectives.size() > 1 && t.method != "nsga2") {
    fail_at(file, *doc.get("method"), "method", "\"" + t.method + "\" optimises one objective; several objectives need method = \"nsga2\"");
  }
  if (t.objectives.size() == 1 && t.method == "nsga2") {
    fail_at(file, *doc.get("method"), "method", "\"nsga2\" needs two or more objectives (objective = [\"...\", \"...\"]); one: \"cmaes\" or \"nelder-mead\"");
  }
  if (auto v = r.integer("budget", 4, 100'000)) t.budget = static_cast<long>(*v);
  if (auto v = r.integer("optimizer_seed", 0, std::numeric_limits<std::int64_t>::max())) t.optimizer_seed = static_cast<std::uint64_t>(*v);
  (void)r.string("description");
  const toml::node* pn = doc.get("parameters");
  if (pn == nullptr || pn->as_table() == nullptr || pn->as_table()->empty()) {
    throw InputError(file, pn != nullptr ? line_of(*pn) : 0, 0, "parameters", "required: a [parameters] table of the scenario keys to tune");
  }
  (void)r.get("parameters");
  for (const auto& [k, v] : *pn->as_table()) t.parameters.push_back(read_parameter(file, std::string(k.str()), v));
  // in the file's order (a TOML table's keys come sorted)
  std::stable_sort(t.parameters.begin(), t.parameters.end(), [](const TuneParameter& a, const TuneParameter& b) { return a.line < b.line; });
  if (const toml::node* cn = r.get("constraint")) {
    const toml::array* a = cn->as_array();
    if (a == nullptr) fail_at(file, *cn, "constraint", "must be [[constraint]] tables, each with expr = \"STAT(METRIC) <= BOUND\"");
    for (const auto& e : *a) {
      const toml::table* ct = e.as_table();
      const toml::node* ex = ct != nullptr ? ct->get("expr") : nullptr;
      if (ex == nullptr || !ex->is_string()) fail_at(file, e, "constraint.expr", "required: \"STAT(METRIC) OP BOUND\", OP one of <=, >=, <, >");
      for (const auto& [k, v] : *ct) {
        if (k.str() != "expr") fail_at(file, v, "constraint." + std::string(k.str()), "unknown key; expected expr");
      }
      const std::string s = *ex->value<std::string>();
      TuneConstraint c;
      c.line = line_of(*ex);
      std::size_t at = std::string::npos;
      for (const char* op : {"<=", ">=", "<", ">"}) {
        if ((at = s.find(op)) != std::string::npos) {
          c.op = op;
          break;
        }
      }
      if (at == std::string::npos) fail_at(file, *ex, "constraint.expr", "\"" + s + "\": expected STAT(METRIC) OP BOUND, OP one of <=, >=, <, >");
      c.lhs = parse_statistic(s.substr(0, at), file, c.line, "constraint.expr");
      const std::string rhs = s.substr(at + c.op.size());
      char* end = nullptr;
      c.bound = std::strtod(rhs.c_str(), &end);
      if (end == rhs.c_str() || rhs.find_first_not_of(" \t", static_cast<std::size_t>(end - rhs.c_str())) != std::string::npos || !std::isfinite(c.bound)) {
        fail_at(file, *ex, "constraint.expr", "\"" + s + "\": the bound must be a number");
      }
      t.constraints.push_back(c);
    }
  }
  // --set: the tune file's own keys, else scenario keys of the tuned configuration
  for (const auto& kv : overrides) {
    const std::string key = key_of(kv);
    if (key.empty()) throw InputError("--set", 0, 0, kv, "expected KEY=VALUE");
    if (key == "runs" || key == "seed" || key == "budget") {
      char* end = nullptr;
      const std::string v = kv.substr(key.size() + 1);
      const long long n = std::strtoll(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || n < (key == "budget" ? 4 : key == "runs" ? 1 : 0)) {
        throw InputError("--set", 0, 0, key, "\"" + v + "\": must be an integer" + (key == "budget" ? " >= 4" : key == "runs" ? " >= 1" : " >= 0"));
      }
      if (key == "runs") t.runs = static_cast<long>(n);
      if (key == "seed") t.seed = static_cast<std::uint64_t>(n);
      if (key == "budget") t.budget = static_cast<long>(n);
      continue;
    }
    if (key.find('.') == std::string::npos) throw InputError("--set", 0, 0, key, "unknown tune key; a scenario key is TABLE.KEY");
    t.overrides.push_back(kv);
  }
  return t;
}

std::string TuneSpec::fingerprint() const {
  std::uint64_t h = fnv1a(0xcbf29ce484222325ULL, text);
  for (const auto& o : overrides) h = fnv1a(fnv1a(h, std::string_view("\0", 1)), o);
  h = fnv1a(h, fmt::format("|{}|{}|{}|{}", runs, seed ? std::to_string(*seed) : "-", budget, optimizer_seed));
  return fmt::format("{:016x}", h);
}

TuneSpec read_tune(const std::filesystem::path& given, const std::vector<std::string>& overrides) {
  const std::filesystem::path path = find_input_file(given);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "tune file not found");
  std::string text;
  if (!read_bounded_file(in, 1 << 20, text)) throw InputError(path.string(), 0, 0, "", "larger than 1 MiB: not a tune file");
  return read_tune_text(text, path.string(), overrides);
}

}  // namespace epclutch::io
