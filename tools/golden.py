#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Golden results of every scenario: runs `epclutch simulate` on each file under scenarios/
(and `epclutch observe` of every observer kind over the simulated truck log) and compares the SHA-256 of trace.csv and of metrics.json (without the wall-clock keys) with
tests/golden/scenario-hashes.txt. A refactoring that must not change results is checked by it;
a change that is meant to change results rewrites the file with --update, in its own commit.

  /usr/bin/python3 tools/golden.py CLI [--update] [--jobs N]
"""
import concurrent.futures
import hashlib
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "scenario-hashes.txt"
WALL_CLOCK = ("wall_time_s", "realtime_factor")
LABELS = ("modes",)  # the names of the controller's mode codes: what the kind declares, not a result


OBSERVERS = ("reduced-order", "adaptive-reduced-order", "full-order", "gradient", "full-order-filtered", "ekf", "ukf")
TRUCK_LOG = "scenarios/thesis-ch5-truck-log.toml"


def digest(cli, scenario, out, observer=None):
    if observer is None:
        cmd = [cli, "simulate", str(scenario), "--out", str(out)]
    else:  # observe the simulated truck log (written beside, by the simulate run of that scenario)
        log = out.parent / "truck" / "trace.csv"
        cmd = [cli, "observe", str(log), "--observer", observer, "--window", "140,150", "--out", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        return f"exit-{run.returncode}", f"exit-{run.returncode}"
    trace = hashlib.sha256((out / "trace.csv").read_bytes()).hexdigest()
    metrics = json.loads((out / "metrics.json").read_text())
    for key in WALL_CLOCK + LABELS:
        metrics.pop(key, None)
    text = json.dumps(metrics, sort_keys=True, separators=(",", ":"))
    return trace, hashlib.sha256(text.encode()).hexdigest()


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    cli, update = argv[1], "--update" in argv
    jobs = int(argv[argv.index("--jobs") + 1]) if "--jobs" in argv else 2
    # scenarios/campaigns/ and scenarios/tuning/ hold campaign and tune files, not scenarios (their
    # runs are tested in tests/app)
    scenarios = sorted(p.relative_to(ROOT) for p in (ROOT / "scenarios").rglob("*.toml") if p.parent.name not in ("campaigns", "tuning"))
    with tempfile.TemporaryDirectory() as tmp, concurrent.futures.ThreadPoolExecutor(jobs) as pool:
        tmp = pathlib.Path(tmp)
        now = {TRUCK_LOG: digest(cli, ROOT / TRUCK_LOG, tmp / "truck")}
        futures = {str(s): pool.submit(digest, cli, ROOT / s, tmp / str(i)) for i, s in enumerate(scenarios) if str(s) != TRUCK_LOG}
        futures.update({f"observe:{k}": pool.submit(digest, cli, None, tmp / k, k) for k in OBSERVERS})
        now.update({s: f.result() for s, f in futures.items()})
    if update:
        lines = [f"{s} {t} {m}" for s, (t, m) in sorted(now.items())]
        GOLDEN.write_text("# scenario, sha256 of trace.csv, sha256 of metrics.json without wall-clock keys (tools/golden.py)\n"
                          + "\n".join(lines) + "\n")
        print(f"golden: wrote {len(lines)} scenarios to {GOLDEN.relative_to(ROOT)}")
        return 0
    want = {}
    for line in GOLDEN.read_text().splitlines():
        if line and not line.startswith("#"):
            s, t, m = line.split()
            want[s] = (t, m)
    bad = 0
    for s in sorted(set(want) | set(now)):
        if s not in want:
            print(f"golden: {s}: new scenario without a golden entry (run with --update)")
            bad += 1
        elif s not in now:
            print(f"golden: {s}: golden entry of a scenario that no longer exists")
            bad += 1
        else:
            for what, w, n in (("trace.csv", want[s][0], now[s][0]), ("metrics.json", want[s][1], now[s][1])):
                if w != n:
                    print(f"golden: {s}: {what} differs ({n[:12]} instead of {w[:12]})")
                    bad += 1
    print(f"{len(now) - len({s for s in now if s in want and now[s] != want[s]})} passed, "
          f"{len({s for s in now if s not in want or now[s] != want[s]})} failed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
