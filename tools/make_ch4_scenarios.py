#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes the Chapter 4 scenarios into scenarios/ (run from the repository root).

Plant: preset thesis-ch5 with the exponential load (4.2) of Table 4.3 for the valve set's
experiment (pre-prototype: K_l 4000, L_l 500; prototype: K_l 5300, L_l 700; M_l 20000), so
that in the nominal runs the controller's load model matches the plant's load. Full-state
feedback: pressure sensor on, velocity from the 40 rad/s filter of 4.1.1, production position
noise (2.2.4), the valve set's delays. Two clutch sequences (5 s)."""

PLANT = {
    "pre-prototype": (4000, 500, 20000),
    "prototype": (5300, 700, 20000),
}
RELAXED = {"pre-prototype": 10.0, "prototype": 1e-4}


def scenario(title, cmd_name, valves, kind, preset=None, extra=(), load=None):
    k, l, m = PLANT[valves] if load is None else load
    lines = [
        f"# {title}",
        f"#   epclutch simulate scenarios/{cmd_name}.toml --out out/{cmd_name}",
        "",
        "[plant]",
        'preset = "thesis-ch5"',
        'load_basis = "exponential"',
        f"load_exp_k_n = {k:.1f}",
        f"load_exp_l_per_m = {l:.1f}",
        f"load_exp_m_n_per_m = {m:.1f}",
        "",
        "[valves]",
        f'preset = "{valves}"',
        "",
        "[sensors]",
        "pressure = true",
        "",
        "[controller]",
        f'kind = "{kind}"',
    ]
    if preset:
        lines.append(f'preset = "{preset}"')
    lines += list(extra)
    lines += ["", "[reference]", 'kind = "clutch-sequence"', "repeat = 2", "", "[simulation]", "seed = 1", ""]
    with open(f"scenarios/{cmd_name}.toml", "w") as f:
        f.write("\n".join(lines))


for valves in ("pre-prototype", "prototype"):
    for kind in ("local", "global", "dual-mode"):
        name = f"thesis-ch4-{kind}-{valves}"
        extra = ['epsilon = "auto"  # the attraction level of Remark 4.2.3, computed'] if kind == "dual-mode" else []
        scenario(f"4.5.1 / 4.5.3 (Tables 4.4, 4.6): {kind} controller, {valves} tuning and valves, nominal load",
                 name, valves, kind, valves, extra)
    name = f"thesis-ch4-dual-mode-{valves}-relaxed"
    scenario(f"Remark 4.4.2: dual-mode controller, {valves}, epsilon relaxed to {RELAXED[valves]:g}",
             name, valves, "dual-mode", valves, [f"epsilon = {RELAXED[valves]:g}"])

for level, kl in (("low", 3500.0), ("high", 6500.0)):
    for kind in ("local", "global", "dual-mode"):
        name = f"thesis-ch4-{kind}-load-{level}"
        extra = [f"load_exp_k_n = {kl:.1f}  # the controller's model; the plant has K_l = 4000 (4.5.2)"]
        if kind == "dual-mode":
            extra.append('epsilon = "auto"')
        scenario(f"4.5.2 (Table 4.5): {kind} controller with a {level} load model (K_l = {kl:g}) against K_l = 4000",
                 name, "pre-prototype", kind, "pre-prototype", extra)

scenario("The production baseline (1.2): PD position control with PWM duties, position measurement only; "
         "pre-prototype plant and valves (tuning: tools/tune_pd_pwm.sh)",
         "thesis-ch4-pd-pwm", "pre-prototype", "pd-pwm", None, ["kp = 1000.0", "kd = 10.0", "deadband_m = 0.4e-3"])
