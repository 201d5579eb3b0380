# SPDX-License-Identifier: Apache-2.0
"""Example 4: the switched controllers of Chapter 4 and the production PD-PWM on the same clutch
sequence, run in parallel threads (the runs release the GIL), with a table of their metrics.
/usr/bin/python3 examples/04_compare_controllers.py"""
import concurrent.futures
import pathlib

import epclutch

ROOT = pathlib.Path(__file__).resolve().parent.parent
NAMES = ["thesis-ch4-local-pre-prototype", "thesis-ch4-global-pre-prototype", "thesis-ch4-dual-mode-pre-prototype-relaxed",
         "thesis-ch4-pd-pwm"]
scenarios = [epclutch.load_scenario(ROOT / "scenarios" / f"{n}.toml", ["reference.repeat=4"]) for n in NAMES]
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
    runs = list(pool.map(epclutch.simulate, scenarios))
print(f"{'scenario':44s} {'mean |e| [mm]':>14s} {'reach [ms]':>11s} {'switches':>9s}")
for name, run in zip(NAMES, runs):
    m = run.metrics
    print(f"{name:44s} {1e3 * m['mean_abs_position_error_m']:14.3f} {1e3 * m['reach_time_mean_s']:11.0f} {m['input_switches']:9d}")
