// epclutch._core.tune: `epclutch tune` for Python (epclutch.tune in python/epclutch/tuning.py).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "epclutch/app/tune.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/tune.hpp"

namespace py = pybind11;
using namespace epclutch;

void bind_tune(py::module_& m) {
  m.def(
      "tune",
      [](const std::string& text, const std::string& file, const std::vector<std::string>& overrides, int jobs,
         const std::optional<std::string>& out, bool force) {
        const io::TuneSpec spec = io::read_tune_text(text, file, overrides);
        std::optional<io::OutputDir> dir;
        if (out) dir.emplace(*out, force, std::vector<std::filesystem::path>{spec.campaign});  // a bad folder fails before the runs
        app::TuneResult r;
        {
          py::gil_scoped_release release;
          app::TuneOptions o;
          o.jobs = jobs;
          r = app::tune(spec, o);
        }
        if (dir) app::write_tune(spec, r, *dir);
        return py::make_tuple(app::tune_summary_json(spec, r), app::tune_history_csv(spec, r), r.best_scenario);
      },
      py::arg("text"), py::arg("file"), py::arg("overrides"), py::arg("jobs"), py::arg("out"), py::arg("force"),
      "Runs a tune file's text: (summary.json, history.csv, best.toml) as text; with `out`, writes them there as the CLI does");
}
