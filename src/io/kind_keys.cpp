// SPDX-License-Identifier: Apache-2.0
// Which kinds of the [observer] and [controller] tables have which keys: the blocks each kind's
// schema lists (kinds/), each with the kinds that list it. The reader refuses a key of another
// kind, `--set TABLE.kind=...` drops them, the writer writes a kind's own, and `epclutch keys`
// prints every key with its kinds.
#include <algorithm>
#include <array>
#include <sstream>

#include "controller_kinds.hpp"
#include "kinds/observers.hpp"
#include "epclutch/kinds.hpp"
#include "kind_schema.hpp"

namespace epclutch::io::schema {
namespace {

bool has(const std::vector<std::string_view>& v, std::string_view x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

const std::vector<Block>& blocks(std::string_view table) {
  static const std::vector<Block> none;
  static const std::vector<Block> observers = blocks_of<estimation::EstimatorParams>();
  static const std::vector<Block> controllers = blocks_of<control::ControllerParams>();
  if (table == "observer") return observers;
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
  if (only_table.empty() || only_table == "observer") kind_table_markdown<estimation::EstimatorParams>(o, "observer", blocks("observer"), only_kind);
  if (only_table.empty() || only_table == "controller") kind_table_markdown<control::ControllerParams>(o, "controller", blocks("controller"), only_kind);
}

}  // namespace epclutch::io::schema
