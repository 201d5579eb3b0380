#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Runs the Chapter 4 scenarios and prints the rows of docs/thesis-comparison.md (Tables 4.4,
4.5, 4.6) as markdown, each with the command that reproduces it. Run from the repository root
after the release build:  /usr/bin/python3 tools/compare_ch4.py [--repeat N]"""
import json, subprocess, sys, tempfile, os

BIN = "build/release/bin/epclutch"
repeat = None
if "--repeat" in sys.argv:
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1])


def run(name):
    with tempfile.TemporaryDirectory() as d:
        cmd = [BIN, "simulate", f"scenarios/{name}.toml", "--out", f"{d}/r", "--quiet"]
        if repeat:
            cmd += ["--set", f"reference.repeat={repeat}"]
        subprocess.run(cmd, check=True)
        return json.load(open(f"{d}/r/metrics.json"))


def mm(m, k):
    return "%.2f mm" % (1e3 * m[k]) if k in m else "-"


def ms(m, k):
    return "%.1f ms" % (1e3 * m[k]) if k in m else "-"


def cmd(name):
    return f"`epclutch simulate scenarios/{name}.toml --out out/{name}`"


print("### Table 4.4 (nominal) and 4.6 (valve sets)\n")
print("| controller | valves | mean abs error | reach | settle | unsettled | input switches | valve openings | controller switches | meets 2.2.1 | command |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for valves in ("pre-prototype", "prototype"):
    for kind in ("local", "global", "dual-mode", "dual-mode-relaxed"):
        name = f"thesis-ch4-{kind}-{valves}" if kind != "dual-mode-relaxed" else f"thesis-ch4-dual-mode-{valves}-relaxed"
        m = run(name)
        print(f"| {kind} | {valves} | {mm(m, 'mean_abs_position_error_m')} | {ms(m, 'reach_time_mean_s')} | "
              f"{ms(m, 'settle_time_mean_s')} | {m['unsettled_steps']}/{m['steps']} | {m['input_switches']} | "
              f"{m['valve_openings']} | {m.get('controller_switches', '-')} | "
              f"{m.get('engagement_steps_meeting_requirement', 0):.2f} | {cmd(name)} |")
m = run("thesis-ch4-pd-pwm")
print(f"| pd-pwm (baseline) | pre-prototype | {mm(m, 'mean_abs_position_error_m')} | {ms(m, 'reach_time_mean_s')} | "
      f"{ms(m, 'settle_time_mean_s')} | {m['unsettled_steps']}/{m['steps']} | {m['input_switches']} | {m['valve_openings']} | - | "
      f"{m.get('engagement_steps_meeting_requirement', 0):.2f} | {cmd('thesis-ch4-pd-pwm')} |")

print("\n### Table 4.5 (load model off: controller K_l = 3500 / 6500, plant K_l = 4000)\n")
print("| controller | K_l = 3500 | K_l = 6500 | commands |")
print("|---|---|---|---|")
for kind in ("local", "global", "dual-mode"):
    lo, hi = run(f"thesis-ch4-{kind}-load-low"), run(f"thesis-ch4-{kind}-load-high")
    print(f"| {kind} | {mm(lo, 'mean_abs_position_error_m')} | {mm(hi, 'mean_abs_position_error_m')} | "
          f"{cmd(f'thesis-ch4-{kind}-load-low')}, {cmd(f'thesis-ch4-{kind}-load-high')} |")
