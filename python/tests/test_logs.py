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
