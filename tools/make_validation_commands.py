#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes scenarios/data/thesis-ch6-validation-commands.csv: a 1.2 s on/off command profile
(t_s,u at 1 ms) that disengages the clutch, steps it back through the engagement zone and
vents it, in the manner of the model validation of thesis 6.1.1 (Figure 6.2)."""
import sys

# (start s, end s, u) segments; u = 0 elsewhere
SEGMENTS = [
    (0.050, 0.105, 1),   # fill: disengage past the engagement zone
    (0.400, 0.425, -1),  # first exhaust pulse
    (0.600, 0.606, -1),
    (0.750, 0.756, -1),
    (0.900, 0.906, -1),
    (1.050, 1.150, -1),  # vent: engage fully
]

def main(path):
    with open(path, "w") as f:
        f.write("t_s,u\n")
        for k in range(1200):
            t = k * 1e-3
            u = 0
            for a, b, v in SEGMENTS:
                if a - 1e-9 <= t < b - 1e-9:
                    u = v
            f.write(f"{k / 1000:.3f},{u}\n")

if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "scenarios/data/thesis-ch6-validation-commands.csv")
