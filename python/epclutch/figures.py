# SPDX-License-Identifier: Apache-2.0
"""The thesis's figures that simulation can reproduce, drawn from our runs.

    python3 -m epclutch.figures OUT_DIR [--quick] [--only 5.5,6.3]

Each figure is written as OUT_DIR/fig-<number>.png with OUT_DIR/fig-<number>.txt beside it: one
line saying what it shows, which scenario and settings made it, and the command. ``--quick``
shortens the 150 s runs to two clutch sequences (for tests); the figures are then of those.

Figures: 3.1(a,b), 3.2(a), 3.3, 4.1, 4.2-4.4, 4.6, 5.2-5.6, 5.11-5.13, 6.3-6.10. The thesis's
truck measurements are replaced by the simulated plant (the scenarios' stand-ins), which is
said in each caption.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
from typing import Callable, Optional

import numpy as np

from . import plot as P
from . import alpha_ratio_curve, flow_curves, load_curve, load_scenario, observe, read_csv, simulate

plt = P.plt
SRC = pathlib.Path(__file__).resolve()


def _scenarios_dir() -> pathlib.Path:
    for base in [pathlib.Path.cwd(), *SRC.parents]:
        if (base / "scenarios" / "thesis-ch6-observer-dual-mode.toml").exists():
            return base / "scenarios"
    raise SystemExit("epclutch.figures: cannot find the scenarios/ folder (run from the source tree)")


class Context:
    """Runs the scenarios once each, cached; `quick` shortens the 150 s ones."""

    def __init__(self, out: pathlib.Path, quick: bool):
        self.out, self.quick = out, quick
        self.scenarios = _scenarios_dir()
        self._runs: dict = {}

    def path(self, name: str) -> pathlib.Path:
        return self.scenarios / f"{name}.toml"

    def long_overrides(self) -> list[str]:
        return ["reference.repeat=2"] if self.quick else []

    def run(self, name: str, overrides: tuple[str, ...] = (), long: bool = False):
        key = (name, overrides, long)
        if key not in self._runs:
            ov = list(overrides) + (self.long_overrides() if long else [])
            self._runs[key] = simulate(load_scenario(self.path(name), ov))
        return self._runs[key]

    def truck_log(self):
        key = ("truck-log",)
        if key not in self._runs:
            d = self.out / "runs" / "truck-log"
            simulate(load_scenario(self.path("thesis-ch5-truck-log"), self.long_overrides()), out=d, force=True)
            self._runs[key] = d / "trace.csv"
        return self._runs[key]

    def truck_plant(self) -> dict:
        """The resolved [plant] of the truck log's run (its scenario.toml)."""
        return P.run_data(self.truck_log().parent).plant

    def observed(self, kind: str, overrides: tuple[str, ...]):
        key = ("observe", kind, overrides)
        if key not in self._runs:
            self._runs[key] = observe(self.truck_log(), kind, list(overrides))
        return self._runs[key]

    def cmd(self, name: str, extra: str = "", long: bool = False) -> str:
        q = " --set reference.repeat=2" if (long and self.quick) else ""
        return f"epclutch simulate scenarios/{name}.toml{extra}{q} --out DIR"


FIGURES: dict[str, Callable[[Context], tuple[plt.Figure, str]]] = {}


def figure(number: str):
    def deco(fn):
        FIGURES[number] = fn
        return fn
    return deco


def _fig(rows=1, cols=1, **kw):
    return plt.subplots(rows, cols, figsize=P.SIZE, dpi=P.DPI, squeeze=False, **kw)


