// SPDX-License-Identifier: Apache-2.0
// Logs in, as a user brings them: .mat files (MATLAB v7.3 written by matio here; v5 by
// scipy.io.savemat in python/tests/test_logs.py), the dSpace ControlDesk layout, columns under
// other names and in other units, and a 10-million-row log in bounded memory.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "epclutch/io/csv.hpp"

#ifdef EPCLUTCH_HAVE_MATIO
#include <matio.h>
#endif

namespace fs = std::filesystem;

namespace {
using namespace epclutch_acceptance;

const std::string kSrc = EPCLUTCH_SOURCE_DIR;

// A simulated truck log (Chapter 5 stand-in, 6 s) and its columns.
epclutch::io::CsvTable truck_log(const fs::path& d) {
  const std::string sc = kSrc + "/scenarios/thesis-ch5-truck-log.toml";
  const CliRun r = cli("simulate " + sc + " --out " + (d / "log").string() + " --quiet --set simulation.duration_s=6", d);
  EXPECT_EQ(r.rc, 0) << r.err;
  return epclutch::io::read_csv(d / "log" / "trace.csv");
}

#ifdef EPCLUTCH_HAVE_MATIO
const std::vector<double>& column(const epclutch::io::CsvTable& t, const char* name) {
  return t.columns[static_cast<std::size_t>(t.require(name))];
}

matvar_t* vector_var(const char* name, const std::vector<double>& v, bool row) {
  size_t dims[2] = {row ? 1 : v.size(), row ? v.size() : 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(v.data()), 0);
}
matvar_t* char_var(const char* name, const std::string& s) {
  size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

// The log's columns as one vector each (flat layout), in a .mat of the given version.
void write_flat(const fs::path& p, const epclutch::io::CsvTable& t, mat_ft version) {
  mat_t* m = Mat_CreateVer(p.c_str(), nullptr, version);
  ASSERT_NE(m, nullptr);
  for (const char* c : {"t_s", "y_meas_m", "u_supply", "u_exhaust", "p_a_pa"}) {
    matvar_t* v = vector_var(c, column(t, c), false);
    ASSERT_EQ(Mat_VarWrite(m, v, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(v);
  }
  Mat_Close(m);
}

// The dSpace ControlDesk export: rec.X(1).Name/Data the time, rec.Y(i).Name/Data/Unit the
// signals; the position in millimetres under the name "Model Root/Clutch/Pos".
void write_dspace(const fs::path& p, const epclutch::io::CsvTable& t, mat_ft version, std::vector<double>& keep_mm) {
  mat_t* m = Mat_CreateVer(p.c_str(), nullptr, version);
  ASSERT_NE(m, nullptr);
  const char* fields[] = {"Name", "Data", "Unit"};
  size_t one[2] = {1, 1};
  matvar_t* x = Mat_VarCreateStruct("X", 2, one, fields, 3);
  Mat_VarSetStructFieldByName(x, "Name", 0, char_var("Name", "Time"));
  Mat_VarSetStructFieldByName(x, "Data", 0, vector_var("Data", column(t, "t_s"), true));
  Mat_VarSetStructFieldByName(x, "Unit", 0, char_var("Unit", "s"));
  const auto& y = column(t, "y_meas_m");
  keep_mm.resize(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) keep_mm[i] = y[i] * 1e3;
  struct Signal {
    const char* name;
    const std::vector<double>* data;
    const char* unit;
  };
  const Signal signals[] = {{"Model Root/Clutch/Pos", &keep_mm, "mm"},
                            {"Model Root/Valves/Supply", &column(t, "u_supply"), "-"},
                            {"Model Root/Valves/Exhaust", &column(t, "u_exhaust"), "-"},
                            {"Model Root/Clutch/pA", &column(t, "p_a_pa"), "Pa"}};
  size_t dims[2] = {1, 4};
  matvar_t* ys = Mat_VarCreateStruct("Y", 2, dims, fields, 3);
  for (std::size_t i = 0; i < 4; ++i) {
    Mat_VarSetStructFieldByName(ys, "Name", i, char_var("Name", signals[i].name));
    Mat_VarSetStructFieldByName(ys, "Data", i, vector_var("Data", *signals[i].data, true));
    Mat_VarSetStructFieldByName(ys, "Unit", i, char_var("Unit", signals[i].unit));
  }
  const char* rec_fields[] = {"X", "Y"};
  matvar_t* rec = Mat_VarCreateStruct("truck_run_1", 2, one, rec_fields, 2);
  Mat_VarSetStructFieldByName(rec, "X", 0, x);
  Mat_VarSetStructFieldByName(rec, "Y", 0, ys);
  ASSERT_EQ(Mat_VarWrite(m, rec, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(rec);
  Mat_Close(m);
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\"");
  if (at == std::string::npos) return std::nan("");
  return std::stod(json.substr(json.find_first_of("-0123456789", json.find(':', at))));
}
#endif
}  // namespace

// A log as .mat (v7.3, HDF5, written by matio; and v5) gives observe and identify exactly the
// results of the same log as CSV; the dSpace layout with its units and names, through --map,
// gives the same up to the rounding of millimetres.
TEST(Logs, MatFilesGiveTheResultsOfTheSameLogAsCsv) {
#ifndef EPCLUTCH_HAVE_MATIO
  GTEST_SKIP() << "this build has no libmatio (apt-get install libmatio-dev): .mat logs are not tested";
#else
  const auto d = work_dir();
  const auto t = truck_log(d);
  const std::string csv = (d / "log" / "trace.csv").string();
  write_flat(d / "flat73.mat", t, MAT_FT_MAT73);
  write_flat(d / "flat5.mat", t, MAT_FT_MAT5);
  std::vector<double> mm;
  write_dspace(d / "dspace.mat", t, MAT_FT_MAT73, mm);
  auto observe = [&](const std::string& log, const std::string& name, const std::string& extra = "") {
    const CliRun r = cli("observe " + log + " --observer full-order --quiet --out " + (d / name).string() + " " + extra, d);
    EXPECT_EQ(r.rc, 0) << name << ": " << r.err;
    return slurp(d / name / "metrics.json");
  };
  observe(csv, "o-csv");
  observe((d / "flat73.mat").string(), "o-flat73");
  observe((d / "flat5.mat").string(), "o-flat5");
  const std::string map =
      "--map 'y_m=Model Root/Clutch/Pos,u_supply=Model Root/Valves/Supply,u_exhaust=Model Root/Valves/Exhaust,p_a_pa=Model Root/Clutch/pA'";
  const std::string ds = observe((d / "dspace.mat").string(), "o-dspace", map);
  // the estimates' columns: the same values (the log's own columns differ by name only)
  auto estimates = [&](const std::string& name) {
    const auto tr = epclutch::io::read_csv(d / name / "trace.csv");
    std::vector<double> v = tr.columns[static_cast<std::size_t>(tr.require("p_a_hat_pa"))];
    return v;
  };
  // every column of the .mat run is the CSV run's, bit for bit (the CSV log has ref_m and v_m_s besides)
  auto same_columns = [&](const std::string& name) {
    const auto x = epclutch::io::read_csv(d / "o-csv" / "trace.csv"), y = epclutch::io::read_csv(d / name / "trace.csv");
    ASSERT_GE(y.header.size(), 12u);
    for (std::size_t c = 0; c < y.header.size(); ++c) {
      EXPECT_TRUE(x.columns[static_cast<std::size_t>(x.require(y.header[c]))] == y.columns[c]) << name << ": " << y.header[c];
    }
  };
  same_columns("o-flat73");
  same_columns("o-flat5");
  const auto a = estimates("o-csv"), b = estimates("o-dspace");
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  EXPECT_LT(worst, 1e-3) << "Pa: the dSpace log in mm is the CSV log up to rounding";
  EXPECT_NEAR(json_number(ds, "mean_abs_pressure_error_pa"), json_number(slurp(d / "o-csv" / "metrics.json"), "mean_abs_pressure_error_pa"), 1e-6);

  // identify: the same fit from the .mat as from the CSV (a log of the Appendix A plant)
  const CliRun sim = cli("simulate " + kSrc + "/scenarios/thesis-appendix-a-log.toml --out " + (d / "alog").string() +
                             " --quiet --set reference.repeat=2", d);
  ASSERT_EQ(sim.rc, 0) << sim.err;
  write_flat(d / "alog73.mat", epclutch::io::read_csv(d / "alog" / "trace.csv"), MAT_FT_MAT73);
  const CliRun f1 = cli("identify " + (d / "alog" / "trace.csv").string() + " --quiet --out " + (d / "f-csv").string(), d);
  const CliRun f2 = cli("identify " + (d / "alog73.mat").string() + " --quiet --out " + (d / "f-mat").string(), d);
  ASSERT_EQ(f1.rc, 0) << f1.err;
  ASSERT_EQ(f2.rc, 0) << f2.err;
  auto theta = [](const std::string& j) { return j.substr(j.find("\"theta\""), j.find(']', j.find("\"theta\"")) - j.find("\"theta\"")); };
  EXPECT_EQ(theta(slurp(d / "f-csv" / "fit.json")), theta(slurp(d / "f-mat" / "fit.json")));

  // bad .mat logs name the file and what is wrong
  std::ofstream(d / "text.mat") << "not a mat file";
  CliRun bad = cli("observe " + (d / "text.mat").string() + " --observer full-order --out " + (d / "bad").string(), d);
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("text.mat"), std::string::npos) << bad.err;
  bad = cli("observe " + (d / "dspace.mat").string() + " --observer full-order --out " + (d / "bad").string(), d);
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("Model Root/Clutch/Pos"), std::string::npos) << "the message lists the log's signals: " << bad.err;
  EXPECT_NE(bad.err.find("--map"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(d / "bad"));
#endif
}

// Columns under other names and in other units: --map, --scale and a units row give the same
// observer run as the log in LOG.csv's names and SI units; every problem is named at once.
TEST(Logs, MappedScaledAndUnitRowLogsAreTheSameLog) {
  const auto d = work_dir();
  const auto t = truck_log(d);
  auto col = [&](const char* n) { return t.columns[static_cast<std::size_t>(t.require(n))]; };
  const auto tt = col("t_s"), y = col("y_meas_m"), us = col("u_supply"), ue = col("u_exhaust"), pa = col("p_a_pa");
  {
    std::ofstream f(d / "si.csv");
    f.precision(17);
    f << "t_s,y_m,u_supply,u_exhaust,p_a_pa\n";
    for (std::size_t i = 0; i < tt.size(); ++i) f << tt[i] << ',' << y[i] << ',' << us[i] << ',' << ue[i] << ',' << pa[i] << '\n';
  }
  {
    // a logger's export: its own names, milliseconds, millimetres, percent duties and bar
    std::ofstream f(d / "logger.csv");
    f.precision(17);
    f << "time,pos,in,out,pA\nms,mm,%,%,bar\n";
    for (std::size_t i = 0; i < tt.size(); ++i) {
      f << tt[i] * 1e3 << ',' << y[i] * 1e3 << ',' << us[i] * 1e2 << ',' << ue[i] * 1e2 << ',' << pa[i] * 1e-5 << '\n';
    }
  }
  {
    std::ofstream f(d / "mm.csv");
    f.precision(17);
    f << "t_s,y_mm,u_supply,u_exhaust\n";
    for (std::size_t i = 0; i < tt.size(); ++i) f << tt[i] << ',' << y[i] * 1e3 << ',' << us[i] << ',' << ue[i] << '\n';
  }
  auto metric = [&](const std::string& name) {
    const std::string j = slurp(d / name / "metrics.json");
    const auto at = j.find("\"mean_abs_pressure_error_pa\"");
    return at == std::string::npos ? std::nan("") : std::stod(j.substr(j.find(':', at) + 1));
  };
  ASSERT_EQ(cli("observe " + (d / "si.csv").string() + " --observer full-order --quiet --out " + (d / "o-si").string(), d).rc, 0);
  const CliRun r = cli("observe " + (d / "logger.csv").string() + " --observer full-order --quiet --out " + (d / "o-logger").string() +
                           " --map t_s=time,y_m=pos --map u_supply=in,u_exhaust=out,p_a_pa=pA", d);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NEAR(metric("o-logger"), metric("o-si"), 1e-6 * metric("o-si"));
  const CliRun s = cli("observe " + (d / "mm.csv").string() + " --observer full-order --quiet --out " + (d / "o-mm").string() +
                           " --map y_m=y_mm --scale y_m=1e-3", d);
  ASSERT_EQ(s.rc, 0) << s.err;

  // bad: every missing column at once; an unknown unit; --scale over a units row; a wrong kind
  auto bad = [&](const std::string& args, std::initializer_list<const char*> words) {
    const CliRun b = cli(args + " --out " + (d / "bad").string(), d);
    EXPECT_EQ(b.rc, 2) << args;
    for (const char* w : words) EXPECT_NE(b.err.find(w), std::string::npos) << "'" << w << "' in: " << b.err;
    EXPECT_FALSE(fs::exists(d / "bad"));
  };
  bad("observe " + (d / "logger.csv").string() + " --observer full-order", {"logger.csv:1", "t_s", "y_m", "u_supply,u_exhaust", "time, pos"});
  bad("observe " + (d / "logger.csv").string() + " --observer full-order --map t_s=time,y_m=pos,u_supply=in,u_exhaust=out,p_a_pa=pA --scale y_m=1e-3",
      {"--scale", "gives the unit of y_m ('mm')"});
  bad("observe " + (d / "logger.csv").string() + " --observer full-order --map t_s=tme", {"--map", "no column 'tme'"});
  bad("observe " + (d / "logger.csv").string() + " --observer full-order --map time=t_s", {"--map", "not a column of LOG.csv"});
  bad("observe " + (d / "mm.csv").string() + " --observer full-order --map y_m=y_mm", {"y_m", "millimetres", "--scale y_m=1e-3"});
  std::ofstream(d / "units.csv") << "t_s,y_m,u\ns,furlong,-\n0,0,0\n0.001,0,1\n";
  bad("observe " + (d / "units.csv").string() + " --observer full-order", {"units.csv:2", "y_m", "unknown unit 'furlong'"});
  std::ofstream(d / "kind.csv") << "t_s,y_m,u\ns,bar,-\n0,0,0\n0.001,0,1\n";
  bad("observe " + (d / "kind.csv").string() + " --observer full-order", {"kind.csv:1", "y_m has the unit 'bar', a pressure, not a length"});
  // a logger's CSV as it is: names with spaces, commas and quotes, signals of other units and a
  // text column that no LOG.csv column uses (skipped, the unusable ones named in a warning), the
  // pressure in bar(g); the same run as the SI log
  {
    std::ofstream f(d / "capture.csv");
    f.precision(17);
    f << "time,\"Pos,filtered \"\"raw\"\"\",in,out,pA,Engine speed,Battery,Mode,Odd\ns,mm,%,%,bar(g),rpm,V,-,furlong\n";
    for (std::size_t i = 0; i < tt.size(); ++i) {
      f << tt[i] << ',' << y[i] * 1e3 << ',' << us[i] * 1e2 << ',' << ue[i] * 1e2 << ',' << (pa[i] - 101325.0) * 1e-5 << ",1200,24.1,"
        << (i % 2 == 0 ? "idle" : "run") << ",3\n";
    }
  }
  const std::string capture_map = " --map 't_s=time,y_m=\"Pos,filtered \"\"raw\"\"\",u_supply=in,u_exhaust=out,p_a_pa=pA'";
  const CliRun c = cli("observe " + (d / "capture.csv").string() + " --observer full-order --quiet --out " + (d / "o-capture").string() + capture_map, d);
  ASSERT_EQ(c.rc, 0) << c.err;
  EXPECT_NEAR(metric("o-capture"), metric("o-si"), 1e-6 * metric("o-si"));
  EXPECT_NE(c.err.find("warning"), std::string::npos) << c.err;
  for (const char* w : {"skipped 2 signals", "'Mode'", "not a number: 'idle'", "'Odd'", "furlong"}) EXPECT_NE(c.err.find(w), std::string::npos) << w << " in " << c.err;
  EXPECT_EQ(c.err.find("Engine speed"), std::string::npos) << "a known unit is skipped without a word: " << c.err;
  // --gauge on a bar(g) column adds the atmosphere twice: refused; a used text column names its line
  bad("observe " + (d / "capture.csv").string() + " --observer full-order --gauge p_a_pa" + capture_map, {"--gauge", "bar(g)"});
  bad("observe " + (d / "capture.csv").string() + " --observer full-order" + capture_map + ",ref_m=Mode", {"capture.csv:3", "ref_m", "not a number: 'idle'"});
  bad("observe " + (d / "capture.csv").string() + " --observer full-order --map 'y_m=\"Pos'", {"--map", "not closed"});
  bad("observe " + (d / "capture.csv").string() + " --observer full-order --gauge y_m" + capture_map, {"--gauge", "only a pressure"});
  // milliseconds and millimetres and bar in one log: three problems named at once
  std::ofstream(d / "three.csv") << "t_s,y_m,u,p_a_pa\n";
  {
    std::ofstream f(d / "three.csv", std::ios::app);
    for (int i = 0; i < 200; ++i) f << i << ',' << 5.0 + (i % 7) << ',' << (i % 3) - 1 << ',' << 1.0 + 0.01 * (i % 50) << '\n';
  }
  bad("observe " + (d / "three.csv").string() + " --observer full-order", {"3 problems", "milliseconds", "millimetres", "bar"});
}

// A 10-million-row log (2.8 hours at 1 ms) is read in bounded memory: under a 3 GiB address
// space limit observe reads it and then refuses, before any work, the trace it would need, with
// the numbers; never an out-of-memory crash.
TEST(Logs, ATenMillionRowLogStaysInBoundedMemory) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the address-space limit does not apply under AddressSanitizer (it reserves terabytes); run in the release build";
#else
  const auto d = work_dir();
  {
    std::ofstream f(d / "big.csv", std::ios::binary);
    f << "t_s,y_m,u\n";
    std::string line;
    char buf[64];
    for (long i = 0; i < 10'000'000; ++i) {
      const int n = std::snprintf(buf, sizeof buf, "%ld.%03ld,0.00%ld,%d\n", i / 1000, i % 1000, 1 + (i / 500) % 8, static_cast<int>((i / 250) % 3) - 1);
      f.write(buf, n);
    }
  }
  ASSERT_GT(fs::file_size(d / "big.csv"), 150'000'000u);
  const CliRun r = cli("observe " + (d / "big.csv").string() + " --observer reduced-order --out " + (d / "o").string(), d,
                       "ulimit -v 3145728; ");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("10000000 rows"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("memory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "o"));
  fs::remove(d / "big.csv");
#endif
}
