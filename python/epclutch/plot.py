"""Figures of a run, readable at a glance: mm and kPa on the axes, legends, and beside the whole
run a zoom on one clutch sequence.

    python3 -m epclutch.plot RUN_DIR      # writes position.png, pressure.png, valves.png,
                                          # parameters.png, load.png (those that apply) into RUN_DIR

From Python, every function takes a trace (dict of arrays, e.g. ``epclutch.simulate(...).trace``
or ``epclutch.read_csv("DIR/trace.csv")``) and returns a matplotlib Figure.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import tomllib
from typing import Any, Mapping, Optional, Sequence

import matplotlib

if "MPLBACKEND" not in os.environ:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SIZE = (11.0, 6.0)   # inches; at DPI: 1100 x 600 pixels
DPI = 100
SEQUENCE_S = 2.5     # the benchmark clutch sequence (CONTRACT.md)
ENGAGE_ZONE_M = (0.003, 0.008)
TOL_ENGAGE_M, TOL_OTHER_M = 2e-4, 5e-4

Trace = Mapping[str, np.ndarray]


def _trace(run: Any) -> Trace:
    return run.trace if hasattr(run, "trace") else run


def zoom_window(t: np.ndarray, length: float = SEQUENCE_S) -> tuple[float, float]:
    """The last whole clutch sequence of the run (the first one if the run is shorter than two)."""
    end = float(t[-1])
    if end < 2 * length:
        return float(t[0]), min(end, float(t[0]) + length)
    start = np.floor(end / length) * length - length
    return float(start), float(start + length)


def _panels(title: str, rows: int = 1, zoom: bool = True):
    cols = 2 if zoom else 1
    fig, axes = plt.subplots(rows, cols, figsize=SIZE, dpi=DPI, squeeze=False,
                             gridspec_kw={"width_ratios": [2, 1]} if zoom else None)
    fig.suptitle(title)
    return fig, axes


def _zoomed(ax, t, window):
    ax.set_xlim(*window)
    ax.set_title(f"zoom: {window[0]:.1f}-{window[1]:.1f} s", fontsize=9)


def tolerance_band(ref: np.ndarray, zone=ENGAGE_ZONE_M, tol_engage=TOL_ENGAGE_M, tol_other=TOL_OTHER_M) -> np.ndarray:
    """The requirement's tolerance around the reference (2.2.1): tighter in the engagement zone."""
    inside = (ref >= zone[0]) & (ref <= zone[1])
    return np.where(inside, tol_engage, tol_other)


