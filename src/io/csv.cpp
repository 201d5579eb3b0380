#include "epclutch/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

//! Splits a line at commas into `cells` (reused between lines: no allocation per row).
void split(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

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

}  // namespace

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

CsvTable parse_csv(const std::string& text, const std::string& file) {
  CsvTable t;
  t.file = file;
  std::size_t pos = 0;
  long line_no = 0;
  bool have_header = false;
  std::vector<std::string_view> cells;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    if (trim(line).empty()) {
      if (pos > text.size()) break;  // a final newline
      throw InputError(file, line_no, 0, "", "empty line");
    }
    split(line, cells);
    if (!have_header) {
      for (const auto c : cells) {
        if (c.empty()) throw InputError(file, line_no, 0, "", "empty column name in the header");
        for (const char ch : c) {
          const auto u = static_cast<unsigned char>(ch);
          if (!(std::isalnum(u) || ch == '_')) {
            throw InputError(file, line_no, 0, printable(c), "column names may hold only letters, digits and '_'");
          }
        }
        if (t.index(std::string(c)) >= 0) throw InputError(file, line_no, 0, std::string(c), "duplicate column");
        t.header.emplace_back(c);
      }
      t.columns.resize(t.header.size());
      have_header = true;
      continue;
    }
    if (cells.size() != t.header.size()) {
      throw InputError(file, line_no, 0, "", "row has " + std::to_string(cells.size()) + " cells, the header " +
                                                 std::to_string(t.header.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string_view c = cells[i];
      double v = 0.0;
      const auto res = std::from_chars(c.data(), c.data() + c.size(), v);
      if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size()) {
        throw InputError(file, line_no, 0, t.header[i], "not a number: '" + printable(c) + "'");
      }
      if (!std::isfinite(v)) throw InputError(file, line_no, 0, t.header[i], "value is not finite: '" + printable(c) + "'");
      t.columns[i].push_back(v);
    }
    t.lines.push_back(line_no);
  }
  if (!have_header) throw InputError(file, 1, 0, "", "empty file: a header row is required");
  if (t.rows() == 0) throw InputError(file, 2, 0, "", "no data rows");
  return t;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, "", "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_csv(ss.str(), path.string());
}

double check_time_column(const CsvTable& t, const std::string& name, bool regular) {
  const auto& c = t.columns[static_cast<std::size_t>(t.require(name))];
  if (c.size() < 2) return 0.0;
  const double period = c[1] - c[0];
  for (std::size_t i = 1; i < c.size(); ++i) {
    const double d = c[i] - c[i - 1];
    if (!(d > 0.0)) {
      throw InputError(t.file, t.lines[i], 0, name, d == 0.0 ? "duplicated time stamp" : "time stamps must increase");
    }
    if (regular && std::abs(d - period) > 1e-6 * period) {
      throw InputError(t.file, t.lines[i], 0, name,
                       "irregular time stamps: interval " + std::to_string(d) + " s, expected " + std::to_string(period) + " s");
    }
  }
  return period;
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

sim::Log log_from_csv(const CsvTable& t) {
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

sim::Log read_log(const std::filesystem::path& path) { return log_from_csv(read_csv(path)); }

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
