# SPDX-License-Identifier: Apache-2.0
"""epclutch from Python: the electropneumatic clutch actuator of Langjord (2011).

The same library as the ``epclutch`` command line, one function per command (CONTRACT.md):

    import epclutch
    run = epclutch.simulate("scenarios/thesis-ch6-observer-dual-mode.toml", overrides=["reference.repeat=4"])
    run.trace["y_m"], run.metrics["mean_abs_position_error_m"]
    obs = epclutch.observe("out/truck/trace.csv", "full-order", overrides=["observer.theta0=[10,10]"])
    fit = epclutch.identify("out/alog/trace.csv", method="partitioned", partitions=8)
    epclutch.analyze("pre-prototype")["attraction_level"]
    res = epclutch.campaign("scenarios/campaigns/worn-cold-low-supply.toml", overrides=["runs=20"])

Traces are dicts of numpy arrays by column name (the columns of trace.csv), metrics and fits
are dicts (the keys of metrics.json and fit.json). Bad input raises ``InputError`` (a
ValueError) and numerical trouble ``SimulationFailure`` (a RuntimeError), with the CLI's
messages. Runs release the GIL: scenarios run in parallel in a ThreadPoolExecutor.
Plots: ``epclutch.plot``; the thesis's figures: ``python3 -m epclutch.figures OUT_DIR``.
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core
from .__main__ import scenarios_path as _scenarios_path
from ._core import InputError, Scenario, SimulationFailure

# scenarios by name (simulate("thesis-ch6-observer-dual-mode")): the installed package's own first
if _scenarios_path():
    os.environ["EPCLUTCH_SCENARIOS_PATH"] = _scenarios_path()
from .campaigns import CampaignResult, campaign
from .tuning import TuneResult, tune

__all__ = [
    "InputError", "SimulationFailure", "Scenario", "Run", "Estimator", "load_scenario", "parse_scenario", "simulate", "replay", "compare", "report",
    "observe", "identify", "analyze", "bound", "ecu_config", "load_curve", "flow_curves", "alpha_ratio_curve", "presets", "read_log",
    "read_csv", "campaign", "CampaignResult", "tune", "TuneResult", "Actuator", "Controller", "ModelWarning",
]

PathLike = Union[str, "os.PathLike[str]"]
LogLike = Union[PathLike, Mapping[str, Sequence[float]]]


@dataclass
class Run:
    """A finished run: the trace (column name -> array), the metrics (metrics.json) and what made it."""

    trace: dict[str, np.ndarray]
    metrics: dict[str, Any]
    scenario: Optional[Scenario] = None
    out: Optional[str] = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, column: str) -> np.ndarray:
        return self.trace[column]

    def __repr__(self) -> str:
        rows = len(next(iter(self.trace.values()))) if self.trace else 0
        head = ", ".join(f"{k}={self.metrics[k]:.4g}" for k in ("mean_abs_position_error_m", "floor_ratio")
                         if isinstance(self.metrics.get(k), float))
        name = self.scenario.file if self.scenario is not None and self.scenario.file else None
        return f"Run({name or 'run'}: {rows} rows x {len(self.trace)} columns{', ' + head if head else ''}{', out=' + repr(self.out) if self.out else ''})"


def _integer(name: str, value: Any) -> int:
    """An integer argument: 8 and 8.0 are taken, 8.5, True and "8" are refused (int() truncated 8.5 to 8)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float, np.floating)):
        raise InputError(f"{name}: {value!r}: must be an integer")
    if isinstance(value, (float, np.floating)) and not float(value).is_integer():
        raise InputError(f"{name}: {value!r}: must be an integer")
    return int(value)


def _overrides(overrides: Iterable[str]) -> list[str]:
    if isinstance(overrides, str):
        raise TypeError("overrides: a list of 'KEY=VALUE' strings, not one string")
    return [str(o) for o in overrides]


