// SPDX-License-Identifier: Apache-2.0
#pragma once
// The validating reader of one TOML table (typed getters with ranges, unknown keys rejected,
// messages naming file, line, column and key) and the --set overrides: internal to the io floor.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <toml++/toml.h>
#include <vector>

#include "epclutch/io/errors.hpp"

namespace epclutch::io::detail {

//! The text of a file, read in blocks up to `limit` bytes: false (and the text so far) when the
//! file holds more (an endless input such as /dev/zero stops at the bound).
bool read_bounded_file(std::istream& in, std::size_t limit, std::string& text);

//! TOML text parsed; a syntax error is an InputError naming `file`, the line and the column.
toml::table parse_toml(const std::string& text, const std::string& file);

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false;  //!< lo itself is excluded
  bool hi_open = false;
  std::string describe() const {
    // engineering notation: "in (0, 1e-3]", ">= 1e6"
    if (lo > -kInf && hi < kInf) {
      return std::string("in ") + (lo_open ? "(" : "[") + engineering(lo) + ", " + engineering(hi) + (hi_open ? ")" : "]");
    }
    if (lo > -kInf) return (lo_open ? "> " : ">= ") + engineering(lo);
    return (hi_open ? "< " : "<= ") + engineering(hi);
  }
  bool contains(double v) const {
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};
inline const Range kPositive{0.0, kInf, true, false};
inline const Range kNonNegative{0.0, kInf, false, false};

inline std::string show(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

//! What all readers of one scenario share: the file, where --set put values, the directory.
struct Context {
  std::string file;
  std::set<std::string> overridden;
  std::filesystem::path dir;
};

//! Validating reader of one TOML table: typed getters with ranges, unknown keys rejected.
class Reader {
 public:
  Reader(const toml::table& t, std::string prefix, const Context& ctx) : t_(t), prefix_(std::move(prefix)), ctx_(ctx) {}

  std::string full(std::string_view key) const { return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key); }

  [[noreturn]] void fail(const toml::node* n, std::string_view key, const std::string& msg) const {
    fail_at(n != nullptr ? n->source() : t_.source(), key, msg);
  }
  [[noreturn]] void fail_at(const toml::source_region& src, std::string_view key, const std::string& msg) const {
    const std::string fk = full(key);
    if (ctx_.overridden.count(fk) > 0) throw InputError("--set", 0, 0, fk, msg);
    // a table that only --set made (--set a.b=1): the override, not the file, is to blame
    if (src.begin.line == 0) {
      for (const auto& o : ctx_.overridden) {
        if (o.rfind(fk + ".", 0) == 0) throw InputError("--set", 0, 0, o, msg);
      }
    }
    throw InputError(ctx_.file, static_cast<long>(src.begin.line), static_cast<long>(src.begin.column), fk, msg);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& msg) { fail(t_.get(key), key, msg); }

  const toml::node* get(std::string_view key) {
    used_.insert(std::string(key));
    return t_.get(key);
  }
  bool has(std::string_view key) const { return t_.get(key) != nullptr; }
  //! The table's keys, in order.
  std::vector<std::string> keys() const {
    std::vector<std::string> k;
    for (const auto& [key, value] : t_) k.emplace_back(key.str());
    return k;
  }
  //! Where this table begins in its file (line, column).
  std::pair<long, long> location() const {
    return {static_cast<long>(t_.source().begin.line), static_cast<long>(t_.source().begin.column)};
  }

  double to_number(const toml::node* n, std::string_view key, const Range& r) const {
    if (!n->is_number()) fail(n, key, std::string("must be a number, got ") + type_name(*n));
    const double v = *n->value<double>();
    if (!std::isfinite(v)) fail(n, key, "must be finite, got " + show(v));
    if (!r.contains(v)) fail(n, key, "must be " + r.describe() + ", got " + show(v));
    return v;
  }
  std::optional<double> number(std::string_view key, const Range& r = {}) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    return to_number(n, key, r);
  }
  void number_into(std::string_view key, double& dst, const Range& r = {}) {
    if (auto v = number(key, r)) dst = *v;
  }
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_integer()) fail(n, key, std::string("must be an integer, got ") + type_name(*n));
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) fail(n, key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    return v;
  }
  std::optional<bool> boolean(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_boolean()) fail(n, key, std::string("must be true or false, got ") + type_name(*n));
    return *n->value<bool>();
  }
  std::optional<std::string> string(std::string_view key, std::initializer_list<std::string_view> allowed = {}) {
    return string(key, std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }
  std::optional<std::string> string(std::string_view key, std::span<const std::string_view> allowed) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_string()) fail(n, key, std::string("must be a string, got ") + type_name(*n));
    std::string v = *n->value<std::string>();
    if (allowed.size() > 0) {
      bool ok = false;
      std::string list;
      for (auto a : allowed) {
        ok = ok || a == v;
        list += (list.empty() ? "" : ", ") + std::string("\"") + std::string(a) + "\"";
      }
      if (!ok) fail(n, key, "unknown value \"" + echo(v) + "\"; expected one of " + list);
    }
    return v;
  }
  std::optional<std::vector<double>> numbers(std::string_view key, std::size_t min_size, std::size_t max_size,
                                             const Range& r = {}) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const toml::array* a = n->as_array();
    if (a == nullptr) fail(n, key, std::string("must be an array of numbers, got ") + type_name(*n));
    if (a->size() < min_size || a->size() > max_size) {
      fail(n, key, min_size == max_size ? "must have " + std::to_string(min_size) + " elements, got " + std::to_string(a->size())
                                        : "must have " + std::to_string(min_size) + " to " + std::to_string(max_size) +
                                              " elements, got " + std::to_string(a->size()));
    }
    std::vector<double> out;
    for (const auto& el : *a) out.push_back(to_number(&el, key, r));
    return out;
  }
  std::optional<Reader> table(std::string_view key) {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (!n->is_table()) fail(n, key, std::string("must be a table, got ") + type_name(*n));
    return Reader(*n->as_table(), full(key), ctx_);
  }
  //! Every key not read is an error (CONTRACT.md: unknown tables or keys are errors).
  void finish() const {
    for (const auto& [k, v] : t_) {
      if (used_.count(std::string(k.str())) == 0) {
        fail_at(k.source().begin.line > 0 ? k.source() : v.source(), k.str(), prefix_.empty() ? "unknown table or key" : "unknown key");
      }
    }
  }
  const Context& context() const { return ctx_; }

  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date or time";
    }
  }

 private:
  const toml::table& t_;
  std::string prefix_;
  const Context& ctx_;
  std::set<std::string> used_;
};

//! Applies "KEY=VALUE" to the document (VALUE a TOML value; a bare word is a string).
void apply_override(toml::table& root, const std::string& kv, Context& ctx);

}  // namespace epclutch::io::detail
