// SPDX-License-Identifier: Apache-2.0
// epclutch._core: the C++ library for Python (pybind11). One function per command of
// CONTRACT.md, all through app/commands.hpp as the CLI, so results, files and error messages are
// the CLI's. The GIL is released while a run, an observer, a fit or an analysis computes.
#include <pybind11/numpy.h>
#include <cmath>
#include <type_traits>
#include <variant>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <fmt/core.h>
#include <map>
#include <tuple>
#include <atomic>
#include <exception>
#include <fstream>
#include <memory>
#include <thread>
#include <optional>
#include <span>
#include <sstream>

#include "epclutch/app/campaign.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/app/ecu_config.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/kinds.hpp"
#include "epclutch/app/compare.hpp"
#include "epclutch/app/report.hpp"
#include "epclutch/sim/actuator.hpp"
#include "epclutch/sim/any_controller.hpp"
#include "epclutch/sim/any_estimator.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/app/tune.hpp"
#include "campaign_object.hpp"

namespace py = pybind11;
using namespace epclutch;
using namespace epclutch::python;

namespace {

py::array_t<double> to_array(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict columns_dict(const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns) {
  py::dict d;
  for (std::size_t i = 0; i < names.size(); ++i) d[py::str(names[i])] = to_array(columns[i]);
  return d;
}

//! A fit's progress callback from Python's `progress(iteration, cost)`: an exception raised there
//! is kept in `error` and stops the fit (raised again by the caller).
std::function<bool(int, double)> fit_progress(const py::object& progress, std::optional<py::error_already_set>& error) {
  return [&progress, &error](int it, double cost) {
    py::gil_scoped_acquire gil;
    if (error) return false;
    try {
      progress(it, cost);
    } catch (py::error_already_set& e) {
      error.emplace(std::move(e));
      return false;
    }
    return true;
  };
}

//! A log from a path (str or os.PathLike) or a mapping of column name to 1-D array.
//! --map, --scale, --offset, --gauge as Python gives them: four lists of option values.
io::LogOptions log_options_of(const std::vector<std::vector<std::string>>& o) {
  auto part = [&](std::size_t i) { return i < o.size() ? o[i] : std::vector<std::string>{}; };
  return io::parse_log_options(part(0), part(1), part(2), part(3));
}

Log log_of(const py::object& log, std::string& name, const io::LogOptions& options = {}) {
  if (py::isinstance<py::str>(log) || py::hasattr(log, "__fspath__")) {
    const auto path = py::cast<std::filesystem::path>(py::module_::import("os").attr("fspath")(log));
    name = path.string();
    Log l;
    {
      py::gil_scoped_release release;
      l = io::read_log(path, options);
    }
    // what reading skipped: a warning each, as the CLI prints them
    for (const auto& note : l.notes) {
      if (PyErr_WarnEx(PyExc_UserWarning, note.c_str(), 1) != 0) throw py::error_already_set();
    }
    return l;
  }
  if (!options.empty()) throw io::InputError("--map", 0, 0, "", "map, scale, offset and gauge apply to a log file; rename and scale arrays in Python");
  if (!py::isinstance<py::dict>(log)) throw py::type_error("log: a path or a dict of column name -> 1-D array");
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  for (const auto& [k, v] : py::cast<py::dict>(log)) {
    names.push_back(py::cast<std::string>(k));
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
    if (!a || a.ndim() != 1) throw py::type_error("log column '" + names.back() + "': a 1-D array of numbers is needed");
    columns.emplace_back(a.data(), a.data() + a.size());
  }
  name = "<log arrays>";
  return app::log_from_columns(names, columns, name);
}

//! A number as Python has it from the JSON files: a non-finite one is None (JSON null).
py::object number(double v) { return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none()); }

//! The metrics as a dict (the keys and values of metrics.json), converted, not parsed.
py::dict metrics_dict(const sim::Metrics& m) {
  py::dict d;
  for (const auto& [k, v] : m.items) {
    std::visit(
        [&](const auto& x) {
          using X = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<X, double>) {
            d[py::str(k)] = number(x);
          } else if constexpr (std::is_same_v<X, long>) {
            d[py::str(k)] = py::int_(x);
          } else {
            py::list l;
            for (double e : x) l.append(number(e));
            d[py::str(k)] = l;
          }
        },
        v);
  }
  return d;
}

//! A typed result's record (app::Record) as a dict, the keys of its --json output.
py::object record_object(const app::Value& x);
py::dict record_dict(const app::Record& r) {
  py::dict d;
  for (const auto& [k, v] : r) d[py::str(k)] = record_object(v);
  return d;
}
py::object record_object(const app::Value& x) {
  return std::visit(
      [](const auto& v) -> py::object {
        using V = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::monostate>) {
          return py::none();
        } else if constexpr (std::is_same_v<V, double>) {
          return number(v);
        } else if constexpr (std::is_same_v<V, std::vector<double>>) {
          py::list l;
          for (double e : v) l.append(number(e));
          return l;
        } else if constexpr (std::is_same_v<V, std::vector<app::Record>>) {
          py::list l;
          for (const auto& r : v) l.append(record_dict(r));
          return l;
        } else {
          return py::cast(v);
        }
      },
      x.v);
}

//! The five states by their trace names.
py::dict state_dict(const plant::PlantState& x) {
  py::dict d;
  d["y_m"] = x.y;
  d["v_m_s"] = x.v;
  d["p_a_pa"] = x.p_a;
  d["p_b_pa"] = x.p_b;
  d["z"] = x.z;
  return d;
}

//! An estimate as Python sees it: the five states, x3, the load and damping where adapted, the
//! valves' flow scales.
py::dict estimate_dict(const StateEstimate& est) {
  py::dict d = state_dict({est.y, est.v, est.p_a, est.p_b, est.z});
  d["x3"] = est.x3;
  if (est.has_load) {
    d["theta"] = std::vector<double>(est.theta.begin(), est.theta.end());
    d["d_n_s_m"] = est.d;
  }
  d["flow_supply"] = est.flow_supply;
  d["flow_exhaust"] = est.flow_exhaust;
  return d;
}

