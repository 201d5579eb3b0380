// SPDX-License-Identifier: Apache-2.0
// epclutch._core.tune: `epclutch tune` for Python (epclutch.tune in python/epclutch/tuning.py).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "campaign_object.hpp"
#include "epclutch/app/tune.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/tune.hpp"

namespace py = pybind11;
using namespace epclutch;
using namespace epclutch::python;

void bind_tune(py::module_& m) {
  m.def(
      "tune",
      [](const std::string& text, const std::string& file, const std::vector<std::string>& overrides, int jobs,
         const std::optional<std::string>& out, bool force, bool resume, const py::object& run_fleet, const py::object& progress,
         int batch) {
        const io::TuneSpec spec = io::read_tune_text(text, file, overrides);
        app::TuneOptions o;
        o.jobs = jobs;
        o.batch = batch;
        if (resume) {
          if (!out) throw io::InputError("resume", 0, 0, "out", "resume continues the tuning in `out`: give it");
          o.resumed = app::resumed_tune_history(spec, *out);
        }
        std::optional<io::OutputDir> dir;
        if (out) dir.emplace(*out, force || resume, std::vector<std::filesystem::path>{spec.campaign});  // a bad folder fails before the runs
        std::atomic<int> stop{0};
        o.stop = &stop;
        const bool main = std::this_thread::get_id() == g_main_thread;
        bool interrupted = false;
        std::exception_ptr callback_error;
        o.progress = [&](long done, long budget, double best) {
          py::gil_scoped_acquire gil;
          if (main && PyErr_CheckSignals() != 0) {
            interrupted = true;  // Ctrl-C: no new candidate; what is done is written, then KeyboardInterrupt
            PyErr_Clear();
            stop.store(2);
            return;
          }
          if (!progress.is_none() && !callback_error) {
            try {
              progress(done, budget, best);
            } catch (...) {
              callback_error = std::current_exception();
              stop.store(1);
            }
          }
        };
        if (!run_fleet.is_none()) {
          // each fleet through Python (an executor): the campaign object, pickled to where it runs
          o.run_fleet = [&run_fleet](std::shared_ptr<const app::CampaignRunner> runner) {
            py::gil_scoped_acquire gil;
            return rows_of(run_fleet(PyCampaign{std::move(runner)}).cast<std::vector<RowTuple>>());
          };
        }
        app::TuneResult r;
        {
          py::gil_scoped_release release;
          r = app::tune(spec, o);
        }
        if (dir) app::write_tune(spec, r, *dir);  // a stopped tuning too: resume continues it
        if (callback_error) std::rethrow_exception(callback_error);
        if (interrupted) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        return py::make_tuple(app::tune_summary_json(spec, r), app::tune_history_csv(spec, r), r.best_scenario,
                              spec.objectives.size() > 1 ? app::tune_pareto_csv(spec, r) : std::string());
      },
      py::arg("text"), py::arg("file"), py::arg("overrides"), py::arg("jobs"), py::arg("out"), py::arg("force"), py::arg("resume") = false,
      py::arg("run_fleet") = py::none(), py::arg("progress") = py::none(), py::arg("batch") = 1,
      "Runs a tune file's text: (summary.json, history.csv, best.toml, pareto.csv) as text; with `out`, writes them there as the CLI "
      "does (`resume`: continuing the stopped tuning there); `run_fleet(campaign)` runs each candidate's fleet (a Campaign) and "
      "returns its rows; Ctrl-C (or an exception of `progress`) stops after the running candidate, writes what is done and raises "
      "KeyboardInterrupt (that exception)");
}