# ---------------------------------------------------------------- Chapter 3
@figure("3.1")
def fig_3_1(ctx):
    p = np.linspace(0.9e5, 9.6e5, 400)
    c = flow_curves("thesis-ch5", p)
    fig, ax = _fig(1, 2)
    fig.suptitle("Figure 3.1: the flows are monotonically decreasing in the pressure")
    a, b = ax[0]
    a.plot(1e-3 * p, 1e3 * c["w_v_supply_kg_s"], label="u = 1 (supply open)")
    a.plot(1e-3 * p, np.zeros_like(p), label="u = 0")
    a.plot(1e-3 * p, 1e3 * c["w_v_exhaust_kg_s"], label="u = -1 (exhaust open)")
    a.set_title("(a) w_v(p_A, u), (3.18)", fontsize=10)
    a.set_xlabel("p_A [kPa]")
    a.set_ylabel("mass flow [g/s]")
    a.legend(fontsize=8)
    pb = np.linspace(0.5e5, 3.0e5, 400)
    cb = flow_curves("thesis-ch5", pb)
    b.plot(1e-3 * pb, 1e3 * cb["w_r_kg_s"], color="k")
    b.set_title("(b) w_r(p_B), (3.21)", fontsize=10)
    b.set_xlabel("p_B [kPa]")
    b.set_ylabel("mass flow [g/s]")
    fig.tight_layout()
    return fig, "Figure 3.1 (a, b): w_v(p_A, u) for u in {1, 0, -1} and w_r(p_B), plant preset thesis-ch5 (Table 5.1); epclutch.flow_curves"


@figure("3.2")
def fig_3_2(ctx):
    c = load_curve("thesis-ch3", [4, 5], 0.0, 0.025, 2e-5)
    fig, ax = _fig(1, 2)
    fig.suptitle("Figure 3.2: the two-spline clutch load model (3.25)/(3.26)")
    a, b = ax[0]
    a.plot(1e3 * c["y_m"], c["phi_1"], label="phi_1")
    a.plot(1e3 * c["y_m"], c["phi_2"], label="phi_2")
    a.set_title("(a) basis functions, knots 0, 0.5, 8 mm", fontsize=10)
    a.set_xlabel("position [mm]")
    a.set_ylabel("phi [N]")
    a.legend(fontsize=8)
    b.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], "--", color="k", label="model, theta = [4, 5]")
    run = ctx.run("thesis-ch4-pd-pwm", ("plant.preset=\"thesis-ch5\"", "reference.repeat=2"))
    b.plot(1e3 * run.trace["y_m"], 1e-3 * 12.3e-3 * (run.trace["p_a_pa"] - 1e5), ".", ms=1, color="0.6",
           label="A_A (p_A - P_0) of a simulated PD-PWM run (friction included)")
    b.set_title("(b) the load, theta = [4, 5]", fontsize=10)
    b.set_xlabel("position [mm]")
    b.set_ylabel("force [kN]")
    b.legend(fontsize=8)
    fig.tight_layout()
    return fig, ("Figure 3.2 (a): the thesis-ch3 basis (epclutch load-curve --basis thesis-ch3); (b) f_l with theta = [4, 5] beside "
                 "A_A (p_A - P_0) of thesis-ch4-pd-pwm.toml on the thesis-ch5 plant (the truck data replaced by simulation)")


@figure("3.3")
def fig_3_3(ctx):
    fig, ax = _fig(1, 2)
    fig.suptitle("Figure 3.3: shifted basis functions for a Multiple Model Scheme, theta = [4, 5]")
    a, b = ax[0]
    for shift in (0.0, 1e-3, 2e-3, 3e-3):
        knots = [shift, shift + 0.5e-3, shift + 8e-3]
        c = load_curve("thesis-ch3", [4, 5], 0.0, 0.025, 2e-5, knots)
        lab = f"knots {1e3 * knots[0]:g}, {1e3 * knots[1]:g}, {1e3 * knots[2]:g} mm"
        a.plot(1e3 * c["y_m"], c["phi_1"], label=lab)
        b.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], label=lab)
    a.set_title("(a) configurations of phi_1", fontsize=10)
    a.set_xlabel("position [mm]")
    a.set_ylabel("phi_1 [N]")
    a.legend(fontsize=8)
    b.set_title("(b) the resulting load models", fontsize=10)
    b.set_xlabel("position [mm]")
    b.set_ylabel("force [kN]")
    fig.tight_layout()
    return fig, "Figure 3.3: the thesis-ch3 basis with its knots shifted by 0-3 mm and f_l with theta = [4, 5] (epclutch.load_curve(..., knots=...))"


