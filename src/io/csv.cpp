// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/csv.hpp"
#include "csv_text.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <cmath>
#include <numbers>
#include <fstream>
#include <sstream>

#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {
using detail::trim;

//! The length of the UTF-8 sequence at s[i] (2 to 4) if it is a valid one, else 0.
std::size_t utf8_sequence(std::string_view s, std::size_t i) {
  const auto b = static_cast<unsigned char>(s[i]);
  const std::size_t n = (b >= 0xc2 && b < 0xe0) ? 2 : (b >= 0xe0 && b < 0xf0) ? 3 : (b >= 0xf0 && b < 0xf5) ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return 0;
  }
  return n;
}

//! At most 40 bytes of s, other bytes than printable ASCII and valid UTF-8 (a unit's degree sign) escaped.
std::string printable(std::string_view s) {
  std::string out;
  s = s.substr(0, 40);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    const auto u = static_cast<unsigned char>(ch);
    if (const std::size_t n = u >= 0x80 ? utf8_sequence(s, i) : 0; n > 0) {
      out += s.substr(i, n);
      i += n - 1;
    } else if (u >= 0x20 && u < 0x7f) {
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
constexpr double kPsi = 6894.757293168361;
constexpr double kRpm = 2.0 * std::numbers::pi / 60.0;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kAtm = kStandardAtmosphere;
constexpr NamedUnit kUnits[] = {
    {"s", {1.0, UnitKind::Time}},        {"ms", {1e-3, UnitKind::Time}},       {"us", {1e-6, UnitKind::Time}},
    {"m", {1.0, UnitKind::Length}},      {"cm", {1e-2, UnitKind::Length}},     {"mm", {1e-3, UnitKind::Length}},
    {"um", {1e-6, UnitKind::Length}},    {"m/s", {1.0, UnitKind::Speed}},      {"mm/s", {1e-3, UnitKind::Speed}},
    {"Pa", {1.0, UnitKind::Pressure}},   {"hPa", {1e2, UnitKind::Pressure}},   {"kPa", {1e3, UnitKind::Pressure}},
    {"MPa", {1e6, UnitKind::Pressure}},  {"mbar", {1e2, UnitKind::Pressure}},  {"bar", {1e5, UnitKind::Pressure}},
    {"psi", {kPsi, UnitKind::Pressure}}, {"-", {1.0, UnitKind::Ratio}}, {"1", {1.0, UnitKind::Ratio}},
    {"%", {1e-2, UnitKind::Ratio}},  // then the gauge pressures (above the atmosphere) and a log's other signals
    {"bar(g)", {1e5, UnitKind::Pressure, kAtm, true}},  {"barg", {1e5, UnitKind::Pressure, kAtm, true}},
    {"mbar(g)", {1e2, UnitKind::Pressure, kAtm, true}}, {"kPa(g)", {1e3, UnitKind::Pressure, kAtm, true}},
    {"kPag", {1e3, UnitKind::Pressure, kAtm, true}},    {"MPa(g)", {1e6, UnitKind::Pressure, kAtm, true}},
    {"psi(g)", {kPsi, UnitKind::Pressure, kAtm, true}}, {"psig", {kPsi, UnitKind::Pressure, kAtm, true}},
    {"rpm", {kRpm, UnitKind::AngularSpeed}}, {"1/min", {kRpm, UnitKind::AngularSpeed}},
    {"rad/s", {1.0, UnitKind::AngularSpeed}}, {"Hz", {1.0, UnitKind::Frequency}}, {"kHz", {1e3, UnitKind::Frequency}},
    {"rad", {1.0, UnitKind::Angle}}, {"deg", {kDeg, UnitKind::Angle}}, {"\u00b0", {kDeg, UnitKind::Angle}},
    {"V", {1.0, UnitKind::Voltage}}, {"mV", {1e-3, UnitKind::Voltage}}, {"A", {1.0, UnitKind::Current}}, {"mA", {1e-3, UnitKind::Current}},
    {"K", {1.0, UnitKind::Temperature}}, {"degC", {1.0, UnitKind::Temperature, 273.15}},
    {"\u00b0C", {1.0, UnitKind::Temperature, 273.15}}, {"\xb0", {kDeg, UnitKind::Angle}},  // Latin-1
    {"\xb0" "C", {1.0, UnitKind::Temperature, 273.15}}, {"N", {1.0, UnitKind::Force}}, {"kN", {1e3, UnitKind::Force}},
    {"Nm", {1.0, UnitKind::Torque}}, {"N*m", {1.0, UnitKind::Torque}}, {"N m", {1.0, UnitKind::Torque}},
};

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
  for (const auto& u : kUnits) {
    if (u.name.front() == '\xb0') continue;  // the Latin-1 spellings of the degree sign: listed in UTF-8
    out += (out.empty() ? "" : ", ") + std::string(u.name);
  }
  return out;
}

std::span<const std::string_view> log_columns() { return kLogColumns; }

namespace detail {
const char* kind_name(UnitKind k) {
  switch (k) {
    case UnitKind::Time: return "a time";
    case UnitKind::Length: return "a length";
    case UnitKind::Speed: return "a speed";
    case UnitKind::Pressure: return "a pressure";
    case UnitKind::Ratio: return "a ratio (-, 1 or %)";
    case UnitKind::AngularSpeed: return "an angular speed";
    case UnitKind::Frequency: return "a frequency";
    case UnitKind::Angle: return "an angle";
    case UnitKind::Voltage: return "a voltage";
    case UnitKind::Current: return "a current";
    case UnitKind::Temperature: return "a temperature";
    case UnitKind::Force: return "a force";
    case UnitKind::Torque: return "a torque";
  }
  return "";
}

std::optional<UnitKind> column_kind(std::string_view name) {
  if (name == "t_s") return UnitKind::Time;
  if (name == "y_m" || name == "y_meas_m" || name == "ref_m") return UnitKind::Length;
  if (name == "v_m_s") return UnitKind::Speed;
  if (name == "p_a_pa") return UnitKind::Pressure;
  if (name == "u_supply" || name == "u_exhaust" || name == "u") return UnitKind::Ratio;
  return std::nullopt;
}
}  // namespace detail
using detail::column_kind;
using detail::kind_name;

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
  explicit CsvParser(const std::string& file, bool log = false) : log_(log) { t_.file = file; }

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
      if (i < dropped_.size() && dropped_[i]) continue;  // a log's signal that is not numbers: skipped
      double v = 0.0;
      const auto res = std::from_chars(c.data(), c.data() + c.size(), v);
      std::string why;
      if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size()) {
        why = "not a number: '" + printable(c) + "'";
      } else if (!std::isfinite(v)) {
        why = "value is not finite: '" + printable(c) + "'";
      }
      if (!why.empty() && !log_) throw InputError(t_.file, line_no_, 0, t_.header[i], why);
      if (!why.empty()) {
        // in a log: the column is unusable, its values dropped (the line named if it is used)
        t_.unusable.resize(cells_.size());
        t_.unusable[i] = {why, line_no_};
        dropped_.resize(cells_.size());
        dropped_[i] = true;
        t_.columns[i].clear();
        t_.columns[i].shrink_to_fit();
        continue;
      }
      t_.columns[i].push_back(factors_.empty() ? v : v * factors_[i].factor + factors_[i].offset);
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
        // a log's signals keep the names their recorder gave them ("Pos [mm]"; --map names them)
        if (log_ ? (u < 0x20 || u == 0x7f) : !(std::isalnum(u) || ch == '_')) {
          throw InputError(t_.file, line_no, 0, printable(c),
                           log_ ? "a column name holds a control character" : "column names may hold only letters, digits and '_'");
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
    std::vector<Unit> factors;
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      const auto u = parse_unit(cells_[i]);
      const std::string why = "unknown unit '" + printable(cells_[i]) + "' in the units row (known: " + known_units() + ")";
      if (!u && !log_) throw InputError(t_.file, line_no_, 0, t_.header[i], why);
      if (!u) {
        // a log's signal in a unit not converted: its numbers as written, the column unusable as it is
        t_.unusable.resize(cells_.size());
        t_.unusable[i] = {why, line_no_};
      }
      factors.push_back(u.value_or(Unit{}));
      t_.units.emplace_back(trim(cells_[i]));
    }
    factors_ = std::move(factors);
    return true;
  }

  CsvTable t_;
  std::vector<Unit> factors_;  // of the units row
  std::vector<bool> dropped_;  // a log's columns that are not numbers
  bool log_ = false;
  long line_no_ = 0;
  bool have_header_ = false;
  std::vector<std::string_view> cells_;
  std::string scratch_;  //!< the unquoted text of quoted cells
};
}  // namespace

