#include "epclutch/io/csv.hpp"
#include "csv_text.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <cmath>
#include <fstream>
#include <sstream>

#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {

using detail::trim;


std::string printable(std::string_view s) {
  std::string out;
  for (const char ch : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x20 && u < 0x7f) {
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    }
  }
  return out;
}

struct NamedUnit {
  std::string_view name;
  Unit unit;
};
constexpr NamedUnit kUnits[] = {
    {"s", {1.0, UnitKind::Time}},        {"ms", {1e-3, UnitKind::Time}},       {"us", {1e-6, UnitKind::Time}},
    {"m", {1.0, UnitKind::Length}},      {"cm", {1e-2, UnitKind::Length}},     {"mm", {1e-3, UnitKind::Length}},
    {"um", {1e-6, UnitKind::Length}},    {"m/s", {1.0, UnitKind::Speed}},      {"mm/s", {1e-3, UnitKind::Speed}},
    {"Pa", {1.0, UnitKind::Pressure}},   {"hPa", {1e2, UnitKind::Pressure}},   {"kPa", {1e3, UnitKind::Pressure}},
    {"MPa", {1e6, UnitKind::Pressure}},  {"mbar", {1e2, UnitKind::Pressure}},  {"bar", {1e5, UnitKind::Pressure}},
    {"psi", {6894.757293168361, UnitKind::Pressure}}, {"-", {1.0, UnitKind::Ratio}}, {"1", {1.0, UnitKind::Ratio}},
    {"%", {1e-2, UnitKind::Ratio}},
};

const char* kind_name(UnitKind k) {
  switch (k) {
    case UnitKind::Time: return "a time";
    case UnitKind::Length: return "a length";
    case UnitKind::Speed: return "a speed";
    case UnitKind::Pressure: return "a pressure";
    case UnitKind::Ratio: return "a ratio (-, 1 or %)";
  }
  return "";
}

//! The kind a LOG.csv column measures.
std::optional<UnitKind> column_kind(std::string_view name) {
  if (name == "t_s") return UnitKind::Time;
  if (name == "y_m" || name == "y_meas_m" || name == "ref_m") return UnitKind::Length;
  if (name == "v_m_s") return UnitKind::Speed;
  if (name == "p_a_pa") return UnitKind::Pressure;
  if (name == "u_supply" || name == "u_exhaust" || name == "u") return UnitKind::Ratio;
  return std::nullopt;
}

constexpr std::string_view kLogColumns[] = {"t_s", "y_m", "y_meas_m", "u_supply", "u_exhaust", "u", "p_a_pa", "v_m_s", "ref_m"};

}  // namespace

std::optional<Unit> parse_unit(std::string_view unit) {
  unit = trim(unit);
  // "[mm]" and "(mm)" as spreadsheets write them
  if (unit.size() >= 2 && ((unit.front() == '[' && unit.back() == ']') || (unit.front() == '(' && unit.back() == ')'))) {
    unit = trim(unit.substr(1, unit.size() - 2));
  }
  if (unit.empty()) return Unit{1.0, UnitKind::Ratio};
  for (const auto& u : kUnits) {
    if (u.name == unit) return u.unit;
  }
  return std::nullopt;
}

std::string known_units() {
  std::string out;
  for (const auto& u : kUnits) out += (out.empty() ? "" : ", ") + std::string(u.name);
  return out;
}

std::span<const std::string_view> log_columns() { return kLogColumns; }

