// SPDX-License-Identifier: Apache-2.0
#pragma once
// A kind's schema: the keys the parameters of one controller kind have, in blocks described once
// and spliced into every kind that has them, and how the kind reads and writes them. Each kind's
// schema is one specialisation of KindSchema<P> in its own file (src/io/kinds/); the reader, the
// writer, the ownership of keys (a key of another kind refused, dropped when `--set` switches the
// kind) and `epclutch keys` are generic visits over a variant of kinds. Internal to the io floor.

#include <algorithm>
#include <array>
#include <span>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "epclutch/kinds.hpp"
#include "schema.hpp"

namespace epclutch::io::schema {

//! `key = value` lines of a table being written.
struct Lines {
  std::ostream& o;
  void kv(std::string_view k, const std::string& v) const { o << k << " = " << v << "\n"; }
  void kd(std::string_view k, double v) const { kv(k, toml_number(v)); }
  void ks(std::string_view k, std::string_view v) const;
};


//! The load keys of a model (its basis, exponential parameters, knots where `knots`, theta).
void write_load(const Lines& w, const physics::LoadModel& load, bool knots);
//! The keys of a [plant] table (its integrator aside): the preset, every parameter, the load.
void write_plant_keys(const Lines& w, std::string_view preset, const plant::PlantParams& p);
//! A design model after its table's keys: `model = "PRESET"`, nothing for the plant's, and, for a
//! model read from a file or given as a table, the [TABLE.model] table of every key.
void write_model_name(const Lines& w, const std::string& name);
void write_model_table(const Lines& w, std::string_view table, const std::string& name, std::string_view preset,
                       const plant::PlantParams& model);

//! What a kind's writer needs beside its parameters: the scenario, the name of the commands file.
struct WriteContext {
  const Scenario& scenario;
  std::string_view commands_name;
};

//! A block of keys, described once: the rows of `epclutch keys`, and the keys a kind that lists
//! the block owns.
struct KeyBlock {
  std::string_view name;
  std::vector<Row> rows;
};

//! The schema of the parameters P of one kind, specialised in the kind's schema file:
//!   static std::vector<const KeyBlock*> blocks();              the blocks of keys it has
//!   static void read(detail::Reader&, Scenario&, P&);          its keys present in the table into P
//!                                                               (P holds the kind's defaults)
//!   static void write(const Lines&, const WriteContext&, const P&);  every key it has
template <class P>
struct KindSchema;

template <class P>
concept HasKindSchema = requires(detail::Reader& r, Scenario& s, P& p, const Lines& w, const WriteContext& c) {
  { KindSchema<P>::blocks() } -> std::same_as<std::vector<const KeyBlock*>>;
  KindSchema<P>::read(r, s, p);
  KindSchema<P>::write(w, c, std::as_const(p));
};

//! Adds the blocks of the kind P to `out` (a block seen before gets P's name among its kinds).
template <class P>
void add_blocks_of(std::vector<const KeyBlock*>& seen, std::vector<Block>& out) {
  static_assert(HasKindSchema<P>, "a kind without its schema (src/io/kinds/)");
  for (const KeyBlock* b : KindSchema<P>::blocks()) {
    const auto at = std::find(seen.begin(), seen.end(), b);
    if (at == seen.end()) {
      seen.push_back(b);
      out.push_back({b->name, {P::kName}, b->rows});
    } else {
      out[static_cast<std::size_t>(at - seen.begin())].kinds.push_back(P::kName);
    }
  }
}
template <class... P>
std::vector<Block> blocks_of_kinds(std::variant<P...>*) {
  std::vector<const KeyBlock*> seen;
  std::vector<Block> out;
  (add_blocks_of<P>(seen, out), ...);
  return out;
}

//! The blocks of the kinds of a variant, each with the kinds that list it, in the order first
//! listed.
template <class Variant>
std::vector<Block> blocks_of() {
  return blocks_of_kinds(static_cast<Variant*>(nullptr));
}

//! The [table] of a variant of kinds: `kind` (required, one of the variant's), a key another kind
//! has refused naming those kinds, the kind's own keys read by its schema, every other key
//! refused as unknown.
template <class Variant>
Variant read_kind(detail::Reader r, Scenario& s, const std::vector<Block>& blocks) {
  static constexpr auto names = kind_names<Variant>();
  const auto given = r.string("kind", {names.begin(), names.end()});
  if (!given) r.fail("kind", "required: one of " + kind_list<Variant>());
  auto params = kind_by_name<Variant>(*given);
  refuse_other_kinds(r, blocks, *given);
  std::visit([&](auto& p) { KindSchema<std::decay_t<decltype(p)>>::read(r, s, p); }, *params);
  r.finish();
  return std::move(*params);
}

//! The kind's keys (after `kind`), every one it has.
template <class Variant>
void write_kind(const Lines& w, const WriteContext& c, const Variant& v) {
  std::visit([&](const auto& p) { KindSchema<std::decay_t<decltype(p)>>::write(w, c, p); }, v);
}

//! The [table] of a variant of kinds as markdown (kind_tables_markdown's section of one table).
template <class Variant>
void kind_table_markdown(std::ostream& o, std::string_view table, const std::vector<Block>& blocks, std::string_view only_kind = {}) {
  constexpr auto names = kind_names<Variant>();
  kind_table_markdown(o, table, std::vector<std::string_view>(names.begin(), names.end()), blocks, only_kind);
}

}  // namespace epclutch::io::schema