struct Run {
  sim::SimulationResult result;
  sim::RunMetrics metrics;
  std::vector<std::string> warnings;
  std::span<const ModeName> modes;  //!< the controller kind's mode codes (static: its kModes)
};

//! Ctrl-C during a run from the main thread: the run stops, its output folder is removed on the
//! way out, and Python raises KeyboardInterrupt (the error PyErr_CheckSignals set).
struct Interrupted {};
}  // namespace

std::thread::id python::g_main_thread;

python::RowTuple python::row_tuple(app::CampaignRow r) {
  return {r.config, r.run, r.seed, std::move(r.values), std::move(r.metrics), std::move(r.status), std::move(r.reason)};
}
std::vector<app::CampaignRow> python::rows_of(std::vector<RowTuple> v) {
  std::vector<app::CampaignRow> rows;
  rows.reserve(v.size());
  for (auto& t : v) {
    app::CampaignRow r;
    std::tie(r.config, r.run, r.seed, r.values, r.metrics, r.status, r.reason) = std::move(t);
    rows.push_back(std::move(r));
  }
  return rows;
}

namespace {

sim::ProgressFn interrupt_check() {
  if (std::this_thread::get_id() != g_main_thread) return {};  // signals reach the main thread only
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  return [last](double) {
    const auto now = std::chrono::steady_clock::now();
    if (now - *last < std::chrono::milliseconds(50)) return;
    *last = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw Interrupted{};
  };
}

//! The interrupt check, and a Python progress callback (the share done, 0 to 1) at most 10 times
//! a second and once at the end; an exception it raises stops the run and is raised again.
sim::ProgressFn with_progress(const py::object& progress, std::shared_ptr<std::optional<py::error_already_set>> error) {
  sim::ProgressFn check = interrupt_check();
  if (progress.is_none()) return check;
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::time_point{});
  return [check, progress, last, error](double fraction) {
    if (check) check(fraction);
    const auto now = std::chrono::steady_clock::now();
    if (fraction < 1.0 && now - *last < std::chrono::milliseconds(100)) return;
    *last = now;
    py::gil_scoped_acquire gil;
    try {
      progress(fraction);
    } catch (py::error_already_set& e) {
      error->emplace(std::move(e));
      throw Interrupted{};
    }
  };
}

Run simulate_scenario(const io::Scenario& s, const std::optional<std::filesystem::path>& out, bool force,
                      const sim::ProgressFn& progress = {}) {
  app::SimulateOutput o = app::simulate(s, {out, force, true, progress ? progress : interrupt_check()});
  return Run{std::move(o.result), std::move(o.metrics), std::move(o.warnings), o.modes};
}

py::dict run_dict(const Run& r) {
  py::dict d;
  d["trace"] = columns_dict(r.result.trace.names, r.result.trace.columns);
  py::dict metrics = metrics_dict(r.metrics.record());
  if (!r.modes.empty()) {
    py::dict modes;  // as metrics.json writes them
    for (const auto& mode : r.modes) modes[py::str(std::to_string(static_cast<int>(mode.code)))] = std::string(mode.name);
    metrics["modes"] = modes;
  }
  d["metrics"] = metrics;
  d["wall_time_s"] = r.result.wall_time;
  d["warnings"] = r.warnings;
  return d;
}

std::optional<std::uint64_t> seed_of(const std::optional<std::int64_t>& seed) {
  if (!seed) return std::nullopt;
  if (*seed < 0) throw io::InputError("seed", 0, 0, std::to_string(*seed), "must be >= 0");
  return static_cast<std::uint64_t>(*seed);
}

py::tuple campaign_state(const PyCampaign& c) {
  const io::Campaign& k = c.runner->campaign();
  std::map<std::string, std::string> bases;
  std::vector<std::vector<std::string>> resolved;
  for (const auto& conf : k.configurations) {
    bases[conf.base.string()] = conf.base_text;
    resolved.push_back(conf.resolved);
  }
  return py::make_tuple(k.text, k.file, k.overrides, bases, resolved, k.runs, k.seed, k.tuned_configuration, k.tuned_sets);
}

PyCampaign campaign_from_state(const py::tuple& t) {
  const auto bases = t[3].cast<std::map<std::string, std::string>>();
  auto overrides = t[2].cast<std::vector<std::string>>();
  overrides.push_back("runs=" + std::to_string(t[5].cast<long>()));
  overrides.push_back("seed=" + std::to_string(t[6].cast<std::uint64_t>()));
  io::Campaign c = io::read_campaign_text(t[0].cast<std::string>(), t[1].cast<std::string>(), overrides, &bases);
  c.overrides = t[2].cast<std::vector<std::string>>();
  if (const auto tuned = t[7].cast<std::string>(); !tuned.empty()) {
    // a tune candidate's campaign: its one configuration with the candidate's sets, as tune made it
    c = app::tuned_campaign(std::move(c), tuned, t[8].cast<std::vector<std::string>>(), c.runs, c.seed);
  }
  const auto resolved = t[4].cast<std::vector<std::vector<std::string>>>();
  for (std::size_t k = 0; k < c.configurations.size() && k < resolved.size(); ++k) c.configurations[k].resolved = resolved[k];
  return {std::make_shared<const app::CampaignRunner>(std::move(c), false)};
}

}  // namespace

void bind_tune(py::module_& m);  // tune.cpp

