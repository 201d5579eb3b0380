# SPDX-License-Identifier: Apache-2.0
"""Figures of a run, readable at a glance: mm and kPa on the axes, legends, and beside the whole
run a zoom on one clutch sequence.

    python3 -m epclutch.plot RUN_DIR      # writes position.png, pressure.png, valves.png,
                                          # parameters.png, load.png (those that apply) into RUN_DIR
    python3 -m epclutch.plot RUN_A RUN_B --out DIR [--format svg]   # the runs overlaid
    python3 -m epclutch.plot RUN --out figs.pdf                     # every figure, a page each
    python3 -m epclutch.plot CAMPAIGN_DIR   # campaign.png, sensitivity-CONF.png
    python3 -m epclutch.plot TUNE_DIR       # convergence.png, parameters.png, pareto.png

From Python, every function takes a run (a run folder, an ``epclutch.Run`` or a trace: a dict of
arrays), or a list of runs to overlay, and ``ax=`` to draw into an axis of one's own; it returns
the matplotlib Figure. Every plotted truth (the plant's theta, D, load, tolerance band) comes from
the run's resolved scenario; titles name the run with its headline metrics; long runs are drawn as
min/max envelopes.
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import pathlib
import re
import sys
import tomllib
from typing import Any, Mapping, Optional, Sequence

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import _core  # noqa: E402

SIZE = (11.0, 6.0)   # inches; at DPI: 1100 x 600 pixels
DPI = 100
SEQUENCE_S = 2.5     # the benchmark clutch sequence (CONTRACT.md)
ENGAGE_ZONE_M = tuple(_core.METRICS_DEFAULTS["engage_zone_m"])  # the [metrics] defaults, from the C++ side
TOL_ENGAGE_M, TOL_OTHER_M = _core.METRICS_DEFAULTS["tolerance_engage_m"], _core.METRICS_DEFAULTS["tolerance_other_m"]

Trace = Mapping[str, np.ndarray]

#: The most points a line is drawn with: longer series are drawn as their min/max envelope.
MAX_POINTS = 4000
FORMATS = ("png", "svg", "pdf")


class RunData:
    """What a figure needs of a run: its name, trace, resolved scenario (TOML tables) and metrics."""

    def __init__(self, name: str, trace: Trace, scenario: Optional[Mapping[str, Any]] = None,
                 metrics: Optional[Mapping[str, Any]] = None, plant_is_truth: bool = True):
        self.name, self.trace = name, trace
        self.scenario = dict(scenario or {})
        self.metrics = dict(metrics or {})
        #: the [plant] is the simulated plant (a simulate run), not an observer's or a fit's model
        self.plant_is_truth = plant_is_truth and bool(self.scenario.get("plant"))

    @property
    def plant(self) -> dict[str, Any]:
        """The run's resolved [plant] (an observe folder: its model's), {} when unknown."""
        return dict(self.scenario.get("plant", {}))

    def headline(self) -> str:
        m, out = self.metrics, []
        if isinstance(m.get("mean_abs_position_error_m"), (int, float)):
            out.append(f"mean |y - ref| {1e3 * m['mean_abs_position_error_m']:.3f} mm")
        if isinstance(m.get("floor_ratio"), (int, float)):
            out.append(f"floor ratio {m['floor_ratio']:.2f}")
        if isinstance(m.get("mean_abs_pressure_error_pa"), (int, float)):
            out.append(f"mean |p_A error| {1e-3 * m['mean_abs_pressure_error_pa']:.2f} kPa")
        if isinstance(m.get("position_rms_m"), (int, float)):
            out.append(f"fit rms {1e3 * m['position_rms_m']:.3f} mm")
        if isinstance(m.get("valve_openings"), (int, float)):
            out.append(f"{m['valve_openings']:.0f} valve openings")
        return ", ".join(out)


def _toml(path: pathlib.Path) -> dict[str, Any]:
    return tomllib.loads(path.read_text()) if path.exists() else {}


def _json(path: pathlib.Path) -> dict[str, Any]:
    return json.loads(path.read_text()) if path.exists() else {}


def run_data(run: Any, name: Optional[str] = None) -> RunData:
    """A RunData of a run folder (trace.csv with scenario.toml, metrics.json or fit.json, model.toml),
    an ``epclutch.Run`` (its scenario and metrics) or a bare trace (dict of arrays)."""
    from . import read_csv

    if isinstance(run, RunData):
        return run
    if isinstance(run, (str, os.PathLike)):
        d = pathlib.Path(run)
        sc, truth = _toml(d / "scenario.toml"), True
        if not sc:  # observe / identify: the model they used, not the plant that made the log
            sc, truth = _toml(d / "model.toml"), False
            if not sc.get("plant") and "model" in _toml(d / "observer.toml").get("observer", {}):
                sc = {"plant": _toml(d / "observer.toml")["observer"]["model"]}
        metrics = _json(d / "metrics.json") or _json(d / "fit.json")
        return RunData(name or d.resolve().name, read_csv(d / "trace.csv"), sc, metrics, truth)
    trace = run.trace if hasattr(run, "trace") else run
    sc: dict[str, Any] = {}
    scenario = getattr(run, "scenario", None)
    if scenario is not None:
        sc = tomllib.loads(scenario.to_toml())
        name = name or (pathlib.Path(scenario.file).stem if scenario.file else None)
    return RunData(name or "run", trace, sc, getattr(run, "metrics", None))


def _runs(run: Any, labels: Optional[Sequence[str]] = None) -> list[RunData]:
    """One run or several (a list or tuple of runs), named by ``labels`` where given; runs of the
    same name (two runs of one scenario) are told apart by their number."""
    runs = [run_data(r) for r in run] if isinstance(run, (list, tuple)) else [run_data(run)]
    if labels is not None:
        if isinstance(labels, str):
            labels = [labels]
        if len(labels) != len(runs):
            raise ValueError(f"labels: {len(labels)} for {len(runs)} run{'s' if len(runs) != 1 else ''}")
        runs = [copy.copy(r) for r in runs]
        for r, label in zip(runs, labels):
            r.name = str(label)
    else:
        names = [r.name for r in runs]
        if len(set(names)) < len(names):
            runs = [copy.copy(r) for r in runs]
            for k, r in enumerate(runs):
                if names.count(r.name) > 1:
                    r.name = f"{r.name} ({k + 1})"
    return runs


def _trace(run: Any) -> Trace:
    return run_data(run).trace


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """The series to draw: itself up to ``max_points``, else per bucket of rows its first, smallest,
    largest and last sample in time order (the min/max envelope: every extreme stays visible)."""
    t, y = np.asarray(t), np.asarray(y)
    n = len(t)
    if n <= max_points or max_points < 8:
        return t, y
    buckets = max_points // 4
    edges = np.linspace(0, n, buckets + 1).astype(int)
    keep = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        if hi <= lo:
            continue
        seg = y[lo:hi]
        a, b = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        keep.extend(sorted({lo, a, b, hi - 1}))
    keep = np.asarray(keep)
    return t[keep], y[keep]


def _line(ax, t, y, *args, step: bool = False, **kw):
    tt, yy = envelope(t, y)
    if step and len(tt) == len(t):
        return ax.step(tt, yy, *args, where="post", **kw)
    return ax.plot(tt, yy, *args, **kw)


def reference_period(r: "RunData") -> float:
    """The length of one cycle of the run's reference: a steps or csv reference's ``length_s``, the
    clutch sequence's 2.5 s; SEQUENCE_S where the run does not say (a log)."""
    ref = r.scenario.get("reference", {}) if isinstance(r.scenario, dict) else {}
    length = ref.get("length_s")
    if isinstance(length, (int, float)) and length > 0:
        return float(length)
    return SEQUENCE_S