def load_scenario(path: PathLike, overrides: Iterable[str] = (), seed: Optional[int] = None) -> Scenario:
    """A scenario file with KEY=VALUE overrides (``--set``) and an optional seed (``--seed``)."""
    return Scenario.load(os.fspath(path), _overrides(overrides), seed)


def parse_scenario(text: str, file: str = "<string>", overrides: Iterable[str] = (), seed: Optional[int] = None) -> Scenario:
    """A scenario from TOML text."""
    return Scenario.parse(text, file, _overrides(overrides), seed)


def simulate(scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), seed: Optional[int] = None,
             out: Optional[PathLike] = None, force: bool = False, progress: Optional[Callable[[float], Any]] = None,
             controller: Optional[Callable[[dict], Any]] = None) -> Run:
    """``epclutch simulate``: runs a scenario (a Scenario or a file); with ``out`` writes the CLI's files.

    ``progress(fraction)`` is called as the run goes (at most 10 times a second, and with 1.0 at
    the end); an exception it raises stops the run. ``controller(measurement)`` replaces the
    scenario's controller by a Python one: called every sample with the measurement (``t_s``,
    ``y_m``, ``ref_m`` and ``p_a_pa`` where the scenario has them), it returns the valve command,
    ``u`` in {-1, 0, 1} or the duties ``(supply, exhaust)``. It is a controller kind the loop of
    simulate runs: the scenario's plant, valves, sensors and faults, its estimator
    (``measurement["estimate"]`` is the estimate at t_k: ``y_m``, ``v_m_s``, ``p_a_pa``, ...; its
    columns ``y_hat_m``, ``p_a_hat_pa``, ... are in the trace), its supervision, the trace's
    columns (``mode`` 7 while a valve is commanded) and the metrics of simulate.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides, seed)
    elif list(overrides) or seed is not None:
        raise TypeError("overrides and seed apply when the scenario is given as a file; load_scenario(...) takes them")
    if controller is not None:
        if out is not None:
            raise TypeError("out: a run with a Python controller is not written; save its trace yourself")
        return _simulate_with(scenario, controller, progress)
    r = _core.simulate(scenario, None if out is None else os.fspath(out), force, progress)
    for w in r["warnings"]:
        warnings.warn(w, RuntimeWarning, stacklevel=2)
    return Run(trace=r["trace"], metrics=r["metrics"], scenario=scenario,
               out=None if out is None else os.fspath(out), extra={"wall_time_s": r["wall_time_s"], "warnings": r["warnings"]})


def _command(u: Any) -> tuple[float, float]:
    """A controller's answer as duties: u in {-1, 0, 1} (supply, hold, exhaust) or (supply, exhaust)."""
    if isinstance(u, (tuple, list, np.ndarray)) and len(u) == 2:
        return float(u[0]), float(u[1])
    if isinstance(u, (int, float, np.integer, np.floating)) and not isinstance(u, bool) and u in (-1, 0, 1):
        return (1.0, 0.0) if u > 0 else ((0.0, 1.0) if u < 0 else (0.0, 0.0))
    raise InputError(f"controller: returned {u!r}: expected u in -1, 0, 1 or the duties (supply, exhaust)")


