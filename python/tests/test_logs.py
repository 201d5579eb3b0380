# SPDX-License-Identifier: Apache-2.0
"""Logs in from Python: .mat files written by scipy.io.savemat (an independent writer: MATLAB v5,
flat and in the dSpace ControlDesk layout) give the results of the same log as CSV; map and scale."""
import numpy as np
import pytest

import epclutch
from conftest import cli

scipy_io = pytest.importorskip("scipy.io", reason="python3-scipy is needed to write .mat files with an independent writer")


@pytest.fixture(scope="module")
def truck(src, tmp_path_factory):
    d = tmp_path_factory.mktemp("truck")
    cli("simulate", src / "scenarios/thesis-ch5-truck-log.toml", "--set", "simulation.duration_s=6", "--out", d / "log", "--quiet")
    return d / "log" / "trace.csv", epclutch.read_csv(d / "log" / "trace.csv")


def test_a_mat_file_from_scipy_is_the_csv_log(truck, tmp_path):
    csv, t = truck
    cols = {k: t[k] for k in ("t_s", "y_meas_m", "u_supply", "u_exhaust", "p_a_pa")}
    scipy_io.savemat(tmp_path / "flat.mat", {k: v.reshape(-1, 1) for k, v in cols.items()})
    a = epclutch.observe(csv, "full-order")
    b = epclutch.observe(tmp_path / "flat.mat", "full-order")
    for k in ("p_a_hat_pa", "p_b_hat_pa", "y_hat_m", "theta_hat_1", "d_hat"):
        assert np.array_equal(a.trace[k], b.trace[k]), k
    assert a.metrics["mean_abs_pressure_error_pa"] == b.metrics["mean_abs_pressure_error_pa"]
    # the CLI reads the same file to the same metrics
    cli("observe", tmp_path / "flat.mat", "--observer", "full-order", "--out", tmp_path / "o", "--quiet")
    assert epclutch.read_csv(tmp_path / "o" / "trace.csv")["p_a_hat_pa"].tolist() == b.trace["p_a_hat_pa"].tolist()