def zoom_window(t: np.ndarray, length: float = SEQUENCE_S) -> tuple[float, float]:
    """The last whole clutch sequence of the run (the first one if the run is shorter than two)."""
    end = float(t[-1])
    if end < 2 * length:
        return float(t[0]), min(end, float(t[0]) + length)
    start = np.floor(end / length) * length - length
    return float(start), float(start + length)


def _title(title: str, runs: Sequence[RunData]) -> str:
    if len(runs) == 1:
        h = runs[0].headline()
        return f"{title}: {runs[0].name}" + (f" ({h})" if h else "")
    return f"{title}: " + " vs ".join(r.name for r in runs)


def _panels(title: str, rows: int = 1, zoom: bool = True, ax=None):
    """The figure and its axes [row][col]: with `ax` given, that one axis (no zoom panel)."""
    if ax is not None:
        return ax.figure, np.array([[ax]]), False
    cols = 2 if zoom else 1
    fig, axes = plt.subplots(rows, cols, figsize=SIZE, dpi=DPI, squeeze=False,
                             gridspec_kw={"width_ratios": [2, 1]} if zoom else None)
    fig.suptitle(title, fontsize=11)
    return fig, axes, zoom


def _zoomed(ax, t, window):
    ax.set_xlim(*window)
    ax.set_title(f"zoom: {window[0]:.1f}-{window[1]:.1f} s", fontsize=9)


#: The legends' font size (points); every plot function takes ``legend_size`` for one figure.
LEGEND_SIZE = 7.0


def _legend(ax, size: Optional[float] = None):
    """Above the axis, beside the others: never on the data."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=min(4, len(handles)),
                  fontsize=LEGEND_SIZE if size is None else size, frameon=False, borderaxespad=0.0)


def tolerance_band(ref: np.ndarray, zone=ENGAGE_ZONE_M, tol_engage=TOL_ENGAGE_M, tol_other=TOL_OTHER_M) -> np.ndarray:
    """The requirement's tolerance around the reference (2.2.1): tighter in the engagement zone.

    The rule is the metrics' own (``sim::MetricsSettings::tolerance``)."""
    return _core.tolerance_band(np.asarray(ref, dtype=float), tuple(zone), tol_engage, tol_other)


