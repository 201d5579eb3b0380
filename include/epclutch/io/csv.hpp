// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Strict CSV reading of logs, commands and references (CONTRACT.md): a header row, then numeric
//! rows. Missing columns, non-numeric cells, NaN/Inf, ragged rows, non-increasing or irregular
//! time stamps are InputErrors naming the file, the line and the column.

#include <filesystem>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <string>
#include <vector>

#include "epclutch/plant/model.hpp"
#include "epclutch/sim/observe.hpp"
#include "epclutch/sim/reference.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::io {

struct CsvTable {
  std::string file;                          //!< the file as named by the user
  std::vector<std::string> header;           //!< column names
  std::vector<std::vector<double>> columns;  //!< values by column
  std::vector<long> lines;                   //!< file line of each row (1-based; a .mat log: the sample's number)
  std::vector<std::string> units;            //!< the units row as written, one per column ("" for none); empty without one
  //! Per column, why a log's signal cannot be used as it is ("" where it can; empty: every one can):
  //! a unit epclutch does not convert, data that are not numbers of the time's length. Such a
  //! column has no values; a log skips it unless it is one of LOG.csv's (log_from_csv).
  struct Unusable {
    std::string why;  //!< "" where the column can be used
    long line = 0;    //!< the line (a .mat log: the sample) it concerns; 0 for the whole column
  };
  std::vector<Unusable> unusable;
  std::vector<std::string> notes;            //!< what reading left out of the file (a .mat's other variables)
  std::size_t rows() const noexcept { return lines.size(); }
  //! Index of a column, -1 if absent.
  int index(const std::string& name) const noexcept;
  //! Index of a required column; InputError naming line 1 if absent.
  int require(const std::string& name) const;
};

//! Bounds of every CSV read: the longest line and the most rows.
inline constexpr std::size_t kMaxCsvLine = 1 << 20;
inline constexpr std::size_t kMaxCsvRows = 100'000'000;

//! What a unit measures: the kind a log column must have (the last ones are no LOG.csv column's:
//! a log's other signals).
enum class UnitKind { Time, Length, Speed, Pressure, Ratio, AngularSpeed, Frequency, Angle, Voltage, Current, Temperature, Force, Torque };
struct Unit {
  double factor = 1.0;  //!< to SI (ms: 1e-3, bar: 1e5, %: 0.01)
  UnitKind kind = UnitKind::Ratio;
  double offset = 0.0;  //!< added after the factor [SI]: a gauge pressure's atmosphere, degC's 273.15 K
  bool gauge = false;   //!< a pressure above the atmosphere (bar(g), psig): offset kStandardAtmosphere
};
//! What a gauge pressure (bar(g), psig, --gauge) is measured above [Pa].
inline constexpr double kStandardAtmosphere = 101325.0;
//! A unit of a units row or of a .mat signal: s, ms, us; m, cm, mm, um; m/s, mm/s; Pa, hPa, kPa,
//! MPa, mbar, bar, psi and their gauge forms (bar(g), barg, kPa(g), psig, ...); -, 1 or nothing,
//! and % for duties; and the units of a log's other signals: rpm, rad/s, Hz, deg, V, mV, A, mA,
//! degC (°C), K, N, kN, Nm. Case as written (mm, not MM); none if unknown.
std::optional<Unit> parse_unit(std::string_view unit);
//! The units `parse_unit` knows, for messages.
std::string known_units();

//! Parses a CSV file, streamed (memory: the values, not the text); InputError on any malformed
//! content, on a line longer than kMaxCsvLine or more than kMaxCsvRows rows. A second row of units
//! (every cell a unit of parse_unit, at least one not a number) converts its columns to SI. With
//! `log`, a unit parse_unit does not know marks its column unusable instead (a log's signal that
//! is skipped unless it is used).
CsvTable read_csv(const std::filesystem::path& path, bool log = false);

//! One CSV line into its fields (the one tokenizer of logs, commands, references and runs.csv):
//! split at commas, each trimmed of spaces and tabs; RFC 4180 quotes: a field in quotes may hold
//! commas, and "" inside it is a quote. The views point into `line` or, for quoted fields, into
//! `scratch` (both must outlive them); a line without quotes allocates nothing.
void split_csv_line(std::string_view line, std::vector<std::string_view>& cells, std::string& scratch);
//! A field as split_csv_line reads it back: quoted where it holds a comma, a quote, a line break
//! or leading or trailing spaces.
std::string csv_field(std::string_view s);
//! Parses CSV text (the file name is used in messages); `log` as for read_csv.
CsvTable parse_csv(const std::string& text, const std::string& file, bool log = false);

//! Checks the time column: strictly increasing and, if `regular`, at a fixed period (each interval
//! within 1e-6 of the period plus the rounding of stamps that large, so that epoch stamps work).
//! Returns the period (the span over the intervals; 0 for a single row).
double check_time_column(const CsvTable& t, const std::string& name, bool regular);

//! COMMANDS.csv: t_s,u_supply,u_exhaust (duties in [0, 1]) or t_s,u (u in {-1, 0, 1}), fixed period.
sim::CommandSchedule read_commands(const std::filesystem::path& path);
sim::CommandSchedule commands_from_csv(const CsvTable& t);

