#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The tables of docs/thesis-comparison.md "Beyond the thesis: estimation under the production
noise": the Chapter 6 loop with the thesis's dual-mode controller fed by every estimator (seeds
1-5), and 10 minutes under a held reference and at rest (drift of p_A_hat, theta_hat, D_hat).
Runs the CLI; prints markdown. The Table 5.3 rows: tools/compare_ch5.py.

  /usr/bin/python3 tools/compare_estimators.py [CLI] [--jobs N]
"""
import concurrent.futures
import csv
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEEDS = (1, 2, 3, 4, 5)
KINDS = ("full-order", "adaptive-reduced-order", "gradient", "full-order-filtered", "ekf", "ukf")
MAIN = "thesis-ch6-observer-dual-mode.toml"
HELD = ("reference.kind=steps", "reference.steps=[[0.0,0.0],[0.5,0.01]]", "reference.length_s=600.0", "reference.repeat=1")
REST = ("reference.kind=steps", "reference.steps=[[0.0,0.0]]", "reference.length_s=600.0", "reference.repeat=1")


def run(cli, overrides, seed=1, trace=False):
    with tempfile.TemporaryDirectory() as out:
        cmd = [cli, "simulate", str(ROOT / "scenarios" / MAIN), "--out", out, "--force", "--seed", str(seed)]
        for o in overrides:
            cmd += ["--set", o]
        subprocess.run(cmd, check=True, capture_output=True)
        m = json.loads((pathlib.Path(out) / "metrics.json").read_text())
        if not trace:
            return m, None
        cols = {"t_s": [], "p_a_pa": [], "p_a_hat_pa": [], "theta_hat_1": [], "theta_hat_2": [], "d_hat": [], "u": []}
        with open(pathlib.Path(out) / "trace.csv") as f:
            for row in csv.DictReader(f):
                for k in cols:
                    cols[k].append(float(row[k]))
        return m, cols


def window(cols, key, t0, t1):
    return statistics.mean(v for t, v in zip(cols["t_s"], cols[key]) if t0 <= t < t1)


def agg(v, fmt):
    return (fmt % statistics.mean(v)) + " (" + (fmt % min(v)) + "-" + (fmt % max(v)) + ")"


def main(argv):
    cli = argv[1] if len(argv) > 1 and not argv[1].startswith("--") else str(ROOT / "build/release/bin/epclutch")
    jobs = int(argv[argv.index("--jobs") + 1]) if "--jobs" in argv else 2
    pool = concurrent.futures.ThreadPoolExecutor(jobs)
    loop = {k: [pool.submit(run, cli, (f"observer.kind={k}",), s) for s in SEEDS] for k in KINDS}
    print("The Chapter 6 loop: the thesis's dual-mode controller fed by each estimator, 150 s, seeds 1-5: mean (min-max)\n")
    print("| estimator | floor ratio | mean abs pressure error | input switches | 2.2.1 met | command |")
    print("|---|---|---|---|---|---|")
    for k in KINDS:
        ms = [f.result()[0] for f in loop[k]]
        print(f"| {k} | " + agg([m["floor_ratio"] for m in ms], "%.3f") + " | "
              + agg([m["mean_abs_pressure_error_pa"] / 1e3 for m in ms], "%.2f kPa") + " | "
              + agg([m["input_switches"] for m in ms], "%.0f") + " | "
              + agg([100 * m.get("engagement_steps_meeting_requirement", 0) for m in ms], "%.0f %%")
              + f" | `epclutch simulate scenarios/{MAIN} --set observer.kind={k} --seed S --out DIR` |")

    drift = {(k, name): pool.submit(run, cli, (f"observer.kind={k}",) + sets, 1, True) for k in KINDS for name, sets in (("held", HELD), ("rest", REST))}
    print("\nTen minutes under a held reference (10 mm from 0.5 s) and at rest (0 mm), the same loop, seed 1: "
          "the change of the 30 s means from 5 to 10 minutes, and the largest |p_A_hat - p_A| over the last 5 minutes\n")
    print("| estimator | run | p_A_hat change | theta_hat_1 change | D_hat change | max pressure error | input switches after 5 min |")
    print("|---|---|---|---|---|---|---|")
    for k in KINDS:
        for name in ("held", "rest"):
            m, c = drift[(k, name)].result()
            dp = window(c, "p_a_hat_pa", 570, 600) - window(c, "p_a_hat_pa", 300, 330)
            dt = window(c, "theta_hat_1", 570, 600) - window(c, "theta_hat_1", 300, 330)
            dd = window(c, "d_hat", 570, 600) - window(c, "d_hat", 300, 330)
            err = max(abs(a - b) for t, a, b in zip(c["t_s"], c["p_a_hat_pa"], c["p_a_pa"]) if t >= 300)
            sw = sum(1 for t, a, b in zip(c["t_s"][1:], c["u"][1:], c["u"]) if t >= 300 and a != b)
            print(f"| {k} | {name} | {dp / 1e3:+.2f} kPa | {dt:+.3f} | {dd:+.0f} N s/m | {err / 1e3:.1f} kPa | {sw} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
