# SPDX-License-Identifier: Apache-2.0
"""Example 3: fit the clutch load (Appendix A) to the synthetic log with known theta, with and
without the sensor offset, and compare with the truth.  /usr/bin/python3 examples/03_fit_the_load.py"""
import pathlib

import epclutch

ROOT = pathlib.Path(__file__).resolve().parent.parent
TRUE = [9.385e5, -0.5817e5, 0.3909e5]
log = epclutch.simulate(ROOT / "scenarios/thesis-appendix-a-log.toml").trace
for offset in (False, True):
    fit = epclutch.identify(log, theta0=[0.5 * t for t in TRUE], fit_offset=offset)
    errs = ", ".join(f"{(a - b) / s:+.1f}" for a, b, s in zip(fit["theta"], TRUE, fit["theta_std"]))
    print(f"fit_offset={offset!s:5}: theta = {[round(x) for x in fit['theta']]}, (theta - truth) / std = [{errs}], "
          f"offset {1e3 * fit['offset_m']:.4f} mm, {fit['iterations']} iterations, {fit['wall_time_s']:.2f} s")