int CsvTable::index(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int CsvTable::require(const std::string& name) const {
  const int i = index(name);
  if (i < 0) throw InputError(file, 1, 0, name, "required column is missing");
  return i;
}

namespace {
//! The CSV grammar, one line at a time (a header row, then numeric rows).
class CsvParser {
 public:
  explicit CsvParser(const std::string& file) { t_.file = file; }

  //! One line without its newline; `last` is true for the text after the final newline.
  void line(std::string_view line, bool last) {
    ++line_no_;
    if (trim(line).empty()) {
      if (last) return;  // a final newline
      throw InputError(t_.file, line_no_, 0, "", "empty line");
    }
    split_csv_line(line, cells_, scratch_);
    if (!have_header_) {
      header(line_no_);
      return;
    }
    if (cells_.size() != t_.header.size()) {
      throw InputError(t_.file, line_no_, 0, "", "row has " + std::to_string(cells_.size()) + " cells, the header " +
                                                     std::to_string(t_.header.size()));
    }
    if (t_.rows() == 0 && t_.units.empty() && units_row()) return;
    if (t_.rows() >= kMaxCsvRows) {
      throw InputError(t_.file, line_no_, 0, "", "more than " + std::to_string(kMaxCsvRows) + " rows (27 hours at 1 ms): split the log");
    }
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const std::string_view c = cells_[i];
      double v = 0.0;
      const auto res = std::from_chars(c.data(), c.data() + c.size(), v);
      if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size()) {
        throw InputError(t_.file, line_no_, 0, t_.header[i], "not a number: '" + printable(c) + "'");
      }
      if (!std::isfinite(v)) throw InputError(t_.file, line_no_, 0, t_.header[i], "value is not finite: '" + printable(c) + "'");
      t_.columns[i].push_back(factors_.empty() ? v : v * factors_[i]);
    }
    t_.lines.push_back(line_no_);
  }

  long line_number() const noexcept { return line_no_; }

  CsvTable finish() {
    if (!have_header_) throw InputError(t_.file, 1, 0, "", "empty file: a header row is required");
    if (t_.rows() == 0) throw InputError(t_.file, 2, 0, "", "no data rows");
    return std::move(t_);
  }

 private:
  void header(long line_no) {
    for (const auto c : cells_) {
      if (c.empty()) throw InputError(t_.file, line_no, 0, "", "empty column name in the header");
      for (const char ch : c) {
        const auto u = static_cast<unsigned char>(ch);
        if (!(std::isalnum(u) || ch == '_')) {
          throw InputError(t_.file, line_no, 0, printable(c), "column names may hold only letters, digits and '_'");
        }
      }
      if (t_.index(std::string(c)) >= 0) throw InputError(t_.file, line_no, 0, std::string(c), "duplicate column");
      t_.header.emplace_back(c);
    }
    t_.columns.resize(t_.header.size());
    have_header_ = true;
  }

  //! The row after the header: a units row when no cell is a number and every cell is a unit
  //! (a row of numbers is data; a row mixing numbers and words is refused as data is).
  bool units_row() {
    bool any_word = false;
    for (const auto c : cells_) {
      double v = 0.0;
      const auto res = std::from_chars(c.data(), c.data() + c.size(), v);
      const bool number = !c.empty() && res.ec == std::errc() && res.ptr == c.data() + c.size();
      if (number) return false;
      any_word = true;
    }
    if (!any_word) return false;
    std::vector<double> factors;
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const auto u = parse_unit(cells_[i]);
      if (!u) {
        throw InputError(t_.file, line_no_, 0, t_.header[i],
                         "unknown unit '" + printable(cells_[i]) + "' in the units row (known: " + known_units() + ")");
      }
      factors.push_back(u->factor);
      t_.units.emplace_back(trim(cells_[i]));
    }
    factors_ = std::move(factors);
    return true;
  }

  CsvTable t_;
  std::vector<double> factors_;  // of the units row
  long line_no_ = 0;
  bool have_header_ = false;
  std::vector<std::string_view> cells_;
  std::string scratch_;  //!< the unquoted text of quoted cells
};
}  // namespace

CsvTable parse_csv(const std::string& text, const std::string& file) {
  CsvParser p(file);
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    p.line(line, pos > text.size());
  }
  return p.finish();
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), 0, 0, "", "is a folder, not a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open file");
  // streamed in blocks, every line bounded: a huge or endless input (/dev/zero) is refused after
  // one line's worth of bytes, not after reading it all
  CsvParser p(path.string());
  std::string buf;
  std::vector<char> block(1 << 20);
  for (;;) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    buf.append(block.data(), got);
    std::size_t pos = 0;
    for (std::size_t nl; (nl = buf.find('\n', pos)) != std::string::npos; pos = nl + 1) {
      p.line(std::string_view(buf.data() + pos, nl - pos), false);
    }
    buf.erase(0, pos);
    if (buf.size() > kMaxCsvLine) {
      throw InputError(path.string(), p.line_number() + 1, 0, "",
                       "a line longer than " + std::to_string(kMaxCsvLine / 1024) + " KiB: not a CSV file of numbers");
    }
  }
  if (in.bad()) throw InputError(path.string(), 0, 0, "", "cannot read the file");
  p.line(buf, true);
  return p.finish();
}