class Actuator:
    """The simulated actuator of a scenario, sample by sample, for a controller of one's own.

        act = epclutch.Actuator("scenarios/thesis-ch6-observer-dual-mode.toml")
        while act.sample < act.samples:
            m = act.sense()                      # {"t_s", "y_m", "ref_m", "p_a_pa" where sensed}
            act.actuate(1 if m["y_m"] < m["ref_m"] else -1)

    ``sense()`` is the noisy sampled measurement at t_k (the scenario's sensors); ``actuate(u)``
    sends u in {-1, 0, 1} or the duties (supply, exhaust) to the valves at t_k (their delays
    apply) and integrates the plant to t_{k+1}. ``state`` is the true state (y, v, p_A, p_B, z);
    ``reset(seed)`` starts again. The plant, valves and sensors are exactly simulate's: the
    commands of a simulate run give its trace bit for bit. Faults are not injected.
    """

    def __init__(self, scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), seed: Optional[int] = None):
        if not isinstance(scenario, Scenario):
            scenario = load_scenario(scenario, overrides, seed)
        self.scenario = scenario
        self._a = _core.Actuator(scenario)

    def sense(self) -> dict[str, float]:
        return self._a.sense()

    def actuate(self, command: Any) -> None:
        self._a.actuate(*_command(command))

    def reset(self, seed: Optional[int] = None) -> None:
        self._a.reset(self.scenario.seed if seed is None else _integer("seed", seed))

    state = property(lambda self: self._a.state, doc="the true state: y_m, v_m_s, p_a_pa, p_b_pa, z")
    t = property(lambda self: self._a.t, doc="the time of the current sample [s]")
    sample = property(lambda self: self._a.sample, doc="the current sample's index")
    samples = property(lambda self: self._a.samples, doc="the index of the scenario's last sample")
    period = property(lambda self: self._a.period, doc="the sample period [s]")

    def __repr__(self) -> str:
        return f"Actuator({self.scenario.file or 'scenario'}: t = {self.t:.3f} s of {self.samples * self.period:.3f} s)"


class Estimator:
    """The scenario's estimator (its ``[observer]``: an observer, a Kalman filter, the sensors with
    the velocity filter, or the true state), sample by sample, for a controller of one's own or a
    log of one's own; the very types the loop of ``simulate`` runs.

        est = epclutch.Estimator("scenarios/epclutch-predictive-ekf.toml")
        e = est.estimate(m)     # at t_k: y_m, v_m_s, x3, p_a_pa, p_b_pa, z (theta, d_n_s_m when adapted)
        est.update(m, u)        # with sample k and the command decided at it: to t_k+1

    ``m`` is a measurement as ``Actuator.sense()`` gives it (``t_s``, ``y_m``, ``p_a_pa`` where
    sensed); ``truth`` (``Actuator.state``) is what the true-state kind returns. ``columns`` and
    ``record()`` are its trace columns and their values now.
    """

    def __init__(self, scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), seed: Optional[int] = None):
        if not isinstance(scenario, Scenario):
            scenario = load_scenario(scenario, overrides, seed)
        self.scenario = scenario
        self._e = _core.Estimator(scenario)

    def estimate(self, measurement: Mapping[str, float], truth: Optional[Mapping[str, float]] = None) -> dict[str, Any]:
        return self._e.estimate(measurement["t_s"], measurement["y_m"], measurement.get("p_a_pa"), None if truth is None else dict(truth))

    def update(self, measurement: Mapping[str, float], command: Any) -> None:
        self._e.update(measurement["t_s"], measurement["y_m"], measurement.get("p_a_pa"), *_command(command))

    columns = property(lambda self: self._e.columns, doc="the estimator's trace columns")

    def record(self) -> list[float]:
        return self._e.record()