def test_a_dspace_export_from_scipy_with_units_and_names(truck, tmp_path):
    csv, t = truck
    signals = [("Model Root/Clutch/Pos", t["y_meas_m"] * 1e3, "mm"), ("Model Root/Valves/In", t["u_supply"] * 100.0, "%"),
               ("Model Root/Valves/Out", t["u_exhaust"] * 100.0, "%"), ("Model Root/Clutch/pA", t["p_a_pa"] / 1e5, "bar")]
    y = np.zeros((1, len(signals)), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
    for i, (name, data, unit) in enumerate(signals):
        y[0, i] = (name, data.reshape(1, -1), unit)
    x = np.zeros((1, 1), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
    x[0, 0] = ("Time", t["t_s"].reshape(1, -1), "s")
    scipy_io.savemat(tmp_path / "rec.mat", {"rec": {"X": x, "Y": y}})
    mapping = {"y_m": "Model Root/Clutch/Pos", "u_supply": "Model Root/Valves/In", "u_exhaust": "Model Root/Valves/Out",
               "p_a_pa": "Model Root/Clutch/pA"}
    log = epclutch.read_log(tmp_path / "rec.mat", map=mapping)
    assert np.allclose(log["y_m"], t["y_meas_m"], rtol=0, atol=1e-15)
    assert np.allclose(log["p_a_pa"], t["p_a_pa"], rtol=1e-15)
    a = epclutch.observe(csv, "full-order")
    b = epclutch.observe(tmp_path / "rec.mat", "full-order", map=mapping)
    assert abs(a.metrics["mean_abs_pressure_error_pa"] - b.metrics["mean_abs_pressure_error_pa"]) < 1e-6
    with pytest.raises(epclutch.InputError, match="Model Root/Clutch/Pos"):
        epclutch.observe(tmp_path / "rec.mat", "full-order")  # unmapped: the message lists the signals


def test_map_and_scale_from_python(truck, tmp_path):
    csv, t = truck
    with open(tmp_path / "mm.csv", "w") as f:
        f.write("time,pos_mm,u_supply,u_exhaust\n")
        for row in zip(t["t_s"], t["y_meas_m"] * 1e3, t["u_supply"], t["u_exhaust"]):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    log = epclutch.read_log(tmp_path / "mm.csv", map={"t_s": "time", "y_m": "pos_mm"}, scale={"y_m": 1e-3})
    assert np.allclose(log["y_m"], t["y_meas_m"], rtol=1e-15, atol=1e-18)
    fit_opts = dict(map="t_s=time,y_m=pos_mm", scale=["y_m=1e-3"])
    run = epclutch.observe(tmp_path / "mm.csv", "reduced-order", **fit_opts)
    assert run.trace["y_hat_m"].max() < 0.03
    with pytest.raises(epclutch.InputError, match="millimetres"):
        epclutch.observe(tmp_path / "mm.csv", "reduced-order", map="t_s=time,y_m=pos_mm")
    with pytest.raises(epclutch.InputError, match="--scale"):
        epclutch.read_log(tmp_path / "mm.csv", map="t_s=time,y_m=pos_mm", scale={"y_m": 0.0})


def test_identify_from_a_scipy_mat_file_is_the_csv_fit(appendix_a_log, tmp_path):
    t = epclutch.read_csv(appendix_a_log)
    cols = {k: t[k] for k in ("t_s", "y_meas_m", "u_supply", "u_exhaust", "p_a_pa")}
    scipy_io.savemat(tmp_path / "alog.mat", {k: v.reshape(1, -1) for k, v in cols.items()})  # row vectors, as MATLAB saves them
    a = epclutch.identify(appendix_a_log)
    b = epclutch.identify(tmp_path / "alog.mat")
    assert a["theta"] == b["theta"] and a["position_rms_m"] == b["position_rms_m"]


def _dspace(path, t_s, signals, x_data=None):
    """A ControlDesk-layout recording: X(1) the time, Y(i) Name/Data/Unit (data may be any object)."""
    y = np.zeros((1, len(signals)), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
    for i, (name, data, unit) in enumerate(signals):
        y[0, i] = (name, data.reshape(1, -1) if isinstance(data, np.ndarray) and data.dtype != object else data, unit)
    x = np.zeros((1, 1), dtype=[("Name", "O"), ("Data", "O"), ("Unit", "O")])
    x[0, 0] = ("Time", t_s.reshape(1, -1) if x_data is None else x_data, "s")
    scipy_io.savemat(path, {"rec": {"X": x, "Y": y}})


def test_a_real_capture_with_signals_it_does_not_use(truck, tmp_path):
    """Unused signals in any unit or type are skipped (a warning names those it could not use);
    a name with commas and quotes is mapped from a dict; a gauge pressure in bar(g)."""
    csv, t = truck
    n = len(t["t_s"])
    cells = np.empty((1, 3), dtype=object)
    cells[0, 0], cells[0, 1], cells[0, 2] = "a", "b", "c"
    pos = 'Model Root/Pos,filtered "raw" [mm]'
    signals = [(pos, t["y_meas_m"] * 1e3, "mm"), ("In=duty", t["u_supply"] * 100.0, "%"), ("Out", t["u_exhaust"] * 100.0, "%"),
               ("pA", t["p_a_pa"] / 1e5 - 1.01325, "bar(g)"), ("Engine speed", np.full(n, 1200.0), "rpm"),
               ("Battery", np.full(n, 24.1), "V"), ("Coolant", np.full(n, 85.0), "°C"), ("Counts", np.arange(n, dtype=float), "counts"),
               ("Status", cells, ""), ("Short", np.zeros(10), "-")]
    _dspace(tmp_path / "capture.mat", t["t_s"], signals)
    mapping = {"y_m": pos, "u_supply": "In=duty", "u_exhaust": "Out", "p_a_pa": "pA"}
    with pytest.warns(UserWarning) as seen:
        log = epclutch.read_log(tmp_path / "capture.mat", map=mapping)
    text = " ".join(str(w.message) for w in seen)
    for skipped in ("Counts", "counts", "Status", "cell array", "Short", "10 samples"):
        assert skipped in text, (skipped, text)
    for used_or_known in ("Engine speed", "Battery", "Coolant"):
        assert used_or_known not in text, (used_or_known, text)
    assert np.allclose(log["y_m"], t["y_meas_m"], rtol=0, atol=1e-15)
    assert np.allclose(log["p_a_pa"], t["p_a_pa"], rtol=1e-12)
    a = epclutch.observe(csv, "full-order")
    with pytest.warns(UserWarning):
        b = epclutch.observe(tmp_path / "capture.mat", "full-order", map=mapping)
    assert abs(a.metrics["mean_abs_pressure_error_pa"] - b.metrics["mean_abs_pressure_error_pa"]) < 1e-6
    # the CLI maps the same names, quoted, and prints the same warning
    quoted = 'y_m="' + pos.replace('"', '""') + '",u_supply="In=duty",u_exhaust=Out,p_a_pa=pA'
    r = cli("observe", tmp_path / "capture.mat", "--observer", "full-order", "--map", quoted, "--out", tmp_path / "o", "--quiet")
    assert "warning" in r.stderr and "Status" in r.stderr
    assert epclutch.read_csv(tmp_path / "o" / "trace.csv")["p_a_hat_pa"].tolist() == b.trace["p_a_hat_pa"].tolist()
    # a used signal that cannot be used is refused, naming it
    with pytest.raises(epclutch.InputError, match="cell array"):
        epclutch.read_log(tmp_path / "capture.mat", map={**mapping, "p_a_pa": "Status"})
    with pytest.raises(epclutch.InputError, match="counts"):
        epclutch.read_log(tmp_path / "capture.mat", map={**mapping, "p_a_pa": "Counts"})
    # --scale gives a unit epclutch does not know its factor
    log = epclutch.read_log(tmp_path / "capture.mat", map={**mapping, "v_m_s": "Counts"}, scale={"v_m_s": 1e-6})
    assert log["v_m_s"][-1] == pytest.approx((n - 1) * 1e-6)


def test_gauge_and_offset_options(truck, tmp_path):
    csv, t = truck
    _dspace(tmp_path / "g.mat", t["t_s"], [("pos", t["y_meas_m"], "m"), ("in", t["u_supply"], "-"), ("out", t["u_exhaust"], "-"),
                                           ("pA", (t["p_a_pa"] - 101325.0) / 1e5, "bar")])
    mapping = {"y_m": "pos", "u_supply": "in", "u_exhaust": "out", "p_a_pa": "pA"}
    log = epclutch.read_log(tmp_path / "g.mat", map=mapping, gauge=["p_a_pa"])
    assert np.allclose(log["p_a_pa"], t["p_a_pa"], rtol=1e-12)
    shifted = epclutch.read_log(tmp_path / "g.mat", map=mapping, gauge="p_a_pa", offset={"p_a_pa": -500.0, "y_m": 1e-4})
    assert np.allclose(shifted["p_a_pa"], t["p_a_pa"] - 500.0, rtol=1e-12)
    assert np.allclose(shifted["y_m"], t["y_meas_m"] + 1e-4, rtol=0, atol=1e-15)
    with pytest.raises(epclutch.InputError, match="--gauge"):
        epclutch.read_log(tmp_path / "g.mat", map=mapping, gauge=["y_m"])
    # without --gauge the diagnosis says how to fix it
    with pytest.raises(epclutch.InputError, match="--gauge p_a_pa"):
        epclutch.observe(tmp_path / "g.mat", "full-order", map=mapping)


def test_unexpected_mat_layouts_are_named_as_what_they_are(truck, tmp_path):
    _, t = truck
    cells = np.empty((1, 2), dtype=object)
    cells[0, 0], cells[0, 1] = t["t_s"][:5], t["t_s"][5:10]
    _dspace(tmp_path / "cellx.mat", t["t_s"], [("pos", t["y_meas_m"], "m")], x_data=cells)
    with pytest.raises(epclutch.InputError, match="X\\(1\\).Data: the time is a 1x2 cell array"):
        epclutch.read_log(tmp_path / "cellx.mat")
    scipy_io.savemat(tmp_path / "nothing.mat", {"notes": "a text", "c": cells})
    with pytest.raises(epclutch.InputError, match="holds no numeric vectors.*notes \\(a 1x6 char array.*c \\(a 1x2 cell array"):
        epclutch.read_log(tmp_path / "nothing.mat")
