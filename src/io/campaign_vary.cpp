// SPDX-License-Identifier: Apache-2.0
// A campaign's [vary] entries: the distribution or list of one scenario key, validated.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <toml++/toml.h>

#include "campaign_vary.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/scenario.hpp"
#include "toml_reader.hpp"

namespace epclutch::io {

using namespace detail;

namespace {

constexpr double kMinBoundedMass = 1e-3;  //!< bounds must keep at least 0.1 % of a distribution

//! A number or an array of numbers, as a vector; `array` says which it was.
struct Numbers {
  std::vector<double> v;
  bool array = false;
};

class VaryReader {
 public:
  VaryReader(const std::string& file, std::string key, const toml::table& spec) : file_(file), key_(std::move(key)), spec_(spec) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& sub, const std::string& msg) const {
    const toml::node& at = n != nullptr ? *n : static_cast<const toml::node&>(spec_);
    throw InputError(file_, line_of(at), column_of(at), "vary." + key_ + (sub.empty() ? "" : "." + sub), msg);
  }

  std::optional<Numbers> numbers(const std::string& sub) const {
    const toml::node* n = spec_.get(sub);
    if (n == nullptr) return std::nullopt;
    Numbers out;
    if (const auto* a = n->as_array()) {
      out.array = true;
      if (a->empty()) fail(n, sub, "must not be an empty array");
      for (const auto& e : *a) {
        if (!e.is_number()) fail(n, sub, std::string("must be a number or an array of numbers, got an array holding ") + Reader::type_name(e));
        out.v.push_back(*e.value<double>());
      }
    } else if (n->is_number()) {
      out.v.push_back(*n->value<double>());
    } else {
      fail(n, sub, std::string("must be a number or an array of numbers, got ") + Reader::type_name(*n));
    }
    for (double x : out.v) {
      if (!std::isfinite(x)) fail(n, sub, "must be finite");
    }
    return out;
  }

  //! `sub` with the shape of `like` (a number is taken for every element); `fill` when absent.
  std::vector<double> shaped(const std::string& sub, const Numbers& like, double fill) const {
    const auto v = numbers(sub);
    if (!v) return std::vector<double>(like.v.size(), fill);
    if (!v->array) return std::vector<double>(like.v.size(), v->v[0]);
    if (!like.array || v->v.size() != like.v.size()) {
      fail(spec_.get(sub), sub,
           fmt::format("must be a number or an array of {} numbers like the others, got {}", like.v.size(), v->v.size()));
    }
    return v->v;
  }

  const toml::node* get(const std::string& sub) const { return spec_.get(sub); }

 private:
  const std::string& file_;
  std::string key_;
  const toml::table& spec_;
};

}  // namespace

