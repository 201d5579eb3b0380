#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Sets up, builds and runs the main job: the observer-based dual-mode control of thesis
# Chapter 6 with a position sensor only (scenarios/thesis-ch6-observer-dual-mode.toml, 150 s),
# and the same job with the predictive on/off controller (epclutch-predictive-ekf.toml, fed by the
# extended Kalman filter; epclutch-predictive-observer.toml, by the thesis's full-order observer),
# then prints them side by side with the physical floor and the thesis's Table 6.2.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
out=${1:-out/main}
# the thesis's design and the predictive one on the same 150 s, the same plant, noise and seed
build/release/bin/epclutch simulate scenarios/thesis-ch6-observer-dual-mode.toml --out "$out" --force
build/release/bin/epclutch simulate scenarios/epclutch-predictive-ekf.toml --out "$out-predictive" --force
build/release/bin/epclutch simulate scenarios/epclutch-predictive-observer.toml --out "$out-predictive-full-order" --force
# the design recommended for a fleet with one nominal calibration (docs/campaigns.md)
build/release/bin/epclutch simulate scenarios/epclutch-recommended.toml --out "$out-recommended" --force
/usr/bin/python3 - "$out" "$out-predictive" "$out-predictive-full-order" "$out-recommended" <<'PY'
import json, sys
thesis, pred, full, rec = (json.load(open(d + "/metrics.json")) for d in sys.argv[1:5])
mm = lambda v: "%.3f mm" % (1e3 * v)
def per_step(m):
    return "%d (%.1f/step)" % (m["valve_openings"], m["valve_openings"] / m["steps"])
# the floor column holds bounds only (what no controller can beat on this plant and reference)
rows = [
    ("mean |y - ref|", lambda m: mm(m["mean_abs_position_error_m"]), mm(thesis["floor_mean_abs_position_error_m"]), "0.963 mm"),
    ("floor ratio (achieved / floor)", lambda m: "%.2f" % m["floor_ratio"], "-", "-"),
    ("engagement steps meeting 2.2.1", lambda m: "%.0f %%" % (100 * m.get("engagement_steps_meeting_requirement", 0)), "-", "-"),
    ("valve openings", per_step, "-", "-"),
    ("input switches", lambda m: "%d" % m["input_switches"], "-", "247"),
    ("controller switches", lambda m: "%d" % m["controller_switches"] if "controller_switches" in m else "-", "-", "2163"),
    ("mean |p_A_hat - p_A|", lambda m: "%.2f kPa" % (1e-3 * m["mean_abs_pressure_error_pa"]), "-", "14.03 kPa"),
    ("theta_hat at the end (plant [3, 6])", lambda m: "[%s]" % ", ".join("%.2f" % t for t in m["theta_hat_final"]), "-", "-"),
    ("D_hat at the end (plant 2500)", lambda m: "%.0f" % m["d_hat_final"], "-", "-"),
    ("real-time factor (loop)", lambda m: "%.0f" % m["realtime_factor"], "-", "-"),
]
print("\nthe main job, %.0f s, seed 1 (%s)" % (thesis["duration_s"], ", ".join(sys.argv[1:5])))
print("  2.2.1: the thesis's requirement on an engagement step: reach the set point within 0.1 s, then stay within 0.2 mm")
head = ("", "our run of the", "predictive", "predictive", "recommended", "physical", "thesis")
sub = ("", "thesis dual-mode", "Kalman filter", "full-order obs.", "for a fleet", "floor (bound)", "Table 6.2 *")
fmt = "  %-37s %-18s %-18s %-18s %-18s %-15s %s"
print(fmt % head)
print(fmt % sub)
for name, f, floor, table in rows:
    print(fmt % (name, f(thesis), f(pred), f(full), f(rec), floor, table))
print("\n  * Table 6.2 is the thesis's published simulation of its dual-mode design with the full-order observer: our run of the")
print("    same design misses it (%.3f against 0.963 mm, %d against 247 input switches, %d against 2163 controller switches;" %
      (1e3 * thesis["mean_abs_position_error_m"], thesis["input_switches"], thesis.get("controller_switches", 0)))
print("    the computed epsilon keeps the controller global, and the thesis does not say over how long it counts:")
print("    docs/thesis-comparison.md, Table 6.2 and its switch counts; scenarios/thesis-ch6-observer-dual-mode-relaxed.toml)")
print("\n  recommended for a fleet (scenarios/epclutch-recommended.toml): on the 500 worn, cold, low-supply clutches of")
print("  scenarios/campaigns/worn-cold-low-supply.toml it meets 2.2.1 on 94 % of the engagement steps at 1.4 openings per")
print("  step, against 50 % for the predictive controller with the plain Kalman filter, 16 % for the thesis's design and")
print("  95 % for the production PD + PWM controller at 48 openings per step (docs/campaigns.md)")
PY