def _band(r: RunData, settings: Optional[Mapping[str, Any]]):
    s = settings if settings is not None else r.scenario.get("metrics", {})
    return (s.get("engage_zone_m", ENGAGE_ZONE_M), s.get("tolerance_engage_m", TOL_ENGAGE_M), s.get("tolerance_other_m", TOL_OTHER_M))


def _colour(k: int, runs: Sequence[RunData], default: str) -> str:
    return default if len(runs) == 1 else f"C{k}"


def position(run: Any, settings: Optional[Mapping[str, Any]] = None, title: str = "Position", ax=None,
             labels: Optional[Sequence[str]] = None, legend_size: Optional[float] = None) -> plt.Figure:
    """Position (true, measured, estimated, fitted where present) with the reference and the
    tolerance band of the run's own [metrics]; below, the error (an identify folder: the fit's
    residual). Several runs are overlaid; with ``ax`` the whole run is drawn into that axis."""
    runs = _runs(run, labels)
    fig, axes, zoom = _panels(_title(title, runs), rows=1 if ax is not None else 2, ax=ax)
    t0 = runs[0].trace["t_s"]
    window = zoom_window(t0, reference_period(runs[0]))
    for col in range(axes.shape[1]):
        a = axes[0][col]
        ae = axes[1][col] if axes.shape[0] > 1 else None
        for k, r in enumerate(runs):
            tr, t = r.trace, r.trace["t_s"]
            tag = "" if len(runs) == 1 else f"{r.name}: "
            if "ref_m" in tr:
                zone, te, to = _band(r, settings)
                tol = tolerance_band(tr["ref_m"], zone, te, to)
                if k == 0:
                    a.fill_between(t, 1e3 * (tr["ref_m"] - tol), 1e3 * (tr["ref_m"] + tol), color="0.87", step="post", label="tolerance (2.2.1)")
                    _line(a, t, 1e3 * tr["ref_m"], color="0.4", lw=1.0, step=True, label="reference")
            if "y_meas_m" in tr:
                _line(a, t, 1e3 * tr["y_meas_m"], color=_colour(k, runs, "tab:gray"), lw=0.5, alpha=0.5, label=tag + "measured")
            if "y_m" in tr:
                _line(a, t, 1e3 * tr["y_m"], color=_colour(k, runs, "tab:blue"), lw=1.0, label=tag + "position y")
            if "y_hat_m" in tr:
                _line(a, t, 1e3 * tr["y_hat_m"], "--", color=_colour(k, runs, "tab:orange"), lw=0.8, label=tag + "estimate")
            if "y_sim_m" in tr:
                _line(a, t, 1e3 * tr["y_sim_m"], "--", color=_colour(k, runs, "tab:red"), lw=1.0, label=tag + "fitted simulation")
            if ae is not None:
                if "ref_m" in tr and "y_m" in tr:
                    zone, te, to = _band(r, settings)
                    tol = tolerance_band(tr["ref_m"], zone, te, to)
                    _line(ae, t, 1e3 * (tr["y_m"] - tr["ref_m"]), color=_colour(k, runs, "tab:blue"), lw=0.8, label=tag + "y - ref")
                    if k == 0:
                        _line(ae, t, 1e3 * tol, color="0.3", ls="--", lw=0.8, step=True, label="tolerance")
                        _line(ae, t, -1e3 * tol, color="0.3", ls="--", lw=0.8, step=True)
                    ae.set_ylim(-3, 3)
                    ae.set_ylabel("error [mm]")
                elif "y_sim_m" in tr and "y_meas_m" in tr:
                    _line(ae, t, 1e3 * (tr["y_meas_m"] - tr["y_sim_m"]), color=_colour(k, runs, "tab:red"), lw=0.6,
                          label=tag + "measured - fitted")
                    ae.set_ylabel("fit residual [mm]")
                ae.set_xlabel("time [s]")
        a.set_ylabel("position [mm]")
        if ae is None:
            a.set_xlabel("time [s]")
        if zoom and col == 1:
            _zoomed(a, t0, window)
            if ae is not None:
                ae.set_xlim(*window)
        else:
            _legend(a, legend_size)
            if ae is not None:
                _legend(ae, legend_size)
    if ax is None:
        fig.tight_layout()
    return fig


