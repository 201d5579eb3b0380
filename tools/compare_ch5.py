#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Runs the Chapter 5 experiments on the simulated truck log and prints the rows of
docs/thesis-comparison.md (Table 5.3, Figures 5.2-5.13 parameter convergence) as markdown.
Run from the repository root after the release build:  /usr/bin/python3 tools/compare_ch5.py"""
import json, os, subprocess, tempfile

BIN = "build/release/bin/epclutch"
NOISE = {
    "none": ["--set", "sensors.position_noise_std_m=0", "--set", "sensors.position_noise_mean_m=0"],
    "white": [],
    "coloured (10 ms)": ["--set", "sensors.position_noise_correlation_s=0.01"],
}
INITS = {"[10, 10], 50": ["--set", "observer.theta0=[10,10]", "--set", "observer.d0=50"],
         "[1, 1], 5000": ["--set", "observer.theta0=[1,1]", "--set", "observer.d0=5000"]}


def run(args):
    subprocess.run([BIN] + args + ["--quiet"], check=True)


with tempfile.TemporaryDirectory() as d:
    logs = {}
    for name, extra in NOISE.items():
        out = os.path.join(d, "log-" + name.split()[0])
        run(["simulate", "scenarios/thesis-ch5-truck-log.toml", "--out", out] + extra)
        logs[name] = (out, " ".join(extra))

    def observe(log, kind, extra):
        out = os.path.join(d, "obs")
        run(["observe", os.path.join(log, "trace.csv"), "--observer", kind, "--window", "140,150", "--out", out, "--force"] + extra)
        return json.load(open(os.path.join(out, "metrics.json")))

    print("### Figures 5.2 / 5.3: reduced-order observer with the true parameters, 140-150 s\n")
    print("| observer | noise | mean / max pressure error | command |")
    print("|---|---|---|---|")
    for label, extra in (("open loop (l_v = l_m = 0), Fig. 5.2", ["--set", "observer.l_v=0", "--set", "observer.l_m=0"]),
                         ("injection l_v = 2000, l_m = 1e-5, Fig. 5.3", [])):
        for noise, (log, sim_extra) in logs.items():
            m = observe(log, "reduced-order", extra)
            print(f"| {label} | {noise} | {m['mean_abs_pressure_error_pa'] / 1e3:.1f} / {m['max_abs_pressure_error_pa'] / 1e3:.1f} kPa | "
                  f"`epclutch observe LOG --observer reduced-order {' '.join(extra)} --window 140,150 --out DIR` |")

    def load_error(theta):
        """Largest |f_l_hat - f_l| / f_l over 3-8 mm (thesis-ch3 basis, truth theta = [4, 5])."""
        def curve(th):
            out = subprocess.run([BIN, "load-curve", "--basis", "thesis-ch3", "--theta", ",".join(map(str, th)),
                                  "--from", "0.003", "--to", "0.008", "--step", "0.00025"], check=True, capture_output=True, text=True).stdout
            rows = [l.split(",") for l in out.strip().splitlines()[1:]]
            return [float(r[-1]) for r in rows]
        truth, est = curve([4, 5]), curve(theta)
        return max(abs(a - b) / abs(b) for a, b in zip(est, truth))

    print("\n### Table 5.3 and Figures 5.5 / 5.9 / 5.12: adaptive observers, 140-150 s\n")
    print("| observer | start theta0, D0 | noise | mean / max pressure error | theta_hat(150 s) | load error 3-8 mm | D_hat(150 s) | F_hat(150 s) |")
    print("|---|---|---|---|---|---|---|---|")
    for kind in ("full-order", "adaptive-reduced-order", "gradient", "full-order-filtered", "ekf", "ukf"):
        for init, extra in INITS.items():
            for noise, (log, sim_extra) in logs.items():
                m = observe(log, kind, extra)
                th = ", ".join("%.2f" % x for x in m["theta_hat_final"])
                f = "%.0f" % m["f_hat_final"] if "f_hat_final" in m else "(400 fixed)"
                le = 100 * load_error(m["theta_hat_final"])
                print(f"| {kind} | {init} | {noise} | {m['mean_abs_pressure_error_pa'] / 1e3:.1f} / "
                      f"{m['max_abs_pressure_error_pa'] / 1e3:.1f} kPa | [{th}] | {le:.1f} % | {m['d_hat_final']:.0f} | {f} |")
    print("\nLogs: `epclutch simulate scenarios/thesis-ch5-truck-log.toml --out LOG` with, per noise row: "
          + "; ".join(f"{n}: `{e or '(defaults)'}`" for n, (_, e) in logs.items()))
