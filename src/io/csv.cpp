#include "epclutch/io/csv.hpp"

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
    split(line, cells_);
    if (!have_header_) {
      header(line_no_);
      return;
    }
    if (cells_.size() != t_.header.size()) {
      throw InputError(t_.file, line_no_, 0, "", "row has " + std::to_string(cells_.size()) + " cells, the header " +
                                                     std::to_string(t_.header.size()));
    }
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
      t_.columns[i].push_back(v);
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

  CsvTable t_;
  long line_no_ = 0;
  bool have_header_ = false;
  std::vector<std::string_view> cells_;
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

std::vector<LogProblem> log_problems(const sim::Log& log, const plant::PlantParams* model) {
  std::vector<LogProblem> out;
  auto add = [&out](const char* column, std::string why) { out.push_back({column, std::move(why)}); };
  // time: the models are made for 0.1 ms to 10 ms samples (the thesis logs at 1 ms)
  const double period = log.period;
  if (!(period >= kMinLogPeriod * (1 - 1e-9) && period <= kMaxLogPeriod * (1 + 1e-9))) {
    std::string why = fmt::format("the sample period {} s is outside the {} to {} s the model is made for", engineering(period),
                                  engineering(kMinLogPeriod), engineering(kMaxLogPeriod));
    if (period >= 1e3 * kMinLogPeriod && period <= 1e3 * kMaxLogPeriod) {
      why += "; t_s looks like milliseconds: give seconds (divide by 1000)";
    } else if (period >= 1e6 * kMinLogPeriod && period <= 1e6 * kMaxLogPeriod) {
      why += "; t_s looks like microseconds: give seconds (divide by 1e6)";
    }
    add("t_s", why);
  }
  if (!log.t.empty() && log.t.back() - log.t.front() > kMaxLogDuration) {
    add("t_s", fmt::format("the log spans {} s, more than {} s: split it", engineering(log.t.back() - log.t.front()),
                           engineering(kMaxLogDuration)));
  }
  auto range = [](const std::vector<double>& v) {
    double lo = v.front(), hi = v.front();
    for (const double x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    return std::pair{lo, hi};
  };
  if (model != nullptr && !log.y.empty()) {
    // the position within the stroke, with a tenth of it for the sensor's noise and offset; a few
    // glitches are the observer's to reject, more than 1 % are not a glitch
    const double s = model->stroke, lo = -0.1 * s, hi = 1.1 * s;
    std::size_t outside = 0;
    for (const double y : log.y) outside += (y < lo || y > hi) ? 1 : 0;
    if (outside > log.y.size() / 100) {
      const auto [ymin, ymax] = range(log.y);
      std::string why = fmt::format("{} of {} positions lie outside the stroke [0, {}] m of the model (the log spans {} to {} m)", outside,
                                    log.y.size(), engineering(s), engineering(ymin), engineering(ymax));
      if (ymin >= 1e3 * lo && ymax <= 1e3 * hi) why += "; the position looks like millimetres: give metres (divide by 1000)";
      add("y_m", why);
    }
  }
  if (model != nullptr && !log.p_a.empty()) {
    const double ps = model->flow.supply_pressure, p0 = model->chamber.ambient_pressure;
    const auto [pmin, pmax] = range(log.p_a);
    if (pmax > 1.2 * ps || pmin < 0.0 || pmin < 0.5 * p0) {
      std::string why = fmt::format("the pressure spans {} to {} Pa; absolute pressures in [{}, {}] Pa (ambient to 1.2 P_S) are expected",
                                    engineering(pmin), engineering(pmax), engineering(0.5 * p0), engineering(1.2 * ps));
      if (pmin >= 0.0 && pmax <= 1.2 * ps / 1e5 && pmax > 0.0) {
        why += "; p_a_pa looks like bar: give pascals (multiply by 1e5)";
      } else if (pmin >= 0.0 && pmax <= 1.2 * ps / 1e3 && pmax > 0.0) {
        why += "; p_a_pa looks like kPa: give pascals (multiply by 1000)";
      } else if (pmin < 0.5 * p0 && pmax <= 1.2 * ps - p0 * 0.5) {
        why += fmt::format("; p_a_pa looks like gauge pressure: give absolute pressure (add the ambient {} Pa)", engineering(p0));
      }
      add("p_a_pa", why);
    }
  }
  if (!log.v.empty()) {
    const auto [vmin, vmax] = range(log.v);
    if (std::max(-vmin, vmax) > kMaxLogSpeed) {
      std::string why = fmt::format("the velocity reaches {} m/s, more than the {} m/s a clutch piston moves", engineering(std::max(-vmin, vmax)),
                                    engineering(kMaxLogSpeed));
      if (std::max(-vmin, vmax) <= 1e3 * kMaxLogSpeed) why += "; v_m_s looks like mm/s: give m/s (divide by 1000)";
      add("v_m_s", why);
    }
  }
  return out;
}

void check_log_plausible(const sim::Log& log, const std::string& file, const plant::PlantParams* model) {
  const auto problems = log_problems(log, model);
  if (problems.empty()) return;
  std::string msg = problems.size() == 1 ? "" : fmt::format("{} problems: ", problems.size());
  for (std::size_t i = 0; i < problems.size(); ++i) {
    msg += (i > 0 ? "; and " : "") + (i > 0 ? problems[i].column + ": " : std::string()) + problems[i].why;
  }
  throw InputError(file, 0, 0, problems.front().column, msg);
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
