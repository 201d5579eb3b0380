# SPDX-License-Identifier: Apache-2.0
"""Example 1: run the main job (observer-based dual-mode control, Chapter 6), print its headline
metrics and plot it.  /usr/bin/python3 examples/01_simulate_main_job.py [OUT_DIR]"""
import pathlib
import sys

import epclutch
from epclutch import plot

ROOT = pathlib.Path(__file__).resolve().parent.parent
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/example-01")
run = epclutch.simulate(ROOT / "scenarios/thesis-ch6-observer-dual-mode.toml", out=out, force=True)
m = run.metrics
print(f"mean |y - ref| {1e3 * m['mean_abs_position_error_m']:.4f} mm (floor ratio {m['floor_ratio']:.2f}), "
      f"pressure estimate {1e-3 * m['mean_abs_pressure_error_pa']:.2f} kPa mean error")
for p in plot.plot_run(out):
    print(p)