def pressure(run: Any, title: str = "Pressure in chamber A", ax=None, labels: Optional[Sequence[str]] = None,
             legend_size: Optional[float] = None) -> plt.Figure:
    """p_A (true, measured, estimated, fitted, (A.26) where present) in kPa; runs overlaid."""
    runs = _runs(run, labels)
    fig, axes, zoom = _panels(_title(title, runs), ax=ax)
    t0 = runs[0].trace["t_s"]
    window = zoom_window(t0, reference_period(runs[0]))
    series = (("p_a_meas_pa", "measured", "tab:gray", "-", 0.5), ("p_a_pa", "p_A", "tab:blue", "-", 1.0),
              ("p_a_hat_pa", "estimate", "tab:orange", "--", 0.9), ("p_a_sim_pa", "fitted simulation", "tab:red", "--", 0.9),
              ("p_a_est_pa", "(A.26) estimate", "tab:purple", ":", 0.9), ("p_b_pa", "p_B", "tab:green", "-", 0.6))
    for col in range(axes.shape[1]):
        a = axes[0][col]
        for k, r in enumerate(runs):
            tag = "" if len(runs) == 1 else f"{r.name}: "
            for key, label, colour, ls, lw in series:
                if key in r.trace:
                    _line(a, r.trace["t_s"], 1e-3 * r.trace[key], ls, color=_colour(k, runs, colour), lw=lw,
                          alpha=0.6 if key == "p_a_meas_pa" else 1.0, label=tag + label)
        a.set_ylabel("pressure [kPa]")
        a.set_xlabel("time [s]")
        if zoom and col == 1:
            _zoomed(a, t0, window)
        else:
            _legend(a, legend_size)
    if ax is None:
        fig.tight_layout()
    return fig


MODES = dict(sorted(_core.MODE_NAMES.items()))  # every controller kind's mode codes, as the C++ kinds declare them


def mode_names(runs) -> dict:
    """The codes of the runs' mode column with their names: their metrics.json "modes", else every kind's."""
    names = {}
    for r in runs:
        names.update({int(code): name for code, name in ((r.metrics or {}).get("modes") or {}).items()})
    return dict(sorted(names.items())) if names else MODES


def valves(run: Any, title: str = "Valve input and controller mode", ax=None, labels: Optional[Sequence[str]] = None,
           legend_size: Optional[float] = None) -> plt.Figure:
    """The valve duties (supply up, exhaust down) or the switched input u, and the controller mode."""
    runs = _runs(run, labels)
    fig, axes, zoom = _panels(_title(title, runs), rows=1 if ax is not None else 2, ax=ax)
    t0 = runs[0].trace["t_s"]
    window = zoom_window(t0, reference_period(runs[0]))
    for col in range(axes.shape[1]):
        a = axes[0][col]
        am = axes[1][col] if axes.shape[0] > 1 else None
        for k, r in enumerate(runs):
            tr, t = r.trace, r.trace["t_s"]
            tag = "" if len(runs) == 1 else f"{r.name}: "
            if "u_supply" in tr:
                _line(a, t, tr["u_supply"], color=_colour(k, runs, "tab:red"), lw=0.8, step=True, label=tag + "supply duty")
                _line(a, t, -tr["u_exhaust"], color=_colour(k, runs, "tab:blue"), lw=0.8, ls="--" if len(runs) > 1 else "-",
                      step=True, label=tag + "- exhaust duty")
            elif "u" in tr:
                _line(a, t, tr["u"], color=_colour(k, runs, "k"), lw=0.8, step=True, label=tag + "u")
            if am is not None and "mode" in tr:
                _line(am, t, tr["mode"], color=_colour(k, runs, "k"), lw=0.8, step=True, label=tag + "mode")
        a.set_ylim(-1.15, 1.15)
        a.set_ylabel("input [-]")
        if am is not None:
            names = mode_names(runs)
            am.set_yticks(list(names), list(names.values()))
            am.set_ylabel("mode")
            am.set_xlabel("time [s]")
        else:
            a.set_xlabel("time [s]")
        if zoom and col == 1:
            _zoomed(a, t0, window)
            if am is not None:
                am.set_xlim(*window)
        else:
            _legend(a, legend_size)
    if ax is None:
        fig.tight_layout()
    return fig


def parameters(run: Any, truth: Optional[Sequence[float]] = None, title: str = "Parameter estimates", ax=None,
               d_truth: Optional[float] = None, labels: Optional[Sequence[str]] = None, legend_size: Optional[float] = None) -> plt.Figure:
    """theta_hat_i and D_hat over the run, with the plant's theta and D of the run's own resolved
    scenario dotted (``truth`` / ``d_truth`` replace them; an observe folder has no plant: none)."""
    runs = _runs(run, labels)
    if ax is not None:
        fig, axes = ax.figure, [ax, ax.twinx()]
    else:
        fig, axes = plt.subplots(2, 1, figsize=SIZE, dpi=DPI, sharex=True)
        fig.suptitle(_title(title, runs), fontsize=11)
    for k, r in enumerate(runs):
        tr, t = r.trace, r.trace["t_s"]
        tag = "" if len(runs) == 1 else f"{r.name}: "
        plant = r.plant if r.plant_is_truth else {}
        th = list(truth) if truth is not None else plant.get("theta")
        dt = d_truth if d_truth is not None else plant.get("viscous_damping")
        names = sorted(c for c in tr if c.startswith("theta_hat_"))
        for i, c in enumerate(names):
            line, = _line(axes[0], t, tr[c], lw=1.0, ls="-" if k == 0 else "--", label=tag + c.replace("_hat_", "_hat "))
            if th is not None and i < len(th) and (k == 0 or truth is None):
                axes[0].axhline(th[i], color=line.get_color(), ls=":", lw=1.0, label=f"{tag}theta {i + 1} of the plant ({th[i]:g})")
        if "d_hat" in tr:
            _line(axes[1], t, tr["d_hat"], color=_colour(k, runs, "k"), lw=1.0, label=tag + "D_hat")
            if dt is not None:
                axes[1].axhline(dt, color=_colour(k, runs, "k"), ls=":", lw=1.0, label=f"{tag}D of the plant ({dt:g})")
    axes[0].set_ylabel("load weights [-]")
    axes[1].set_ylabel("viscous friction D [N s/m]")
    if ax is None:
        axes[1].set_xlabel("time [s]")
        _legend(axes[0], legend_size)
        _legend(axes[1], legend_size)
        fig.tight_layout()
    else:
        ax.set_xlabel("time [s]")
        _legend(ax, legend_size)
    return fig