class Controller:
    """The scenario's controller (its ``[controller]``: dual-mode, predictive, the production PD, ...),
    sample by sample, on an estimate of one's own or the toolkit's; the very types the loop of
    ``simulate`` runs.

        est, ctl = epclutch.Estimator(path), epclutch.Controller(path)
        e = est.estimate(m)
        d = ctl.decide(m["t_s"], m["ref_m"], e, y_m=m["y_m"])   # {"u_supply", "u_exhaust", "mode", "u"}
        est.update(m, (d["u_supply"], d["u_exhaust"]))

    ``estimate`` is a dict as ``Estimator.estimate`` gives it: ``y_m``, and for a controller that
    decides on the state (``uses_state``) ``v_m_s``, ``x3``, ``p_a_pa``, ``p_b_pa``, ``z``; ``theta``
    with ``d_n_s_m`` where a load is adapted. ``y_m`` (the measured position) defaults to the
    estimate's; ``preview`` is r(t + i T_s) for i = 0, 1, ... where known. ``u`` is there for a
    switched law (``switched_input``). The controller keeps its own state (hysteresis, plans):
    call it once per sample, in order.
    """

    def __init__(self, scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), seed: Optional[int] = None):
        if not isinstance(scenario, Scenario):
            scenario = load_scenario(scenario, overrides, seed)
        self.scenario = scenario
        self._c = _core.Controller(scenario)

    def decide(self, t_s: float, ref_m: float, estimate: Mapping[str, Any], y_m: Optional[float] = None,
               preview: Optional[Iterable[float]] = None) -> dict[str, Any]:
        return self._c.decide(float(t_s), float(ref_m), dict(estimate), None if y_m is None else float(y_m),
                              None if preview is None else [float(r) for r in preview])

    switched_input = property(lambda self: self._c.switched_input, doc="whether its command is u in {-1, 0, 1}")
    uses_state = property(lambda self: self._c.uses_state, doc="whether it decides on the state estimate")

    def __repr__(self) -> str:
        return f"Controller({self.scenario.controller_kind})"


def _simulate_with(scenario: Scenario, controller: Callable[[dict], Any], progress: Optional[Callable[[float], Any]]) -> Run:
    r = _core.simulate_with(scenario, lambda m: _command(controller(m)), progress)
    for w in r["warnings"]:
        warnings.warn(w, RuntimeWarning, stacklevel=3)
    return Run(trace=r["trace"], metrics=r["metrics"], scenario=scenario,
               extra={"controller": getattr(controller, "__name__", "python"), "wall_time_s": r["wall_time_s"], "warnings": r["warnings"]})


def replay(commands: PathLike, plant: str, overrides: Iterable[str] = (), seed: Optional[int] = None,
           out: Optional[PathLike] = None, force: bool = False) -> Run:
    """``epclutch replay``: recorded valve commands open loop through a plant preset or a scenario's plant."""
    s = Scenario.replay(os.fspath(commands), str(plant), _overrides(overrides), seed)
    return simulate(s, out=out, force=force)


def _log(log: LogLike):
    if isinstance(log, (str, os.PathLike)):
        return os.fspath(log)
    return {str(k): np.asarray(v, dtype=float) for k, v in dict(log).items()}


def observe(log: LogLike, observer: str, overrides: Iterable[str] = (), window: Optional[tuple[float, float]] = None,
            out: Optional[PathLike] = None, force: bool = False, plant: Optional[PathLike] = None, map: Any = None,
            scale: Any = None, offset: Any = None, gauge: Any = None) -> Run:
    """``epclutch observe``: an observer of Chapter 5 over a log (a path, or a dict of arrays with the LOG.csv columns).

    ``plant``: the actuator whose plant is the observer's model, a plant preset or a scenario file
    (``--plant``); ``overrides`` take observer.KEY, plant.KEY and valves.KEY. The resolved model is
    in ``run.extra["model_toml"]`` (model.toml in ``out``). ``map``, ``scale``, ``offset`` and
    ``gauge`` as in ``read_log``.
    """
    t0, t1 = (-1e300, 1e300) if window is None else (float(window[0]), float(window[1]))
    if not t0 < t1:
        raise InputError(f"--window: {window}: expected T0,T1 with T0 < T1")
    r = _core.observe(_log(log), observer, _overrides(overrides), t0, t1, None if out is None else os.fspath(out), force,
                      "" if plant is None else os.fspath(plant), _log_options(map, scale, offset, gauge))
    return Run(trace=r["trace"], metrics=r["metrics"], out=None if out is None else os.fspath(out),
               extra={"observer_toml": r["observer_toml"], "model_toml": r["model_toml"]})