# ---------------------------------------------------------------- Chapter 4
@figure("4.1")
def fig_4_1(ctx):
    x1 = np.linspace(0.0, 0.025, 251)
    fig, ax = _fig()
    a = ax[0][0]
    cmap = plt.get_cmap("viridis")
    for i, x1s in enumerate(np.linspace(0.0, 0.025, 11)):
        a.plot(1e3 * x1, alpha_ratio_curve("pre-prototype", x1, x1s), lw=1.0, color=cmap(i / 10), label=f"x1* = {1e3 * x1s:.1f} mm")
    a.set_xlabel("x_1 [mm]")
    a.set_ylabel("right-hand side of (4.32)")
    a.set_title("Figure 4.1: the bound on alpha_2 / lambda_2 (4.32), pre-prototype model (Table 4.2/4.3)")
    a.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig, "Figure 4.1: the right-hand side of (4.32) over x_1 for x_1* in [0, 25] mm, controller preset pre-prototype (epclutch analyze --preset pre-prototype gives its minimum)"


def _nominal(number, kind):
    name = f"thesis-ch4-{kind}-pre-prototype"

    def make(ctx):
        run = ctx.run(name, ("reference.repeat=1",))
        fig = P.position(run, title=f"Figure {number}: {kind} controller, nominal conditions (full-state feedback, pre-prototype)")
        return fig, (f"Figure {number}: position and error with the requirement limits, {kind} controller, one clutch sequence; "
                     f"{ctx.cmd(name, ' --set reference.repeat=1')} (the truck replaced by the thesis-ch4 plant)")
    return make


FIGURES["4.2"] = _nominal("4.2", "local")
FIGURES["4.3"] = _nominal("4.3", "global")
FIGURES["4.4"] = _nominal("4.4", "dual-mode")


@figure("4.6")
def fig_4_6(ctx):
    fig, ax = _fig(3, 1, sharex=True)
    fig.suptitle("Figure 4.6: position errors with an error in the modelled load (K_l = 6500 gray, 3500 black; plant 4000)")
    for i, kind in enumerate(("local", "global", "dual-mode")):
        a = ax[i][0]
        for level, color in (("high", "0.6"), ("low", "k")):
            run = ctx.run(f"thesis-ch4-{kind}-load-{level}", ("reference.repeat=1",))
            a.plot(run.trace["t_s"], 1e3 * (run.trace["y_m"] - run.trace["ref_m"]), color=color, lw=0.8, label=f"load model {level}")
        tol = P.tolerance_band(run.trace["ref_m"])
        a.step(run.trace["t_s"], 1e3 * tol, where="post", ls="--", color="0.3", lw=0.7)
        a.step(run.trace["t_s"], -1e3 * tol, where="post", ls="--", color="0.3", lw=0.7)
        a.set_ylim(-2, 2)
        a.set_ylabel(f"{kind}\nerror [mm]")
        a.legend(fontsize=7, loc="upper right")
    ax[2][0].set_xlabel("time [s]")
    fig.tight_layout()
    return fig, "Figure 4.6: y - ref of thesis-ch4-{local,global,dual-mode}-load-{high,low}.toml, one clutch sequence each (Table 4.5's runs)"


