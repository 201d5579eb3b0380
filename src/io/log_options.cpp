// SPDX-License-Identifier: Apache-2.0
// How a log's columns become LOG.csv's: --map (names, quoted where they hold commas), --scale,
// --offset and --gauge, parsed, checked and applied to the table read.
#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "csv_text.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {

using detail::trim;

bool log_column(std::string_view name) {
  const auto cols = log_columns();
  return std::find(cols.begin(), cols.end(), name) != cols.end();
}

std::string column_list() {
  std::string list;
  for (const auto c : log_columns()) list += (list.empty() ? "" : ", ") + std::string(c);
  return list;
}

//! The items of one option value: NAME=VALUE separated by commas, VALUE in double or single quotes
//! where it holds commas (a doubled quote inside it is one); `bare` items (--gauge) are names alone.
std::vector<std::pair<std::string, std::string>> items(const char* option, const std::string& v, bool bare) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = 0;
  const std::string_view form = bare ? "NAME[,NAME...]" : "NAME=VALUE[,NAME=VALUE...]";
  for (;;) {
    const std::size_t start = i;
    std::string name, value;
    while (i < v.size() && v[i] != ',' && (bare || v[i] != '=')) ++i;
    name = std::string(trim(std::string_view(v).substr(start, i - start)));
    if (!bare) {
      if (i >= v.size() || v[i] != '=' || name.empty()) throw InputError(option, 0, 0, echo(v.substr(start, v.find(',', start) - start)), "expected " + std::string(form));
      ++i;
      while (i < v.size() && (v[i] == ' ' || v[i] == '\t')) ++i;
      if (i < v.size() && (v[i] == '"' || v[i] == '\'')) {
        const char q = v[i++];
        for (;;) {
          if (i >= v.size()) throw InputError(option, 0, 0, echo(v.substr(start)), fmt::format("the quote {} is not closed", q));
          if (v[i] == q && i + 1 < v.size() && v[i + 1] == q) {
            value += q;
            i += 2;
          } else if (v[i] == q) {
            ++i;
            break;
          } else {
            value += v[i++];
          }
        }
        while (i < v.size() && (v[i] == ' ' || v[i] == '\t')) ++i;
        if (i < v.size() && v[i] != ',') throw InputError(option, 0, 0, echo(v.substr(start)), "text after the closing quote");
      } else {
        const std::size_t b = i;
        while (i < v.size() && v[i] != ',') ++i;
        value = std::string(trim(std::string_view(v).substr(b, i - b)));
      }
      if (value.empty()) throw InputError(option, 0, 0, echo(v.substr(start, i - start)), "expected " + std::string(form));
    } else if (name.empty()) {
      throw InputError(option, 0, 0, echo(v), "expected " + std::string(form));
    }
    out.emplace_back(std::move(name), std::move(value));
    if (i >= v.size()) break;
    ++i;  // the comma
  }
  return out;
}

double number(const char* option, const std::string& name, const std::string& value) {
  double f = 0.0;
  const auto res = std::from_chars(value.data(), value.data() + value.size(), f);
  if (res.ec != std::errc() || res.ptr != value.data() + value.size() || !std::isfinite(f)) {
    throw InputError(option, 0, 0, echo(name + "=" + value), "the value must be a finite number");
  }
  return f;
}

template <class Pairs>
void check_once(const char* option, const Pairs& pairs, const char* what) {
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const std::string& name = pairs[i].first;
    if (!log_column(name)) throw InputError(option, 0, 0, echo(name), "'" + echo(name) + "' is not a column of LOG.csv (" + column_list() + ")");
    for (std::size_t j = 0; j < i; ++j) {
      if (pairs[j].first == name) throw InputError(option, 0, 0, echo(name), name + " is " + what + " twice");
    }
  }
}

}  // namespace

LogOptions parse_log_options(const std::vector<std::string>& map, const std::vector<std::string>& scale, const std::vector<std::string>& offset,
                             const std::vector<std::string>& gauge) {
  LogOptions o;
  for (const auto& v : map) {
    for (auto& [name, value] : items("--map", v, false)) o.map.emplace_back(std::move(name), std::move(value));
  }
  for (const auto& v : scale) {
    for (const auto& [name, value] : items("--scale", v, false)) {
      const double f = number("--scale", name, value);
      if (f == 0.0) throw InputError("--scale", 0, 0, echo(name + "=" + value), "the factor must be a finite nonzero number (y_m=1e-3 for millimetres)");
      o.scale.emplace_back(name, f);
    }
  }
  for (const auto& v : offset) {
    for (const auto& [name, value] : items("--offset", v, false)) o.offset.emplace_back(name, number("--offset", name, value));
  }
  for (const auto& v : gauge) {
    for (const auto& [name, value] : items("--gauge", v, true)) o.gauge.push_back(name);
  }
  check_log_options(o);
  return o;
}