class ModelWarning(UserWarning):
    """The residuals of a fit say its model does not explain the log (fit.json's ``warning``)."""


def identify(log: Union[LogLike, Sequence[LogLike]], method: str = "ballistic", partitions: int = 0, basis: str = "",
             plant: PathLike = "thesis-appendix-a", sets: Iterable[str] = (), theta0: Sequence[float] = (), lower: Sequence[float] = (),
             upper: Sequence[float] = (), pressure_weight: float = 0.0, step: float = 1e-4, single_stage: bool = False,
             fit_offset: bool = False, out: Optional[PathLike] = None, force: bool = False, map: Any = None, scale: Any = None,
             offset: Any = None, gauge: Any = None,
             progress: Optional[Callable[[int, float], Any]] = None, fit: Sequence[str] = (),
             bounds: Optional[Mapping[str, Sequence[float]]] = None, sensor_noise: float = 0.0, bootstrap: int = 0,
             profile: Sequence[str] = ()) -> dict[str, Any]:
    """``epclutch identify``: fits the load weights theta to a log (Appendix A), or with ``fit``
    any of the model's keys (``["theta", "plant.coulomb_friction_n", "valves.supply_delay_s", ...]``,
    docs/identification.md) to one log or a list of logs, ``bounds`` a dict of key -> (low, high),
    ``bootstrap`` N resamples of the block bootstrap, ``profile`` one or two fitted keys whose cost
    profile is computed (``"profiles"``: each key's values, costs, threshold and interval). Each
    parameter of the result says whose 95 % interval it gives (``interval_from``) and
    ``intervals_why`` why.

    ``plant`` is a plant preset or a scenario file (its [plant] and [valves]). Returns fit.json as
    a dict, plus the fitted simulation as arrays under ``"trace"`` (t_s, y_meas_m, y_sim_m,
    p_a_sim_pa, p_a_est_pa, p_a_meas_pa where the log has it; with ``fit``: ``"traces"``, one per
    log) and the fit's model (model.toml) under ``"model_toml"``. ``map``, ``scale``, ``offset``
    and ``gauge`` as in ``read_log``. ``progress(iteration, cost)`` is called after every accepted iterate of the
    solver; an exception raised there stops the fit at once, is raised again, and nothing is
    written. Where the residuals say the model does not explain the log (over 1.1 times the
    sensor noise and autocorrelated), a ModelWarning says so and names the keys to add.
    """
    several = isinstance(log, (list, tuple))
    if fit or several:
        if isinstance(fit, str):
            raise TypeError("fit: a list of keys, not one string")
        if any(x for x in (theta0, lower, upper)) or pressure_weight or single_stage or method != "ballistic" or partitions or basis:
            raise _core.InputError("fit: theta0, lower, upper, pressure_weight, single_stage, method, partitions and basis apply to the "
                                   "load fit without fit (with fit: sets=['plant.theta=[...]'] for the start, bounds for the box)")
        box = [f"{k}={float(v[0])!r}:{float(v[1])!r}" for k, v in (bounds or {}).items()]
        if isinstance(profile, str):
            raise TypeError("profile: a list of keys, not one string")
        r = _core.identify_model([_log(x) for x in (log if several else [log])], [str(k) for k in (fit or ["theta"])], box, os.fspath(plant),
                                 _overrides(sets), float(step), bool(fit_offset), float(sensor_noise), None if out is None else os.fspath(out),
                                 force, _log_options(map, scale, offset, gauge), progress, _integer("bootstrap", bootstrap),
                                 [str(k) for k in profile])
        result = r["fit"]
        result["model_toml"] = r["model_toml"]
        result["traces"] = r["traces"]
        result["profiles"] = r["profiles"]
    else:
        if bootstrap or profile:
            raise _core.InputError("bootstrap and profile apply to a fit of keys: give fit=[...]")
        r = _core.identify(_log(log), method, _integer("partitions", partitions), basis, os.fspath(plant), _overrides(sets),
                           [float(x) for x in theta0], [float(x) for x in lower], [float(x) for x in upper], float(pressure_weight),
                           float(step), bool(single_stage), bool(fit_offset), None if out is None else os.fspath(out), force,
                           _log_options(map, scale, offset, gauge), progress, float(sensor_noise))
        result = r.pop("fit")
        result["model_toml"] = r.pop("model_toml")
        result["trace"] = r
    if result.get("warning"):
        warnings.warn(result["warning"], ModelWarning, stacklevel=2)
    return result


