// SPDX-License-Identifier: Apache-2.0
#pragma once
// The scenario schema, written once: every numeric key of every table with its member, unit,
// range and meaning; the names of every choice; and the other keys (arrays, names, files) with
// their meaning. The reader validates against it, the writer writes from it, the messages name
// its ranges, and `epclutch keys` prints it as the table of docs/scenario-keys.md. Internal to
// the io floor.

#include <array>
#include <optional>
#include <set>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/io/scenario.hpp"
#include "toml_reader.hpp"

namespace epclutch::io::schema {

//! A number in a table: the key, the member it sets, its range, unit and meaning.
template <class S>
struct NumberKey {
  std::string_view key;
  double& (*at)(S&);
  detail::Range range;
  std::string_view unit;
  std::string_view doc;
  std::string_view default_from = {};  //!< where the default comes from when not the struct's own
};

//! A key that is not a plain number (an array, a name, a file, an integer): for the docs.
struct OtherKey {
  std::string_view key;
  std::string_view type;
  std::string_view doc;
};

template <class S>
struct PairKey;
template <class S>
struct FlagKey;

//! The numeric keys of each table (or part of one).
std::span<const NumberKey<plant::PlantParams>> plant();
std::span<const NumberKey<plant::IntegratorSettings>> integrator();
std::span<const NumberKey<plant::ValveSetParams>> valves();
std::span<const NumberKey<plant::SensorParams>> sensors();
std::span<const NumberKey<control::LocalGains>> local_gains();
std::span<const NumberKey<control::GlobalGains>> global_gains();
std::span<const NumberKey<control::ControlModelParams>> control_model();
std::span<const NumberKey<control::PdPwmParams>> pd_pwm();
std::span<const NumberKey<double>> deadband();  //!< pd-pwm's and the switched kinds' deadband_m
std::span<const NumberKey<control::PredictiveSettings>> predictive();
std::span<const NumberKey<plant::ValveSetParams>> predictive_valves();
std::span<const NumberKey<sim::MetricsSettings>> metrics();
std::span<const NumberKey<sim::FaultSettings>> faults();
//! The exponential load (4.2): [plant] and the switched controllers' control model.
std::span<const NumberKey<physics::ExponentialLoadParams>> exponential_load();
//! [metrics] engage_zone_m.
std::span<const PairKey<sim::MetricsSettings>> metrics_pairs();

//! The names of each choice, in the order of its enum (or its presets).
inline constexpr std::array<std::string_view, 4> kPlantPresets = {"thesis-ch4", "thesis-ch5", "thesis-ch6", "thesis-appendix-a"};
inline constexpr std::array<std::string_view, 3> kValvePresets = {"pre-prototype", "prototype", "ideal"};
inline constexpr std::array<std::string_view, 2> kControllerPresets = {"pre-prototype", "prototype"};
inline constexpr std::array<std::string_view, 3> kLoadBases = {"thesis-ch3", "appendix-a", "exponential"};  // physics::LoadBasisKind
inline constexpr std::array<std::string_view, 3> kIntegrators = {"euler", "rk4", "dopri5"};              // plant::Integrator
inline constexpr std::array<std::string_view, 3> kReferenceKinds = {"clutch-sequence", "steps", "csv"};
inline constexpr std::array<std::string_view, 5> kSensorFaults = {"none", "stuck", "dropout", "spike", "drift"};  // sim::SensorFault
inline constexpr std::array<std::string_view, 5> kValveFaults = {"none", "supply-stuck-open", "supply-stuck-closed",
                                                                 "exhaust-stuck-open", "exhaust-stuck-closed"};  // sim::ValveFault
inline constexpr std::array<std::string_view, 2> kPredictivePositions = {"estimate", "measured"};
inline constexpr std::array<std::string_view, 2> kPredictiveCorrections = {"from-rest", "any-time"};
inline constexpr std::array<std::string_view, 2> kPredictiveClosings = {"sub-sample", "on-sample"};
inline constexpr std::array<std::string_view, 2> kSafeActions = {"hold", "vent"};                                // sim::SafeAction

//! The index of `name` in a list of choices (the reader has checked it is there).
template <std::size_t N>
int index_of(const std::array<std::string_view, N>& names, std::string_view name) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return 0;
}

//! Reads every numeric key of `keys` present in the table into `s`.
template <class S>
void read(detail::Reader& r, std::span<const NumberKey<S>> keys, S& s) {
  for (const auto& k : keys) r.number_into(k.key, k.at(s), k.range);
}

