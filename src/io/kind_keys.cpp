// Which kinds of the [observer] and [controller] tables have which keys: each block of keys is
// described once (schema.cpp) and named here with the kinds it is spliced into. The reader refuses
// a key of another kind, `--set TABLE.kind=...` drops them, the writer writes a kind's own, and
// `epclutch keys` prints every key with its kinds.
#include <algorithm>
#include <array>
#include <sstream>

#include "controller_kinds.hpp"
#include "epclutch/kinds.hpp"
#include "kind_schema.hpp"

namespace epclutch::io::schema {
namespace {

// every name below must be a kind of the variant: a typo is a compile error
template <class Variant, std::size_t N>
constexpr bool all_kinds_of(const std::array<std::string_view, N>& names) {
  constexpr auto kinds = kind_names<Variant>();
  for (auto n : names) {
    if (std::find(kinds.begin(), kinds.end(), n) == kinds.end()) return false;
  }
  return true;
}

constexpr std::array<std::string_view, 7> kObservers = {"reduced-order", "adaptive-reduced-order", "full-order", "gradient",
                                                        "full-order-filtered", "ekf", "ukf"};
constexpr std::array<std::string_view, 5> kChapter5 = {"reduced-order", "adaptive-reduced-order", "full-order", "gradient",
                                                       "full-order-filtered"};
constexpr std::array<std::string_view, 6> kAdaptive = {"adaptive-reduced-order", "full-order", "gradient", "full-order-filtered", "ekf", "ukf"};
constexpr std::array<std::string_view, 3> kAdaptationLaw = {"adaptive-reduced-order", "full-order", "full-order-filtered"};
constexpr std::array<std::string_view, 2> kPositionFilter = {"full-order", "full-order-filtered"};
constexpr std::array<std::string_view, 2> kKalman = {"ekf", "ukf"};
static_assert(all_kinds_of<estimation::EstimatorParams>(kObservers));
static_assert(all_kinds_of<estimation::EstimatorParams>(kAdaptive));

template <std::size_t N>
std::vector<std::string_view> kinds(const std::array<std::string_view, N>& a) {
  return {a.begin(), a.end()};
}

Row other(std::string_view key, std::string_view type, std::string_view doc) { return {key, std::string(type), "-", doc}; }

//! A block: its name, its kinds, its rows (other keys first, then numbers).
template <class... Parts>
Block block(std::string_view name, std::vector<std::string_view> k, std::vector<Row> others, Parts... numbers) {
  Block b{name, std::move(k), std::move(others)};
  (b.rows.insert(b.rows.end(), numbers.begin(), numbers.end()), ...);
  return b;
}

const std::vector<Block>& observer_blocks() {
  static const std::vector<Block> b = [] {
    std::vector<Block> v;
    v.push_back(block("the observer-design model and timing", kinds(kObservers),
                      {other("model", "name, file or table",
                             "the observer-design model: a plant preset, \"plant\" (the default), a scenario file (its [plant]) or a table of [plant] keys"),
                       other("theta0", "array of numbers", "initial theta_hat (reduced-order: the fixed theta)")},
                      rows(observer_model())));
    v.push_back(block("the injection gains (5.6)", kinds(kChapter5), {}, rows(injection())));
    v.push_back(block("the position filter (5.23a)", kinds(kPositionFilter), {}, rows(position_filter())));
    v.push_back(block("the load adaptation (5.14), (5.17)", kinds(kAdaptationLaw),
                      {other("boost_zone_m", "[low, high]", "where Gamma is boosted (6.1.1)")}, rows(adaptation())));
    v.push_back(block("the freeze rule (5.3.3)", kinds(kAdaptive),
                      {other("freeze_debounce", "integer in [1, 1000]", "consecutive samples over the threshold before adaptation")},
                      rows(freeze_rule())));
    v.push_back(block("the projection", kinds(kAdaptive),
                      {other("theta_bounds", "[low, high]", "projection of each theta_hat_i"),
                       other("d_bounds", "[low, high]", "projection of D_hat")}));
    v.push_back(block("the gradient method (Figure 5.7)", {"gradient"}, {other("f_bounds", "[low, high]", "projection of F_hat")},
                      rows(gradient())));
    v.push_back(block("the noise-robust adaptation (7.2)", {"full-order-filtered"}, {}, rows(robust())));
    v.push_back(block("the Kalman noise", kinds(kKalman), {}, rows(kalman())));
    return v;
  }();
  return b;
}

bool has(const std::vector<std::string_view>& v, std::string_view x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

const std::vector<Block>& blocks(std::string_view table) {
  static const std::vector<Block> none;
  if (table == "observer") return observer_blocks();
  static const std::vector<Block> controllers = blocks_of<control::ControllerParams>();
  if (table == "controller") return controllers;
  return none;
}

std::vector<std::string_view> kinds_of(std::string_view table, std::string_view key) { return kinds_of(blocks(table), key); }

std::vector<std::string_view> kinds_of(const std::vector<Block>& blocks, std::string_view key) {
  std::vector<std::string_view> out;
  for (const auto& b : blocks) {
    if (std::none_of(b.rows.begin(), b.rows.end(), [&](const Row& r) { return r.key == key; })) continue;
    for (auto k : b.kinds) {
      if (!has(out, k)) out.push_back(k);
    }
  }
  return out;
}

bool owns(std::string_view table, std::string_view kind, std::string_view key) { return key == "kind" || has(kinds_of(table, key), kind); }

std::string quoted_list(const std::vector<std::string_view>& kinds) {
  std::string s;
  for (auto k : kinds) s += (s.empty() ? "\"" : ", \"") + std::string(k) + "\"";
  return s;
}

void refuse_other_kinds(detail::Reader& r, std::string_view table, std::string_view kind) { refuse_other_kinds(r, blocks(table), kind); }

void refuse_other_kinds(detail::Reader& r, const std::vector<Block>& blocks, std::string_view kind) {
  for (const auto& key : r.keys()) {
    const auto k = kinds_of(blocks, key);
    if (k.empty() || has(k, kind)) continue;  // this kind's, or unknown (finish() says so)
    r.fail(key, "applies only to kind = " + quoted_list(k) + " (this table's kind is \"" + std::string(kind) + "\")");
  }
}

std::vector<std::string> drop_other_kinds(toml::table& t, std::string_view table, std::string_view kind, const std::set<std::string>& keep) {
  return drop_other_kinds(t, table, blocks(table), kind, keep);
}

std::vector<std::string> drop_other_kinds(toml::table& t, std::string_view table, const std::vector<Block>& blocks, std::string_view kind,
                                          const std::set<std::string>& keep) {
  std::vector<std::string> dropped;
  for (const auto& [key, value] : t) {
    const std::string k(key.str());
    const auto ks = kinds_of(blocks, k);
    if (!ks.empty() && !has(ks, kind) && keep.count(std::string(table) + "." + k) == 0) dropped.push_back(k);
  }
  for (const auto& k : dropped) t.erase(k);
  return dropped;
}

void kind_table_markdown(std::ostream& o, std::string_view table, const std::vector<std::string_view>& names, const std::vector<Block>& blocks,
                         std::string_view only_kind) {
  o << "\n### [" << table << "]" << (only_kind.empty() ? "" : " kind = \"" + std::string(only_kind) + "\"") << "\n\n";
  o << "Each kind has its own keys; a key of another kind is an error, and `--set " << table
    << ".kind=...` drops the keys the new kind does not have (naming them on stderr).\n\n";
  o << "| key | kinds | type, range | default | meaning |\n|---|---|---|---|---|\n";
  std::string all;
  for (auto n : names) all += (all.empty() ? "`" : ", `") + std::string(n) + "`";
  o << "| `kind` | every kind | name | - | required: " << all << " |\n";
  for (const auto& b : blocks) {
    if (!only_kind.empty() && !has(b.kinds, only_kind)) continue;
    std::string ks;
    for (auto k : b.kinds) ks += (ks.empty() ? "" : ", ") + std::string(k);
    for (const auto& r : b.rows) o << "| `" << r.key << "` | " << ks << " | " << r.type << " | " << r.deflt << " | " << r.doc << " |\n";
  }
}

void kind_tables_markdown(std::ostream& o, std::string_view only) {
  std::string_view only_table, only_kind;
  if (!only.empty()) {
    const auto dot = only.find('.');
    only_table = only.substr(0, dot);
    only_kind = dot == std::string_view::npos ? std::string_view{} : only.substr(dot + 1);
  }
  if (only_table.empty() || only_table == "observer") {
    constexpr auto names = kind_names<estimation::EstimatorParams>();
    kind_table_markdown(o, "observer", {names.begin(), names.end()}, blocks("observer"), only_kind);
  }
  if (only_table.empty() || only_table == "controller") kind_table_markdown<control::ControllerParams>(o, "controller", blocks("controller"), only_kind);
}

}  // namespace epclutch::io::schema