def analyze(what: Union[str, Scenario, PathLike], overrides: Iterable[str] = ()) -> dict[str, Any]:
    """``epclutch analyze --json``: epsilon, the alpha2/lambda2 bound and the M_l bound of Chapter 4.

    ``what``: a controller preset name (``--preset``), or a scenario (a Scenario or a file) whose
    switched controller is analysed with its own gains and model.
    """
    if isinstance(what, Scenario):
        return _core.analyze_scenario(what)
    text = os.fspath(what)
    if text.endswith(".toml") or os.path.exists(text):
        return _core.analyze_scenario(load_scenario(text, overrides))
    return _core.analyze(text)


def bound(scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), plant: Optional[PathLike] = None) -> dict[str, Any]:
    """``epclutch bound --json``: the physical floor of tracking for a scenario.

    ``plant``: another actuator, a plant preset or a scenario file whose [plant] and [valves]
    replace the scenario's (``--plant``); plant.KEY and valves.KEY overrides apply to it.
    """
    if plant is not None:
        if isinstance(scenario, Scenario):
            raise InputError("--plant: give the scenario as a file to run it on another actuator")
        scenario = _core.load_scenario_on_actuator(os.fspath(scenario), os.fspath(plant), _overrides(overrides))
    elif not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    return _core.bound(scenario)


def ecu_config(scenario: Union[Scenario, PathLike], overrides: Iterable[str] = (), format: str = "cpp",
               namespace: str = "ecu_params", out: Optional[PathLike] = None) -> str:
    """``epclutch ecu-config``: the scenario's ECU configuration (estimator, controller, models,
    delays, limits, fault monitor) as a C++ header of constexpr structures, or as JSON
    (``format="json"``); the text, also written to ``out`` where given (docs/ecu.md)."""
    if format not in ("cpp", "json"):
        raise InputError(f"format: '{format}' is not cpp or json")
    if not namespace.isidentifier() or not namespace.isascii():
        raise InputError(f"namespace: '{namespace}' is not a C++ identifier")
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    text = _core.ecu_config(scenario, format, namespace)
    if out is not None:
        import tempfile
        folder, name = os.path.split(os.path.abspath(os.fspath(out)))
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.tmp.", dir=folder)  # a name of its own per call
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, out)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
    return text


def load_curve(basis: str, theta: Optional[Sequence[float]] = None, start: float = 0.0, stop: float = 0.025,
               step: float = 1e-4, knots: Optional[Sequence[float]] = None, table: Optional[PathLike] = None) -> dict[str, Any]:
    """``epclutch load-curve``: y_m, phi_1..phi_n, f_l_N of a basis on a grid (other knots [m]
    optional); ``table``: a release-force CSV (y_m,f_n) whose fit gives the weights, its fit in
    ``"note"``."""
    return _core.load_curve(basis, [] if theta is None else [float(x) for x in theta], start, stop, step,
                            [] if knots is None else [float(x) for x in knots], "" if table is None else os.fspath(table))


def flow_curves(plant: str, pressures: Sequence[float]) -> dict[str, np.ndarray]:
    """The flows of Figure 3.1: w_v(p, u = 1), w_v(p, u = -1) (3.18) and w_r(p) (3.21) [kg/s] on a pressure grid [Pa]."""
    return _core.flow_curves(plant, [float(p) for p in pressures])


