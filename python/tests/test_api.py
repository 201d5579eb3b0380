# SPDX-License-Identifier: Apache-2.0
"""The Python API against the CLI: same traces, same fits, same error messages; the GIL released."""
import concurrent.futures
import json
import threading

import numpy as np
import pytest

import epclutch
from conftest import cli

PD = "scenarios/thesis-ch4-pd-pwm.toml"
MAIN = "scenarios/thesis-ch6-observer-dual-mode.toml"


def test_scenario_round_trip(src):
    s = epclutch.load_scenario(src / MAIN, ["reference.repeat=2"], seed=5)
    text = s.to_toml()
    again = epclutch.parse_scenario(text, "round-trip.toml")
    # the text differs only where the original said epsilon = "auto" (now the number it resolved to)
    first = [line for line in text.splitlines() if not line.startswith("# epsilon computed")]
    assert first == again.to_toml().splitlines()
    assert epclutch.parse_scenario(again.to_toml()).to_toml() == again.to_toml()
    assert again.seed == 5 and again.duration_s == pytest.approx(5.0)
    np.testing.assert_array_equal(epclutch.simulate(again).trace["y_m"], epclutch.simulate(s).trace["y_m"])
    assert s.observer_kind == "full-order" and s.controller_kind == "dual-mode"


def test_simulate_trace_is_the_clis_for_the_same_seed(src, tmp_path):
    cli("simulate", src / MAIN, "--set", "reference.repeat=1", "--seed", "7", "--out", tmp_path / "cli", "--quiet")
    run = epclutch.simulate(src / MAIN, ["reference.repeat=1"], seed=7)
    ref = epclutch.read_csv(tmp_path / "cli" / "trace.csv")
    assert list(ref) == list(run.trace)
    for name, column in ref.items():
        np.testing.assert_array_equal(run.trace[name], column, err_msg=name)  # bit for bit (shortest round-trip CSV)
    cli_metrics = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    for k in ("mean_abs_position_error_m", "input_switches", "floor_ratio"):
        assert run.metrics[k] == cli_metrics[k]


def test_simulate_writes_the_clis_files(src, tmp_path):
    run = epclutch.simulate(src / PD, ["reference.repeat=1"], out=tmp_path / "py")
    for f in ("trace.csv", "metrics.json", "scenario.toml"):
        assert (tmp_path / "py" / f).stat().st_size > 0
    assert json.loads((tmp_path / "py" / "metrics.json").read_text()) == run.metrics
    with pytest.raises(epclutch.InputError, match="exists"):
        epclutch.simulate(src / PD, ["reference.repeat=1"], out=tmp_path / "py")


