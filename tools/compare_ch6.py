#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Runs the Chapter 6 scenarios (150 s each) and prints the Table 6.2 rows of
docs/thesis-comparison.md with the floor ratio. From the repository root after the release build:
/usr/bin/python3 tools/compare_ch6.py"""
import json, subprocess, tempfile

BIN = "build/release/bin/epclutch"
RUNS = [
    ("observer feedback, theta0 = [3, 6], D0 = 2500", "thesis-ch6-observer-dual-mode", []),
    ("observer feedback, theta0 = [5, 9], D0 = 4500", "thesis-ch6-observer-dual-mode-offset", []),
    ("pressure-sensor feedback (6.2.2)", "thesis-ch6-pressure-sensor", []),
    ("true state (reference run)", "thesis-ch6-observer-dual-mode", ["--set", "observer.kind=true-state"]),
    ("observer, adaptation off (true theta, D)", "thesis-ch6-observer-dual-mode", ["--set", "observer.gamma=0", "--set", "observer.gamma_d=0"]),
    ("observer, coloured noise (10 ms)", "thesis-ch6-observer-dual-mode", ["--set", "sensors.position_noise_correlation_s=0.01"]),
    ("observer, [5, 9] start, coloured noise", "thesis-ch6-observer-dual-mode-offset", ["--set", "sensors.position_noise_correlation_s=0.01"]),
]
print("| run | mean abs error | floor | floor ratio | engagement steps meeting 2.2.1 | mean pressure error | input switches | controller switches | theta_hat, D_hat at 150 s | command |")
print("|---|---|---|---|---|---|---|---|---|---|")
with tempfile.TemporaryDirectory() as d:
    for label, name, extra in RUNS:
        subprocess.run([BIN, "simulate", f"scenarios/{name}.toml", "--out", f"{d}/r", "--quiet", "--force"] + extra, check=True)
        m = json.load(open(f"{d}/r/metrics.json"))
        p = "%.2f kPa" % (m["mean_abs_pressure_error_pa"] / 1e3) if "mean_abs_pressure_error_pa" in m else "-"
        th = ("[%s], %.0f" % (", ".join("%.2f" % t for t in m["theta_hat_final"]), m["d_hat_final"])) if "theta_hat_final" in m else "-"
        cmd = f"`epclutch simulate scenarios/{name}.toml --out DIR {' '.join(extra)}`".replace(" `", "`")
        print(f"| {label} | {1e3 * m['mean_abs_position_error_m']:.3f} mm | {1e3 * m['floor_mean_abs_position_error_m']:.3f} mm | "
              f"{m['floor_ratio']:.2f} | {100 * m.get('engagement_steps_meeting_requirement', 0):.0f} % | {p} | {m['input_switches']} | "
              f"{m.get('controller_switches', 0)} | {th} | {cmd} |")