//! A choice: the index of the name given, or nothing when the key is absent.
template <std::size_t N>
std::optional<int> read_choice(detail::Reader& r, std::string_view key, const std::array<std::string_view, N>& names) {
  if (auto v = r.string(key, std::span<const std::string_view>(names.data(), N))) return index_of(names, *v);
  return std::nullopt;
}

//! Shortest round-trip text of a double, always recognisable as a TOML float.
std::string toml_number(double v);

//! Writes every numeric key of `keys` as `key = value` lines.
template <class S>
void write(std::ostream& o, std::span<const NumberKey<S>> keys, const S& s) {
  for (const auto& k : keys) o << k.key << " = " << toml_number(k.at(const_cast<S&>(s))) << "\n";
}

//! One row of the keys' table: the key, its type and range, its default, its meaning.
struct Row {
  std::string_view key;
  std::string type;
  std::string deflt;
  std::string_view doc;
};

//! The rows of numeric keys; the default is the struct's own unless the key names its source, or
//! `preset` names the preset that sets the whole block.
template <class S>
std::vector<Row> rows(std::span<const NumberKey<S>> keys, std::string_view preset = {}) {
  S defaults{};
  std::vector<Row> out;
  for (const auto& k : keys) {
    std::string d = !preset.empty() ? std::string(preset)
                    : !k.default_from.empty() ? std::string(k.default_from)
                                              : "`" + toml_number(k.at(defaults)) + "`";
    std::string type = "number [" + std::string(k.unit) + "]";
    if (k.range.lo > -detail::kInf || k.range.hi < detail::kInf) type += ", " + k.range.describe();
    out.push_back({k.key, std::move(type), std::move(d), k.doc});
  }
  return out;
}

//! A TOML array of numbers, and a [low, high] pair.
std::string array(const double* v, std::size_t n);
std::string pair(double a, double b);

//! A [low, high] pair of numbers: the key, the two members it sets, whether low = high is allowed,
//! the range of each, the unit and the meaning. Read, written and described from this one entry.
template <class S>
struct PairKey {
  std::string_view key;
  double& (*low)(S&);
  double& (*high)(S&);
  bool equal;  //!< low <= high (else low < high)
  detail::Range range;
  std::string_view unit;
  std::string_view doc;
};
//! An integer in [lo, hi].
template <class S>
struct IntegerKey {
  std::string_view key;
  int& (*at)(S&);
  int lo, hi;
  std::string_view doc;
};
//! A choice of two names that sets a flag: `set_by` (one of `names`) sets it, the other clears it.
template <class S>
struct FlagKey {
  std::string_view key;
  bool& (*at)(S&);
  std::array<std::string_view, 2> names;
  std::string_view set_by;
  std::string_view doc;
  std::string_view name(bool on) const noexcept { return on ? set_by : (names[0] == set_by ? names[1] : names[0]); }
};

