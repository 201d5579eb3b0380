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
rows = [
    ("mean |y - ref|", lambda m: mm(m["mean_abs_position_error_m"]), mm(thesis["floor_mean_abs_position_error_m"]), "0.963 mm"),
    ("floor ratio (achieved / floor)", lambda m: "%.2f" % m["floor_ratio"], "1.00", "-"),
    ("engagement steps meeting 2.2.1", lambda m: "%.0f %%" % (100 * m.get("engagement_steps_meeting_requirement", 0)), "100 %", "-"),
    ("valve openings", per_step, "%d (1.0/step)" % thesis["steps"], "-"),
    ("input switches", lambda m: "%d" % m["input_switches"], "-", "247"),
    ("mean |p_A_hat - p_A|", lambda m: "%.2f kPa" % (1e-3 * m["mean_abs_pressure_error_pa"]), "-", "14.03 kPa"),
    ("theta_hat at the end", lambda m: "[%s]" % ", ".join("%.2f" % t for t in m["theta_hat_final"]), "[3, 6]", "-"),
    ("D_hat at the end", lambda m: "%.0f" % m["d_hat_final"], "2500", "-"),
    ("real-time factor (loop)", lambda m: "%.0f" % m["realtime_factor"], "-", "-"),
]
print("\nthe main job, %.0f s, seed 1 (%s)" % (thesis["duration_s"], ", ".join(sys.argv[1:5])))
head = ("", "thesis dual-mode", "predictive", "predictive", "recommended", "physical", "thesis")
sub = ("", "full-order obs.", "Kalman filter", "full-order obs.", "for a fleet", "floor", "Table 6.2")
fmt = "  %-32s %-18s %-18s %-18s %-18s %-15s %s"
print(fmt % head)
print(fmt % sub)
for name, f, floor, table in rows:
    print(fmt % (name, f(thesis), f(pred), f(full), f(rec), floor, table))
print("\n  recommended for a fleet (scenarios/epclutch-recommended.toml): on the 500 worn, cold, low-supply clutches of")
print("  scenarios/campaigns/worn-cold-low-supply.toml it meets 2.2.1 on 94 % of the engagement steps at 1.4 openings per")
print("  step, against 50 % for the predictive controller with the plain Kalman filter, 16 % for the thesis's design and")
print("  95 % for the production PD + PWM controller at 48 openings per step (docs/campaigns.md)")
PY
