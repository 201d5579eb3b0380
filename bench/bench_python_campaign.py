#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""How campaigns scale with workers: threads (the C++ runner), a ProcessPoolExecutor and Dask.

One campaign (the main job's thesis design, 10 s runs, the load weights varied) run on 1 and on
2 workers of each executor, alternating, in this one process; prints the wall times, the
speed-ups and Dask's cost over the threads. Dask runs on a LocalCluster of worker processes on
loopback (Debian's python3-distributed), its start-up not counted.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/bench_python_campaign.py [--runs 200] [--repeat 3]
"""
import argparse
import concurrent.futures
import pathlib
import statistics
import time

import epclutch

ROOT = pathlib.Path(__file__).resolve().parent.parent


def spec(runs):
    return {
        "base": str(ROOT / "scenarios/thesis-ch6-observer-dual-mode.toml"),
        "runs": runs,
        "vary": {"plant.theta": {"dist": "uniform", "low": [2.4, 5.0], "high": [4.0, 7.5]}},
        "compare": [{"name": "thesis", "set": ["simulation.duration_s=10.0", "controller.epsilon=1.2250641504019348e-06"]}],
    }


def timed(f):
    t0 = time.monotonic()
    r = f()
    return time.monotonic() - t0, r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3, help="campaigns per configuration (the median is reported)")
    a = ap.parse_args()
    s = spec(a.runs)
    times, csv = {}, set()

    def record(name, f):
        t, r = timed(f)
        times.setdefault(name, []).append(t)
        csv.add(r.runs_csv)

    pools = {w: concurrent.futures.ProcessPoolExecutor(w) for w in (1, 2)}
    clusters = {}
    try:
        import distributed
        for w in (1, 2):
            cl = distributed.LocalCluster(n_workers=w, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
            clusters[w] = (cl, distributed.Client(cl))
    except ImportError:
        print("python3-distributed is not installed: Dask not measured")
    for pool in pools.values():  # warm the worker processes (import, first task)
        epclutch.campaign(spec(4), executor=pool)
    for _, client in clusters.values():
        epclutch.campaign(spec(4), executor=client)
    for _ in range(a.repeat):
        for w in (1, 2):
            record(f"threads x{w}", lambda: epclutch.campaign(s, jobs=w))
            record(f"processes x{w}", lambda: epclutch.campaign(s, executor=pools[w]))
            if w in clusters:
                record(f"dask x{w}", lambda: epclutch.campaign(s, executor=clusters[w][1]))
    for cl, client in clusters.values():
        client.close()
        cl.close()
    for pool in pools.values():
        pool.shutdown()
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"{a.runs} runs of 10 s, median of {a.repeat}; runs.csv identical across all: {len(csv) == 1}")
    for k, v in med.items():
        print(f"  {k:14s} {v:7.3f} s  {a.runs / v:7.1f} runs/s")
    for kind in ("threads", "processes", "dask"):
        if f"{kind} x2" in med:
            print(f"  {kind}: 2 workers {med[f'{kind} x1'] / med[f'{kind} x2']:.2f}x one worker")
    if "dask x2" in med:
        print(f"  dask x2 against threads x2: {med['dask x2'] / med['threads x2']:.2f}x the time")


if __name__ == "__main__":
    main()
