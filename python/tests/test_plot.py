"""Every plot function draws a non-empty PNG of the expected size; the module's command line."""
import struct
import subprocess
import sys

import matplotlib.pyplot as plt
import pytest

import epclutch
from epclutch import plot

W, H = int(plot.SIZE[0] * plot.DPI), int(plot.SIZE[1] * plot.DPI)


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def run(src):
    return epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=3"])


@pytest.mark.parametrize("name", ["position", "pressure", "valves", "parameters", "load"])
def test_each_plot_is_a_png_of_the_expected_size(run, tmp_path, name):
    fn = getattr(plot, name)
    fig = fn(run, "thesis-ch3", [3.0, 6.0]) if name == "load" else fn(run)
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=plot.DPI)
    plt.close(fig)
    assert path.stat().st_size > 20_000  # axes, curves and text: far above an empty canvas
    assert png_size(path) == (W, H)


def test_zoom_window_is_the_last_whole_sequence():
    import numpy as np

    assert plot.zoom_window(np.arange(0, 10.0005, 0.001)) == (7.5, 10.0)
    assert plot.zoom_window(np.arange(0, 3.0, 0.001)) == (0.0, 2.5)


def test_command_line_writes_the_figures_of_a_run_folder(src, tmp_path):
    epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=2"], out=tmp_path / "run")
    r = subprocess.run([sys.executable, "-m", "epclutch.plot", str(tmp_path / "run")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("position", "pressure", "valves", "parameters", "load"):
        assert png_size(tmp_path / "run" / f"{name}.png") == (W, H)
    bad = subprocess.run([sys.executable, "-m", "epclutch.plot", str(tmp_path / "nothing")], capture_output=True, text=True)
    assert bad.returncode == 2 and "trace.csv" in bad.stderr
