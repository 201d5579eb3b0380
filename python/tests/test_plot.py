# SPDX-License-Identifier: Apache-2.0
"""Every plot function draws a non-empty PNG of the expected size; the module's command line."""
import struct
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy as np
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
    # what drives the headline metric: a tornado of every sampled column, then its strongest ones
    for conf in ("thesis", "ours"):
        assert png_size(tmp_path / "c" / f"sensitivity-{conf}.png")[0] > 400
        assert f"sensitivity-{conf}.png" in (tmp_path / "c" / ".epclutch-output").read_text().split()
    fig = plot.sensitivity(tmp_path / "c", configuration="thesis", metric="floor_ratio")
    tornado = fig.axes[0]
    assert sorted(t.get_text() for t in tornado.get_yticklabels()) == ["plant.theta_1", "plant.theta_2"]
    assert fig.axes[1].get_xlabel() in ("plant.theta_1", "plant.theta_2")
    plt.close(fig)
    with pytest.raises(ValueError, match="no configuration 'x'"):
        plot.sensitivity(tmp_path / "c", configuration="x")


# ---- the figures draw the run's own truths, fit folders, long runs, titles, axes of one's own, several runs

def _hlines(ax):
    """The y of the horizontal lines of an axis (axhline: two equal y values spanning the axis)."""
    return sorted(float(l.get_ydata()[0]) for l in ax.get_lines() if len(set(map(float, l.get_ydata()))) == 1 and len(l.get_ydata()) == 2)


def test_truths_come_from_the_runs_own_scenario(src):
    run = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml",
                            ["reference.repeat=1", "plant.theta=[5.5,8.5]", "plant.viscous_damping=3100"])
    fig = plot.parameters(run)
    assert _hlines(fig.axes[0]) == [5.5, 8.5]   # not a constant [4, 5] (nor the preset's [3, 6])
    assert _hlines(fig.axes[1]) == [3100.0]
    plt.close(fig)
    # the load with the plant's own knots
    knots = [0.001, 0.002, 0.01]
    run = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml",
                            ["reference.repeat=1", f"plant.load_knots_m={knots}"])
    fig = plot.load(run)
    line = next(l for l in fig.axes[0].get_lines() if l.get_label().startswith("f_l of the plant"))
    want = epclutch.load_curve("thesis-ch3", [3.0, 6.0], knots=knots)
    assert np.allclose(line.get_ydata(), 1e-3 * want["f_l_N"])
    default = epclutch.load_curve("thesis-ch3", [3.0, 6.0])
    assert not np.allclose(line.get_ydata(), 1e-3 * default["f_l_N"])
    plt.close(fig)


def test_an_identify_folder_shows_the_fit(appendix_a_log, tmp_path):
    epclutch.identify(appendix_a_log, out=tmp_path / "fit")
    written = {p.name for p in plot.plot_run(tmp_path / "fit")}
    assert {"position.png", "pressure.png"} <= written
    rd = plot.run_data(tmp_path / "fit")
    fig = plot.position(rd)
    labels = [l.get_label() for a in fig.axes for l in a.get_lines()]
    assert "fitted simulation" in labels and "measured - fitted" in labels
    assert all(a.has_data() for a in fig.axes), "no empty panels"
    assert fig._suptitle.get_text().startswith("Position: fit (fit rms ")
    plt.close(fig)
    fig = plot.pressure(rd)
    labels = [l.get_label() for l in fig.axes[0].get_lines()]
    assert "fitted simulation" in labels and "(A.26) estimate" in labels
    plt.close(fig)


def test_long_runs_are_drawn_as_envelopes_and_titles_name_the_run(src):
    run = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=12"])  # 30 s, 30 001 rows
    fig = plot.pressure(run)
    line = next(l for l in fig.axes[0].get_lines() if l.get_label() == "p_A")
    y = line.get_ydata()
    assert len(y) <= plot.MAX_POINTS < len(run.trace["t_s"])
    assert np.isclose(y.max(), 1e-3 * run.trace["p_a_pa"].max()) and np.isclose(y.min(), 1e-3 * run.trace["p_a_pa"].min())
    title = fig._suptitle.get_text()
    assert "thesis-ch6-observer-dual-mode" in title and "floor ratio" in title and "mm" in title
    plt.close(fig)
    t, v = plot.envelope(np.arange(100000.0), np.sin(np.arange(100000.0) / 1000.0), 400)
    assert len(t) <= 400 and np.all(np.diff(t) > 0) and v.max() == pytest.approx(1.0, abs=1e-6)