void check_log_options(const LogOptions& o) {
  check_once("--map", o.map, "mapped");
  for (const auto& [name, from] : o.map) {
    if (from.empty()) throw InputError("--map", 0, 0, name, "names no column of the log");
  }
  check_once("--scale", o.scale, "scaled");
  for (const auto& [name, f] : o.scale) {
    if (!std::isfinite(f) || f == 0.0) {
      throw InputError("--scale", 0, 0, name, "the factor must be a finite nonzero number (y_m=1e-3 for millimetres)");
    }
  }
  check_once("--offset", o.offset, "offset");
  for (const auto& [name, v] : o.offset) {
    if (!std::isfinite(v)) throw InputError("--offset", 0, 0, name, "the value must be a finite number");
  }
  std::vector<std::pair<std::string, int>> gauges;
  for (const auto& g : o.gauge) gauges.emplace_back(g, 0);
  check_once("--gauge", gauges, "given");
  for (const auto& g : o.gauge) {
    if (detail::column_kind(g) != UnitKind::Pressure) throw InputError("--gauge", 0, 0, g, "only a pressure (p_a_pa) is measured above the atmosphere");
  }
}

void apply_log_options(CsvTable& t, const LogOptions& o) {
  // renames first, all checked against the log as read
  std::vector<std::string> header = t.header;
  for (const auto& [name, from] : o.map) {
    const int i = t.index(from);
    if (i < 0) {
      std::string have;
      for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + echo(csv_field(h));
      throw InputError("--map", 0, 0, name + "=" + echo(from), fmt::format("{} has no column '{}'; it has {}", t.file, echo(from), have));
    }
    if (from != name && t.index(name) >= 0) {
      throw InputError("--map", 0, 0, name + "=" + echo(from), fmt::format("{} already has a column {}", t.file, name));
    }
    header[static_cast<std::size_t>(i)] = name;
  }
  t.header = std::move(header);
  auto unit_of = [&](std::size_t k) { return k < t.units.size() ? t.units[k] : std::string(); };
  for (const auto& [name, factor] : o.scale) {
    const int i = t.index(name);
    if (i < 0) throw InputError("--scale", 0, 0, fmt::format("{}={:g}", name, factor), fmt::format("{} has no column {}", t.file, name));
    const auto k = static_cast<std::size_t>(i);
    const std::string unit = unit_of(k);
    const bool unusable = k < t.unusable.size() && !t.unusable[k].why.empty();
    if (unusable && t.columns[k].size() != t.rows()) {
      throw InputError("--scale", 0, 0, fmt::format("{}={:g}", name, factor), fmt::format("{}: {} cannot be scaled: {}", t.file, name, t.unusable[k].why));
    }
    const auto u = parse_unit(unit);
    if (!unit.empty() && u && u->kind == detail::column_kind(name)) {
      throw InputError("--scale", 0, 0, fmt::format("{}={:g}", name, factor),
                       fmt::format("{} gives the unit of {} ('{}'): it is converted already", t.file, name, unit));
    }
    // a unit of another kind (V, counts): the factor takes it to SI, and the column has no unit left
    if (!unit.empty()) t.units[k].clear();
    if (unusable) t.unusable[k] = {};
    for (double& v : t.columns[k]) v *= factor;
  }
  for (const auto& [name, add] : o.offset) {
    const int i = t.index(name);
    if (i < 0) throw InputError("--offset", 0, 0, fmt::format("{}={:g}", name, add), fmt::format("{} has no column {}", t.file, name));
    for (double& v : t.columns[static_cast<std::size_t>(i)]) v += add;
  }
  for (const auto& name : o.gauge) {
    const int i = t.index(name);
    if (i < 0) throw InputError("--gauge", 0, 0, name, fmt::format("{} has no column {}", t.file, name));
    const auto k = static_cast<std::size_t>(i);
    if (const auto u = parse_unit(unit_of(k)); u && u->gauge) {
      throw InputError("--gauge", 0, 0, name, fmt::format("{} gives {} in '{}', a gauge unit: the atmosphere is added already", t.file, name, unit_of(k)));
    }
    for (double& v : t.columns[k]) v += kStandardAtmosphere;
  }
}

}  // namespace epclutch::io