# ---------------------------------------------------------------- Chapter 5
def _states(number, title, kind, overrides, window_tail=2.5):
    def make(ctx):
        obs = ctx.observed(kind, tuple(overrides))
        full = read_csv(ctx.truck_log())
        t = obs.trace["t_s"]
        w = (t[-1] - window_tail, t[-1])
        sel = (t >= w[0]) & (t <= w[1])
        fig, ax = _fig(2, 2, sharex=True)
        fig.suptitle(f"Figure {number}: {title}")
        pairs = [("v_m_s", "v_hat_m_s", 1e3, "velocity [mm/s]"), ("p_a_pa", "p_a_hat_pa", 1e-3, "p_A [kPa]"),
                 ("p_b_pa", "p_b_hat_pa", 1e-3, "p_B [kPa]"), ("z", "z_hat", 1.0, "deflection z [-]")]
        for a, (true_name, est_name, scale, label) in zip(ax.flat, pairs):
            a.plot(t[sel], scale * full[true_name][sel], color="0.6", lw=1.2, label="plant (the truck's stand-in)")
            a.plot(t[sel], scale * obs.trace[est_name][sel], "--", color="k", lw=0.9, label="observer")
            a.set_ylabel(label)
        ax[0][0].legend(fontsize=7)
        for a in ax[1]:
            a.set_xlabel("time [s]")
        fig.tight_layout()
        return fig, (f"Figure {number}: {title}, last {window_tail} s of the truck-log stand-in; epclutch simulate "
                     f"scenarios/thesis-ch5-truck-log.toml --out LOG; epclutch observe LOG/trace.csv --observer {kind}"
                     + "".join(f" --set {o}" for o in overrides) + " --out DIR")
    return make


FIGURES["5.2"] = _states("5.2", "open-loop observer (zero gains), nominal parameters", "reduced-order",
                         ["observer.l_v=0", "observer.l_m=0"])
FIGURES["5.3"] = _states("5.3", "observer with input injections l_v = 2000, l_m = 1e-5", "reduced-order", [])
STARTS = (("observer.theta0=[10,10]", "observer.d0=50"), ("observer.theta0=[1,1]", "observer.d0=5000"))
FIGURES["5.4"] = _states("5.4", "reduced-order adaptive observer after the adaptation (theta0 = [10, 10], D0 = 50)",
                         "adaptive-reduced-order", list(STARTS[0]))
FIGURES["5.11"] = _states("5.11", "full-order adaptive observer after the adaptation (theta0 = [10, 10], D0 = 50)",
                          "full-order", list(STARTS[0]))


def _parameters(number, title, kind):
    def make(ctx):
        fig, ax = _fig(2, 1, sharex=True)
        fig.suptitle(f"Figure {number}: {title}")
        for start, color in zip(STARTS, ("k", "0.6")):
            obs = ctx.observed(kind, start)
            t = obs.trace["t_s"]
            lab = start[0].split("=")[1] + ", D0 = " + start[1].split("=")[1]
            ax[0][0].plot(t, obs.trace["theta_hat_1"], ":", color=color, lw=1.2, label=f"theta_1, start {lab}")
            ax[0][0].plot(t, obs.trace["theta_hat_2"], "-", color=color, lw=1.0, label=f"theta_2, start {lab}")
            ax[1][0].plot(t, obs.trace["d_hat"], color=color, lw=1.0, label=f"D, start {lab}")
        plant = ctx.truck_plant()  # the truths: the log's own resolved plant
        for v in plant["theta"]:
            ax[0][0].axhline(v, color="tab:blue", lw=0.6, ls="--")
        ax[1][0].axhline(plant["viscous_damping"], color="tab:blue", lw=0.6, ls="--")
        ax[0][0].set_ylabel("theta_hat [-]")
        ax[1][0].set_ylabel("D_hat [N s/m]")
        ax[1][0].set_xlabel("time [s]")
        ax[0][0].legend(fontsize=7, ncol=2)
        ax[1][0].legend(fontsize=7)
        fig.tight_layout()
        return fig, (f"Figure {number}: {title}; the log's plant dashed blue (theta = {plant['theta']}, D = {plant['viscous_damping']:g}, "
                     "from its scenario.toml); epclutch observe "
                     f"TRUCK_LOG --observer {kind} --set observer.theta0=[10,10] --set observer.d0=50 (and [1,1], 5000)")
    return make


