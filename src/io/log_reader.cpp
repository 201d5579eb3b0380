// SPDX-License-Identifier: Apache-2.0
// Logs in: CSV (csv.cpp) or MATLAB .mat through libmatio (v5, v7 and v7.3), the column mapping
// and scaling of --map / --scale, then LOG.csv's checks (log_from_csv).
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"

#ifdef EPCLUTCH_HAVE_MATIO
#include <matio.h>
#endif

namespace epclutch::io {
namespace {

bool has_extension(const std::filesystem::path& p, const char* ext) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ext;
}

}  // namespace

#ifdef EPCLUTCH_HAVE_MATIO
namespace {

struct MatCloser {
  void operator()(mat_t* m) const noexcept { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const noexcept { Mat_VarFree(v); }
};
using MatFile = std::unique_ptr<mat_t, MatCloser>;
using MatVar = std::unique_ptr<matvar_t, VarFreer>;

std::size_t elements(const matvar_t* v) {
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
  return n;
}

bool is_numeric(const matvar_t* v) {
  switch (v->class_type) {
    case MAT_C_DOUBLE: case MAT_C_SINGLE: case MAT_C_INT8: case MAT_C_UINT8: case MAT_C_INT16: case MAT_C_UINT16:
    case MAT_C_INT32: case MAT_C_UINT32: case MAT_C_INT64: case MAT_C_UINT64:
      return v->isComplex == 0 && v->isLogical == 0;
    default:
      return false;
  }
}

//! A vector (1 x n or n x 1) of numbers.
bool is_vector(const matvar_t* v) {
  if (!is_numeric(v) || v->rank != 2) return false;
  return v->dims[0] == 1 || v->dims[1] == 1;
}

//! The values of a numeric variable whose data were read, as doubles.
std::vector<double> values_of(const matvar_t* v, const std::string& file, const std::string& name, bool finite = true) {
  const std::size_t n = elements(v);
  std::vector<double> out(n);
  if (v->data == nullptr && n > 0) throw InputError(file, 0, 0, name, "the variable's data could not be read");
  auto copy = [&](auto* p) {
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
  };
  switch (v->class_type) {
    case MAT_C_DOUBLE: copy(static_cast<const double*>(v->data)); break;
    case MAT_C_SINGLE: copy(static_cast<const float*>(v->data)); break;
    case MAT_C_INT8: copy(static_cast<const std::int8_t*>(v->data)); break;
    case MAT_C_UINT8: copy(static_cast<const std::uint8_t*>(v->data)); break;
    case MAT_C_INT16: copy(static_cast<const std::int16_t*>(v->data)); break;
    case MAT_C_UINT16: copy(static_cast<const std::uint16_t*>(v->data)); break;
    case MAT_C_INT32: copy(static_cast<const std::int32_t*>(v->data)); break;
    case MAT_C_UINT32: copy(static_cast<const std::uint32_t*>(v->data)); break;
    case MAT_C_INT64: copy(static_cast<const std::int64_t*>(v->data)); break;
    case MAT_C_UINT64: copy(static_cast<const std::uint64_t*>(v->data)); break;
    default: throw InputError(file, 0, 0, name, "is not numeric");
  }
  for (std::size_t i = 0; finite && i < n; ++i) {
    if (!std::isfinite(out[i])) throw InputError(file, static_cast<long>(i) + 1, 0, name, "value is not finite");
  }
  return out;
}

//! What a variable is, for messages: "a 1x3 cell array", "a char array", "a 4x5 double matrix".
std::string describe(const matvar_t* v) {
  if (v == nullptr) return "missing";
  std::string dims;
  for (int i = 0; i < v->rank; ++i) dims += (i == 0 ? "" : "x") + std::to_string(v->dims[i]);
  const char* what = "array";
  switch (v->class_type) {
    case MAT_C_CELL: what = "cell array"; break;
    case MAT_C_STRUCT: what = "struct"; break;
    case MAT_C_CHAR: what = "char array (text)"; break;
    case MAT_C_SPARSE: what = "sparse matrix"; break;
    case MAT_C_OBJECT: what = "object"; break;
    case MAT_C_FUNCTION: what = "function handle"; break;
    default:
      if (v->isComplex != 0) what = "complex array";
      else if (v->isLogical != 0) what = "logical array";
      else if (is_numeric(v)) what = v->rank == 2 && (v->dims[0] == 1 || v->dims[1] == 1) ? "numeric vector" : "numeric matrix";
  }
  return fmt::format("a {} {}", dims, what);
}

//! A char variable's text (8-bit characters as they are, UTF-16 as UTF-8).
std::string text_of(const matvar_t* v) {
  if (v == nullptr || v->class_type != MAT_C_CHAR || v->data == nullptr) return {};
  const std::size_t n = elements(v);
  std::string s;
  if (v->data_type == MAT_T_UINT16 || v->data_type == MAT_T_UTF16) {
    const auto* p = static_cast<const std::uint16_t*>(v->data);
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned c = p[i];
      if (c < 0x80) {
        s += static_cast<char>(c);
      } else if (c < 0x800) {
        s += static_cast<char>(0xc0 | (c >> 6));
        s += static_cast<char>(0x80 | (c & 0x3f));
      } else {
        s += static_cast<char>(0xe0 | (c >> 12));
        s += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
        s += static_cast<char>(0x80 | (c & 0x3f));
      }
    }
  } else {
    const auto* p = static_cast<const char*>(v->data);
    s.assign(p, n);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

//! The bound on what a .mat log may hold, checked before its data are read.
void check_size(const std::string& file, std::size_t rows, std::size_t columns) {
  if (rows > kMaxCsvRows) {
    throw InputError(file, 0, 0, "", fmt::format("{} samples, more than {} (27 hours at 1 ms): split the log", rows, kMaxCsvRows));
  }
  // the values as doubles, twice (as read, and as the log's columns)
  const double need = 16.0 * static_cast<double>(rows) * static_cast<double>(columns);
  if (const double have = available_memory(); need > 0.8 * have) {
    throw InputError(file, 0, 0, "", fmt::format("reading {} samples of {} signals needs about {:.3g} GB of memory, {:.3g} GB is free: split the log",
                                                 rows, columns, need / 1e9, have / 1e9));
  }
}

//! The dSpace ControlDesk layout: a struct with X (the time: X(1).Data) and Y (Y(i).Name, Y(i).Data, Y(i).Unit).
bool is_dspace(matvar_t* v) {
  return v->class_type == MAT_C_STRUCT && Mat_VarGetStructFieldByName(v, "X", 0) != nullptr &&
         Mat_VarGetStructFieldByName(v, "Y", 0) != nullptr;
}

CsvTable dspace_table(matvar_t* v, const std::string& file, const std::string& var) {
  CsvTable t;
  t.file = file;
  matvar_t* x = Mat_VarGetStructFieldByName(v, "X", 0);
  matvar_t* y = Mat_VarGetStructFieldByName(v, "Y", 0);
  auto field = [&](matvar_t* s, const char* name, std::size_t i) -> matvar_t* {
    return s->class_type == MAT_C_STRUCT ? Mat_VarGetStructFieldByName(s, name, i) : nullptr;
  };
  if (x->class_type != MAT_C_STRUCT) {
    throw InputError(file, 0, 0, var + ".X", "is " + describe(x) + ", not the struct array of the time (X(1).Data) a dSpace recording has");
  }
  if (y->class_type != MAT_C_STRUCT) {
    throw InputError(file, 0, 0, var + ".Y", "is " + describe(y) + ", not the struct array of the signals (Y(i).Name, Y(i).Data) a dSpace recording has");
  }
  matvar_t* xd = field(x, "Data", 0);
  if (xd == nullptr) throw InputError(file, 0, 0, var + ".X(1).Data", "the time (X(1).Data, a numeric vector) is missing");
  if (!is_vector(xd)) throw InputError(file, 0, 0, var + ".X(1).Data", "the time is " + describe(xd) + ", not a numeric vector");
  const std::size_t rows = elements(xd);
  const std::size_t n = elements(y);
  bool units = false;
  for (std::size_t i = 0; i < n; ++i) units = units || field(y, "Unit", i) != nullptr;
  std::vector<std::string> unit_row;
  // a signal is skipped, not refused, unless the log uses it (log_from_csv): its reason kept
  auto add = [&](std::string name, matvar_t* data, std::string unit, const std::string& where) {
    std::string why;
    if (data == nullptr) {
      why = where + " is missing";
    } else if (!is_vector(data)) {
      why = where + " is " + describe(data) + ", not a numeric vector";
    } else if (elements(data) != rows) {
      why = fmt::format("{} has {} samples, the time {}", where, elements(data), rows);
    }
    std::optional<Unit> u;
    if (why.empty() && !unit.empty() && !(u = parse_unit(unit))) why = fmt::format("{}: unit '{}' is not one epclutch converts", where, echo(unit));
    if (const int same = t.index(name); same >= 0) {
      why = fmt::format("two signals are named '{}'", echo(name));
      t.unusable.resize(t.header.size());
      t.unusable[static_cast<std::size_t>(same)] = {why, 0};
      t.columns[static_cast<std::size_t>(same)].clear();
    }
    std::vector<double> c;
    if (why.empty() || (data != nullptr && is_vector(data) && elements(data) == rows && t.index(name) < 0)) {
      c = values_of(data, file, name, false);  // an unknown unit: the numbers as recorded (--scale gives their factor)
      if (u) {
        for (double& val : c) val = val * u->factor + u->offset;
      }
      const auto bad = std::find_if(c.begin(), c.end(), [](double val) { return !std::isfinite(val); });
      if (bad != c.end()) {
        why = fmt::format("{}: sample {} is not finite", where, bad - c.begin() + 1);
        c.clear();
      }
    }
    if (!why.empty()) {
      t.unusable.resize(t.header.size() + 1);
      t.unusable.back() = {why, 0};
    }
    t.header.push_back(std::move(name));
    t.columns.push_back(std::move(c));
    unit_row.push_back(std::move(unit));
  };
  add("t_s", xd, text_of(field(x, "Unit", 0)), var + ".X(1).Data");  // the time is t_s whatever X(1).Name says
  for (std::size_t i = 0; i < n; ++i) {
    const std::string where = fmt::format("{}.Y({})", var, i + 1);
    std::string name = text_of(field(y, "Name", i));
    if (name.empty()) {
      t.notes.push_back(fmt::format("{}: skipped {}: the signal has no name", file, where));
      continue;
    }
    add(std::move(name), field(y, "Data", i), text_of(field(y, "Unit", i)), where + ".Data");
  }
  if (!t.unusable.empty()) t.unusable.resize(t.header.size());
  if (units) t.units = std::move(unit_row);
  t.lines.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) t.lines[i] = static_cast<long>(i) + 1;
  return t;
}

}  // namespace

bool mat_supported() noexcept { return true; }

CsvTable read_mat(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(file, 0, 0, "", "is a folder, not a .mat file");
  if (!std::filesystem::exists(path, ec)) throw InputError(file, 0, 0, "", "cannot open file");
  MatFile mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) throw InputError(file, 0, 0, "", "not a MATLAB .mat file (v5, v7 or v7.3) that libmatio can read");
  // first the variables' sizes, no data
  struct Info {
    std::string name, what;
    std::size_t rows = 0;
    bool vector = false, dspace = false;
  };
  std::vector<Info> infos;
  for (;;) {
    MatVar v(Mat_VarReadNextInfo(mat.get()));
    if (!v) break;
    Info in;
    in.name = v->name != nullptr ? v->name : "";
    in.what = describe(v.get());
    if (is_vector(v.get())) {
      in.vector = true;
      in.rows = elements(v.get());
    } else if (v->class_type == MAT_C_STRUCT && elements(v.get()) == 1) {
      // the struct's field infos are read with it: its size is known before its data
      if (is_dspace(v.get())) {
        in.dspace = true;
        matvar_t* xd = Mat_VarGetStructFieldByName(Mat_VarGetStructFieldByName(v.get(), "X", 0), "Data", 0);
        in.rows = xd != nullptr ? elements(xd) : 0;
        matvar_t* y = Mat_VarGetStructFieldByName(v.get(), "Y", 0);
        check_size(file, in.rows, 1 + elements(y));
      }
    }
    infos.push_back(std::move(in));
  }
  const auto dspace = std::find_if(infos.begin(), infos.end(), [](const Info& i) { return i.dspace; });
  if (dspace != infos.end()) {
    MatVar v(Mat_VarRead(mat.get(), dspace->name.c_str()));
    if (!v) throw InputError(file, 0, 0, dspace->name, "the recording could not be read");
    return dspace_table(v.get(), file, dspace->name);
  }
  // flat: every numeric vector of the length the most of them share
  std::vector<const Info*> cols;
  for (const auto& in : infos) {
    if (in.vector && in.rows > 1) cols.push_back(&in);
  }
  if (cols.empty()) {
    std::string held;
    for (const auto& in : infos) held += fmt::format("{}{} ({})", held.empty() ? "" : ", ", echo(in.name), in.what);
    throw InputError(file, 0, 0, "", fmt::format("holds no numeric vectors: expected one per column (t_s, y_m, ...) or a dSpace recording "
                                                 "(a struct with X and Y); it holds {}", held.empty() ? std::string("nothing") : held));
  }
  std::size_t rows = cols.front()->rows;
  for (const auto* c : cols) {
    const auto same = static_cast<std::size_t>(std::count_if(cols.begin(), cols.end(), [&](const Info* d) { return d->rows == c->rows; }));
    const auto best = static_cast<std::size_t>(std::count_if(cols.begin(), cols.end(), [&](const Info* d) { return d->rows == rows; }));
    if (same > best) rows = c->rows;
  }
  check_size(file, rows, cols.size());
  CsvTable t;
  t.file = file;
  std::string skipped;
  for (const auto& in : infos) {
    if (!in.vector || in.rows != rows) skipped += fmt::format("{}{} ({})", skipped.empty() ? "" : ", ", echo(in.name), in.what);
  }
  if (!skipped.empty()) t.notes.push_back(fmt::format("{}: skipped the variables that are no column of {} samples: {}", file, rows, skipped));
  for (const auto* c : cols) {
    if (c->rows != rows) continue;  // another length: not a column of this log
    MatVar v(Mat_VarRead(mat.get(), c->name.c_str()));
    if (!v) throw InputError(file, 0, 0, c->name, "could not be read");
    t.header.push_back(c->name);
    t.columns.push_back(values_of(v.get(), file, c->name, false));
    auto& col = t.columns.back();
    const auto bad = std::find_if(col.begin(), col.end(), [](double val) { return !std::isfinite(val); });
    if (bad != col.end()) {
      // skipped unless it is used (log_from_csv)
      t.unusable.resize(t.header.size());
      t.unusable.back() = {"value is not finite", bad - col.begin() + 1};
      col.clear();
    }
  }
  if (!t.unusable.empty()) t.unusable.resize(t.header.size());
  t.lines.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) t.lines[i] = static_cast<long>(i) + 1;
  return t;
}

#else

bool mat_supported() noexcept { return false; }

CsvTable read_mat(const std::filesystem::path& path) {
  throw InputError(path.string(), 0, 0, "", "this build reads no .mat files (it was built without libmatio: install libmatio-dev and rebuild)");
}

#endif

sim::Log read_log(const std::filesystem::path& path, const LogOptions& options) {
  CsvTable t = has_extension(path, ".mat") ? read_mat(path) : read_csv(path, true);
  apply_log_options(t, options);
  return log_from_csv(t);
}

}  // namespace epclutch::io