double check_time_column(const CsvTable& t, const std::string& name, bool regular) {
  const auto& c = t.columns[static_cast<std::size_t>(t.require(name))];
  if (c.size() < 2) return 0.0;
  // each interval may differ from the first by a part in 1e6 of the period plus the rounding of
  // stamps of that size (epoch stamps, ~1.7e9 s, carry ~2e-7 s)
  const double period = c[1] - c[0];
  for (std::size_t i = 1; i < c.size(); ++i) {
    const double d = c[i] - c[i - 1];
    if (!(d > 0.0)) {
      throw InputError(t.file, t.lines[i], 0, name, d == 0.0 ? "duplicated time stamp" : "time stamps must increase");
    }
    const double rounding = 8.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(c[i]), std::abs(c[i - 1]));
    if (regular && std::abs(d - period) > 1e-6 * period + rounding) {
      const double k = d / period;
      std::string why = fmt::format("irregular time stamps: interval {:.9g} s after {:.9g} s, the log's period is {:.9g} s", d,
                                    c[i - 1], period);
      if (k > 1.5 && std::abs(k - std::round(k)) < 0.01) why += fmt::format(" ({:g} rows missing?)", std::round(k) - 1.0);
      throw InputError(t.file, t.lines[i], 0, name, why);
    }
  }
  return regular ? (c.back() - c.front()) / static_cast<double>(c.size() - 1) : period;  // the span: exact for epoch stamps
}

sim::CommandSchedule commands_from_csv(const CsvTable& t) {
  sim::CommandSchedule s;
  s.period = check_time_column(t, "t_s", true);
  if (t.rows() < 2) throw InputError(t.file, t.lines.front(), 0, "t_s", "at least two rows are needed to know the period");
  const auto& time = t.columns[static_cast<std::size_t>(t.require("t_s"))];
  const int iu = t.index("u");
  const int is = t.index("u_supply");
  const int ie = t.index("u_exhaust");
  s.times = time;
  if (iu >= 0 && (is >= 0 || ie >= 0)) throw InputError(t.file, 1, 0, "u", "give either u or u_supply,u_exhaust, not both");
  if (iu >= 0) {
    const auto& u = t.columns[static_cast<std::size_t>(iu)];
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (u[i] != -1.0 && u[i] != 0.0 && u[i] != 1.0) throw InputError(t.file, t.lines[i], 0, "u", "must be -1, 0 or 1");
      const int ui = static_cast<int>(u[i]);
      s.switched.push_back(ui);
      s.duties.push_back(ValveCommand::from_switched(ui));
    }
    return s;
  }
  if (is < 0) t.require("u_supply");
  if (ie < 0) t.require("u_exhaust");
  const auto& us = t.columns[static_cast<std::size_t>(is)];
  const auto& ue = t.columns[static_cast<std::size_t>(ie)];
  for (std::size_t i = 0; i < us.size(); ++i) {
    if (us[i] < 0.0 || us[i] > 1.0) throw InputError(t.file, t.lines[i], 0, "u_supply", "duty must be in [0, 1]");
    if (ue[i] < 0.0 || ue[i] > 1.0) throw InputError(t.file, t.lines[i], 0, "u_exhaust", "duty must be in [0, 1]");
    s.duties.push_back({us[i], ue[i]});
  }
  return s;
}

sim::CommandSchedule read_commands(const std::filesystem::path& path) { return commands_from_csv(read_csv(path)); }

