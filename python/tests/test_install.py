# SPDX-License-Identifier: Apache-2.0
"""`pip install .` into a fresh environment with numpy (a venv over Debian's packages), offline and
without build isolation, CMake underneath; the installed package runs outside the source tree and
gives the build's results. Skipped, with a message, without pip or venv."""
import json
import os
import pathlib
import subprocess
import sys

import pytest


def test_pip_install_into_a_venv_and_run_outside_the_source_tree(src, tmp_path):
    import epclutch

    try:
        import pip  # noqa: F401
        import venv  # noqa: F401
    except ImportError as e:
        pytest.skip(f"pip or venv is missing ({e}; apt-get install python3-pip python3-venv): pip install . is not tested")
    # the build tree this test runs from: pip's CMake step rebuilds only what changed there
    build = pathlib.Path(epclutch.__file__).resolve().parents[2]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["EPCLUTCH_BUILD_DIR"] = str(build)
    env["PIP_NO_INDEX"] = "1"
    venv_dir = tmp_path / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv_dir)], capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"python3 -m venv fails ({made.stderr.strip()[-200:]}; apt-get install python3-venv)")
    py = venv_dir / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", str(src)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    code = ("import epclutch, json, sys; r = epclutch.simulate(sys.argv[1]);"
            "print(json.dumps({'file': epclutch.__file__, 'metrics': {k: v for k, v in r.metrics.items() if k not in ('wall_time_s', 'realtime_factor')}}))")
    run = subprocess.run([str(py), "-c", code, str(src / "scenarios/thesis-ch4-pd-pwm.toml")], capture_output=True, text=True, env=env,
                         cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert str(venv_dir) in out["file"], "imported from the venv, not the source or build tree"
    here = epclutch.simulate(src / "scenarios/thesis-ch4-pd-pwm.toml").metrics
    assert out["metrics"] == {k: v for k, v in here.items() if k not in ("wall_time_s", "realtime_factor")}


def test_the_installed_package_has_the_command_and_the_scenarios_by_name(src, tmp_path):
    """The `epclutch` entry point in the venv is the build's CLI; scenarios are package data, found
    by name from a folder outside the source tree, by the CLI and by Python."""
    import epclutch

    try:
        import pip  # noqa: F401
        import venv  # noqa: F401
    except ImportError as e:
        pytest.skip(f"pip or venv is missing ({e}; apt-get install python3-pip python3-venv): the wheel is not tested")
    build = pathlib.Path(epclutch.__file__).resolve().parents[2]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "EPCLUTCH_CLI", "EPCLUTCH_SCENARIOS_PATH")}
    env["EPCLUTCH_BUILD_DIR"] = str(build)
    env["PIP_NO_INDEX"] = "1"
    venv_dir = tmp_path / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv_dir)], capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip(f"python3 -m venv fails ({made.stderr.strip()[-200:]}; apt-get install python3-venv)")
    py, exe = venv_dir / "bin" / "python", venv_dir / "bin" / "epclutch"
    r = subprocess.run([str(py), "-m", "pip", "install", "--no-build-isolation", "--no-index", "--no-deps", str(src)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    run = lambda *args: subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, cwd=elsewhere)  # noqa: E731
    version = run(exe, "--version")
    assert version.returncode == 0 and version.stdout.strip() == "epclutch 0.1.0", version.stdout + version.stderr
    assert run(py, "-m", "epclutch", "--version").stdout == version.stdout
    # the CLI by name, from another folder: the package's scenarios are searched first
    sim = run(exe, "simulate", "thesis-ch4-pd-pwm", "--out", "pd", "--quiet")
    assert sim.returncode == 0, sim.stderr
    here = epclutch.simulate(src / "scenarios/thesis-ch4-pd-pwm.toml").metrics
    there = json.loads((elsewhere / "pd" / "metrics.json").read_text())
    for k in ("mean_abs_position_error_m", "input_switches", "valve_openings"):
        assert there[k] == here[k], k
    missing = run(exe, "simulate", "no-such-scenario", "--out", "x")
    assert missing.returncode == 2 and str(venv_dir) in missing.stderr and "scenarios" in missing.stderr, missing.stderr
    # a campaign by its name under scenarios/, its base found beside it
    camp = run(exe, "campaign", "campaigns/worn-cold-low-supply", "--set", "runs=2", "--set", "simulation.duration_s=1", "--out", "c",
               "--quiet", "--jobs", "1")
    assert camp.returncode == 0, camp.stderr
    # Python by name: the scenario is the package's file
    code = ("import epclutch, json; s = epclutch.load_scenario('thesis-ch6-observer-dual-mode');"
            "print(json.dumps({'file': s.file, 'package': epclutch.__file__}))")
    out = run(py, "-c", code)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    assert got["file"].startswith(str(venv_dir)) and got["file"].endswith("scenarios/thesis-ch6-observer-dual-mode.toml"), got
    # tune and campaign files by name too (epclutch.tune reads its file in Python)
    found = run(py, "-c", "import epclutch; print(epclutch._core.find_input_file('tuning/pd-pwm-error-against-openings'))")
    assert found.stdout.strip().startswith(str(venv_dir)) and found.stdout.strip().endswith(".toml"), found.stdout + found.stderr