def alpha_ratio_curve(preset: str, x1: Sequence[float], x1s: float) -> np.ndarray:
    """The right-hand side of (4.32) over x1 [m] at one x1* [m] for a controller preset's model (Figure 4.1)."""
    return _core.alpha_ratio_curve(preset, [float(x) for x in x1], float(x1s))


def presets() -> list[dict[str, str]]:
    """``epclutch presets``: kind, name and thesis source of every preset."""
    return _core.presets()


def _mapping(value: Any, what: str) -> list[str]:
    """--map / --scale / --offset values from a dict ({"t_s": "time"}), a "a=b,c=d" string or a list of them.

    A dict's names are taken as they are: quoted for the option's parser, so that commas, equals
    signs and quotes in a log's signal names need nothing from the caller."""
    if value is None:
        return []
    if isinstance(value, dict):
        out = []
        for k, v in value.items():
            if what == "map":
                if not isinstance(v, str):
                    raise InputError(f"--map: {k}: the log's column is named by a string, not {v!r}")
                out.append(f'{k}="{v.replace(chr(34), chr(34) * 2)}"')
            else:
                out.append(f"{k}={float(v)!r}")
        return out
    if isinstance(value, str):
        return [value]
    try:
        return [str(v) for v in value]
    except TypeError:
        raise InputError(f"--{what}: {value!r}: expected a dict, a 'NAME=VALUE,...' string or a list of them") from None


def _log_options(map: Any, scale: Any, offset: Any = None, gauge: Any = None) -> list[list[str]]:
    """How a log's columns become LOG.csv's (read_log): --map, --scale, --offset, --gauge."""
    if isinstance(gauge, str):
        gauges = [gauge]
    else:
        gauges = [str(g) for g in (gauge or ())]
    return [_mapping(map, "map"), _mapping(scale, "scale"), _mapping(offset, "offset"), gauges]


def read_log(path: PathLike, map: Any = None, scale: Any = None, offset: Any = None, gauge: Any = None) -> dict[str, np.ndarray]:
    """A log (LOG.csv, a simulate trace, or a .mat file) as arrays, validated as observe and identify read it.

    ``map`` names the log's column of each LOG.csv column (``{"t_s": "time", "y_m": "Pos,filtered"}``,
    as ``--map``; a dict's names are taken as they are, commas and quotes included); ``scale``
    multiplies columns (``{"y_m": 1e-3}``, as ``--scale``); ``offset`` adds to them after that, in
    SI (``{"p_a_pa": -2e3}``); ``gauge`` names the pressures measured above the atmosphere
    (``["p_a_pa"]``: 101 325 Pa added). Signals no LOG.csv column uses are skipped whatever their
    unit or type; those that could not have been used are named in a UserWarning.
    """
    return _core.read_log(os.fspath(path), _log_options(map, scale, offset, gauge))


def compare(*runs: PathLike) -> dict[str, Any]:
    """``epclutch compare --json`` of run folders: ``runs`` (with the thesis experiment each is,
    unchanged), ``metrics`` (per metric the values, and the thesis's figures where they exist),
    ``scenario_differences``; the printed table under ``"text"``."""
    if len(runs) == 1 and not isinstance(runs[0], (str, os.PathLike)):
        runs = tuple(runs[0])
    return _core.compare([os.fspath(r) for r in runs])


def report(runs: Iterable[PathLike], out: PathLike, force: bool = False, points: int = 6000) -> str:
    """``epclutch report``: one self-contained HTML page of the run folders (plots overlaid, metrics,
    scenario differences). Returns the file's path."""
    _core.report([os.fspath(r) for r in runs], os.fspath(out), bool(force), _integer("points", points))
    return os.fspath(out)


def read_csv(path: PathLike) -> dict[str, np.ndarray]:
    """Any CSV of the project (trace.csv, ...) as a dict of arrays."""
    return _core.read_csv(os.fspath(path))