def position(run: Any, settings: Optional[Mapping[str, Any]] = None, title: str = "Position") -> plt.Figure:
    """Position (true, measured, estimated where present) with the reference and its tolerance band."""
    tr = _trace(run)
    t = tr["t_s"]
    s = settings or {}
    fig, axes = _panels(title, rows=2)
    window = zoom_window(t)
    for col in range(2):
        ax, axe = axes[0][col], axes[1][col]
        if "ref_m" in tr:
            ref = tr["ref_m"]
            tol = tolerance_band(ref, s.get("engage_zone_m", ENGAGE_ZONE_M), s.get("tolerance_engage_m", TOL_ENGAGE_M),
                                 s.get("tolerance_other_m", TOL_OTHER_M))
            ax.fill_between(t, 1e3 * (ref - tol), 1e3 * (ref + tol), color="0.85", step="post", label="tolerance")
            ax.step(t, 1e3 * ref, where="post", color="0.4", lw=1.0, label="reference")
        if "y_meas_m" in tr:
            ax.plot(t, 1e3 * tr["y_meas_m"], color="tab:gray", lw=0.5, alpha=0.6, label="measured")
        if "y_m" in tr:
            ax.plot(t, 1e3 * tr["y_m"], color="tab:blue", lw=1.0, label="position y")
        if "y_hat_m" in tr:
            ax.plot(t, 1e3 * tr["y_hat_m"], "--", color="tab:orange", lw=0.8, label="estimate")
        ax.set_ylabel("position [mm]")
        if "ref_m" in tr and "y_m" in tr:
            err = tr["y_m"] - tr["ref_m"]
            tol = tolerance_band(tr["ref_m"])
            axe.plot(t, 1e3 * err, color="tab:blue", lw=0.8, label="y - ref")
            axe.step(t, 1e3 * tol, where="post", color="0.3", ls="--", lw=0.8, label="tolerance")
            axe.step(t, -1e3 * tol, where="post", color="0.3", ls="--", lw=0.8)
            axe.set_ylim(-3, 3)
        axe.set_ylabel("error [mm]")
        axe.set_xlabel("time [s]")
        if col == 1:
            _zoomed(ax, t, window)
            axe.set_xlim(*window)
        else:
            ax.legend(loc="upper right", fontsize=8)
            axe.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def pressure(run: Any, title: str = "Pressure in chamber A") -> plt.Figure:
    """p_A (true, measured, estimated where present) in kPa."""
    tr = _trace(run)
    t = tr["t_s"]
    fig, axes = _panels(title)
    window = zoom_window(t)
    for col in range(2):
        ax = axes[0][col]
        if "p_a_meas_pa" in tr:
            ax.plot(t, 1e-3 * tr["p_a_meas_pa"], color="tab:gray", lw=0.5, alpha=0.6, label="measured")
        if "p_a_pa" in tr:
            ax.plot(t, 1e-3 * tr["p_a_pa"], color="tab:blue", lw=1.0, label="p_A")
        if "p_a_hat_pa" in tr:
            ax.plot(t, 1e-3 * tr["p_a_hat_pa"], "--", color="tab:orange", lw=0.9, label="estimate")
        if "p_b_pa" in tr:
            ax.plot(t, 1e-3 * tr["p_b_pa"], color="tab:green", lw=0.6, alpha=0.7, label="p_B")
        ax.set_ylabel("pressure [kPa]")
        ax.set_xlabel("time [s]")
        if col == 1:
            _zoomed(ax, t, window)
        else:
            ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def valves(run: Any, title: str = "Valve input and controller mode") -> plt.Figure:
    """The valve duties (supply up, exhaust down) or the switched input u, and the controller mode."""
    tr = _trace(run)
    t = tr["t_s"]
    fig, axes = _panels(title, rows=2)
    window = zoom_window(t)
    modes = {0: "off", 1: "local", 2: "global", 3: "pd-pwm", 4: "open loop", 5: "predictive"}
    for col in range(2):
        ax, axm = axes[0][col], axes[1][col]
        if "u_supply" in tr:
            ax.step(t, tr["u_supply"], where="post", color="tab:red", lw=0.8, label="supply duty")
            ax.step(t, -tr["u_exhaust"], where="post", color="tab:blue", lw=0.8, label="- exhaust duty")
        elif "u" in tr:
            ax.step(t, tr["u"], where="post", color="k", lw=0.8, label="u")
        ax.set_ylim(-1.15, 1.15)
        ax.set_ylabel("input [-]")
        if "mode" in tr:
            axm.step(t, tr["mode"], where="post", color="k", lw=0.8)
            axm.set_yticks(list(modes), [modes[k] for k in modes])
        axm.set_ylabel("mode")
        axm.set_xlabel("time [s]")
        if col == 1:
            _zoomed(ax, t, window)
            axm.set_xlim(*window)
        else:
            ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig


