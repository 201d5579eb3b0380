// SPDX-License-Identifier: Apache-2.0
// Logs in and reports out: reading a 150 s truck log (150 001 rows) as CSV and as .mat (v7.3
// and v5, written by matio), and building the HTML report of two 150 s runs.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "epclutch/app/commands.hpp"
#include "epclutch/app/report.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/output.hpp"

#ifdef EPCLUTCH_HAVE_MATIO
#include <matio.h>
#endif

namespace {
namespace fs = std::filesystem;
using namespace epclutch;

const fs::path& dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("epclutch-bench-logs-" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    const auto s = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/thesis-ch5-truck-log.toml");
    app::write_run(s, app::run_checked(s), p / "truck", false);
    const auto s2 = app::load_scenario(std::string(EPCLUTCH_SOURCE_DIR) + "/scenarios/epclutch-predictive-ekf.toml");
    app::write_run(s2, app::run_checked(s2), p / "ours", false);
#ifdef EPCLUTCH_HAVE_MATIO
    const auto t = io::read_csv(p / "truck" / "trace.csv");
    for (const auto& [name, ver] : {std::pair{"log73.mat", MAT_FT_MAT73}, std::pair{"log5.mat", MAT_FT_MAT5}}) {
      mat_t* m = Mat_CreateVer((p / name).c_str(), nullptr, ver);
      for (const char* c : {"t_s", "y_meas_m", "u_supply", "u_exhaust", "p_a_pa"}) {
        auto& v = const_cast<std::vector<double>&>(t.columns[static_cast<std::size_t>(t.require(c))]);
        size_t dims[2] = {v.size(), 1};
        matvar_t* var = Mat_VarCreate(c, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, v.data(), 0);
        Mat_VarWrite(m, var, MAT_COMPRESSION_NONE);
        Mat_VarFree(var);
      }
      Mat_Close(m);
    }
#endif
    return p;
  }();
  return d;
}

void BM_ReadLogCsv(benchmark::State& state) {
  const fs::path f = dir() / "truck" / "trace.csv";
  for (auto _ : state) benchmark::DoNotOptimize(io::read_log(f).t.size());
  state.counters["rows/s"] = benchmark::Counter(150001.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ReadLogCsv)->Unit(benchmark::kMillisecond);

void BM_ReadLogMat(benchmark::State& state) {
#ifdef EPCLUTCH_HAVE_MATIO
  const fs::path f = dir() / (state.range(0) == 73 ? "log73.mat" : "log5.mat");
  for (auto _ : state) benchmark::DoNotOptimize(io::read_log(f).t.size());
  state.counters["rows/s"] = benchmark::Counter(150001.0, benchmark::Counter::kIsIterationInvariantRate);
#else
  state.SkipWithError("built without libmatio");
#endif
}
BENCHMARK(BM_ReadLogMat)->Arg(73)->Arg(5)->ArgName("version")->Unit(benchmark::kMillisecond);

void BM_BuildReport(benchmark::State& state) {
  for (auto _ : state) {
    const auto r = app::build_report({dir() / "truck", dir() / "ours"});
    benchmark::DoNotOptimize(app::report_html(r, "").size());
  }
}
BENCHMARK(BM_BuildReport)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