@pytest.mark.parametrize("args, key", [
    (["plant.mass_kg=-1"], "plant.mass_kg"),
    (["controller.kind=\"fuzzy\""], "controller.kind"),
    (["plant.no_such_key=1"], "no_such_key"),
])
def test_bad_input_raises_with_the_clis_message(src, tmp_path, args, key):
    r = cli("simulate", src / PD, *sum((["--set", a] for a in args), []), "--out", tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(epclutch.InputError) as e:
        epclutch.simulate(src / PD, args)
    assert key in str(e.value)
    assert r.stderr.strip() == "epclutch: " + str(e.value)
    assert isinstance(e.value, ValueError)


def test_numerical_trouble_raises_simulation_failure(src):
    with pytest.raises(epclutch.SimulationFailure, match="the observer's estimates became non-finite"):
        epclutch.simulate(src / MAIN, ["reference.repeat=1", "observer.l_v=1e9", "controller.epsilon=1.2e-6"])
    # a step the plant cannot be integrated with is bad input, found before the run
    with pytest.raises(epclutch.InputError, match="too large"):
        epclutch.simulate(src / PD, ["reference.repeat=1", "plant.step_s=1e-3", "plant.mass_kg=0.05"])


def test_observe_from_a_path_and_from_arrays_agree(src, tmp_path):
    cli("simulate", src / "scenarios/thesis-ch5-truck-log.toml", "--set", "reference.repeat=2", "--out", tmp_path / "log", "--quiet")
    log = tmp_path / "log" / "trace.csv"
    a = epclutch.observe(log, "full-order", ["observer.theta0=[10,10]"], window=(2.5, 5.0))
    arrays = epclutch.read_log(log)
    b = epclutch.observe(arrays, "full-order", ["observer.theta0=[10,10]"], window=(2.5, 5.0))
    np.testing.assert_array_equal(a.trace["p_a_hat_pa"], b.trace["p_a_hat_pa"])
    assert a.metrics["mean_abs_pressure_error_pa"] == b.metrics["mean_abs_pressure_error_pa"] > 0
    cli("observe", log, "--observer", "full-order", "--set", "observer.theta0=[10,10]", "--window", "2.5,5", "--out", tmp_path / "o")
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["mean_abs_pressure_error_pa"] == a.metrics["mean_abs_pressure_error_pa"]
    bad = dict(arrays)
    bad["y_m"] = bad["y_m"].copy()
    bad["y_m"][10] = np.nan
    with pytest.raises(epclutch.InputError, match="y_m"):
        epclutch.observe(bad, "full-order")
    # implausible units are named with their likely cause, all at once, before any work
    units = dict(arrays)
    units["t_s"] = arrays["t_s"] * 1e3
    units["y_m"] = arrays["y_m"] * 1e3
    with pytest.raises(epclutch.InputError, match="milliseconds.*and y_m: .*millimetres"):
        epclutch.observe(units, "full-order")


def test_identify_matches_the_cli(appendix_a_log, tmp_path):
    fit = epclutch.identify(appendix_a_log, method="partitioned", partitions=4, theta0=[4.7e5, -2.9e4, 1.95e4])
    cli("identify", appendix_a_log, "--method", "partitioned", "--partitions", "4", "--theta0", "4.7e5,-2.9e4,1.95e4",
        "--out", tmp_path / "fit", "--quiet")
    ref = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert fit["theta"] == ref["theta"] and fit["iterations"] == ref["iterations"] and fit["converged"]
    assert fit["theta"][0] == pytest.approx(9.385e5, rel=0.01)
    assert len(fit["trace"]["y_sim_m"]) == len(fit["trace"]["t_s"]) == 10001
    with pytest.raises(epclutch.InputError, match="N >= 2"):
        epclutch.identify(appendix_a_log, method="partitioned")
    for bad in (4.5, "4", True):  # int() truncated 4.5 to 4
        with pytest.raises(epclutch.InputError, match="partitions: .*integer"):
            epclutch.identify(appendix_a_log, method="partitioned", partitions=bad)


def test_analyze_bound_load_curve_presets(src):
    a = epclutch.analyze("prototype")
    assert a["alpha_ratio_ok"] and a["attraction_level"] > 0
    b = epclutch.bound(src / MAIN, ["reference.repeat=1"])
    assert 0 < b["floor_mean_abs_position_error_m"] < 1e-3 and len(b["steps"]) == 6
    c = epclutch.load_curve("thesis-ch3", [4, 5], 0.0, 0.008, 0.001)
    assert list(c) == ["y_m", "phi_1", "phi_2", "f_l_N"] and len(c["y_m"]) == 9
    np.testing.assert_allclose(c["f_l_N"], 4 * c["phi_1"] + 5 * c["phi_2"])
    kinds = {p["kind"] for p in epclutch.presets()}
    assert kinds == {"plant", "valves", "controller", "basis"}
    with pytest.raises(epclutch.InputError, match="unknown controller preset"):
        epclutch.analyze("nope")


def test_runs_release_the_gil(src):
    """While a run computes in a worker thread, the main thread keeps running Python."""
    s = epclutch.load_scenario(src / MAIN, ["controller.epsilon=1.2e-6"])  # 150 s: about 0.1 s of C++
    ticks = 0
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        fut = pool.submit(epclutch.simulate, s)
        while not fut.done():
            ticks += 1
        run = fut.result()
    assert run.metrics["samples"] == 150001
    # with the GIL held the main thread could not run a single iteration during the C++ call;
    # a loaded machine may schedule it late, so the bar is low
    assert ticks > 100, f"the main thread ran only {ticks} loop iterations during the run"


def test_parallel_runs_give_the_sequential_results(src):
    scenarios = [epclutch.load_scenario(src / PD, ["reference.repeat=2"], seed=k) for k in range(4)]
    sequential = [epclutch.simulate(s).metrics["mean_abs_position_error_m"] for s in scenarios]
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        parallel = [r.metrics["mean_abs_position_error_m"] for r in pool.map(epclutch.simulate, scenarios)]
    assert parallel == sequential
    assert len(set(sequential)) == 4  # the seeds differ


def test_the_predictive_controller_from_python(src, tmp_path):
    """The predictive kind through the same API: the CLI's trace, its mode code, few openings."""
    scenario = src / "scenarios" / "epclutch-predictive-true-state.toml"
    run = epclutch.simulate(scenario, ["reference.repeat=2", "controller.prediction_step_s=0.002"], seed=3)
    cli("simulate", scenario, "--set", "reference.repeat=2", "--seed", "3", "--out", tmp_path / "cli", "--quiet")
    np.testing.assert_array_equal(run.trace["u"], epclutch.read_csv(tmp_path / "cli" / "trace.csv")["u"])
    assert set(np.unique(run.trace["mode"])) <= {0.0, 5.0} and 5.0 in run.trace["mode"]
    assert run.metrics["valve_openings"] <= run.metrics["steps"]
    assert run.metrics["floor_ratio"] < 1.15
    assert epclutch.load_scenario(scenario).controller_kind == "predictive"


@pytest.mark.parametrize("kind", ["ekf", "ukf", "full-order-filtered"])
def test_the_new_estimators_from_python(src, tmp_path, kind):
    """The Kalman filters and the filtered observer through the same API: observe equals the CLI,
    the closed loop runs with them, and they beat the thesis's full-order observer under noise."""
    cli("simulate", src / "scenarios/thesis-ch5-truck-log.toml", "--set", "reference.repeat=4", "--out", tmp_path / "log", "--quiet")
    log = tmp_path / "log" / "trace.csv"
    sets = ["observer.theta0=[10,10]", "observer.d0=50"]
    new = epclutch.observe(log, kind, sets, window=(5.0, 10.0))
    thesis = epclutch.observe(log, "full-order", sets, window=(5.0, 10.0))
    assert new.metrics["mean_abs_pressure_error_pa"] < thesis.metrics["mean_abs_pressure_error_pa"]
    cli("observe", log, "--observer", kind, "--set", sets[0], "--set", sets[1], "--window", "5,10", "--out", tmp_path / "o")
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["mean_abs_pressure_error_pa"] == new.metrics["mean_abs_pressure_error_pa"]
    if kind != "full-order-filtered":
        assert np.all(new.trace["p_a_std_pa"] > 0)
    run = epclutch.simulate(src / MAIN, ["reference.repeat=2", f'observer.kind="{kind}"'])
    assert run.metrics["mean_abs_pressure_error_pa"] < 5e3
    assert epclutch.load_scenario(src / MAIN, [f'observer.kind="{kind}"']).observer_kind == kind


def test_setting_a_kind_drops_the_keys_it_lacks_and_says_so(src):
    """One file, any design: the dropped keys are named in notes and in the run's warnings."""
    s = epclutch.load_scenario(src / MAIN, ["observer.kind=ekf", "controller.kind=predictive", "reference.repeat=1"])
    assert (s.observer_kind, s.controller_kind) == ("ekf", "predictive")
    assert len(s.notes) == 1 and "deadband_m" in s.notes[0] and "epsilon" in s.notes[0]
    with pytest.warns(RuntimeWarning, match="dropped the keys"):
        epclutch.simulate(s)
    with pytest.raises(epclutch.InputError, match="applies only to kind"):
        epclutch.load_scenario(src / MAIN, ["controller.kind=pd-pwm", "controller.k=50"])


def test_threads_writing_one_out_folder(src, tmp_path):
    """Two threads with the same out=: one wins, the other raises InputError; the folder is the winner's, complete."""
    s = epclutch.load_scenario(src / PD, ["reference.repeat=1"])
    results, errors = [], []

    def run():
        try:
            results.append(epclutch.simulate(s, out=tmp_path / "same"))
        except epclutch.InputError as e:
            errors.append(str(e))

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 1 and len(errors) == 1, (results, errors)
    assert "another epclutch run" in errors[0] or "exists" in errors[0]
    written = json.loads((tmp_path / "same" / "metrics.json").read_text())
    assert written["samples"] == results[0].metrics["samples"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same"], "no temporary folder or lock left"


def test_ctrl_c_stops_a_run_and_leaves_no_folder(src, tmp_path):
    """KeyboardInterrupt during a long run from the main thread: raised within the run, not after it; nothing written."""
    import _thread
    import time
    s = epclutch.load_scenario(src / PD, ["simulation.duration_s=60", "plant.step_s=1e-6"])  # about 2 s of C++
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        epclutch.simulate(s, out=tmp_path / "run")
    assert time.monotonic() - start < 1.5, "the run went on after the interrupt"
    assert list(tmp_path.iterdir()) == [], "no result, temporary folder or lock left"


def test_run_repr_is_short_and_warnings_reach_python(src):
    with pytest.warns(RuntimeWarning, match="never entered its local mode"):
        run = epclutch.simulate(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["simulation.duration_s=1.0"])
    text = repr(run)
    assert len(text) < 200 and "1001 rows" in text and "floor_ratio=" in text, text
    assert run.extra["warnings"] and "local gains" in run.extra["warnings"][0]


def test_your_own_actuator_from_python_is_the_clis(src, tmp_path):
    """observe / identify / bound / analyze take the user's actuator and scenario as the CLI does."""
    mine = tmp_path / "mine.toml"
    mine.write_text('[plant]\npreset = "thesis-ch5"\ntheta = [3.0, 6.0]\n[valves]\nsupply_delay_s = 0.0025\n')
    cli("simulate", src / "scenarios/thesis-ch5-truck-log.toml", "--set", "reference.repeat=2", "--set", "plant.theta=[3,6]",
        "--out", tmp_path / "log", "--quiet")
    log = tmp_path / "log" / "trace.csv"
    cli("observe", log, "--observer", "reduced-order", "--plant", mine, "--out", tmp_path / "cli", "--quiet")
    run = epclutch.observe(log, "reduced-order", plant=mine, out=tmp_path / "py")
    assert (tmp_path / "py" / "trace.csv").read_bytes() == (tmp_path / "cli" / "trace.csv").read_bytes()
    assert run.extra["model_toml"] == (tmp_path / "cli" / "model.toml").read_text()
    assert "supply_delay_s = 0.0025" in run.extra["model_toml"]
    # the same actuator as a preset with overrides
    same = epclutch.observe(log, "reduced-order", ["plant.theta=[3,6]", "valves.supply_delay_s=0.0025"], plant="thesis-ch5")
    assert np.array_equal(same.trace["p_a_hat_pa"], run.trace["p_a_hat_pa"])
    with pytest.raises(epclutch.InputError, match="--plant"):
        epclutch.observe(log, "full-order", plant="thesis-ch9")
    # bound on another actuator, analyze of a scenario file
    main = src / "scenarios/thesis-ch6-observer-dual-mode.toml"
    slow = epclutch.bound(main, ["valves.supply_delay_s=0.008"], plant="thesis-ch6")
    own = epclutch.bound(main)
    assert slow["floor_mean_abs_position_error_m"] > own["floor_mean_abs_position_error_m"]
    sc = src / "scenarios/thesis-ch4-dual-mode-prototype.toml"
    a = epclutch.analyze(sc, ["controller.k=500"])
    c = json.loads(cli("analyze", sc, "--set", "controller.k=500", "--json").stdout)
    assert a["attraction_level"] == c["attraction_level"] > 0
    assert a["attraction_level_thesis"] is None  # not the preset's gains: no thesis figure


def test_ecu_config_is_the_clis(src, tmp_path):
    # the JSON of the Python call holds the CLI's values (the generator line aside)
    text = epclutch.ecu_config(src / "scenarios/epclutch-recommended.toml", ["controller.band_m=0.25e-3"], format="json",
                               out=tmp_path / "cfg.json")
    ours = json.loads(text)
    assert json.loads((tmp_path / "cfg.json").read_text()) == ours
    cli("ecu-config", str(src / "scenarios/epclutch-recommended.toml"), "--set", "controller.band_m=0.25e-3", "--out", str(tmp_path / "cli.json"))
    theirs = json.loads((tmp_path / "cli.json").read_text())
    for d in (ours, theirs):
        d.pop("generator")
    assert ours == theirs
    assert ours["controller"]["params"]["settings"]["band"] == 0.25e-3
    header = epclutch.ecu_config("thesis-ch6-observer-dual-mode", namespace="truck_a")
    assert "namespace truck_a {" in header and "DualModeControllerParams" in header
    with pytest.raises(epclutch.InputError, match="namespace"):
        epclutch.ecu_config("thesis-ch6-observer-dual-mode", namespace="9lives")
    with pytest.raises(epclutch.InputError, match="observer.kind"):
        epclutch.ecu_config("thesis-ch6-observer-dual-mode", ['observer.kind="true-state"'])