PYBIND11_MODULE(_core, m) {
  {
    const sim::MetricsSettings d{};
    m.attr("METRICS_DEFAULTS") = py::dict(py::arg("engage_zone_m") = py::make_tuple(d.engage_zone_low, d.engage_zone_high),
                                          py::arg("tolerance_engage_m") = d.tolerance_engage, py::arg("tolerance_other_m") = d.tolerance_other);
  }
  {
    py::dict modes;  // every controller kind's mode codes (kModes), one vocabulary
    for (auto name : kind_names<control::ControllerParams>()) {
      for (const auto& mode : modes_of(*kind_by_name<control::ControllerParams>(name))) modes[py::int_(static_cast<int>(mode.code))] = std::string(mode.name);
    }
    m.attr("MODE_NAMES") = modes;
  }
  m.def(
      "tolerance_band",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& ref, std::pair<double, double> zone, double engage,
         double other) {
        const sim::MetricsSettings s{zone.first, zone.second, engage, other};
        py::array_t<double> out(ref.size());
        auto* o = out.mutable_data();
        const double* r = ref.data();
        for (py::ssize_t i = 0; i < ref.size(); ++i) o[i] = s.tolerance(r[i]);
        return out.reshape(std::vector<py::ssize_t>(ref.shape(), ref.shape() + ref.ndim()));
      },
      py::arg("ref"), py::arg("engage_zone_m"), py::arg("tolerance_engage_m"), py::arg("tolerance_other_m"),
      "The tolerance of 2.2.1 around each set point (sim::MetricsSettings::tolerance, the metrics' rule)");
  g_main_thread = std::this_thread::get_id();  // the importing thread: Python's main thread
  m.doc() = "epclutch: the C++ core (model, controllers, observers, load fit) behind the Python package";
  // the CLI's messages, as exceptions: bad input (exit 2 there) and numerical trouble (exit 1)
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<io::SimulationFailure>(m, "SimulationFailure", PyExc_RuntimeError);
  bind_tune(m);

  py::class_<io::Scenario>(m, "Scenario", "A validated scenario (CONTRACT.md): load, parse or build from a plant preset, then run")
      .def_static(
          "load",
          [](const std::filesystem::path& path, const std::vector<std::string>& overrides, std::optional<std::int64_t> seed) {
            return app::load_scenario(path, overrides, seed_of(seed));
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("seed") = py::none(),
          "Loads a scenario file with KEY=VALUE overrides (as --set) and an optional seed (as --seed)")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& file, const std::vector<std::string>& overrides,
             std::optional<std::int64_t> seed) { return app::parse_scenario(text, file, overrides, seed_of(seed)); },
          py::arg("text"), py::arg("file") = "<string>", py::arg("overrides") = std::vector<std::string>{},
          py::arg("seed") = py::none(), "Parses scenario TOML text; `file` names it in messages")
      .def_static(
          "from_plant_preset",
          [](const std::string& preset, const std::vector<std::string>& overrides, std::optional<std::int64_t> seed) {
            return app::scenario_from_plant_preset(preset, overrides, seed_of(seed));
          },
          py::arg("preset"), py::arg("overrides") = std::vector<std::string>{}, py::arg("seed") = py::none())
      .def_static(
          "replay",
          [](const std::filesystem::path& commands, const std::string& plant, const std::vector<std::string>& overrides,
             std::optional<std::int64_t> seed) { return app::replay_scenario(commands, plant, overrides, seed_of(seed)); },
          py::arg("commands"), py::arg("plant"), py::arg("overrides") = std::vector<std::string>{}, py::arg("seed") = py::none(),
          "The scenario of `epclutch replay COMMANDS.csv --plant PRESET_OR_SCENARIO`")
      .def(
          "to_toml",
          [](const io::Scenario& s) {
            std::ostringstream out;
            io::write_scenario(out, s, s.commands_file.empty() ? "" : s.commands_file.string(),
                               s.reference_file.empty() ? "" : s.reference_file.string());
            return out.str();
          },
          "The fully resolved scenario as TOML (what simulate writes as scenario.toml)")
      .def_property_readonly("file", [](const io::Scenario& s) { return s.file; })
      .def_property_readonly("duration_s", [](const io::Scenario& s) { return s.config.duration; })
      .def_property_readonly("seed", [](const io::Scenario& s) { return s.config.seed; })
      .def_property_readonly("plant_preset", [](const io::Scenario& s) { return s.plant_preset; })
      .def_property_readonly("controller_kind", [](const io::Scenario& s) { return s.controller_kind(); })
      .def_property_readonly("observer_kind", [](const io::Scenario& s) { return s.observer_kind(); })
      .def_property_readonly("notes", [](const io::Scenario& s) { return s.notes; },
                             "What reading did beyond the file: the keys a set of a kind dropped, one line each")
      .def_property_readonly("sample_period_s", [](const io::Scenario& s) { return s.config.sensors.sample_period; })
      .def_property_readonly("has_reference", [](const io::Scenario& s) { return s.config.reference.has_value(); })
      .def_property_readonly("pressure_sensor", [](const io::Scenario& s) { return s.config.sensors.pressure; })
      .def(py::pickle(
          // the fully resolved text (files by absolute path): it reproduces the run bit for bit
          [](const io::Scenario& s) {
            std::ostringstream out;
            io::write_scenario(out, s, s.commands_file.empty() ? "" : std::filesystem::absolute(s.commands_file).string(),
                               s.reference_file.empty() ? "" : std::filesystem::absolute(s.reference_file).string());
            return py::make_tuple(out.str(), s.file, s.epsilon_auto);
          },
          [](const py::tuple& t) {
            io::Scenario s = app::parse_scenario(t[0].cast<std::string>(), t[1].cast<std::string>());
            s.epsilon_auto = t[2].cast<bool>();  // the computed epsilon is in the text; where it came from is kept
            return s;
          }));

  py::class_<PyCampaign>(m, "Campaign", "A campaign file read and checked: its tasks (run x configuration) run anywhere")
      .def_static(
          "load",
          [](const std::filesystem::path& path, const std::vector<std::string>& overrides) {
            py::gil_scoped_release release;
            return PyCampaign{std::make_shared<const app::CampaignRunner>(io::read_campaign(path, overrides))};
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{})
      .def_static(
          "parse",
          [](const std::string& text, const std::string& file, const std::vector<std::string>& overrides) {
            py::gil_scoped_release release;
            return PyCampaign{std::make_shared<const app::CampaignRunner>(io::read_campaign_text(text, file, overrides))};
          },
          py::arg("text"), py::arg("file") = "<dict>", py::arg("overrides") = std::vector<std::string>{})
      .def_property_readonly("tasks", [](const PyCampaign& c) { return c.runner->tasks(); })
      .def_property_readonly("runs", [](const PyCampaign& c) { return c.runner->campaign().runs; })
      .def_property_readonly("file", [](const PyCampaign& c) { return c.runner->campaign().file; })
      .def_property_readonly("configurations",
                             [](const PyCampaign& c) {
                               std::vector<std::string> n;
                               for (const auto& conf : c.runner->campaign().configurations) n.push_back(conf.name);
                               return n;
                             })
      .def(
          "run",
          [](const PyCampaign& c, const std::vector<long>& tasks) {
            std::vector<RowTuple> out;
            py::gil_scoped_release release;
            for (long t : tasks) {
              if (t < 0 || t >= c.runner->tasks()) throw py::index_error("task " + std::to_string(t) + " is not a task of this campaign");
              out.push_back(row_tuple(c.runner->run(t)));
            }
            return out;
          },
          py::arg("tasks"), "Runs the tasks (run * configurations + configuration), metrics only: their rows")
      .def(
          "run_all",
          [](const PyCampaign& c, int jobs, const std::vector<RowTuple>& done, const py::object& progress, int batch) {
            std::atomic<int> stop{0};
            app::CampaignRunOptions o;
            o.jobs = std::max(1, jobs);
            o.batch = batch;
            o.stop = &stop;
            const bool main = std::this_thread::get_id() == g_main_thread;
            bool interrupted = false;
            std::exception_ptr callback_error;
            o.progress = [&](long k, long n, long) {
              py::gil_scoped_acquire gil;
              if (main && PyErr_CheckSignals() != 0) {
                interrupted = true;
                stop.store(2);
                return;
              }
              if (!progress.is_none() && !callback_error) {
                try {
                  progress(k, n);
                } catch (...) {
                  callback_error = std::current_exception();
                  stop.store(1);
                }
              }
            };
            std::vector<app::CampaignRow> rows;
            {
              py::gil_scoped_release release;
              rows = app::run_campaign(*c.runner, rows_of(done), o);
            }
            if (interrupted) throw py::error_already_set();
            if (callback_error) std::rethrow_exception(callback_error);
            std::vector<RowTuple> out;
            for (auto& r : rows) out.push_back(row_tuple(std::move(r)));
            return out;
          },
          py::arg("jobs"), py::arg("done") = std::vector<RowTuple>{}, py::arg("progress") = py::none(), py::arg("batch") = 1,
          "Runs every task not in `done` on `jobs` threads, `batch` runs of a configuration stepped together (the same rows); "
          "Ctrl-C raises KeyboardInterrupt")
      .def(
          "runs_csv", [](const PyCampaign& c, const std::vector<RowTuple>& rows) { return app::runs_csv(c.runner->campaign(), rows_of(rows)); },
          py::arg("rows"))
      .def(
          "summary_json",
          [](const PyCampaign& c, const std::vector<RowTuple>& rows, bool complete, int worst, double wall) {
            return app::summary_json(c.runner->campaign(), rows_of(rows), complete, worst, wall);
          },
          py::arg("rows"), py::arg("complete") = true, py::arg("worst") = 5, py::arg("wall_time_s") = 0.0)
      .def(
          "write",
          [](const PyCampaign& c, const std::vector<RowTuple>& rows, const std::filesystem::path& out, bool force, int keep_traces,
             double wall) {
            const auto r = rows_of(rows);
            py::gil_scoped_release release;
            std::vector<std::filesystem::path> inputs;
            if (c.runner->campaign().file != "<dict>") inputs.emplace_back(c.runner->campaign().file);
            for (const auto& conf : c.runner->campaign().configurations) inputs.push_back(conf.base);
            io::OutputDir dir(out, force, inputs);
            const bool complete = static_cast<long>(r.size()) == c.runner->tasks();
            app::write_campaign(*c.runner, r, complete, complete ? keep_traces : 0, wall, dir);
          },
          py::arg("rows"), py::arg("out"), py::arg("force") = false, py::arg("keep_traces") = 0, py::arg("wall_time_s") = 0.0,
          "Writes runs.csv, summary.json, campaign.toml (and worst/ with keep_traces) as `epclutch campaign` does")
      .def(py::pickle([](const PyCampaign& c) { return campaign_state(c); }, [](const py::tuple& t) { return campaign_from_state(t); }));

  m.def(
      "simulate",
      [](const io::Scenario& s, std::optional<std::filesystem::path> out, bool force, const py::object& progress) {
        Run r;
        auto error = std::make_shared<std::optional<py::error_already_set>>();
        const sim::ProgressFn fn = with_progress(progress, error);
        try {
          py::gil_scoped_release release;
          r = simulate_scenario(s, out, force, fn);
          if (fn && r.result.status == Status::Ok) fn(1.0);
        } catch (const Interrupted&) {
          if (*error) throw std::move(**error);  // the progress callback's own exception
          throw py::error_already_set();  // the KeyboardInterrupt, with the GIL held again
        }
        return run_dict(r);
      },
      py::arg("scenario"), py::arg("out") = py::none(), py::arg("force") = false, py::arg("progress") = py::none(),
      "Runs a scenario; with `out`, writes trace.csv, metrics.json and scenario.toml there as the CLI does");

  m.def(
      "simulate_with",
      [](const io::Scenario& s, const py::function& controller, const py::object& progress) {
        // the loop runs with the GIL held: it calls the Python controller at every sample
        auto error = std::make_shared<std::optional<py::error_already_set>>();
        std::optional<io::InputError> bad;
        const bool has_reference = s.config.reference.has_value();
        sim::CallbackControllerParams p;
        p.decide = [&](const ControlInput& in, ValveCommand& u) noexcept {
          try {
            py::dict meas;
            meas["t_s"] = in.t;
            meas["y_m"] = in.measurement != nullptr ? in.measurement->y : in.y_measured;
            if (in.measurement != nullptr && in.measurement->has_pressure) meas["p_a_pa"] = in.measurement->p_a;
            if (has_reference) meas["ref_m"] = in.reference;
            meas["estimate"] = estimate_dict(in.estimate);
            const auto duties = controller(meas).cast<std::pair<double, double>>();
            u = {duties.first, duties.second};
            if (!sim::Actuator::valid(u)) {
              bad.emplace("controller", 0, 0, fmt::format("({:g}, {:g}) at t = {:.6g} s", u.supply, u.exhaust, in.t),
                          "duties must be finite and in [0, 1]");
              return false;
            }
            return true;
          } catch (py::error_already_set& e) {
            error->emplace(std::move(e));
          } catch (const std::exception& e) {
            bad.emplace("controller", 0, 0, fmt::format("t = {:.6g} s", in.t), e.what());
          }
          return false;
        };
        Run r;
        const sim::ProgressFn fn = with_progress(progress, error);
        try {
          r.result = app::run_checked_with(s, p, fn);
        } catch (const Interrupted&) {
          if (*error) throw std::move(**error);
          throw py::error_already_set();
        }
        if (*error) throw std::move(**error);  // the controller's own exception
        if (bad) throw *bad;
        if (fn && r.result.status == Status::Ok) fn(1.0);
        r.metrics = sim::run_metrics(s.config, r.result);
        r.warnings = s.notes;
        r.modes = sim::CallbackControllerParams::kModes;
        return run_dict(r);
      },
      py::arg("scenario"), py::arg("controller"), py::arg("progress") = py::none(),
      "Runs a scenario's world and estimator with a Python controller (the one loop: sim::simulate_with)");

  m.def(
      "observe",
      [](const py::object& log, const std::string& kind, const std::vector<std::string>& overrides, double t0, double t1,
         std::optional<std::filesystem::path> out, bool force, const std::string& plant, const std::vector<std::vector<std::string>>& log_options) {
        std::string name;
        const Log l = log_of(log, name, log_options_of(log_options));
        app::ObserveOutput o;
        {
          py::gil_scoped_release release;
          o = app::observe(l, name, {kind, overrides, t0, t1, plant, out, force});
        }
        py::dict d;
        d["trace"] = columns_dict(o.result.trace.names, o.result.trace.columns);
        d["metrics"] = metrics_dict(o.metrics.record());
        d["observer_toml"] = o.resolved;
        d["model_toml"] = o.model;
        return d;
      },
      py::arg("log"), py::arg("observer"), py::arg("overrides") = std::vector<std::string>{}, py::arg("t0") = -1e300,
      py::arg("t1") = 1e300, py::arg("out") = py::none(), py::arg("force") = false, py::arg("plant") = "",
      py::arg("log_options") = std::vector<std::vector<std::string>>{},
      "Runs an observer of Chapter 5 or a Kalman filter over a log (a path or a dict of arrays)");

  m.def(
      "identify",
      [](const py::object& log, const std::string& method, int partitions, const std::string& basis, const std::string& plant,
         const std::vector<std::string>& sets, const std::vector<double>& theta0, const std::vector<double>& lower,
         const std::vector<double>& upper, double pressure_weight, double step, bool single_stage, bool fit_offset,
         std::optional<std::filesystem::path> out, bool force, const std::vector<std::vector<std::string>>& log_options,
         const py::object& progress, double sensor_noise) {
        std::string name;
        const Log l = log_of(log, name, log_options_of(log_options));
        app::IdentifyOptions o;
        std::optional<py::error_already_set> callback_error;
        if (!progress.is_none()) {
          // after every accepted solver iterate: (iteration, cost); an exception stops the fit, is
          // raised again, and nothing is written
          o.progress = fit_progress(progress, callback_error);
        }
        o.method = method;
        o.partitions = partitions;
        o.basis = basis;
        o.plant = plant;
        o.sets = sets;
        o.theta0 = theta0;
        o.lower = lower;
        o.upper = upper;
        o.pressure_weight = pressure_weight;
        o.step = step;
        o.single_stage = single_stage;
        o.fit_offset = fit_offset;
        o.sensor_noise = sensor_noise;
        app::IdentifyOutput r;
        {
          py::gil_scoped_release release;
          r = app::identify(l, name, o, out, force);
        }
        if (callback_error) throw std::move(*callback_error);
        py::dict d;
        d["fit"] = record_dict(r.record);
        d["model_toml"] = r.model;
        d["t_s"] = to_array(l.t);
        d["y_meas_m"] = to_array(l.y);
        d["y_sim_m"] = to_array(r.fit.y_sim);
        d["p_a_sim_pa"] = to_array(r.fit.p_a_sim);
        d["p_a_est_pa"] = to_array(r.fit.p_a_est);
        if (!l.p_a.empty()) d["p_a_meas_pa"] = to_array(l.p_a);
        return d;
      },
      py::arg("log"), py::arg("method") = "ballistic", py::arg("partitions") = 0, py::arg("basis") = "",
      py::arg("plant") = "thesis-appendix-a", py::arg("sets") = std::vector<std::string>{},
      py::arg("theta0") = std::vector<double>{}, py::arg("lower") = std::vector<double>{}, py::arg("upper") = std::vector<double>{},
      py::arg("pressure_weight") = 0.0, py::arg("step") = 1e-4, py::arg("single_stage") = false, py::arg("fit_offset") = false,
      py::arg("out") = py::none(), py::arg("force") = false, py::arg("log_options") = std::vector<std::vector<std::string>>{}, py::arg("progress") = py::none(), py::arg("sensor_noise") = 0.0,
      "Fits the clutch load weights to a log (Appendix A)");

  m.def(
      "identify_model",
      [](const py::list& logs, const std::vector<std::string>& fit, const std::vector<std::string>& bounds, const std::string& plant,
         const std::vector<std::string>& sets, double step, bool fit_offset, double sensor_noise, std::optional<std::filesystem::path> out,
         bool force, const std::vector<std::vector<std::string>>& log_options, const py::object& progress, int bootstrap,
         const std::vector<std::string>& profile) {
        std::vector<Log> ls;
        std::vector<std::string> names;
        for (const auto& item : logs) {
          std::string name;
          ls.push_back(log_of(py::reinterpret_borrow<py::object>(item), name, log_options_of(log_options)));
          names.push_back(name);
        }
        app::IdentifyOptions o;
        std::optional<py::error_already_set> callback_error;
        if (!progress.is_none()) {
          o.progress = fit_progress(progress, callback_error);
        }
        o.fit = fit;
        o.bounds = bounds;
        o.plant = plant;
        o.sets = sets;
        o.step = step;
        o.fit_offset = fit_offset;
        o.sensor_noise = sensor_noise;
        o.bootstrap = bootstrap;
        o.profile = profile;
        app::ModelIdentifyOutput r;
        {
          py::gil_scoped_release release;
          r = app::identify(ls, names, o, out, force);
        }
        if (callback_error) throw std::move(*callback_error);
        py::dict d;
        d["fit"] = record_dict(r.record);
        d["model_toml"] = r.model;
        py::list traces;
        for (std::size_t k = 0; k < ls.size(); ++k) {
          py::dict t;
          t["t_s"] = to_array(ls[k].t);
          t["y_meas_m"] = to_array(ls[k].y);
          t["y_sim_m"] = to_array(r.fit.y_sim[k]);
          t["p_a_sim_pa"] = to_array(r.fit.p_a_sim[k]);
          if (!ls[k].p_a.empty()) t["p_a_meas_pa"] = to_array(ls[k].p_a);
          traces.append(t);
        }
        d["traces"] = traces;
        py::list profiles;
        for (const auto& p : r.profiles) {
          std::vector<double> v, c;
          for (const auto& q : p.points) {
            v.push_back(q.value);
            c.push_back(q.cost);
          }
          py::dict pd;
          pd["key"] = p.key;
          pd["value"] = to_array(v);
          pd["cost"] = to_array(c);
          pd["threshold"] = p.threshold;
          pd["low"] = p.low;
          pd["high"] = p.high;
          pd["agrees"] = p.agrees;
          profiles.append(pd);
        }
        d["profiles"] = profiles;
        return d;
      },
      py::arg("logs"), py::arg("fit"), py::arg("bounds") = std::vector<std::string>{}, py::arg("plant") = "thesis-appendix-a",
      py::arg("sets") = std::vector<std::string>{}, py::arg("step") = 1e-4, py::arg("fit_offset") = false, py::arg("sensor_noise") = 0.0,
      py::arg("out") = py::none(), py::arg("force") = false, py::arg("log_options") = std::vector<std::vector<std::string>>{}, py::arg("progress") = py::none(), py::arg("bootstrap") = 0,
      py::arg("profile") = std::vector<std::string>{}, "Fits any of the model's keys to one or several logs (identify LOG... --fit KEY,...)");

  m.def(
      "analyze",
      [](const std::string& preset) {
        app::Analysis a;
        {
          py::gil_scoped_release release;
          a = app::analyze(preset);
        }
        return record_dict(a.record());
      },
      py::arg("preset"), "Stability analysis of Chapter 4 for a controller preset (the keys of analyze --json)");
  py::class_<sim::AnyEstimator>(m, "Estimator", "The scenario's estimator, sample by sample (sim::AnyEstimator: the loop's types)")
      .def(py::init([](const io::Scenario& s) { return sim::AnyEstimator(s.config.estimator); }), py::arg("scenario"))
      .def(
          "estimate",
          [](sim::AnyEstimator& e, double t, double y, std::optional<double> p_a, std::optional<py::dict> truth) {
            Measurement meas{t, y, p_a.has_value(), p_a.value_or(0.0)};
            plant::PlantState x;
            if (truth) {
              x = {py::cast<double>((*truth)["y_m"]), py::cast<double>((*truth)["v_m_s"]), py::cast<double>((*truth)["p_a_pa"]),
                   py::cast<double>((*truth)["p_b_pa"]), py::cast<double>((*truth)["z"])};
            }
            return estimate_dict(e.estimate(meas, truth ? &x : nullptr));
          },
          py::arg("t_s"), py::arg("y_m"), py::arg("p_a_pa") = py::none(), py::arg("truth") = py::none())
      .def(
          "update",
          [](sim::AnyEstimator& e, double t, double y, std::optional<double> p_a, double supply, double exhaust) {
            const Measurement meas{t, y, p_a.has_value(), p_a.value_or(0.0)};
            if (const auto st = e.update(meas, ValveCommand{supply, exhaust}); st != Status::Ok) {
              throw io::SimulationFailure(fmt::format("the estimator stopped at t = {:.6g} s ({})", t, status_name(st)));
            }
          },
          py::arg("t_s"), py::arg("y_m"), py::arg("p_a_pa"), py::arg("supply"), py::arg("exhaust"))
      .def_property_readonly("columns",
                             [](const sim::AnyEstimator& e) {
                               const char* names[estimation::kMaxEstimatorColumns];
                               const int n = e.columns(names);
                               return std::vector<std::string>(names, names + n);
                             })
      .def("record", [](const sim::AnyEstimator& e) {
        const char* names[estimation::kMaxEstimatorColumns];
        double row[estimation::kMaxEstimatorColumns];
        const int n = e.columns(names);
        e.record(row);
        return std::vector<double>(row, row + n);
      });

  py::class_<sim::AnyController>(m, "Controller", "The scenario's controller, sample by sample (sim::AnyController: the loop's types)")
      .def(py::init([](const io::Scenario& s) { return std::make_unique<sim::AnyController>(s.config.controller); }), py::arg("scenario"))
      .def(
          "decide",
          [](sim::AnyController& c, double t, double ref, const py::dict& estimate, std::optional<double> y_measured,
             std::optional<std::vector<double>> preview) {
            auto number = [&](const char* key) -> double {
              if (!estimate.contains(key)) {
                throw io::InputError("decide", 0, 0, std::string("estimate.") + key, "missing: the controller decides on the state (y_m, v_m_s, x3, p_a_pa, p_b_pa, z)");
              }
              return py::cast<double>(estimate[key]);
            };
            ControlInput in;
            in.t = t;
            in.reference = ref;
            StateEstimate& e = in.estimate;
            e.y = number("y_m");
            if (c.uses_state()) {
              e.v = number("v_m_s");
              e.x3 = number("x3");
              e.p_a = number("p_a_pa");
              e.p_b = number("p_b_pa");
              e.z = number("z");
            }
            if (estimate.contains("theta")) {
              const auto theta = py::cast<std::vector<double>>(estimate["theta"]);
              if (theta.size() > e.theta.size()) throw io::InputError("decide", 0, 0, "estimate.theta", "at most 4 load weights");
              std::copy(theta.begin(), theta.end(), e.theta.begin());
              e.has_load = true;
              e.d = number("d_n_s_m");
            }
            if (estimate.contains("flow_supply")) e.flow_supply = number("flow_supply");
            if (estimate.contains("flow_exhaust")) e.flow_exhaust = number("flow_exhaust");
            in.y_measured = y_measured.value_or(e.y);
            if (preview && !preview->empty()) {
              in.preview = preview->data();
              in.preview_count = static_cast<int>(preview->size());
            }
            const ControlDecision d = c.decide(in);
            py::dict out;
            if (c.switched_input()) out["u"] = d.u;
            out["u_supply"] = d.duties.supply;
            out["u_exhaust"] = d.duties.exhaust;
            out["mode"] = static_cast<int>(d.mode);
            return out;
          },
          py::arg("t_s"), py::arg("ref_m"), py::arg("estimate"), py::arg("y_m") = py::none(), py::arg("preview") = py::none())
      .def_property_readonly("switched_input", &sim::AnyController::switched_input)
      .def_property_readonly("uses_state", &sim::AnyController::uses_state);

  py::class_<sim::Actuator>(m, "Actuator", "The simulated actuator of a scenario, sample by sample (sim::Actuator)")
      .def(py::init([](const io::Scenario& s) {
             if (s.config.faults.enabled) throw io::InputError(s.file, 0, 0, "faults", "the step-wise actuator injects no faults: remove [faults]");
             return sim::Actuator(s.config);
           }),
           py::arg("scenario"))
      .def("sense",
           [](sim::Actuator& a) {
             const auto& meas = a.sense();
             py::dict d;
             d["t_s"] = meas.t;
             d["y_m"] = meas.y;
             if (meas.has_pressure) d["p_a_pa"] = meas.p_a;
             if (a.has_reference()) d["ref_m"] = a.reference();
             return d;
           })
      .def("actuate",
           [](sim::Actuator& a, double supply, double exhaust) {
             const ValveCommand u{supply, exhaust};
             if (!sim::Actuator::valid(u)) {
               throw io::InputError("actuate", 0, 0, fmt::format("({:g}, {:g})", supply, exhaust), "duties must be finite and in [0, 1]");
             }
             const double t = a.time();
             if (const auto st = a.actuate(u); st != Status::Ok) {
               const auto& x = a.state();
               throw io::SimulationFailure(fmt::format("the plant stopped between t = {:.6g} s and the next sample ({}): y = {:.6g} m, "
                                                       "p_A = {:.6g} Pa, p_B = {:.6g} Pa",
                                                       t, status_name(st), x.y, x.p_a, x.p_b));
             }
           },
           py::arg("supply"), py::arg("exhaust"))
      .def("reset", [](sim::Actuator& a, std::uint64_t seed) { a.reset(seed); }, py::arg("seed"))
      .def_property_readonly("state",
                             [](const sim::Actuator& a) { return state_dict(a.state()); })
      .def_property_readonly("t", &sim::Actuator::time)
      .def_property_readonly("sample", &sim::Actuator::sample)
      .def_property_readonly("samples", &sim::Actuator::samples)
      .def_property_readonly("period", [](const sim::Actuator& a) { return a.config().sensors.sample_period; })
      .def_property_readonly("seed", [](const sim::Actuator& a) { return a.config().seed; })
      .def_property_readonly("input_switches", [](const sim::Actuator& a) { return a.driver().input_switches(); })
      .def_property_readonly("valve_openings", [](const sim::Actuator& a) { return a.driver().valve_openings(); });

  m.def(
      "run_metrics",
      [](const io::Scenario& s, const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns, long switches,
         long openings) {
        sim::SimulationResult r;
        r.trace.names = names;
        r.trace.columns = columns;
        r.input_switches = switches;
        r.valve_openings = openings;
        sim::RunMetrics metrics;
        {
          py::gil_scoped_release release;
          metrics = sim::run_metrics(s.config, r);
        }
        return metrics_dict(metrics.record());
      },
      py::arg("scenario"), py::arg("names"), py::arg("columns"), py::arg("input_switches"), py::arg("valve_openings"),
      "The metrics of simulate for a trace with its columns (a run driven from Python)");

  m.def(
      "compare",
      [](const std::vector<std::filesystem::path>& runs) {
        app::Comparison c;
        {
          py::gil_scoped_release release;
          c = app::compare_runs(runs);
        }
        py::dict d = record_dict(c.record());
        d["text"] = c.text();
        return d;
      },
      py::arg("runs"), "Compares run folders: the keys of compare --json, and its text under \"text\"");
  m.def(
      "report",
      [](const std::vector<std::filesystem::path>& runs, const std::filesystem::path& out, bool force, std::size_t points) {
        py::gil_scoped_release release;
        app::write_report(runs, out, force, points);
      },
      py::arg("runs"), py::arg("out"), py::arg("force") = false, py::arg("points") = 6000,
      "Writes the self-contained HTML report of run folders (epclutch report)");
  m.def(
      "analyze_scenario",
      [](const io::Scenario& s) {
        app::Analysis a;
        {
          py::gil_scoped_release release;
          a = app::analyze(s);
        }
        return record_dict(a.record());
      },
      py::arg("scenario"), "Stability analysis of Chapter 4 for a scenario's switched controller (analyze SCENARIO.toml --json)");
  m.def(
      "load_scenario_on_actuator",
      [](const std::filesystem::path& path, const std::string& plant, const std::vector<std::string>& overrides) {
        py::gil_scoped_release release;
        return app::load_scenario_on_actuator(path, plant, overrides);
      },
      py::arg("path"), py::arg("plant"), py::arg("overrides") = std::vector<std::string>{},
      "A scenario on the actuator of --plant (a preset or a scenario file); plant.KEY and valves.KEY overrides apply to it");

  m.def(
      "bound",
      [](const io::Scenario& s) {
        app::BoundReport b;
        {
          py::gil_scoped_release release;
          b = app::bound(s, s.file.empty() ? std::string("scenario") : s.file);
        }
        return record_dict(b.record());
      },
      py::arg("scenario"), "The physical floor of tracking (the keys of bound --json)");

  m.def(
      "ecu_config",
      [](const io::Scenario& s, const std::string& format, const std::string& name_space, const std::string& name) {
        app::EcuConfigOptions o;
        o.format = format == "json" ? app::EcuConfigFormat::Json : app::EcuConfigFormat::Cpp;
        o.name_space = name_space;
        o.scenario = name.empty() ? std::filesystem::path(s.file).stem().string() : name;
        o.generator = "epclutch (Python)";
        return app::ecu_config(s, o);
      },
      py::arg("scenario"), py::arg("format") = "cpp", py::arg("namespace") = "ecu_params", py::arg("name") = "",
      "The ECU configuration of a scenario (epclutch ecu-config): the C++ header's or the JSON's text");

  m.def(
      "load_curve",
      [](const std::string& basis, const std::vector<double>& theta, double start, double stop, double step,
         const std::vector<double>& knots, const std::string& table) {
        const auto c = app::load_curve(basis, theta, start, stop, step, knots, table);
        py::dict d = columns_dict(c.names, c.columns);
        if (!c.note.empty()) d["note"] = c.note;
        return d;
      },
      py::arg("basis"), py::arg("theta") = std::vector<double>{}, py::arg("start") = 0.0, py::arg("stop") = 0.025,
      py::arg("step") = 1e-4, py::arg("knots") = std::vector<double>{}, py::arg("table") = std::string(),
      "A load basis and f_l on a grid: y_m, phi_1.., f_l_N (with a table: the weights fitted to it, and its note)");

  m.def(
      "flow_curves",
      [](const std::string& plant, const std::vector<double>& pressures) {
        const auto c = app::flow_curves(plant, pressures);
        return columns_dict(c.names, c.columns);
      },
      py::arg("plant"), py::arg("pressures"), "w_v(p, u = 1), w_v(p, u = -1) (3.18) and w_r(p) (3.21) on a pressure grid");

  m.def(
      "alpha_ratio_curve",
      [](const std::string& preset, const std::vector<double>& x1, double x1s) { return to_array(app::alpha_ratio_curve(preset, x1, x1s)); },
      py::arg("preset"), py::arg("x1"), py::arg("x1s"), "The right-hand side of (4.32) over x1 at one x1* (Figure 4.1)");

  m.def(
      "presets",
      []() {
        py::list l;
        for (const auto& r : app::preset_rows()) {
          py::dict d;
          d["kind"] = r.kind;
          d["name"] = r.name;
          d["source"] = r.source;
          l.append(d);
        }
        return l;
      },
      "Every named preset with its source");

  m.def(
      "read_log",
      [](const std::filesystem::path& path, const std::vector<std::vector<std::string>>& log_options) {
        std::string name;
        const Log l = log_of(py::str(path.string()), name, log_options_of(log_options));
        py::dict d;
        d["t_s"] = to_array(l.t);
        d["y_m"] = to_array(l.y);
        std::vector<double> us, ue;
        for (const auto& u : l.u) {
          us.push_back(u.supply);
          ue.push_back(u.exhaust);
        }
        d["u_supply"] = to_array(us);
        d["u_exhaust"] = to_array(ue);
        if (!l.p_a.empty()) d["p_a_pa"] = to_array(l.p_a);
        if (!l.v.empty()) d["v_m_s"] = to_array(l.v);
        if (!l.ref.empty()) d["ref_m"] = to_array(l.ref);
        return d;
      },
      py::arg("path"), py::arg("log_options") = std::vector<std::vector<std::string>>{},
      "Reads a log (CSV or .mat) into arrays, mapped, scaled and validated as observe and identify do");

  m.def(
      "find_input_file", [](const std::filesystem::path& path) { return io::find_input_file(path).string(); }, py::arg("path"),
      "A scenario, campaign or tune file by its path, or by its name in the scenario folders (io::find_input_file)");

  m.def(
      "read_csv",
      [](const std::filesystem::path& path) {
        io::CsvTable t;
        {
          py::gil_scoped_release release;
          t = io::read_csv(path);
        }
        return columns_dict(t.header, t.columns);
      },
      py::arg("path"), "Reads any CSV of the project (trace.csv, ...) into a dict of arrays");
}