def load(run: Any, basis: Optional[str] = None, theta: Optional[Sequence[float]] = None, area_a: Optional[float] = None,
         ambient: Optional[float] = None, title: str = "Clutch load characteristic", ax=None,
         knots: Optional[Sequence[float]] = None, labels: Optional[Sequence[str]] = None, legend_size: Optional[float] = None) -> plt.Figure:
    """The load characteristic: the plant's f_l (its basis, knots and theta from the run's resolved
    scenario unless given), the estimate with the final theta_hat, and A_A (p_A - P_0) against y
    from the trace (the thesis's "measured" load, friction included)."""
    from . import load_curve

    runs = _runs(run, labels)
    if ax is None:
        fig, ax_ = plt.subplots(figsize=SIZE, dpi=DPI)
        fig.suptitle(_title(title, runs), fontsize=11)
    else:
        fig, ax_ = ax.figure, ax
    for k, r in enumerate(runs):
        tr, plant = r.trace, r.plant
        tag = "" if len(runs) == 1 else f"{r.name}: "
        b = basis or plant.get("load_basis")
        th = theta if theta is not None else plant.get("theta")
        kn = knots if knots is not None else plant.get("load_knots_m")
        aa = area_a if area_a is not None else plant.get("area_a_m2", 12.3e-3)
        p0 = ambient if ambient is not None else plant.get("ambient_pressure_pa", 1e5)
        if "p_a_pa" in tr and "y_m" in tr:
            y, f = envelope(1e3 * tr["y_m"], 1e-3 * aa * (tr["p_a_pa"] - p0), 20 * MAX_POINTS)
            ax_.plot(y, f, ".", ms=1.0, color=_colour(k, runs, "0.6"), alpha=0.5, label=tag + "A_A (p_A - P_0) along the run")
        if b is None:
            continue
        if b != "exponential" or theta is not None:
            c = load_curve(b, th if b != "exponential" else None, knots=kn if b != "exponential" else None)
            ax_.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], color=_colour(k, runs, "tab:blue"), lw=1.5,
                     label=tag + f"f_l of the {'plant' if r.plant_is_truth else 'model'}, {b}" + ("" if th is None else f" {list(th)}"))
        names = sorted(c for c in tr if c.startswith("theta_hat_"))
        if names and b != "exponential":
            final = [float(tr[c][-1]) for c in names]
            c = load_curve(b, final, knots=kn)
            ax_.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], "--", color=_colour(k, runs, "tab:orange"), lw=1.5,
                     label=tag + "estimate at the end = [" + ", ".join(f"{x:.3g}" for x in final) + "]")
    ax_.set_xlabel("position [mm]")
    ax_.set_ylabel("force [kN]")
    stroke = runs[0].plant.get("stroke_m", 0.025)
    ax_.set_xlim(0, 1e3 * stroke)
    _legend(ax_, legend_size)
    if ax is None:
        fig.tight_layout()
    return fig