namespace {
//! Every missing column of a log at once, with the log's own columns and the --map that would help.
void check_log_columns(const CsvTable& t) {
  std::vector<std::string> missing;
  if (t.index("t_s") < 0) missing.emplace_back("t_s");
  if (t.index("y_meas_m") < 0 && t.index("y_m") < 0) missing.emplace_back("y_m (or y_meas_m)");
  const bool duties = t.index("u_supply") >= 0 && t.index("u_exhaust") >= 0;
  if (!duties && t.index("u") < 0) {
    missing.emplace_back(t.index("u_supply") >= 0 ? "u_exhaust" : t.index("u_exhaust") >= 0 ? "u_supply" : "u_supply,u_exhaust (or u)");
  }
  // a unit that does not measure what the column is (y_m in bar)
  std::vector<std::string> wrong;
  for (std::size_t i = 0; i < t.units.size() && i < t.header.size(); ++i) {
    const auto kind = column_kind(t.header[i]);
    const auto u = parse_unit(t.units[i]);
    if (kind && u && !t.units[i].empty() && u->kind != *kind) {
      wrong.push_back(fmt::format("{} has the unit '{}', not {}", t.header[i], t.units[i], kind_name(*kind)));
    }
  }
  if (missing.empty() && wrong.empty()) return;
  std::string msg;
  if (!missing.empty()) {
    std::string list, have;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + h;
    msg = fmt::format("{} missing: {}; the log has {} (name its columns with --map, e.g. --map t_s={},y_m=...)",
                      missing.size() == 1 ? "a required column is" : "required columns are", list, have,
                      t.header.empty() ? std::string("time") : t.header.front());
  }
  for (const auto& w : wrong) msg += (msg.empty() ? "" : "; and ") + w;
  const std::string first = missing.empty() ? wrong.front().substr(0, wrong.front().find(' ')) : missing.front().substr(0, missing.front().find(' '));
  throw InputError(t.file, 1, 0, first, msg);
}
}  // namespace

