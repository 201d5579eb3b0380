#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Do Python threads run epclutch scenarios in parallel? (the GIL is released during runs)

Runs the same set of scenarios sequentially and on a ThreadPoolExecutor of 1, 2 (and N) workers,
alternating, and prints the wall times and the speed-ups measured in this one run.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/bench_python_threads.py [--runs 8] [--repeat 3]
"""
import argparse
import concurrent.futures
import os
import pathlib
import statistics
import time

import epclutch

ROOT = pathlib.Path(__file__).resolve().parent.parent


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=8, help="scenarios per batch")
    ap.add_argument("--repeat", type=int, default=3, help="batches per configuration (the median is reported)")
    a = ap.parse_args()
    scenarios = [epclutch.load_scenario(ROOT / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=20"], seed=k)
                 for k in range(a.runs)]
    workers = sorted({1, 2, os.cpu_count() or 2})
    times = {w: [] for w in ["sequential", *workers]}
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        for s in scenarios:
            epclutch.simulate(s)
        times["sequential"].append(time.perf_counter() - t0)
        for w in workers:
            with concurrent.futures.ThreadPoolExecutor(max_workers=w) as pool:
                t0 = time.perf_counter()
                list(pool.map(epclutch.simulate, scenarios))
                times[w].append(time.perf_counter() - t0)
    base = statistics.median(times["sequential"])
    print(f"{a.runs} runs of the main scenario (50 s each), {os.cpu_count()} cores, median of {a.repeat}:")
    print(f"  sequential          {base:.3f} s")
    for w in workers:
        m = statistics.median(times[w])
        print(f"  {w} thread(s)         {m:.3f} s   speed-up {base / m:.2f}")


if __name__ == "__main__":
    main()