def parameters(run: Any, truth: Optional[Sequence[float]] = None, title: str = "Parameter estimates") -> plt.Figure:
    """theta_hat_i and D_hat over the run (with the true values as dotted lines where given)."""
    tr = _trace(run)
    t = tr["t_s"]
    names = sorted(k for k in tr if k.startswith("theta_hat_"))
    fig, axes = plt.subplots(2, 1, figsize=SIZE, dpi=DPI, sharex=True)
    fig.suptitle(title)
    for i, k in enumerate(names):
        line, = axes[0].plot(t, tr[k], lw=1.0, label=k.replace("_hat_", "_hat ").replace("theta", "theta"))
        if truth is not None and i < len(truth):
            axes[0].axhline(truth[i], color=line.get_color(), ls=":", lw=1.0, label=f"theta {i + 1} (plant)")
    axes[0].set_ylabel("load weights [-]")
    axes[0].legend(loc="upper right", fontsize=8)
    if "d_hat" in tr:
        axes[1].plot(t, tr["d_hat"], color="k", lw=1.0, label="D_hat")
        axes[1].legend(loc="upper right", fontsize=8)
    axes[1].set_ylabel("viscous friction D [N s/m]")
    axes[1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def load(run: Any, basis: str, theta: Optional[Sequence[float]] = None, area_a: float = 12.3e-3,
         ambient: float = 1.0e5, title: str = "Clutch load characteristic") -> plt.Figure:
    """The load characteristic: the plant's f_l (theta), the estimate with the final theta_hat, and
    A_A (p_A - P_0) against y from the trace (the thesis's "measured" load, friction included)."""
    from . import load_curve

    tr = _trace(run)
    fig, ax = plt.subplots(figsize=SIZE, dpi=DPI)
    fig.suptitle(title)
    if "p_a_pa" in tr and "y_m" in tr:
        ax.plot(1e3 * tr["y_m"], 1e-3 * area_a * (tr["p_a_pa"] - ambient), ".", ms=1.0, color="0.6",
                label="A_A (p_A - P_0) along the run")
    if basis != "exponential" or theta is not None:
        c = load_curve(basis, theta)
        ax.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], color="tab:blue", lw=1.5, label=f"f_l, {basis}" + ("" if theta is None else f" {list(theta)}"))
    names = sorted(k for k in tr if k.startswith("theta_hat_"))
    if names and basis != "exponential":
        final = [float(tr[k][-1]) for k in names]
        c = load_curve(basis, final)
        ax.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], "--", color="tab:orange", lw=1.5,
                label="estimate, theta_hat at the end = [" + ", ".join(f"{x:.3g}" for x in final) + "]")
    ax.set_xlabel("position [mm]")
    ax.set_ylabel("force [kN]")
    ax.set_xlim(0, 25)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def _settings(run_dir: pathlib.Path) -> dict[str, Any]:
    p = run_dir / "scenario.toml"
    return tomllib.loads(p.read_text()) if p.exists() else {}


def plot_run(run_dir: os.PathLike | str) -> list[pathlib.Path]:
    """Writes every figure that applies to a run folder (trace.csv, scenario.toml) as PNG into it."""
    from . import read_csv

    d = pathlib.Path(run_dir)
    tr = read_csv(d / "trace.csv")
    sc = _settings(d)
    plant = sc.get("plant", {})
    written = []

    def save(fig, name):
        path = d / name
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
        written.append(path)

    if "y_m" in tr or "y_meas_m" in tr:
        save(position(tr, sc.get("metrics")), "position.png")
    if any(k in tr for k in ("p_a_pa", "p_a_hat_pa", "p_a_meas_pa")):
        save(pressure(tr), "pressure.png")
    if "u_supply" in tr or "u" in tr:
        save(valves(tr), "valves.png")
    if any(k.startswith("theta_hat_") for k in tr):
        save(parameters(tr, plant.get("theta")), "parameters.png")
    if "load_basis" in plant:
        theta = plant.get("theta") if plant["load_basis"] != "exponential" else None
        save(load(tr, plant["load_basis"], theta, plant.get("area_a_m2", 12.3e-3), plant.get("ambient_pressure_pa", 1e5)), "load.png")
    register(d, written)
    return written


def register(d: pathlib.Path, written: Sequence[pathlib.Path]) -> None:
    """The figures are epclutch's files too: listed in the folder's marker, a later --force may replace them."""
    marker = d / ".epclutch-output"
    if marker.exists():
        listed = set(marker.read_text().split())
        with marker.open("a") as f:
            for p in written:
                if p.name not in listed:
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


def plot_campaign(campaign_dir: os.PathLike | str) -> list[pathlib.Path]:
    """Writes campaign.png (the distributions per configuration) into a campaign folder."""
    d = pathlib.Path(campaign_dir)
    fig = campaign(d)
    path = d / "campaign.png"
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    register(d, [path])
    return [path]


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m epclutch.plot", description="Write the figures of a run folder as PNG into it")
    ap.add_argument("run_dir", help="a folder written by epclutch simulate/observe (trace.csv, scenario.toml) or campaign (runs.csv)")
    a = ap.parse_args(argv)
    d = pathlib.Path(a.run_dir)
    if (d / "runs.csv").exists() and (d / "summary.json").exists():
        for p in plot_campaign(d):
            print(p)
        return 0
    if not (d / "trace.csv").exists():
        print(f"epclutch.plot: {d / 'trace.csv'}: no such file", file=sys.stderr)
        return 2
    from . import InputError

    try:
        for p in plot_run(d):
            print(p)
    except InputError as e:
        print(f"epclutch.plot: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
