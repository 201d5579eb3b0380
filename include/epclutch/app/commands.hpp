// SPDX-License-Identifier: Apache-2.0
#pragma once
//! The application floor (ARCHITECTURE.md): the commands of CONTRACT.md as library calls, what
//! the CLI (apps/epclutch) and the Python module (python/) share, so that both give the same
//! results, files and error messages. Typed results: the CLI prints them, Python converts them.
//! Everything here may throw io::InputError (bad input, exit 2) or io::SimulationFailure (exit 1).

#include <array>
#include <optional>
#include <span>
#include <utility>
#include <variant>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "epclutch/sim/callback.hpp"
#include "epclutch/control/analysis.hpp"
#include "epclutch/identification/load_fit.hpp"
#include "epclutch/identification/model_fit.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/io/scenario.hpp"
#include "epclutch/sim/bound.hpp"
#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/observe.hpp"

namespace epclutch::app {

using io::OutputDir;
using io::Scenario;

//! Reads a scenario (io::read_scenario) and runs the checks that need dynamics: a 0.1 s probe
//! of the plant at its step (a step that makes the integration diverge is bad input, exit 2,
//! naming [plant]), and a dual-mode epsilon = "auto" computed by the attraction analysis
//! (Remark 4.2.3, about a second). What every run uses. Throws InputError.
Scenario load_scenario(const std::filesystem::path& path, const std::vector<std::string>& overrides = {},
                       std::optional<std::uint64_t> seed = std::nullopt);
//! A dual-mode controller's epsilon = "auto": control::attraction_level of `dm` (the controller of
//! `s`), remembered per resolved controller (io::controller_key, the analysis's build) in the
//! process and on disk, in EPCLUTCH_CACHE_DIR or ${XDG_CACHE_HOME:-~/.cache}/epclutch
//! (epsilon-HASH.txt: the value in hexadecimal, the same bits, and the key it is for);
//! EPCLUTCH_CACHE=off leaves the disk alone. A cache that cannot be read or written is computed
//! past, never an error.
double auto_epsilon(const Scenario& s, const control::DualModeControllerParams& dm);
//! The same from scenario text (`file` names it in messages, anchors its relative paths).
Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides = {},
                        std::optional<std::uint64_t> seed = std::nullopt);
//! The same for a plant preset with every other table at its default (replay --plant NAME).
Scenario scenario_from_plant_preset(const std::string& preset, const std::vector<std::string>& overrides = {},
                                    std::optional<std::uint64_t> seed = std::nullopt);
//! The checks that need dynamics, on a scenario read by io (what the three above add). Without
//! `epsilon` an automatic epsilon stays NaN (a campaign computes it once per controller).
void complete_scenario(Scenario& s, bool epsilon = true);

//! Runs a scenario; SimulationFailure (naming the time, the state and the likely cause) when the
//! run stops on numerical trouble.
sim::SimulationResult run_checked(const Scenario& s, const sim::ProgressFn& progress = {},
                                  sim::Recording recording = sim::Recording::Trace);

//! Runs a scenario's world and estimator with a controller of one's own (sim::simulate_with:
//! Python's `simulate(controller=fn)`), checked as run_checked. A run the callback stopped ends
//! at that sample without an error: the callback's caller says why.
sim::SimulationResult run_checked_with(const Scenario& s, const sim::CallbackControllerParams& controller,
                                       const sim::ProgressFn& progress = {});

//! `epclutch simulate` as one call: where its files go (none: the run alone), whether the trace
//! is kept, the progress callback.
struct SimulateRequest {
  std::optional<std::filesystem::path> out;  //!< the output folder (created; replaced only with `force`)
  bool force = false;
  bool with_trace = true;                    //!< false: metrics only, no trace.csv (a fraction of the memory)
  sim::ProgressFn progress;
};
struct SimulateOutput {
  sim::SimulationResult result;
  sim::RunMetrics metrics;
  std::vector<std::string> warnings;         //!< run_warnings: the notes of reading, settings that could not act
  std::span<const ModeName> modes;           //!< the controller kind's mode codes
};
//! Opens the output folder (a bad one fails before the run), runs the scenario checked
//! (run_checked), writes trace.csv, metrics.json and scenario.toml (write_run) and collects the
//! warnings: what the CLI and Python call.
SimulateOutput simulate(const Scenario& s, const SimulateRequest& request = {});

//! What a finished run says about settings that could not act: e.g. a dual-mode controller that
//! never entered its local mode (its local gains had no effect). Empty when there is nothing.
std::vector<std::string> run_warnings(const Scenario& s, const sim::SimulationResult& r);

