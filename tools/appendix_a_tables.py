#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Appendix A, Tables 1 and 2, for the synthetic stand-in of the truck data.

Simulates scenarios/thesis-appendix-a-log.toml (150 s, known theta), fits it by ballistic and
partitioned ballistic simulation (N = 2, 4, 8, 16, 32) with `epclutch identify`, and prints the
weights (Table 1) and the errors (Table 2: sums of squared position errors [m^2] and of squared
errors of the simulated chamber-A pressure [Pa^2]; the static estimate (A.26) beside it) as
Markdown, with the thesis's figures beside ours.

    /usr/bin/python3 tools/appendix_a_tables.py [--out out/appendix-a]
"""
import argparse
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
CLI = ROOT / "build" / "release" / "bin" / "epclutch"

THESIS_T1 = {  # Appendix A Table 1
    "ballistic": (9.3850e5, -0.5817e5, 0.3909e5), 2: (8.4554e5, -0.1678e5, 0.0971e5), 4: (8.5581e5, -0.2233e5, 0.0),
    8: (9.8251e5, -0.3468e5, 0.5386e5), 16: (8.9178e5, -0.3527e5, 0.0), 32: (8.8767e5, -0.5476e5, 0.0)}
THESIS_T2 = {  # Appendix A Table 2: position error [m^2], pressure error [Pa^2]
    "ballistic": (0.2678e-4, 2.7602e12), 2: (8.8691e-4, 1.7203e12), 4: (8.7327e-4, 1.7330e12), 8: (3.3932e-4, 5.3149e12),
    16: (2.5684e-4, 2.1805e12), 32: (4.1361e-3, 1.020e12)}


def run(*args):
    r = subprocess.run([str(CLI), *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"epclutch {' '.join(args)} failed ({r.returncode}): {r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/appendix-a")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    run("simulate", str(ROOT / "scenarios/thesis-appendix-a-log.toml"), "--out", str(out / "log"), "--force", "--quiet")
    log = str(out / "log" / "trace.csv")
    fits = {}
    for method in ["ballistic", 2, 4, 8, 16, 32]:
        args = ["--method", "ballistic"] if method == "ballistic" else ["--method", "partitioned", "--partitions", str(method)]
        d = out / (f"fit-{method}" if method == "ballistic" else f"fit-N{method}")
        run("identify", log, *args, "--out", str(d), "--force", "--quiet")
        fits[method] = json.loads((d / "fit.json").read_text())

    def name(m):
        return "Ballistic" if m == "ballistic" else f"Part. ball., N={m}"

    def cmd(m):
        tail = "--method ballistic" if m == "ballistic" else f"--method partitioned --partitions {m}"
        return f"`epclutch identify out/appendix-a/log/trace.csv {tail} --out DIR`"

    print("Table 1 (theta; ours: synthetic log with known theta = [9.385e5, -0.5817e5, 0.3909e5], +- one standard error)\n")
    print("| method | thesis theta_1 | thesis theta_2 | thesis theta_3 | ours theta_1 | ours theta_2 | ours theta_3 | iterations | wall [s] | command |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for m, f in fits.items():
        t, s = f["theta"], f["theta_std"]
        th = THESIS_T1[m]
        print(f"| {name(m)} | {th[0]:.4e} | {th[1]:.4e} | {th[2]:.4e} | {t[0]:.4e} +- {s[0]:.1e} | {t[1]:.4e} +- {s[1]:.1e} | "
              f"{t[2]:.4e} +- {s[2]:.1e} | {f['iterations']} | {f['wall_time_s']:.2f} | {cmd(m)} |")
    print("\nTable 2 (sums of squares over the log: position [m^2], pressure [Pa^2])\n")
    print("| method | thesis position | thesis pressure | ours position | ours pressure (simulated p_A) | ours pressure ((A.26)) | ours position rms [mm] | ours pressure rms [kPa] sim / (A.26) |")
    print("|---|---|---|---|---|---|---|---|")
    for m, f in fits.items():
        th = THESIS_T2[m]
        print(f"| {name(m)} | {th[0]:.4e} | {th[1]:.4e} | {f['position_error']:.4e} | {f['pressure_error']:.4e} | "
              f"{f['pressure_error_a26']:.4e} | {1e3 * f['position_rms_m']:.4f} | {1e-3 * f['pressure_rms_pa']:.2f} / {1e-3 * f['pressure_rms_a26_pa']:.2f} |")


if __name__ == "__main__":
    main()
