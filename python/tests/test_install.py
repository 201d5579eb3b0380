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
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv_dir)], check=True)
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