def _loads(number, title, kind):
    def make(ctx):
        full = read_csv(ctx.truck_log())
        plant = ctx.truck_plant()  # basis, knots, theta, areas: the log's own resolved plant
        fig, ax = _fig()
        a = ax[0][0]
        fig.suptitle(f"Figure {number}: {title}")
        a.plot(1e3 * full["y_m"], 1e-3 * plant["area_a_m2"] * (full["p_a_pa"] - plant["ambient_pressure_pa"]), ".", ms=0.8, color="0.7",
               label="A_A (p_A - P_0) of the plant")
        basis, knots = plant["load_basis"], plant.get("load_knots_m")
        c = load_curve(basis, plant["theta"], knots=knots)
        a.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], color="tab:blue", lw=1.2, label=f"plant's f_l, theta = {plant['theta']}")
        for start, color, ls in zip(STARTS, ("k", "0.5"), (":", "-.")):
            obs = ctx.observed(kind, start)
            th = [float(obs.trace["theta_hat_1"][-1]), float(obs.trace["theta_hat_2"][-1])]
            c = load_curve(basis, th, knots=knots)
            a.plot(1e3 * c["y_m"], 1e-3 * c["f_l_N"], ls=ls, color=color, lw=1.5,
                   label=f"estimate at the end from {start[0].split('=')[1]}: [{th[0]:.3g}, {th[1]:.3g}]")
        a.set_xlabel("position [mm]")
        a.set_ylabel("force [kN]")
        a.set_xlim(0, 25)
        a.legend(fontsize=8, loc="lower right")
        fig.tight_layout()
        return fig, (f"Figure {number}: {title}; A_A (p_A - P_0) of scenarios/thesis-ch5-truck-log.toml and the final theta_hat of "
                     f"epclutch observe TRUCK_LOG --observer {kind} from theta0 = [10, 10], D0 = 50 and [1, 1], 5000")
    return make


FIGURES["5.5"] = _parameters("5.5", "estimated parameters, reduced-order adaptive observer", "adaptive-reduced-order")
FIGURES["5.6"] = _loads("5.6", "clutch load characteristics, reduced-order adaptive observer", "adaptive-reduced-order")
FIGURES["5.12"] = _parameters("5.12", "estimated parameters, full-order adaptive observer", "full-order")
FIGURES["5.13"] = _loads("5.13", "clutch load characteristics, full-order adaptive observer", "full-order")


# ---------------------------------------------------------------- Chapter 6
def _ch6_states(number, name, title):
    def make(ctx):
        run = ctx.run(name, long=True)
        tr = run.trace
        t = tr["t_s"]
        w = P.zoom_window(t)
        fig, ax = plt.subplots(2, 2, figsize=P.SIZE, dpi=P.DPI, squeeze=False, gridspec_kw={"width_ratios": [2, 1]})
        fig.suptitle(f"Figure {number}: {title}")
        for col in range(2):
            a, b = ax[0][col], ax[1][col]
            a.step(t, 1e3 * tr["ref_m"], where="post", color="k", lw=1.0, label="reference")
            a.plot(t, 1e3 * tr["y_m"], "--", color="tab:blue", lw=0.9, label="position y")
            b.plot(t, 1e-3 * tr["p_a_pa"], color="k", lw=1.0, label="p_A")
            est = "p_a_hat_pa" if "p_a_hat_pa" in tr else "p_a_meas_pa"
            b.plot(t, 1e-3 * tr[est], "--", color="tab:orange", lw=0.9, label="observer" if est == "p_a_hat_pa" else "measured")
            a.set_ylabel("position [mm]")
            b.set_ylabel("p_A [kPa]")
            b.set_xlabel("time [s]")
            if col == 1:
                a.set_xlim(*w)
                b.set_xlim(*w)
                a.set_title(f"zoom: {w[0]:.1f}-{w[1]:.1f} s", fontsize=9)
            else:
                a.legend(fontsize=8, loc="upper right")
                b.legend(fontsize=8, loc="upper right")
        fig.tight_layout()
        return fig, f"Figure {number}: {title}; {ctx.cmd(name, long=True)}"
    return make


def _ch6_valves(number, name, title):
    def make(ctx):
        fig = P.valves(ctx.run(name, long=True), title=f"Figure {number}: {title}")
        return fig, f"Figure {number}: {title}; {ctx.cmd(name, long=True)}"
    return make