def test_ax_and_several_runs(src, tmp_path):
    a = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=1"], out=tmp_path / "thesis")
    b = epclutch.simulate(src / "scenarios/epclutch-predictive-ekf.toml", ["reference.repeat=1"], out=tmp_path / "ours")
    fig, axes = plt.subplots(1, 2)
    assert plot.position(a, ax=axes[0]) is fig and plot.pressure([tmp_path / "thesis", tmp_path / "ours"], ax=axes[1]) is fig
    assert axes[0].has_data() and len(axes[1].get_lines()) >= 4
    labels = [l.get_label() for l in axes[1].get_lines()]
    assert any(x.startswith("thesis: ") for x in labels) and any(x.startswith("ours: ") for x in labels)
    plt.close(fig)
    # the command line: several runs into a folder as SVG, into one PDF, one figure as PNG
    cmd = [sys.executable, "-m", "epclutch.plot", str(tmp_path / "thesis"), str(tmp_path / "ours")]
    r = subprocess.run(cmd + ["--out", str(tmp_path / "both"), "--format", "svg"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "both" / "position.svg").read_text()[:200].find("<svg") >= 0
    r = subprocess.run(cmd + ["--out", str(tmp_path / "both.pdf")], capture_output=True, text=True)
    assert r.returncode == 0 and (tmp_path / "both.pdf").read_bytes()[:4] == b"%PDF"
    r = subprocess.run(cmd + ["--out", str(tmp_path / "p.png"), "--figure", "pressure"], capture_output=True, text=True)
    assert r.returncode == 0 and png_size(tmp_path / "p.png") == (W, H)
    bad = subprocess.run(cmd + ["--out", str(tmp_path / "p.png")], capture_output=True, text=True)
    assert bad.returncode == 2 and "--figure" in bad.stderr
    r = subprocess.run(cmd + ["--out", str(tmp_path / "l.svg"), "--figure", "pressure", "--labels", "new,worn", "--legend-size", "9"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    svg = (tmp_path / "l.svg").read_text()
    assert "new: " in svg and "worn: " in svg
    bad = subprocess.run(cmd + ["--out", str(tmp_path / "l.svg"), "--labels", "one"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--labels" in bad.stderr
    bad = subprocess.run(cmd, capture_output=True, text=True)
    assert bad.returncode == 2 and "--out" in bad.stderr


def test_labels_legend_size_and_one_colour_per_run(src):
    """Two runs of one scenario are told apart; labels= names them; each run keeps its colour in
    every panel; legend_size sets the legend's font."""
    a = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=1"])
    b = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["reference.repeat=1", "plant.theta=[3.0,6.5]"])
    fig = plot.position([a, b])
    names = {l.get_label().split(":")[0] for l in fig.axes[0].get_lines() if ":" in l.get_label()}
    assert len(names) == 2, names
    plt.close(fig)
    fig = plot.position([a, b], labels=["new clutch", "worn clutch"], legend_size=11)
    colours = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            label = line.get_label()
            if label.startswith(("new clutch: ", "worn clutch: ")):
                colours.setdefault(label.split(":")[0], set()).add(line.get_color())
    assert set(colours) == {"new clutch", "worn clutch"}
    assert all(len(c) == 1 for c in colours.values()) and colours["new clutch"] != colours["worn clutch"], colours
    legend = fig.axes[0].get_legend()
    assert legend is not None and legend.get_texts()[0].get_fontsize() == 11
    plt.close(fig)
    fig = plot.pressure([a, b], labels=("one", "two"))
    assert {l.get_label().split(":")[0] for l in fig.axes[0].get_lines() if ":" in l.get_label()} == {"one", "two"}
    plt.close(fig)
    with pytest.raises(ValueError, match="labels"):
        plot.valves([a, b], labels=["only one"])


def test_the_zoom_is_one_cycle_of_the_runs_own_reference(src, tmp_path):
    """A steps reference of 4 s cycles zooms on a 4 s cycle, the clutch sequence on 2.5 s."""
    run = epclutch.simulate(src / "scenarios/thesis-ch4-pd-pwm.toml",
                            ["reference.kind=steps", "reference.steps=[[0.0, 0.004], [2.0, 0.012]]", "reference.length_s=4.0",
                             "reference.repeat=3"], out=tmp_path / "steps")
    r = plot.run_data(tmp_path / "steps")
    assert plot.reference_period(r) == 4.0
    fig = plot.position(tmp_path / "steps")
    lo, hi = fig.axes[1].get_xlim()
    assert hi - lo == pytest.approx(4.0), (lo, hi)
    plt.close(fig)
    assert plot.reference_period(plot.run_data(run)) == 4.0
    clutch = epclutch.simulate(src / "scenarios/thesis-ch4-pd-pwm.toml", ["reference.repeat=3"])
    assert plot.reference_period(plot.run_data(clutch)) == plot.SEQUENCE_S


def test_tolerance_band_is_the_metrics_rule():
    """The plots' band is the C++ rule: the zone's ends included, the scenario's own settings honoured."""
    ref = np.array([0.0, 0.003, 0.005, 0.008, 0.0081, 0.02])
    np.testing.assert_array_equal(plot.tolerance_band(ref), [5e-4, 2e-4, 2e-4, 2e-4, 5e-4, 5e-4])
    np.testing.assert_array_equal(plot.tolerance_band(ref, (0.004, 0.02), 1e-4, 3e-4), [3e-4, 3e-4, 1e-4, 1e-4, 1e-4, 1e-4])
    assert plot.ENGAGE_ZONE_M == (0.003, 0.008)


def test_the_mode_axis_takes_the_names_of_the_runs_metrics(src, tmp_path):
    """metrics.json names the run's mode codes; the plots label the axis with them."""
    epclutch.simulate(src / "scenarios/epclutch-predictive-ekf.toml", ["reference.repeat=1"], out=tmp_path / "p")
    r = plot.run_data(tmp_path / "p")
    assert plot.mode_names([r]) == {0: "off", 5: "predictive"}
    assert plot.MODES[1] == "local" and plot.MODES[5] == "predictive"