CsvTable parse_csv(const std::string& text, const std::string& file, bool log) {
  CsvParser p(file, log);
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    p.line(line, pos > text.size());
  }
  return p.finish();
}

CsvTable read_csv(const std::filesystem::path& path, bool log) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string(), 0, 0, "", "is a folder, not a CSV file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open file");
  // streamed in blocks, every line bounded: a huge or endless input (/dev/zero) is refused after
  // one line's worth of bytes, not after reading it all
  CsvParser p(path.string(), log);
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
    if (i < t.unusable.size() && !t.unusable[i].why.empty()) continue;
    const auto kind = column_kind(t.header[i]);
    const auto u = parse_unit(t.units[i]);
    if (kind && u && !t.units[i].empty() && u->kind != *kind) {
      wrong.push_back(fmt::format("{} has the unit '{}', {}, not {} (--scale {}=FACTOR takes it to SI)", t.header[i], t.units[i],
                                  kind_name(u->kind), kind_name(*kind), t.header[i]));
    }
  }
  if (missing.empty() && wrong.empty()) return;
  std::string msg;
  if (!missing.empty()) {
    std::string list, have;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + echo(csv_field(h));  // quoted where a name holds a comma
    msg = fmt::format("{} missing: {}; the log has {} (name its columns with --map, e.g. --map t_s={},y_m=...)",
                      missing.size() == 1 ? "a required column is" : "required columns are", list, have,
                      t.header.empty() ? std::string("time") : t.header.front());
  }
  for (const auto& w : wrong) msg += (msg.empty() ? "" : "; and ") + w;
  const std::string first = missing.empty() ? wrong.front().substr(0, wrong.front().find(' ')) : missing.front().substr(0, missing.front().find(' '));
  throw InputError(t.file, 1, 0, first, msg);
}
}  // namespace

