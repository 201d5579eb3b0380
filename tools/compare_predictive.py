#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The tables of docs/thesis-comparison.md "Beyond the thesis: the predictive on/off controller":
the main job over seeds 1-5 (the thesis's dual-mode design and the predictive one with each
estimator), the same law under model errors, and the Chapter 4 full-state-feedback scenarios
against the best thesis controller on each. Runs the CLI; prints markdown.

  /usr/bin/python3 tools/compare_predictive.py [CLI] [--jobs N]
"""
import concurrent.futures
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEEDS = (1, 2, 3, 4, 5)


def run(cli, scenario, overrides=(), seed=None):
    with tempfile.TemporaryDirectory() as out:
        cmd = [cli, "simulate", str(ROOT / "scenarios" / scenario), "--out", out, "--force"]
        for o in overrides:
            cmd += ["--set", o]
        if seed is not None:
            cmd += ["--seed", str(seed)]
        subprocess.run(cmd, check=True, capture_output=True)
        return json.loads((pathlib.Path(out) / "metrics.json").read_text())


def row(ms):
    """Mean (min-max) of the headline metrics over runs."""
    def agg(f, fmt):
        v = [f(m) for m in ms]
        if len(v) == 1:
            return fmt % v[0]
        return (fmt % statistics.mean(v)) + " (" + (fmt % min(v)) + "-" + (fmt % max(v)) + ")"
    return [
        agg(lambda m: m["floor_ratio"], "%.3f"),
        agg(lambda m: m["valve_openings"] / m["steps"], "%.2f"),
        agg(lambda m: m["input_switches"], "%.0f"),
        agg(lambda m: 100 * m.get("engagement_steps_meeting_requirement", 0), "%.0f %%"),
        agg(lambda m: 1e3 * m["mean_abs_position_error_m"], "%.3f mm"),
    ]


def main(argv):
    cli = argv[1] if len(argv) > 1 and not argv[1].startswith("--") else str(ROOT / "build/release/bin/epclutch")
    jobs = int(argv[argv.index("--jobs") + 1]) if "--jobs" in argv else 2
    pool = concurrent.futures.ThreadPoolExecutor(jobs)
    main_rows = [
        ("thesis dual-mode, full-order observer", "thesis-ch6-observer-dual-mode.toml", ()),
        ("predictive, full-order observer", "epclutch-predictive-observer.toml", ()),
        ("predictive, full-order observer, its y_hat", "epclutch-predictive-observer.toml", ("controller.position=estimate",)),
        ("predictive, gradient observer", "epclutch-predictive-gradient.toml", ()),
        ("predictive, gradient observer, corrections any time", "epclutch-predictive-gradient.toml", ("controller.corrections=any-time",)),
        ("predictive, adaptation off (true theta, D)", "epclutch-predictive-observer.toml", ("observer.gamma=0", "observer.gamma_d=0")),
        ("predictive, pressure sensor + velocity filter", "epclutch-predictive-pressure-sensor.toml", ()),
        ("predictive, true state", "epclutch-predictive-true-state.toml", ()),
        ("predictive, true state, sub-sample closing, learned landing, braking", "epclutch-predictive-true-state.toml",
         ("controller.prediction_step_s=1e-3", "controller.budget_steps=4000", "controller.closing=sub-sample",
          "controller.landing_rate=0.5", "controller.landing_lead_m=1e-4",
          "controller.max_brake_s=0.014", "controller.brake_after_s=0.095")),
        ("thesis dual-mode, extended Kalman filter", "epclutch-ekf-dual-mode.toml", ()),
        ("predictive, extended Kalman filter", "epclutch-predictive-ekf.toml", ()),
        ("predictive, unscented Kalman filter", "epclutch-predictive-ekf.toml", ("observer.kind=ukf",)),
        ("recommended for a fleet (EKF with flow capacities, sub-sample closing, learned landing, braking)", "epclutch-recommended.toml", ()),
        ("predictive, full-order-filtered observer (7.2)", "epclutch-predictive-observer.toml",
         ("observer.kind=full-order-filtered", "controller.position=estimate")),
    ]
    futures = {name: [pool.submit(run, cli, s, o, seed) for seed in SEEDS] for name, s, o in main_rows}
    print("Main job, 150 s, seeds 1-5: mean (min-max)\n")
    print("| design | floor ratio | openings per step | input switches | 2.2.1 met | mean abs error |")
    print("|---|---|---|---|---|---|")
    for name, s, o in main_rows:
        print("| " + name + " | " + " | ".join(row([f.result() for f in futures[name]])) + " |")

    model = ("controller.model=thesis-ch6", "controller.supply_delay_s=0.002", "controller.exhaust_delay_s=0.0035")
    variants = [
        ("worn clutch (theta = [3.9, 7.8])", ("plant.theta=[3.9,7.8]",)),
        ("lower supply (8 bar)", ("plant.supply_pressure_pa=8e5",)),
        ("valve delays 50 % longer", ("valves.supply_delay_s=0.003", "valves.exhaust_delay_s=0.00525")),
        ("coloured noise (5 ms)", ("sensors.position_noise_correlation_s=0.005",)),
        ("another reference", ("reference.kind=steps",
                               "reference.steps=[[0.0,0.0],[0.3,0.012],[0.9,0.004],[1.5,0.015],[2.1,0.007],[2.6,0.0]]",
                               "reference.length_s=3.0", "reference.repeat=50")),
    ]
    estimators = [("true state", "epclutch-predictive-true-state.toml", ()),
                  ("gradient observer", "epclutch-predictive-gradient.toml", ("observer.model=thesis-ch6",
                                                                               "observer.supply_delay_s=0.002",
                                                                               "observer.exhaust_delay_s=0.0035")),
                  ("extended Kalman filter", "epclutch-predictive-ekf.toml", ("observer.model=thesis-ch6",
                                                                              "observer.supply_delay_s=0.002",
                                                                              "observer.exhaust_delay_s=0.0035"))]
    futures = {(v, e): pool.submit(run, cli, s, model + eo + vo, 1) for v, vo in variants for e, s, eo in estimators}
    print("\nThe same law under model errors (its model: Table 6.1, 2 / 3.5 ms delays), 150 s, seed 1\n")
    print("| change | estimator | floor ratio | openings per step | input switches | 2.2.1 met | mean abs error |")
    print("|---|---|---|---|---|---|---|")
    for v, _ in variants:
        for e, _, _ in estimators:
            print(f"| {v} | {e} | " + " | ".join(row([futures[(v, e)].result()])) + " |")

    ch4 = [("pre-prototype", ("local", "global", "dual-mode")), ("prototype", ("local", "global", "dual-mode"))]
    print("\nChapter 4, full-state feedback (pressure sensor, filtered velocity), 2 sequences, seed 1\n")
    print("| valves | controller | floor ratio | openings per step | input switches | 2.2.1 met | mean abs error |")
    print("|---|---|---|---|---|---|---|")
    for valves, kinds in ch4:
        for k in kinds:
            print(f"| {valves} | thesis {k} | " + " | ".join(row([run(cli, f"thesis-ch4-{k}-{valves}.toml")])) + " |")
        print(f"| {valves} | predictive | " + " | ".join(row([run(cli, f"epclutch-predictive-ch4-{valves}.toml")])) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