//! The most plant steps of one run (about an hour of computing).
inline constexpr double kMaxPlantSteps = 1e11;
//! The memory the system can give now (/proc/meminfo MemAvailable) [bytes].
double available_memory();
//! The work budget of a run, before it starts: its memory (trace and reference) within 80 % of
//! `memory` and at most kMaxPlantSteps plant steps; InputError with the numbers otherwise.
void check_budget(const Scenario& s, sim::Recording recording, double memory);

//! Writes trace.csv (with `with_trace`), metrics.json and scenario.toml (and copies of the files
//! it refers to) of a run into the folder `dir`, which exists. Returns the metrics.
sim::RunMetrics write_run_files(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& dir, bool with_trace);
//! Writes a run as simulate does: trace.csv, metrics.json, scenario.toml (and copies of the
//! files it refers to) into `out`, atomically. Returns the metrics.
sim::RunMetrics write_run(const Scenario& s, const sim::SimulationResult& r, const std::filesystem::path& out, bool force);
//! The same into an OutputDir opened before the run (so that a bad --out fails first); commits it.
//! Without `with_trace` (a run recorded metrics-only) there is no trace.csv.
sim::RunMetrics write_run(const Scenario& s, const sim::SimulationResult& r, OutputDir& out, bool with_trace = true);

//! The actuator named by `--plant` (observe, identify, bound): a plant preset with every other
//! table at its default, or a scenario file (its [plant] and [valves] are the actuator; the other
//! tables are not read), then `overrides` (plant.KEY=VALUE, valves.KEY=VALUE). InputError naming --plant
//! when it is neither a preset nor a file, or naming the key.
Scenario actuator_scenario(const std::string& plant, const std::vector<std::string>& overrides = {});
//! A scenario on the actuator named by `plant` (actuator_scenario with the plant.KEY / valves.KEY
//! overrides; the other overrides go to the scenario), completed as load_scenario does:
//! `bound SCENARIO --plant ...`.
Scenario load_scenario_on_actuator(const std::filesystem::path& path, const std::string& plant, const std::vector<std::string>& overrides);
//! Whether a --plant value names a scenario file rather than a preset.
bool names_a_file(const std::string& plant);
//! The resolved [plant] and [valves] of a scenario as a scenario file of its own: what
//! `--plant FILE` reads back to the same actuator (model.toml beside observe and identify).
std::string actuator_text(const Scenario& s, const std::string& what);

//! The scenario of `epclutch replay COMMANDS.csv --plant PRESET_OR_SCENARIO`.
Scenario replay_scenario(const std::filesystem::path& commands, const std::string& plant, std::vector<std::string> overrides,
                         std::optional<std::uint64_t> seed = std::nullopt);

//! A typed result as named fields in order: what the JSON writer (`--json`) and the Python
//! conversion (a dict) both walk, so the two give the same keys.
struct Value;
using Record = std::vector<std::pair<std::string, Value>>;
struct Value {
  std::variant<std::monostate, double, long, bool, std::string, std::vector<double>, std::vector<Record>> v;  //!< monostate: null
};
//! The record as JSON text (2-space indent).
std::string to_json(const Record& r);

//! `epclutch analyze --preset NAME`: the stability analysis of Chapter 4.
struct Analysis {
  std::string preset;                             //!< the preset, or the scenario file
  double stroke = 0.025;                          //!< the range of positions and references analysed: the actuator's stroke [m]
  control::AttractionLevel attraction{};          //!< epsilon of Remark 4.2.3 with its worst reference and boundary point
  double attraction_thesis = 0.0;                 //!< the thesis's epsilon
  double attraction_with_printed_beta1 = 0.0;     //!< epsilon with Table 4.3's printed beta_1
  long evaluations = 0;                           //!< V_1 evaluations of both searches
  control::AlphaRatioBound alpha_bound{};         //!< the bound of (4.32) and where it is tightest
  double alpha_ratio = 0.0;                       //!< the preset's alpha_2 / lambda_2
  control::MlBound ml_bound{};                    //!< the bound of (4.27)
  double ml = 0.0;                                //!< M_l of the exponential load [N/m] (NaN for a spline load)
  double load_slope_max = 0.0;                    //!< the steepest slope of the controller's load over the stroke [N/m]
  double beta1_used = 0.0, beta1_printed = 0.0;
  bool alpha1_equals_beta1_k2 = true;             //!< the printed beta_1 meets alpha_1 = beta_1 k^2
  std::string method;                             //!< how the searches work
  double wall_time = 0.0;                         //!< [s]
  Record record() const;                          //!< the fields of `epclutch analyze --json`
};
Analysis analyze(const std::string& preset);
//! `epclutch analyze SCENARIO.toml`: the same for the scenario's switched controller (its gains
//! and model as resolved, --set included); the thesis's figures only where they are the preset's.
//! InputError naming controller.kind for another kind.
Analysis analyze(const Scenario& s);