sim::Log log_from_csv(const CsvTable& t) {
  sim::Log log;
  log.notes = t.notes;
  // a log's signals it cannot use: refused where LOG.csv needs them, else skipped with a note
  std::vector<std::string> skipped;
  for (std::size_t i = 0; i < t.unusable.size() && i < t.header.size(); ++i) {
    const auto& [why, line] = t.unusable[i];
    if (why.empty()) continue;
    const bool used = std::find(std::begin(kLogColumns), std::end(kLogColumns), t.header[i]) != std::end(kLogColumns);
    if (!used) {
      skipped.push_back(fmt::format("'{}' ({}{})", echo(t.header[i]), line > 0 ? fmt::format("line {}: ", line) : "", why));
      continue;
    }
    const bool numbers = t.columns[i].size() == t.rows();
    throw InputError(t.file, line, 0, t.header[i],
                     why + (numbers ? fmt::format("; --scale {}=FACTOR gives its factor to SI", t.header[i]) : std::string()));
  }
  if (!skipped.empty()) {
    std::string list;
    for (const auto& s : skipped) list += (list.empty() ? "" : ", ") + s;
    log.notes.push_back(fmt::format("{}: skipped {} signal{} not used: {}", t.file, skipped.size(), skipped.size() == 1 ? "" : "s", list));
  }
  check_log_columns(t);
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
