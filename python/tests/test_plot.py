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


def test_a_campaign_folder_gets_its_distributions(src, tmp_path):
    spec = {
        "base": str(src / "scenarios/thesis-ch6-observer-dual-mode.toml"),
        "runs": 6,
        "vary": {"plant.theta": {"dist": "uniform", "low": [2.4, 5.0], "high": [4.0, 7.5]}},
        "compare": [{"name": "thesis", "set": ["simulation.duration_s=1.0"]},
                    {"name": "ours", "base": str(src / "scenarios/epclutch-predictive-ekf.toml"), "set": ["simulation.duration_s=1.0"]}],
    }
    epclutch.campaign(spec, out=tmp_path / "c")
    r = subprocess.run([sys.executable, "-m", "epclutch.plot", str(tmp_path / "c")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    w, h = png_size(tmp_path / "c" / "campaign.png")
    assert w > 400 and h > 400
    # one panel per distribution, one histogram per configuration, labelled with its median
    fig = plot.campaign(tmp_path / "c")
    panels = [a for a in fig.axes if a.get_visible()]
    assert [a.get_xlabel().split(" ")[0] for a in panels] == ["floor", "valve", "mean", "share"]
    for a in panels:
        labels = [t.get_text() for t in a.get_legend().get_texts()]
        assert labels[0].startswith("thesis (P50 ") and labels[1].startswith("ours (P50 ")
    plt.close(fig)
    # the figure is listed as an epclutch file: a later --force may replace the folder
    assert "campaign.png" in (tmp_path / "c" / ".epclutch-output").read_text().split()