def residual(run: Any, title: str = "Residual of the fit", lags: int = 200, labels: Optional[Sequence[str]] = None,
             legend_size: Optional[float] = None) -> plt.Figure:
    """An identify folder's residual y_sim - y_meas over the log and its autocorrelation against
    the band white noise would stay in (+-1.96 / sqrt(n)), titled with fit.json's verdict."""
    runs = _runs(run, labels)
    fig, (a, b) = plt.subplots(1, 2, figsize=SIZE, gridspec_kw={"width_ratios": [2, 1]})
    for k, r in enumerate(runs):
        tr = r.trace
        if "y_sim_m" not in tr or "y_meas_m" not in tr:
            continue
        e = tr["y_sim_m"] - tr["y_meas_m"]
        e = e - np.mean(e)
        _line(a, tr["t_s"], 1e3 * e, color=_colour(k, runs, "tab:red"), lw=0.6, label=r.name)
        n = len(e)
        var = float(np.dot(e, e))
        m = min(lags, n - 1)
        ac = [float(np.dot(e[j:], e[:n - j]) / var) if var > 0 else 0.0 for j in range(m + 1)]
        b.plot(np.arange(m + 1) * (tr["t_s"][1] - tr["t_s"][0]) * 1e3, ac, color=_colour(k, runs, "tab:red"), lw=1.0, label=r.name)
        band = 1.96 / np.sqrt(n)
        b.axhspan(-band, band, color="0.85", label="white noise, 95 %" if k == 0 else None)
        m_ = r.metrics
        if "residual_to_noise" in m_ and m_["residual_to_noise"] is not None:
            verdict = "explains the log" if m_.get("model_explains_log") else "does NOT explain the log"
            a.set_title(f"{r.name}: {m_['residual_rms_m'] * 1e3:.3f} mm rms, {m_['residual_to_noise']:.2f}x the sensor noise: the model {verdict}",
                        fontsize=9)
    a.set_xlabel("t [s]")
    a.set_ylabel("y_sim - y_meas (mean removed) [mm]")
    b.set_xlabel("lag [ms]")
    b.set_ylabel("autocorrelation")
    b.set_title("autocorrelation of the residual", fontsize=9)
    b.legend(fontsize=LEGEND_SIZE + 1 if legend_size is None else legend_size, loc="upper right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


FIGURE_KINDS = ("position", "pressure", "valves", "parameters", "load", "residual", "load_band", "profile")


def figures_of(runs: Sequence[RunData]) -> dict[str, plt.Figure]:
    """Every figure that applies to the runs (overlaid), by kind."""
    out = {}
    if any("y_m" in r.trace or "y_meas_m" in r.trace for r in runs):
        out["position"] = position(runs)
    if any(k in r.trace for r in runs for k in ("p_a_pa", "p_a_hat_pa", "p_a_meas_pa", "p_a_sim_pa")):
        out["pressure"] = pressure(runs)
    if any("u_supply" in r.trace or "u" in r.trace for r in runs):
        out["valves"] = valves(runs)
    if any(k.startswith("theta_hat_") for r in runs for k in r.trace):
        out["parameters"] = parameters(runs)
    if any("load_basis" in r.plant for r in runs):
        out["load"] = load(runs)
    if any("y_sim_m" in r.trace and "y_meas_m" in r.trace for r in runs):
        out["residual"] = residual(runs)
    return out


def plot_run(run_dir: os.PathLike | str, fmt: str = "png") -> list[pathlib.Path]:
    """Writes every figure that applies to a run folder (trace.csv, scenario.toml) into it."""
    from .identify_figures import identify_figures

    d = pathlib.Path(run_dir)
    written = []
    for kind, fig in {**figures_of(_folder_runs(d)), **identify_figures(d)}.items():
        path = d / f"{kind}.{fmt}"
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
        written.append(path)
    register(d, written)
    return written


def _folder_runs(d: pathlib.Path) -> list[RunData]:
    """A run folder's run, or an identify folder's logs (trace-K.csv) of a fit of several."""
    from .identify_figures import log_runs, log_traces

    if not (d / "trace.csv").exists() and log_traces(d):
        return [RunData(name, trace, model, metrics, plant_is_truth=False) for name, trace, model, metrics in log_runs(d)]
    return [run_data(d)]


def _settings(run_dir: pathlib.Path) -> dict[str, Any]:
    return _toml(run_dir / "scenario.toml")


def register(d: pathlib.Path, written: Sequence[pathlib.Path]) -> None:
    """The figures are epclutch's files too: listed in the folder's marker, a later --force may replace them."""
    marker = d / ".epclutch-output"
    if marker.exists():
        listed = set(marker.read_text().split())
        with marker.open("a") as f:
            for p in written:
                if p.resolve().parent == d.resolve() and p.name not in listed:
                    f.write(p.name + "\n")


#: The distributions a campaign figure draws: runs.csv column, axis label.
CAMPAIGN_PANELS = (
    ("floor_ratio", "floor ratio (mean |y - ref| / the physical floor)"),
    ("valve_openings_per_step", "valve openings per reference step"),
    ("mean_abs_pressure_error_pa", "mean |p_A - p_A_hat| [Pa]"),
    ("engagement_steps_meeting_requirement", "share of engagement steps meeting 2.2.1"),
)


def campaign(campaign_dir: os.PathLike | str, ax=None) -> plt.Figure:
    """The distributions of a campaign folder (runs.csv, summary.json), one histogram per configuration."""
    from .campaigns import _columns

    d = pathlib.Path(campaign_dir)
    runs = _columns((d / "runs.csv").read_text())
    summary = json.loads((d / "summary.json").read_text())
    names = [c["name"] for c in summary["configurations"]]
    panels = [(k, label) for k, label in CAMPAIGN_PANELS if k in runs]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.6 * len(panels)), squeeze=False)
    title = f"{summary['campaign']}: {summary['runs']} runs" + ("" if summary["complete"] else " (stopped)")
    fig.suptitle(title, fontsize=10)
    for (key, label), a in zip(panels, axes[:, 0]):
        values = [runs[key][(runs["configuration"] == n) & (runs["status"] == "ok")] for n in names]
        values = [v[np.isfinite(v)] for v in values]
        every = np.concatenate(values) if values else np.array([])
        if every.size == 0:
            a.set_visible(False)
            continue
        # the axis ends at the 99.5th percentile: a few outliers do not flatten the rest
        top = float(np.percentile(every, 99.5))
        bins = np.linspace(every.min(), top, 41) if top > every.min() else 10
        for n, v in zip(names, values):
            conf = next(c for c in summary["configurations"] if c["name"] == n)
            beyond = int(np.sum(v > top))
            note = f", {beyond} beyond the axis" if beyond else ""
            a.hist(np.minimum(v, top), bins=bins, histtype="step", linewidth=1.4,
                   label=f"{n} (P50 {np.median(v):.3g}, {conf['failed']} failed{note})" if v.size else n)
        a.set_xlabel(label)
        a.set_ylabel("runs")
        a.legend(fontsize=8, loc="best", framealpha=0.8)
    fig.tight_layout()
    return fig