//! How a log's columns become LOG.csv's, in this order after any units: `map` names the log's
//! column of a LOG.csv column (t_s=time), `scale` multiplies a column by a factor (y_m=1e-3; of a
//! column whose unit measures something else, V say, the factor takes that unit to SI), `offset`
//! adds a value in SI (p_a_pa=1.2e3), `gauge` adds the atmosphere (kStandardAtmosphere) to a
//! pressure measured above it.
struct LogOptions {
  std::vector<std::pair<std::string, std::string>> map;  //!< LOG.csv name, the log's name
  std::vector<std::pair<std::string, double>> scale;     //!< LOG.csv name, factor
  std::vector<std::pair<std::string, double>> offset;    //!< LOG.csv name, added [SI]
  std::vector<std::string> gauge;                        //!< LOG.csv pressure columns
  bool empty() const noexcept { return map.empty() && scale.empty() && offset.empty() && gauge.empty(); }
};
//! The LOG.csv columns a log may have: t_s, y_m, y_meas_m, u_supply, u_exhaust, u, p_a_pa, v_m_s, ref_m.
std::span<const std::string_view> log_columns();
//! `--map`, `--scale`, `--offset` values: each "NAME=VALUE[,NAME=VALUE...]", repeatable; a --map
//! VALUE in double or single quotes may hold commas, equals signs and the other quote (a doubled
//! quote inside is one: y_m="Pos,filtered [mm]"). `--gauge`: NAME[,NAME...]. Then check_log_options.
LogOptions parse_log_options(const std::vector<std::string>& map, const std::vector<std::string>& scale,
                             const std::vector<std::string>& offset = {}, const std::vector<std::string>& gauge = {});
//! InputError naming the option: an unknown LOG.csv name, a name given twice, a factor that is not
//! a finite nonzero number, an offset that is not finite, a gauge column that is not a pressure.
void check_log_options(const LogOptions& o);
//! Renames, scales and offsets a log's table; InputError naming --map (a column the log lacks, a
//! name the log already has), --scale (a column that is not there, or whose unit already gives
//! it in SI) or --gauge (a column whose unit is a gauge one already).
void apply_log_options(CsvTable& t, const LogOptions& o);

//! A .mat log (MATLAB v5, v7 and v7.3, through libmatio): numeric vectors of one length as columns
//! (t_s, y_m, ... by their names), or the dSpace ControlDesk export (a struct with X(1).Data the
//! time and Y(i).Name, Y(i).Data the signals, Y(i).Unit where given). Sized before its data are
//! read: more than kMaxCsvRows samples, or values that would not fit in 80 % of the free memory,
//! are refused before any is read.
CsvTable read_mat(const std::filesystem::path& path);
//! Whether this build reads .mat files (built with libmatio).
bool mat_supported() noexcept;

//! LOG.csv (observe, identify): t_s at a fixed period; the measured position y_meas_m (a simulate
//! trace) or y_m; the duties u_supply,u_exhaust or u; optional p_a_pa, v_m_s, ref_m for
//! validation. Values are checked (duties in [0, 1], u in {-1, 0, 1}); a position may be NaN-free
//! but outside the stroke (the observer rejects it).
//! A log file: .mat by its extension (read_mat), else CSV; then the options, then log_from_csv.
//! Every missing column is named at once, with the log's columns and the --map that would help.
//! A signal that is no LOG.csv column (not mapped) is skipped whatever its unit or type; those
//! that could not have been used are listed in the log's notes.
sim::Log read_log(const std::filesystem::path& path, const LogOptions& options = {});
sim::Log log_from_csv(const CsvTable& t);

//! The range of logs the models are made for.
inline constexpr double kMinLogPeriod = 1e-4;     //!< [s]
inline constexpr double kMaxLogPeriod = 1e-2;     //!< [s]
inline constexpr double kMaxLogDuration = 1e5;    //!< [s], 27 hours
inline constexpr double kMaxLogSpeed = 10.0;      //!< [m/s]

struct LogProblem {
  std::string column;  //!< the column it concerns
  std::string why;     //!< what is wrong and the likely cause
};

//! Plausibility of a log before any work: the sample period within [kMinLogPeriod, kMaxLogPeriod]
//! and the span within kMaxLogDuration; with a model, the positions within its stroke (a tenth of
//! it either side; at most 1 % of the samples outside) and p_a_pa within [P_0 / 2, 1.2 P_S]; the
//! speed within kMaxLogSpeed. Each problem says its likely cause ("t_s looks like milliseconds",
//! "y looks like millimetres", bar, kPa, gauge pressure, mm/s).
std::vector<LogProblem> log_problems(const sim::Log& log, const plant::PlantParams* model);
//! Every problem of log_problems at once, as one InputError naming `file` and the first column.
void check_log_plausible(const sim::Log& log, const std::string& file, const plant::PlantParams* model);

//! REFERENCE.csv: t_s,ref_m, each set point held until the next row. `length` <= 0 takes the
//! last time plus the last interval as the cycle length.
sim::ReferenceProfile read_reference_csv(const std::filesystem::path& path, double length, int repeat);

}  // namespace epclutch::io
