#!/usr/bin/env bash
# Sets up, builds and runs the main job: the observer-based dual-mode control of thesis
# Chapter 6 with a position sensor only (scenarios/thesis-ch6-observer-dual-mode.toml, 150 s),
# then prints its headline metrics beside the thesis's Table 6.2 and the physical floor.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
out=${1:-out/main}
build/release/bin/epclutch simulate scenarios/thesis-ch6-observer-dual-mode.toml --out "$out" --force
/usr/bin/python3 - "$out/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
rows = [
    ("mean |y - ref|", "%.3f mm" % (1e3 * m["mean_abs_position_error_m"]), "0.963 mm"),
    ("floor of that (epclutch bound)", "%.3f mm" % (1e3 * m["floor_mean_abs_position_error_m"]), "-"),
    ("floor ratio (achieved / floor)", "%.2f" % m["floor_ratio"], "-"),
    ("engagement steps meeting 2.2.1", "%.0f %%" % (100 * m.get("engagement_steps_meeting_requirement", 0)), "-"),
    ("mean |p_A_hat - p_A|", "%.2f kPa" % (1e-3 * m["mean_abs_pressure_error_pa"]), "14.03 kPa"),
    ("input switches", "%d" % m["input_switches"], "247"),
    ("controller switches", "%d" % m.get("controller_switches", 0), "2163"),
    ("theta_hat, D_hat at the end", "[%s], %.0f" % (", ".join("%.2f" % t for t in m["theta_hat_final"]), m["d_hat_final"]), "-"),
    ("real-time factor (loop)", "%.0f" % m["realtime_factor"], "-"),
]
print("\nheadline metrics (%s, %.0f s)        ours          thesis Table 6.2" % (sys.argv[1], m["duration_s"]))
for name, ours, thesis in rows:
    print("  %-36s %-14s %s" % (name, ours, thesis))
PY