LogOptions parse_log_options(const std::vector<std::string>& map, const std::vector<std::string>& scale) {
  LogOptions o;
  auto pairs = [](const char* option, const std::vector<std::string>& values, auto&& add) {
    for (const auto& v : values) {
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = v.find(',', start);
        const std::string item(trim(std::string_view(v).substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
        const std::size_t eq = item.find('=');
        if (item.empty() || eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
          throw InputError(option, 0, 0, echo(item.empty() ? v : item), "expected NAME=VALUE[,NAME=VALUE...]");
        }
        const std::string name(trim(std::string_view(item).substr(0, eq)));
        if (std::find(std::begin(kLogColumns), std::end(kLogColumns), name) == std::end(kLogColumns)) {
          std::string list;
          for (const auto c : kLogColumns) list += (list.empty() ? "" : ", ") + std::string(c);
          throw InputError(option, 0, 0, echo(item), "'" + echo(name) + "' is not a column of LOG.csv (" + list + ")");
        }
        add(name, std::string(trim(std::string_view(item).substr(eq + 1))), item);
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    }
  };
  pairs("--map", map, [&](const std::string& name, const std::string& value, const std::string& item) {
    for (const auto& [n, v] : o.map) {
      if (n == name) throw InputError("--map", 0, 0, echo(item), name + " is mapped twice");
    }
    o.map.emplace_back(name, value);
  });
  pairs("--scale", scale, [&](const std::string& name, const std::string& value, const std::string& item) {
    double f = 0.0;
    const auto res = std::from_chars(value.data(), value.data() + value.size(), f);
    if (res.ec != std::errc() || res.ptr != value.data() + value.size() || !std::isfinite(f) || f == 0.0) {
      throw InputError("--scale", 0, 0, echo(item), "the factor must be a finite nonzero number (y_m=1e-3 for millimetres)");
    }
    for (const auto& [n, v] : o.scale) {
      if (n == name) throw InputError("--scale", 0, 0, echo(item), name + " is scaled twice");
    }
    o.scale.emplace_back(name, f);
  });
  return o;
}

void apply_log_options(CsvTable& t, const LogOptions& o) {
  // renames first, all checked against the log as read
  std::vector<std::string> header = t.header;
  for (const auto& [name, from] : o.map) {
    const int i = t.index(from);
    if (i < 0) {
      std::string have;
      for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + h;
      throw InputError("--map", 0, 0, name + "=" + echo(from), fmt::format("{} has no column '{}'; it has {}", t.file, echo(from), have));
    }
    if (from != name && t.index(name) >= 0) {
      throw InputError("--map", 0, 0, name + "=" + echo(from), fmt::format("{} already has a column {}", t.file, name));
    }
    header[static_cast<std::size_t>(i)] = name;
  }
  t.header = std::move(header);
  for (const auto& [name, factor] : o.scale) {
    const int i = t.index(name);
    if (i < 0) throw InputError("--scale", 0, 0, fmt::format("{}={:g}", name, factor), fmt::format("{} has no column {}", t.file, name));
    const auto k = static_cast<std::size_t>(i);
    if (k < t.units.size() && !t.units[k].empty()) {
      throw InputError("--scale", 0, 0, fmt::format("{}={:g}", name, factor),
                       fmt::format("{} gives the unit of {} ('{}'): it is converted already", t.file, name, t.units[k]));
    }
    for (double& v : t.columns[k]) v *= factor;
  }
}

sim::Log log_from_csv(const CsvTable& t) {
  check_log_columns(t);
  sim::Log log;
  log.period = check_time_column(t, "t_s", true);
  if (t.rows() < 2) throw InputError(t.file, t.lines.front(), 0, "t_s", "a log needs at least two rows");
  auto col = [&](const char* name) -> const std::vector<double>* {
    const int i = t.index(name);
    return i < 0 ? nullptr : &t.columns[static_cast<std::size_t>(i)];
  };
  log.t = t.columns[static_cast<std::size_t>(t.require("t_s"))];
  const auto* y = col("y_meas_m") != nullptr ? col("y_meas_m") : col("y_m");
  if (y == nullptr) throw InputError(t.file, 1, 0, "y_m", "required column is missing (y_m, or y_meas_m of a simulate trace)");
  log.y = *y;
  const auto* us = col("u_supply");
  const auto* ue = col("u_exhaust");
  const auto* u = col("u");
  if (us != nullptr && ue != nullptr) {
    for (std::size_t i = 0; i < us->size(); ++i) {
      if ((*us)[i] < 0.0 || (*us)[i] > 1.0) throw InputError(t.file, t.lines[i], 0, "u_supply", "duty must be in [0, 1]");
      if ((*ue)[i] < 0.0 || (*ue)[i] > 1.0) throw InputError(t.file, t.lines[i], 0, "u_exhaust", "duty must be in [0, 1]");
      log.u.push_back({(*us)[i], (*ue)[i]});
      // a simulate trace has both: u in {-1, 1} where a switched controller decided, 0 for PWM duties
      if (u != nullptr && (*u)[i] != 0.0 && !(log.u.back() == ValveCommand::from_switched((*u)[i] > 0.0 ? 1 : -1))) {
        throw InputError(t.file, t.lines[i], 0, "u",
                         "disagrees with u_supply,u_exhaust (u = " + std::to_string(static_cast<int>((*u)[i])) +
                             " needs duties " + ((*u)[i] > 0.0 ? "1,0" : "0,1") + "); keep one of them");
      }
    }
  } else if (u != nullptr) {
    for (std::size_t i = 0; i < u->size(); ++i) {
      if ((*u)[i] != -1.0 && (*u)[i] != 0.0 && (*u)[i] != 1.0) throw InputError(t.file, t.lines[i], 0, "u", "must be -1, 0 or 1");
      log.u.push_back(ValveCommand::from_switched(static_cast<int>((*u)[i])));
    }
  } else {
    throw InputError(t.file, 1, 0, us == nullptr ? "u_supply" : "u_exhaust", "required column is missing (u_supply,u_exhaust or u)");
  }
  if (const auto* p = col("p_a_pa")) log.p_a = *p;
  if (const auto* v = col("v_m_s")) log.v = *v;
  if (const auto* r = col("ref_m")) log.ref = *r;
  return log;
}


sim::ReferenceProfile read_reference_csv(const std::filesystem::path& path, double length, int repeat) {
  const CsvTable t = read_csv(path);
  check_time_column(t, "t_s", false);
  const auto& time = t.columns[static_cast<std::size_t>(t.require("t_s"))];
  const auto& ref = t.columns[static_cast<std::size_t>(t.require("ref_m"))];
  if (time.front() != 0.0) throw InputError(t.file, t.lines.front(), 0, "t_s", "the first set point must start at t = 0");
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (ref[i] < 0.0) throw InputError(t.file, t.lines[i], 0, "ref_m", "set point must be >= 0 m");
  }
  sim::ReferenceProfile r;
  r.kind = "csv";
  r.times = time;
  r.values = ref;
  r.repeat = repeat;
  if (length <= 0.0) {
    length = time.size() > 1 ? time.back() + (time.back() - time[time.size() - 2]) : 1.0;
  } else if (length <= time.back()) {
    throw InputError(t.file, t.lines.back(), 0, "t_s", "set point starts after the cycle length " + std::to_string(length) + " s");
  }
  r.length = length;
  return r;
}

}  // namespace epclutch::io