#: The metric the sensitivity figure ranks the sampled keys by, the first a campaign has.
SENSITIVITY_METRICS = ("floor_ratio", "steps_meeting_requirement", "engagement_steps_meeting_requirement",
                       "mean_abs_position_error_m", "valve_openings_per_step", "failed")


def sensitivity(campaign_dir: os.PathLike | str, metric: Optional[str] = None, configuration: Optional[str] = None,
                keys: int = 3) -> plt.Figure:
    """What drives a campaign's metric (sensitivity.json, runs.csv): a tornado of every sampled key's
    rank correlation with it (and its first-order variance share), and the metric against the
    `keys` strongest keys run by run, with the binned means."""
    from .campaigns import _columns

    d = pathlib.Path(campaign_dir)
    sens = json.loads((d / "sensitivity.json").read_text())
    runs = _columns((d / "runs.csv").read_text())
    conf = configuration or next(iter(sens))
    if conf not in sens:
        raise ValueError(f"{d / 'sensitivity.json'}: no configuration {conf!r}; one of {', '.join(sens)}")
    by_metric = sens[conf]
    metric = metric or next((m for m in SENSITIVITY_METRICS if m in by_metric), next(iter(by_metric), None))
    if metric is None or metric not in by_metric:
        raise ValueError(f"{d / 'sensitivity.json'}: configuration {conf!r} has no sensitivity of {metric!r}")
    entries = by_metric[metric]
    top = entries[:keys]
    fig, axes = plt.subplots(1, 1 + len(top), figsize=(4.2 * (1 + len(top)), 3.6), squeeze=False)
    fig.suptitle(f"{conf}: what drives {metric}", fontsize=10)
    a = axes[0, 0]
    names = [e["key"] for e in entries][::-1]
    rho = [e["rank_correlation"] for e in entries][::-1]
    a.barh(names, rho, color=["#c0392b" if r > 0 else "#2471a3" for r in rho])
    for i, e in enumerate(entries[::-1]):
        if e.get("variance_share") is not None:
            a.text(rho[i], i, f" {100 * e['variance_share']:.0f} %", va="center", fontsize=7)
    a.axvline(0.0, color="k", linewidth=0.8)
    a.set_xlim(-1, 1)
    a.set_xlabel("rank correlation (variance share)")
    a.tick_params(axis="y", labelsize=7)
    ok = (runs["configuration"] == conf) & (runs["status"] == "ok")
    for e, ax in zip(top, axes[0, 1:]):
        if e["key"] in runs and metric in runs:
            ax.plot(runs[e["key"]][ok], runs[metric][ok], ".", markersize=3, alpha=0.6)
        centres = [0.5 * (b["low"] + b["high"]) for b in e["bins"]]
        ax.plot(centres, [b["mean"] for b in e["bins"]], "o-", color="k", linewidth=1.2, label="binned mean")
        ax.set_xlabel(e["key"], fontsize=8)
        ax.set_ylabel(metric, fontsize=8)
        ax.set_title(f"rho = {e['rank_correlation']:+.2f}", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_campaign(campaign_dir: os.PathLike | str) -> list[pathlib.Path]:
    """Writes campaign.png (the distributions per configuration) and, where the campaign has its
    sensitivity.json, sensitivity-CONFIGURATION.png (what drives its headline metric) into a
    campaign folder."""
    d = pathlib.Path(campaign_dir)
    fig = campaign(d)
    path = d / "campaign.png"
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    written = [path]
    if (d / "sensitivity.json").exists():
        for conf, by_metric in json.loads((d / "sensitivity.json").read_text()).items():
            if not by_metric:
                continue
            fig = sensitivity(d, configuration=conf)
            p = d / f"sensitivity-{re.sub(r'[^A-Za-z0-9_.-]', '_', conf)}.png"
            fig.savefig(p, dpi=DPI)
            plt.close(fig)
            written.append(p)
    register(d, written)
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    global LEGEND_SIZE
    ap = argparse.ArgumentParser(prog="python3 -m epclutch.plot",
                                 description="Figures of run folders: one run's into its folder, several runs overlaid")
    ap.add_argument("runs", nargs="+", help="folders written by epclutch simulate/replay/observe/identify (trace.csv), campaign (runs.csv) "
                                            "or tune (history.csv)")
    ap.add_argument("-o", "--out", help="a folder (each figure as KIND.FORMAT), or one file: FILE.pdf (every figure, a page each), "
                                        "FILE.png / FILE.svg (with --figure); default: the run's folder (one run)")
    ap.add_argument("--format", choices=FORMATS, default="png", help="of the figures written into a folder (default png)")
    ap.add_argument("--figure", action="append", choices=FIGURE_KINDS, help="only this figure (repeatable)")
    ap.add_argument("--labels", help="the runs' names in the legends, A,B,... (one per run; default: the folders' names)")
    ap.add_argument("--legend-size", type=float, default=None, help=f"the legends' font size in points (default {LEGEND_SIZE:g})")
    a = ap.parse_args(argv)
    if a.legend_size is not None:
        if not a.legend_size > 0:
            print(f"epclutch.plot: --legend-size {a.legend_size:g}: a size in points > 0", file=sys.stderr)
            return 2
        LEGEND_SIZE = a.legend_size
    dirs = [pathlib.Path(r) for r in a.runs]
    if len(dirs) == 1 and (dirs[0] / "runs.csv").exists() and (dirs[0] / "summary.json").exists():
        for p in plot_campaign(dirs[0]):
            print(p)
        return 0
    if len(dirs) == 1 and (dirs[0] / "history.csv").exists() and (dirs[0] / "summary.json").exists():
        from .tune_figures import plot_tune
        for p in plot_tune(dirs[0]):
            print(p)
        return 0
    from .identify_figures import identify_figures, log_traces

    for d in dirs:
        if not (d / "trace.csv").exists() and not log_traces(d):
            print(f"epclutch.plot: {d / 'trace.csv'}: no such file", file=sys.stderr)
            return 2
    if len(dirs) > 1 and a.out is None:
        print("epclutch.plot: several runs are overlaid: give --out FOLDER or --out FILE.pdf", file=sys.stderr)
        return 2
    from . import InputError

    try:
        runs = [r for d in dirs for r in _folder_runs(d)]
        if a.labels is not None:
            names = [x.strip() for x in a.labels.split(",")]
            if len(names) != len(runs):
                print(f"epclutch.plot: --labels {a.labels}: {len(names)} names for {len(runs)} runs", file=sys.stderr)
                return 2
            runs = _runs(runs, names)
        figs = figures_of(runs)
        if len(dirs) == 1:
            figs.update(identify_figures(dirs[0]))
    except InputError as e:
        print(f"epclutch.plot: {e}", file=sys.stderr)
        return 2
    if a.figure:
        figs = {k: f for k, f in figs.items() if k in a.figure}
        missing = [k for k in a.figure if k not in figs]
        if missing:
            print(f"epclutch.plot: --figure {', '.join(missing)}: not applicable to these runs (they have {', '.join(figs) or 'none'})",
                  file=sys.stderr)
            return 2
    out = pathlib.Path(a.out) if a.out else dirs[0]
    suffix = out.suffix.lower().lstrip(".")
    written: list[pathlib.Path] = []
    if suffix in FORMATS and not out.is_dir():
        if suffix != "pdf" and len(figs) != 1:
            print(f"epclutch.plot: --out {out}: a .{suffix} file holds one figure; choose it with --figure ({', '.join(figs)}), "
                  "or write a .pdf (a page each) or a folder", file=sys.stderr)
            return 2
        out.parent.mkdir(parents=True, exist_ok=True)
        if suffix == "pdf":
            from matplotlib.backends.backend_pdf import PdfPages
            with PdfPages(out) as pdf:
                for f in figs.values():
                    pdf.savefig(f)
        else:
            next(iter(figs.values())).savefig(out, dpi=DPI)
        written.append(out)
    elif suffix and not out.is_dir() and "." in out.name:
        print(f"epclutch.plot: --out {out}: expected a folder or a .png, .svg or .pdf file", file=sys.stderr)
        return 2
    else:
        out.mkdir(parents=True, exist_ok=True)
        for kind, f in figs.items():
            p = out / f"{kind}.{a.format}"
            f.savefig(p, dpi=DPI)
            written.append(p)
        if out.resolve() in [d.resolve() for d in dirs]:
            register(out, written)
    for f in figs.values():
        plt.close(f)
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