//! `epclutch bound SCENARIO`: the physical floor of tracking (one cycle's steps).
struct BoundReport {
  std::string scenario, plant;
  double supply_delay = 0.0, exhaust_delay = 0.0;  //!< [s]
  sim::Bound bound{};                              //!< the floor, every step of the run
  double cycle_length = 0.0;                       //!< steps of the first cycle are reported [s]
  sim::MetricsSettings requirement{};              //!< the scenario's requirement ([requirements])
  //! Whether the requirement judges a step and its required reach time is shorter than the
  //! step's minimum: no controller can meet it on this actuator.
  bool impossible(const sim::StepBound& st) const noexcept;
  long impossible_steps() const noexcept;          //!< of the reported (first cycle's) steps
  Record record() const;                           //!< the fields of `epclutch bound --json`
};
BoundReport bound(const Scenario& s, const std::string& name);

//! `epclutch load-curve`: columns y_m, phi_1..phi_n, f_l_N of a basis on a grid; `theta` empty
//! for the preset's weights.
struct LoadCurve {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::string note;  //!< with a table: its fit (the weights, the rms and largest error)
};
//! `knots` empty for the thesis's knots, else the basis's knots [m] (e.g. shifted for the
//! Multiple Model Scheme of Figure 3.3). `table`: a measured release-force table (CSV y_m,f_n)
//! whose fit to the basis gives the weights (as plant.load_table_file; not with `theta`).
LoadCurve load_curve(const std::string& basis, const std::vector<double>& theta, double from, double to, double step,
                     const std::vector<double>& knots = {}, const std::filesystem::path& table = {});

//! The flows of Figure 3.1 for a plant preset on a pressure grid: w_v(p, u = 1), w_v(p, u = -1)
//! (3.18) and w_r(p) (3.21) [kg/s]. Columns p_pa, w_v_supply_kg_s, w_v_exhaust_kg_s, w_r_kg_s.
LoadCurve flow_curves(const std::string& plant, const std::vector<double>& pressures);

//! The right-hand side of (4.32) (Figure 4.1) for a controller preset's model, on a grid of x1
//! at one x1*.
std::vector<double> alpha_ratio_curve(const std::string& preset, const std::vector<double>& x1, double x1s);

//! `epclutch presets`: kind ("plant", "valves", "controller", "basis"), name, source.
struct PresetRow {
  std::string kind, name, source;
};
std::vector<PresetRow> preset_rows();

//! `epclutch observe`: the observer over a log, checked; metrics over [t0, t1].
struct ObserveOutput {
  sim::ObserveResult result;
  sim::ObserveMetrics metrics;
  std::string resolved;  //!< the resolved [observer] table
  std::string model;     //!< model.toml: the actuator's [plant] and [valves] ("" without --plant or plant.* overrides)
};
//! `plant` ("" = none: the observer's model is thesis-ch5 unless observer.model names one) and the
//! plant.KEY / valves.KEY overrides give the actuator whose plant is the observer's model.
ObserveOutput observe_log(const Log& log, const std::string& log_name, const std::string& kind,
                          const std::vector<std::string>& overrides, double t0, double t1, const std::string& plant = {});
//! Writes trace.csv, metrics.json and observer.toml of an observe run into `out` and commits it.
void write_observe(const ObserveOutput& o, const std::string& kind, OutputDir& out);
//! `epclutch observe` as one call: the observer, its overrides, the error window, the actuator,
//! where its files go (none: the run alone).
struct ObserveRequest {
  std::string kind;
  std::vector<std::string> overrides;
  double t0 = -1e300, t1 = 1e300;
  std::string plant;
  std::optional<std::filesystem::path> out;  //!< the output folder (created; replaced only with `force`)
  bool force = false;
};
//! Opens the output folder (a bad one fails before the run), runs observe_log and writes it:
//! what the CLI and Python call.
ObserveOutput observe(const Log& log, const std::string& log_name, const ObserveRequest& request);