def _ch6_parameters(number, name, title):
    def make(ctx):
        run = ctx.run(name, long=True)
        fig = P.parameters(run, title=f"Figure {number}: {title}")  # the truths from the run's resolved scenario
        theta = P.run_data(run).plant.get("theta")
        return fig, f"Figure {number}: {title} (the plant's theta = {theta} dotted); {ctx.cmd(name, long=True)}"
    return make


MAIN, OFFSET, PSENSOR = "thesis-ch6-observer-dual-mode", "thesis-ch6-observer-dual-mode-offset", "thesis-ch6-pressure-sensor"
FIGURES["6.3"] = _ch6_states("6.3", MAIN, "dual-mode controller and full-order adaptive observer, theta0 = [3, 6], D0 = 2500")
FIGURES["6.4"] = _ch6_valves("6.4", MAIN, "controller signal and controller in use, theta0 = [3, 6], D0 = 2500")
FIGURES["6.5"] = _ch6_parameters("6.5", MAIN, "estimated parameters, theta0 = [3, 6], D0 = 2500")
FIGURES["6.6"] = _ch6_states("6.6", OFFSET, "dual-mode controller and full-order adaptive observer, theta0 = [5, 9], D0 = 4500")
FIGURES["6.7"] = _ch6_valves("6.7", OFFSET, "controller signal and controller in use, theta0 = [5, 9], D0 = 4500")
FIGURES["6.8"] = _ch6_parameters("6.8", OFFSET, "estimated parameters, theta0 = [5, 9], D0 = 4500")
FIGURES["6.9"] = _ch6_states("6.9", PSENSOR, "controller with feedback from the pressure measurement")


@figure("6.10")
def fig_6_10(ctx):
    a_run, b_run = ctx.run(PSENSOR, long=True), ctx.run(MAIN, long=True)
    t = a_run.trace["t_s"]
    w = P.zoom_window(t)
    fig, ax = _fig()
    a = ax[0][0]
    a.step(t, 1e3 * a_run.trace["ref_m"], where="post", color="0.5", lw=1.0, label="reference")
    a.plot(t, 1e3 * a_run.trace["y_m"], "--", color="k", lw=1.0, label="pressure feedback from the measurement")
    a.plot(b_run.trace["t_s"], 1e3 * b_run.trace["y_m"], "-", color="tab:blue", lw=1.0, label="pressure feedback from the observer")
    a.set_xlim(*w)
    a.set_xlabel("time [s]")
    a.set_ylabel("position [mm]")
    a.legend(fontsize=8)
    fig.suptitle("Figure 6.10: a clutch sequence with pressure feedback from the sensor (dashed) and from the observer (solid)")
    fig.tight_layout()
    return fig, f"Figure 6.10: the last clutch sequence of {ctx.cmd(PSENSOR, long=True)} and of {ctx.cmd(MAIN, long=True)}"


def generate(out: pathlib.Path, quick: bool = False, only: Optional[list[str]] = None) -> list[pathlib.Path]:
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(out, quick)
    written = []
    for number, make in FIGURES.items():
        if only and number not in only:
            continue
        fig, caption = make(ctx)
        png = out / f"fig-{number}.png"
        fig.savefig(png, dpi=P.DPI)
        plt.close(fig)
        (out / f"fig-{number}.txt").write_text(caption + ("  [--quick: shortened runs]" if quick else "") + "\n")
        written.append(png)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m epclutch.figures", description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir")
    ap.add_argument("--quick", action="store_true", help="shorten the 150 s runs to two clutch sequences")
    ap.add_argument("--only", default="", help="comma-separated figure numbers, e.g. 5.5,6.3")
    a = ap.parse_args(argv)
    only = [x.strip() for x in a.only.split(",") if x.strip()] or None
    unknown = [x for x in (only or []) if x not in FIGURES]
    if unknown:
        print(f"epclutch.figures: --only: unknown figures {unknown}; known: {', '.join(FIGURES)}", file=sys.stderr)
        return 2
    for p in generate(pathlib.Path(a.out_dir), a.quick, only):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
