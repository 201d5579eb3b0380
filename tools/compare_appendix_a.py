#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Ceres (epclutch identify) against scipy.optimize.least_squares on the same model and data.

The Appendix A model of the fit (explicit Euler at 0.1 ms, B-valued flows, full LuGre with D_z,
valve delays, end stops, (A.24) start) is written out below in Python from the fully resolved
scenario.toml that `epclutch simulate` writes; the load basis comes from `epclutch load-curve`
on a 1 um grid (linear interpolation: the basis differs from the C++ splines by < 1e-9
relative). The script first checks that this Python simulation reproduces the C++ one
(`y_sim_m` of identify's trace.csv), then fits theta from the same start with both:

  * epclutch identify --single-stage (Ceres Levenberg-Marquardt, Jacobian by ceres::Jet), and
  * scipy.optimize.least_squares (method "trf", the same bounds, Jacobian by 2-point
    finite differences: the only option without derivatives of the model),

and prints the two fits, their agreement and the wall-time ratio. Both are single-stage: scipy
has no coarse stage, and the comparison is of the optimisers on one model.

    /usr/bin/python3 tools/compare_appendix_a.py [--seconds 10] [--out out/appendix-a-compare]

It takes about a minute and a half for the default 10 s log (pure Python simulates about
50 000 Euler steps per second); it is not part of the tests.
"""
import argparse
import csv
import json
import math
import pathlib
import subprocess
import sys
import time
import tomllib

import numpy as np
from scipy.optimize import least_squares

ROOT = pathlib.Path(__file__).resolve().parent.parent
CLI = ROOT / "build" / "release" / "bin" / "epclutch"
THETA_TRUE = [9.385e5, -0.5817e5, 0.3909e5]


def run(*args):
    r = subprocess.run([str(CLI), *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"epclutch {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r.stdout


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    cols = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(head)}
    return cols


class Model:
    """The fit's simulation: run() in src/identification/load_fit.cpp."""

    def __init__(self, scenario, grid, log, step=1e-4):
        p, v = scenario["plant"], scenario["valves"]
        self.p = p
        self.step = step
        self.grid_y = grid["y_m"]
        self.phi = [grid[f"phi_{i}"] for i in (1, 2, 3)]
        self.y_log = log["y_meas_m"]
        period = log["t_s"][1] - log["t_s"][0]
        self.per_row = round(period / step)
        n = len(self.y_log)
        # mean openings per Euler step through the transport delays (3.19)/(3.20)
        def openings(duty, delay, r0, r1):
            out = np.empty(n * self.per_row)
            for k in range(n):
                for j in range(self.per_row):
                    t = k * period + j * step
                    m = math.floor((t - delay + 0.5 * step) / period + 1e-9)
                    d = duty[m] if m >= 0 else 0.0
                    out[k * self.per_row + j] = min(1.0, max(0.0, (d - r0) / (r1 - r0)))
            return out
        self.os = openings(log["u_supply"], v["supply_delay_s"], p["duty_start_supply"], p["duty_full_supply"])
        self.oe = openings(log["u_exhaust"], v["exhaust_delay_s"], p["duty_start_exhaust"], p["duty_full_exhaust"])

    @staticmethod
    def omega(r, b, b0):
        if r >= 1.0:
            return 0.0
        o0 = 1.0 if r <= 0.0 else math.sqrt(1.0 - r * r)
        if b == 0.0:
            return o0
        if b > 0.0:
            shape = 1.0 if r <= b0 else math.sqrt(1.0 - ((r - b0) / (1.0 - b0)) ** 2)
            return o0 + b * (shape - o0)
        laminar = 1.0 if r <= 0.0 else 1.0 - r
        return o0 + b * (o0 - laminar)

    def simulate(self, theta):
        p, h = self.p, self.step
        aa, ab, a0 = p["area_a_m2"], p["area_b_m2"], p["area_rod_m2"]
        va0, vb0 = p["volume_a0_m3"], p["volume_b0_m3"]
        p0, ps = p["ambient_pressure_pa"], p["supply_pressure_pa"]
        rt = p["gas_constant"] * p["temperature_k"]
        rho = p["density_kg_m3"]
        cs, ce, cr = p["conductance_supply"], p["conductance_exhaust"], p["conductance_restriction"]
        bs, be, bi, bo = p["flow_parameter_supply"], p["flow_parameter_exhaust"], p["flow_parameter_in"], p["flow_parameter_out"]
        b0 = p["critical_pressure_ratio"]
        mass, dv, fc, kz, dz = p["mass_kg"], p["viscous_damping"], p["coulomb_friction_n"], p["asperity_stiffness"], p["deflection_damping"]
        stroke = p["stroke_m"]
        # the load on the grid for these weights, interpolated
        fl_grid = theta[0] * self.phi[0] + theta[1] * self.phi[1] + theta[2] * self.phi[2]
        gy0, gdy = self.grid_y[0], self.grid_y[1] - self.grid_y[0]
        glast = len(fl_grid) - 1
        omega = self.omega
        y, v, pa, pb, z = self.y_log[0], 0.0, p0, p0, 0.0  # (A.24)
        out = np.empty(len(self.y_log))
        os_, oe_ = self.os, self.oe
        i = 0
        for k in range(len(self.y_log)):
            out[k] = y
            for _ in range(self.per_row):
                u = (y - gy0) / gdy
                m = min(max(int(u), 0), glast - 1)
                fl = fl_grid[m] + (u - m) * (fl_grid[m + 1] - fl_grid[m])
                zr = kz * (v - abs(v) * z) / fc
                ff = fc * z + dv * v + dz * fc / kz * zr
                fp = aa * pa - ab * pb - a0 * p0
                w = 0.0
                if os_[i] != 0.0:
                    w += rho * cs * omega(pa / ps, bs, b0) * ps * os_[i]
                if oe_[i] != 0.0:
                    w -= rho * ce * omega(p0 / pa, be, b0) * pa * oe_[i]
                if pb < p0:
                    wr = rho * cr * omega(pb / p0, bi, b0) * p0
                elif p0 < pb:
                    wr = -rho * cr * omega(p0 / pb, bo, b0) * pb
                else:
                    wr = 0.0
                va, vb = va0 + aa * y, vb0 - ab * y
                dy_, dvv = v, (fp - fl - ff) / mass
                dpa = (-aa * v * pa + rt * w) / va
                dpb = (ab * v * pb + rt * wr) / vb
                y, v, pa, pb, z = y + h * dy_, v + h * dvv, pa + h * dpa, pb + h * dpb, z + h * zr
                if y <= 0.0:
                    y = 0.0
                    if v < 0.0:
                        v = 0.0
                elif y >= stroke:
                    y = stroke
                    if v > 0.0:
                        v = 0.0
                i += 1
        return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=10.0, help="length of the log (multiple of the 2.5 s sequence)")
    ap.add_argument("--start", type=float, default=1.3, help="start = this factor times the true theta")
    ap.add_argument("--out", default="out/appendix-a-compare")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    repeat = max(1, round(a.seconds / 2.5))
    run("simulate", str(ROOT / "scenarios/thesis-appendix-a-log.toml"), "--set", f"reference.repeat={repeat}",
        "--out", str(out / "log"), "--force", "--quiet")
    scenario = tomllib.loads((out / "log" / "scenario.toml").read_text())
    grid_text = run("load-curve", "--basis", "appendix-a", "--from", "0", "--to", str(scenario["plant"]["stroke_m"]), "--step", "1e-6")
    grid_path = out / "basis.csv"
    grid_path.write_text(grid_text)
    grid = read_csv(grid_path)
    log = read_csv(out / "log" / "trace.csv")
    start = [a.start * t for t in THETA_TRUE]
    lower, upper = [0.0, -1e7, -1e7], [1e7, 1e7, 1e7]

    # the C++ fit, single stage from the same start
    run("identify", str(out / "log" / "trace.csv"), "--single-stage", "--theta0", ",".join(f"{x:.17g}" for x in start),
        "--out", str(out / "ceres"), "--force", "--quiet")
    fit = json.loads((out / "ceres" / "fit.json").read_text())
    ceres_trace = read_csv(out / "ceres" / "trace.csv")

    model = Model(scenario, grid, log)
    t0 = time.perf_counter()
    y_py = model.simulate(np.array(fit["theta"]))
    t_sim = time.perf_counter() - t0
    agree = float(np.max(np.abs(y_py - ceres_trace["y_sim_m"])))
    print(f"python simulation of {len(y_py)} rows in {t_sim:.2f} s; max |y_python - y_epclutch| = {agree:.3g} m")
    if agree > 1e-6:
        sys.exit("the Python model does not reproduce the C++ simulation: the comparison would not be on the same model")

    y_meas = log["y_meas_m"]
    evals = [0]

    def residual(th):
        evals[0] += 1
        return (model.simulate(th) - y_meas) * 1e3  # mm, as the C++ fit

    t0 = time.perf_counter()
    sp = least_squares(residual, np.array(start), bounds=(lower, upper), method="trf", x_scale="jac", jac="2-point")
    t_scipy = time.perf_counter() - t0
    rel = [abs(sp.x[i] - fit["theta"][i]) / max(abs(fit["theta"][i]), 1.0) for i in range(3)]
    std = fit["theta_std"]
    print(f"scipy.optimize.least_squares: theta = {list(sp.x)}, cost {sp.cost:.6g}, {sp.nfev} evaluations "
          f"({evals[0]} with the Jacobian's), status {sp.status}: {sp.message}; {t_scipy:.1f} s")
    print(f"epclutch identify (Ceres):    theta = {fit['theta']}, cost {fit['cost']:.6g}, {fit['iterations']} iterations; "
          f"{fit['wall_time_s']:.2f} s")
    print(f"one simulation: Python {t_sim:.3g} s; the whole fit: scipy {evals[0]} simulations, Ceres {fit['iterations']} iterations "
          f"(each one Jet simulation and about one double simulation)")
    print(f"difference / standard error: {[abs(sp.x[i] - fit['theta'][i]) / std[i] for i in range(3)]}")
    print()
    print("| optimiser | theta_1 | theta_2 | theta_3 | cost | wall time [s] | time ratio |")
    print("|---|---|---|---|---|---|---|")
    print(f"| Ceres 2.1, Jet Jacobian (epclutch identify --single-stage) | {fit['theta'][0]:.6g} | {fit['theta'][1]:.6g} | "
          f"{fit['theta'][2]:.6g} | {fit['cost']:.6g} | {fit['wall_time_s']:.2f} | 1 |")
    print(f"| scipy least_squares trf, 2-point differences (pure-Python model) | {sp.x[0]:.6g} | {sp.x[1]:.6g} | {sp.x[2]:.6g} | "
          f"{sp.cost:.6g} | {t_scipy:.1f} | {t_scipy / fit['wall_time_s']:.0f} |")
    (out / "comparison.json").write_text(json.dumps({
        "seconds": a.seconds, "start_factor": a.start, "ceres": {"theta": fit["theta"], "cost": fit["cost"], "wall_time_s": fit["wall_time_s"],
                                                                   "iterations": fit["iterations"]},
        "scipy": {"theta": list(sp.x), "cost": sp.cost, "wall_time_s": t_scipy, "nfev": int(sp.nfev), "status": int(sp.status)},
        "python_vs_cpp_max_abs_m": agree, "python_simulation_s": t_sim, "relative_difference": rel, "time_ratio": t_scipy / fit["wall_time_s"]}, indent=2))


if __name__ == "__main__":
    main()