//! `epclutch identify`: the options of the command line.
struct IdentifyOptions {
  std::string method = "ballistic";  //!< ballistic | partitioned
  int partitions = 0;                //!< N (>= 2 for partitioned)
  std::string basis;                 //!< "" = the plant's; appendix-a | thesis-ch3
  std::string plant = "thesis-appendix-a";  //!< a plant preset or a scenario file (its [plant] and [valves])
  std::vector<std::string> sets;     //!< plant.KEY=VALUE, valves.KEY=VALUE
  std::vector<double> theta0, lower, upper;  //!< empty = defaults
  double pressure_weight = 0.0;
  double step = 1e-4;
  bool single_stage = false;
  bool fit_offset = false;
  //! The keys to fit (--fit): any of identification::fit_keys(), "theta" for every weight of the
  //! basis; empty: the load fit of Appendix A (theta, the sensor offset with fit_offset).
  std::vector<std::string> fit;
  std::vector<std::string> bounds;   //!< --bounds KEY=LOW:HIGH of fitted keys
  double sensor_noise = 0.0;         //!< the log's position-sensor noise std [m]; 0: estimated from the log
  int bootstrap = 0;                 //!< --bootstrap N: resamples of a block bootstrap of a --fit (0: none)
  std::vector<std::string> profile;  //!< --profile KEY[,KEY]: the cost's profile of one or two fitted keys
  std::function<bool(int iterations, double cost)> progress;  //!< after every accepted solver iterate; false stops the fit
};
//! What the residuals of a fit say about its model: their diagnosis against the sensor noise,
//! and where the model does not explain the log, the warning with the keys that would explain
//! the most of what is left.
struct ModelCheck {
  identification::ResidualDiagnosis residuals;
  std::vector<identification::MissingParameter> missing;  //!< the candidates ranked (where not explained)
  std::string warning;                                    //!< "" where the model explains the log
};
struct IdentifyOutput {
  identification::FitResult fit;
  Record record;     //!< the fields of fit.json
  int n = 0;         //!< basis size
  std::string model; //!< model.toml: the fit's model, its [plant] (the fitted theta) and [valves]
  ModelCheck check;
};
//! `identify LOG... --fit KEY,...`: any parameters from one or several logs.
struct ModelIdentifyOutput {
  identification::ModelFitResult fit;
  std::optional<identification::BootstrapResult> bootstrap;  //!< with --bootstrap
  std::vector<identification::CostProfile> profiles;          //!< with --profile
  //! Per parameter the 95 % interval trusted and whose it is ("jacobian", "bootstrap", "profile"), and why.
  struct Interval {
    double low = 0.0, high = 0.0;
    std::string from;
  };
  std::vector<Interval> intervals;
  std::string intervals_why;
  Record record;      //!< fit.json
  std::string load;   //!< load.csv ("" where no weight is fitted)
  std::string model;  //!< model.toml: the fit's model with every fitted value
  ModelCheck check;
  std::vector<std::string> logs;  //!< their names
};
//! Validates the options (InputError naming the option or key), checks each log and fits the
//! keys of `o.fit` to them all.
ModelIdentifyOutput identify_model(const std::vector<Log>& logs, const std::vector<std::string>& names, const IdentifyOptions& o);
//! fit.json, model.toml, and per log its fitted simulation: trace.csv (one log) or trace-K.csv.
void write_identify_model(const ModelIdentifyOutput& r, const std::vector<Log>& logs, OutputDir& out);
//! identify_model and its files in `out` (a bad folder fails before the fit; nothing written
//! where the progress callback stopped the fit).
ModelIdentifyOutput identify(const std::vector<Log>& logs, const std::vector<std::string>& names, const IdentifyOptions& o,
                             const std::optional<std::filesystem::path>& out = {}, bool force = false);
//! Validates the options (InputError naming the option), checks the log (InputError naming it
//! with the reason it cannot identify the load) and fits.
IdentifyOutput identify_log(const Log& log, const std::string& log_name, const IdentifyOptions& o);
//! Writes fit.json and trace.csv into `out`, atomically.
void write_identify(const IdentifyOutput& r, const Log& log, const std::filesystem::path& out, bool force);
void write_identify(const IdentifyOutput& r, const Log& log, OutputDir& out);
//! `epclutch identify` as one call: opens the output folder `out` where given (a bad one fails
//! before the fit), fits (identify_log) and writes fit.json and trace.csv, unless the progress
//! callback stopped the fit (fit.stopped: nothing is written). What the CLI and Python call.
IdentifyOutput identify(const Log& log, const std::string& log_name, const IdentifyOptions& o,
                        const std::optional<std::filesystem::path>& out = {}, bool force = false);

//! A log from named columns (the Python module's numpy arrays): the columns of LOG.csv.
Log log_from_columns(const std::vector<std::string>& names, const std::vector<std::vector<double>>& columns,
                     const std::string& name);

}  // namespace epclutch::app