sim::VariedKey detail::read_varied(const std::string& file, const std::string& key, const toml::node& node) {
  const toml::table* spec = node.as_table();
  if (spec == nullptr) {
    throw InputError(file, line_of(node), column_of(node), "vary." + key,
                     std::string("must be a table such as { dist = \"uniform\", low = 1.0, high = 2.0 } or { values = [1.0, 2.0] }, got ") +
                         Reader::type_name(node));
  }
  VaryReader r(file, key, *spec);
  for (const auto& [k, v] : *spec) {
    static const std::set<std::string, std::less<>> known = {"dist", "low", "high", "mean", "std", "values", "grid"};
    if (known.count(k.str()) == 0) {
      r.fail(&v, std::string(k.str()), "unknown key; expected dist, low, high, mean, std (distributions) or values, grid (lists)");
    }
  }
  sim::VariedKey out;
  out.key = key;
  std::string dist = spec->contains("values") ? "list" : "";
  if (const toml::node* d = r.get("dist")) {
    if (!d->is_string()) r.fail(d, "dist", std::string("must be a string, got ") + Reader::type_name(*d));
    dist = *d->value<std::string>();
    if (dist != "uniform" && dist != "normal" && dist != "lognormal" && dist != "list") {
      r.fail(d, "dist", "unknown distribution \"" + echo(dist) + "\"; expected \"uniform\", \"normal\", \"lognormal\" or a list (values = [...])");
    }
  }
  if (dist.empty()) r.fail(nullptr, "dist", "give a distribution (dist = \"uniform\", \"normal\", \"lognormal\") or a list (values = [...])");
  if (dist == "list") {
    out.kind = sim::VariedKey::Kind::List;
    for (const char* k : {"low", "high", "mean", "std"}) {
      if (r.get(k) != nullptr) r.fail(r.get(k), k, "applies only to a distribution, not to a list of values");
    }
    const toml::node* vn = r.get("values");
    if (vn == nullptr) r.fail(nullptr, "values", "a list needs values = [...]");
    const toml::array* a = vn->as_array();
    if (a == nullptr || a->empty()) r.fail(vn, "values", "must be a non-empty array of numbers or of arrays of numbers");
    for (const auto& e : *a) {
      std::vector<double> value;
      if (const auto* ea = e.as_array()) {
        out.array = true;
        for (const auto& x : *ea) {
          if (!x.is_number()) r.fail(vn, "values", std::string("must hold numbers or arrays of numbers, got ") + Reader::type_name(x));
          value.push_back(*x.value<double>());
        }
      } else if (e.is_number()) {
        value.push_back(*e.value<double>());
      } else {
        r.fail(vn, "values", std::string("must hold numbers or arrays of numbers, got ") + Reader::type_name(e) +
                                 " (vary a choice such as a kind with [[compare]])");
      }
      for (double x : value) {
        if (!std::isfinite(x)) r.fail(vn, "values", "must be finite");
      }
      if (!out.values.empty() && (value.size() != out.values.front().size() || out.array != (e.as_array() != nullptr))) {
        r.fail(vn, "values", "every value must have the same shape as the first");
      }
      if (value.empty()) r.fail(vn, "values", "an empty array is not a value");
      out.values.push_back(std::move(value));
    }
    if (const toml::node* g = r.get("grid")) {
      if (!g->is_boolean()) r.fail(g, "grid", std::string("must be true or false, got ") + Reader::type_name(*g));
      out.grid = *g->value<bool>();
    }
    return out;
  }
  if (r.get("values") != nullptr) r.fail(r.get("values"), "values", "applies only to a list, not to dist = \"" + dist + "\"");
  if (r.get("grid") != nullptr) r.fail(r.get("grid"), "grid", "applies only to a list of values");
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (dist == "uniform") {
    out.kind = sim::VariedKey::Kind::Uniform;
    for (const char* k : {"mean", "std"}) {
      if (r.get(k) != nullptr) r.fail(r.get(k), k, "applies to normal and lognormal; a uniform distribution takes low and high");
    }
    const auto low = r.numbers("low");
    if (!low) r.fail(nullptr, "low", "a uniform distribution needs low and high");
    if (!r.numbers("high")) r.fail(nullptr, "high", "a uniform distribution needs low and high");
    out.array = low->array;
    out.low = low->v;
    out.high = r.shaped("high", *low, 0.0);
    for (std::size_t e = 0; e < out.low.size(); ++e) {
      if (!(out.low[e] < out.high[e])) {
        r.fail(r.get("low"), "low",
               fmt::format("must be below high{}: low = {}, high = {} (inverted or empty interval)", out.array ? fmt::format(" in element {}", e + 1) : "",
                           out.low[e], out.high[e]));
      }
    }
    return out;
  }
  out.kind = dist == "normal" ? sim::VariedKey::Kind::Normal : sim::VariedKey::Kind::LogNormal;
  const auto mean = r.numbers("mean");
  if (!mean) r.fail(nullptr, "mean", "a " + dist + " distribution needs mean and std (of the value itself)");
  if (!r.numbers("std")) r.fail(nullptr, "std", "a " + dist + " distribution needs mean and std (of the value itself)");
  out.array = mean->array;
  out.mean = mean->v;
  out.std = r.shaped("std", *mean, 0.0);
  out.low = r.shaped("low", *mean, -inf);
  out.high = r.shaped("high", *mean, inf);
  for (std::size_t e = 0; e < out.mean.size(); ++e) {
    const std::string at = out.array ? fmt::format(" (element {})", e + 1) : "";
    if (!(out.std[e] > 0.0)) r.fail(r.get("std"), "std", fmt::format("must be > 0{}, got {}", at, out.std[e]));
    if (out.kind == sim::VariedKey::Kind::LogNormal) {
      if (!(out.mean[e] > 0.0)) r.fail(r.get("mean"), "mean", fmt::format("a lognormal's mean must be > 0{}, got {}", at, out.mean[e]));
      if (r.get("low") != nullptr && out.low[e] < 0.0) r.fail(r.get("low"), "low", fmt::format("a lognormal value is positive: low must be >= 0{}", at));
    }
    if (!(out.low[e] < out.high[e])) {
      r.fail(r.get("low"), "low", fmt::format("must be below high{}: low = {}, high = {} (inverted bounds)", at, out.low[e], out.high[e]));
    }
    const double mass = out.kind == sim::VariedKey::Kind::Normal ? sim::normal_mass(out.mean[e], out.std[e], out.low[e], out.high[e])
                                                                 : sim::lognormal_mass(out.mean[e], out.std[e], out.low[e], out.high[e]);
    if (mass < kMinBoundedMass) {
      r.fail(r.get("low") != nullptr ? r.get("low") : r.get("high"), r.get("low") != nullptr ? "low" : "high",
             fmt::format("the bounds [{}, {}] keep {:.2g} % of the {} distribution{} (mean {}, std {}): at least 0.1 % is needed", out.low[e],
                         out.high[e], 100.0 * mass, dist, at, out.mean[e], out.std[e]));
    }
  }
  return out;
}

}  // namespace epclutch::io