template <class S>
void read(detail::Reader& r, std::span<const PairKey<S>> keys, S& s) {
  for (const auto& k : keys) {
    if (auto b = r.numbers(k.key, 2, 2, k.range)) {
      if (k.equal ? !((*b)[1] >= (*b)[0]) : !((*b)[1] > (*b)[0])) {
        r.fail(k.key, k.equal ? "must be [low, high] with low <= high" : "must be [low, high] with low < high");
      }
      k.low(s) = (*b)[0];
      k.high(s) = (*b)[1];
    }
  }
}
template <class S>
void read(detail::Reader& r, std::span<const IntegerKey<S>> keys, S& s) {
  for (const auto& k : keys) {
    if (auto v = r.integer(k.key, k.lo, k.hi)) k.at(s) = static_cast<int>(*v);
  }
}
template <class S>
void read(detail::Reader& r, std::span<const FlagKey<S>> keys, S& s) {
  for (const auto& k : keys) {
    if (auto v = r.string(k.key, std::span<const std::string_view>(k.names.data(), 2))) k.at(s) = *v == k.set_by;
  }
}
template <class S>
void write(std::ostream& o, std::span<const PairKey<S>> keys, const S& s) {
  for (const auto& k : keys) o << k.key << " = " << pair(k.low(const_cast<S&>(s)), k.high(const_cast<S&>(s))) << "\n";
}
template <class S>
void write(std::ostream& o, std::span<const IntegerKey<S>> keys, const S& s) {
  for (const auto& k : keys) o << k.key << " = " << k.at(const_cast<S&>(s)) << "\n";
}
template <class S>
void write(std::ostream& o, std::span<const FlagKey<S>> keys, const S& s) {
  for (const auto& k : keys) o << k.key << " = " << toml_quoted(k.name(k.at(const_cast<S&>(s)))) << "\n";
}
//! Their rows of the keys' table, the defaults those of S{}.
template <class S>
std::vector<Row> rows(std::span<const PairKey<S>> keys) {
  S d{};
  std::vector<Row> out;
  for (const auto& k : keys) {
    std::string type = "[low, high] [" + std::string(k.unit) + "]";
    if (k.range.lo > -detail::kInf || k.range.hi < detail::kInf) type += ", each " + k.range.describe();
    out.push_back({k.key, std::move(type), "`" + pair(k.low(d), k.high(d)) + "`", k.doc});
  }
  return out;
}
template <class S>
std::vector<Row> rows(std::span<const IntegerKey<S>> keys) {
  S d{};
  std::vector<Row> out;
  for (const auto& k : keys) {
    out.push_back({k.key, "integer in [" + std::to_string(k.lo) + ", " + std::to_string(k.hi) + "]", "`" + std::to_string(k.at(d)) + "`", k.doc});
  }
  return out;
}
template <class S>
std::vector<Row> rows(std::span<const FlagKey<S>> keys) {
  S d{};
  std::vector<Row> out;
  for (const auto& k : keys) {
    out.push_back({k.key, "`" + std::string(k.names[0]) + "` or `" + std::string(k.names[1]) + "`", "`" + std::string(k.name(k.at(d))) + "`", k.doc});
  }
  return out;
}
//! Rows of several parts of a block, in order.
inline void append_rows(std::vector<Row>& to, std::vector<Row> part) {
  for (auto& row : part) to.push_back(std::move(row));
}

//! A block of keys of the [observer] or [controller] table, described once and spliced into every
//! kind that has it (the observer-design model, the freeze rule, the Kalman noise, the deadband ...).
struct Block {
  std::string_view name;
  std::vector<std::string_view> kinds;  //!< the kinds that have these keys
  std::vector<Row> rows;
};

//! The blocks of "observer" or "controller" (none for another table).
const std::vector<Block>& blocks(std::string_view table);

//! The kinds of `table` that have `key` (empty: no kind has it; `kind` itself is every kind's).
std::vector<std::string_view> kinds_of(std::string_view table, std::string_view key);
std::vector<std::string_view> kinds_of(const std::vector<Block>& blocks, std::string_view key);

//! Whether the kind `kind` of `table` has `key`.
bool owns(std::string_view table, std::string_view kind, std::string_view key);

//! `"a", "b"`: a list of kinds for the messages.
std::string quoted_list(const std::vector<std::string_view>& kinds);

//! Refuses every key of the table that belongs to other kinds only, naming the kinds that have it.
void refuse_other_kinds(detail::Reader& r, std::string_view table, std::string_view kind);
void refuse_other_kinds(detail::Reader& r, const std::vector<Block>& blocks, std::string_view kind);

//! Removes the keys of `t` (the [table] of a scenario) that other kinds have and `kind` has not,
//! except those in `keep`; returns their names.
std::vector<std::string> drop_other_kinds(toml::table& t, std::string_view table, std::string_view kind,
                                          const std::set<std::string>& keep);
std::vector<std::string> drop_other_kinds(toml::table& t, std::string_view table, const std::vector<Block>& blocks, std::string_view kind,
                                          const std::set<std::string>& keep);

//! The [observer] and [controller] tables as markdown, each key with the kinds that have it; with
//! `only` ("observer.ekf"), the keys of that one kind.
void kind_tables_markdown(std::ostream& o, std::string_view only = {});

//! One [table] of kinds as markdown: `kind` with the kinds' names, then every block's keys (with
//! `only_kind`, that kind's).
void kind_table_markdown(std::ostream& o, std::string_view table, const std::vector<std::string_view>& names, const std::vector<Block>& blocks,
                         std::string_view only_kind = {});

//! The whole schema as markdown: per table, every key with its type or unit, range and meaning.
std::string markdown();

//! Every key the schema describes in the table `table` ("plant", "observer", ...).
bool describes(std::string_view table, std::string_view key);

}  // namespace epclutch::io::schema
