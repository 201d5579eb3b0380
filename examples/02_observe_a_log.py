# SPDX-License-Identifier: Apache-2.0
"""Example 2: make the truck-log stand-in, run every observer of Chapter 5 over it from a poor start
and compare their pressure errors over the last 10 s.  /usr/bin/python3 examples/02_observe_a_log.py"""
import pathlib

import epclutch

ROOT = pathlib.Path(__file__).resolve().parent.parent
log = epclutch.simulate(ROOT / "scenarios/thesis-ch5-truck-log.toml").trace  # a dict of arrays is a log too
for kind in ("reduced-order", "adaptive-reduced-order", "full-order", "gradient"):
    obs = epclutch.observe(log, kind, ["observer.theta0=[10,10]", "observer.d0=50"], window=(140.0, 150.0))
    print(f"{kind:24s} pressure error 140-150 s: mean {1e-3 * obs.metrics['mean_abs_pressure_error_pa']:6.2f} kPa")
