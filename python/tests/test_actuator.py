# SPDX-License-Identifier: Apache-2.0
"""Python where the user works: the step-wise actuator, a Python controller in simulate, progress callbacks."""
import numpy as np
import pytest

import epclutch

SC = "scenarios/thesis-ch6-observer-dual-mode.toml"


def test_the_actuator_replays_a_simulate_run_bit_for_bit(src):
    run = epclutch.simulate(src / SC, ["simulation.duration_s=2"])
    act = epclutch.Actuator(src / SC, ["simulation.duration_s=2"])
    assert act.samples + 1 == len(run.trace["t_s"]) and act.period == 1e-3
    y, y_meas = [], []
    for k in range(act.samples + 1):
        m = act.sense()
        y.append(act.state["y_m"])
        y_meas.append(m["y_m"])
        assert m["ref_m"] == run.trace["ref_m"][k]
        if k < act.samples:
            act.actuate((run.trace["u_supply"][k], run.trace["u_exhaust"][k]))
    assert np.array_equal(y, run.trace["y_m"]) and np.array_equal(y_meas, run.trace["y_meas_m"])
    act.reset()
    assert act.t == 0.0 and act.sense()["y_m"] == run.trace["y_meas_m"][0]
    act.reset(seed=7)
    assert act.sense()["y_m"] != run.trace["y_meas_m"][0]
    with pytest.raises(epclutch.InputError, match="duties"):
        act.actuate((1.5, 0.0))
    with pytest.raises(epclutch.InputError, match="controller"):
        act.actuate(2)
    assert "Actuator(" in repr(act)


def test_a_python_controller_in_simulate(src):
    """A bang-bang controller with a dead band, in Python: it tracks the reference, its metrics are
    simulate's (the floor included), and it is the same run as driving the Actuator by hand."""
    calls = []

    def bang_bang(m):
        calls.append(m["t_s"])
        e = m["ref_m"] - m["y_m"]
        return 0 if abs(e) < 0.5e-3 else (1 if e > 0 else -1)

    run = epclutch.simulate(src / SC, ["reference.repeat=2"], controller=bang_bang)
    assert len(calls) == len(run.trace["t_s"]) == 5001
    m = run.metrics
    assert m["floor_ratio"] >= 1.0 and m["mean_abs_position_error_m"] < 3e-3  # it tracks, above the physical floor
    assert m["input_switches"] > 10 and m["valve_openings"] > 5
    # by hand: the same trace
    act = epclutch.Actuator(src / SC, ["reference.repeat=2"])
    y = []
    while True:
        meas = act.sense()
        y.append(act.state["y_m"])
        e = meas["ref_m"] - meas["y_m"]
        if act.sample == act.samples:
            break
        act.actuate(0 if abs(e) < 0.5e-3 else (1 if e > 0 else -1))
    assert np.array_equal(y, run.trace["y_m"])
    with pytest.raises(epclutch.InputError, match="returned"):
        epclutch.simulate(src / SC, ["simulation.duration_s=0.1"], controller=lambda m: "open")


def test_progress_callbacks(src):
    seen = []
    epclutch.simulate(src / SC, ["reference.repeat=4"], progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0.0 <= a <= b <= 1.0 for a, b in zip(seen, seen[1:]))
    seen.clear()
    epclutch.simulate(src / SC, ["reference.repeat=2"], controller=lambda m: 0, progress=seen.append)
    # the documented throttle (at most 10 a second) applies: the first sample, the end, monotone
    assert seen[0] == 0.0 and seen[-1] == 1.0 and all(a <= b for a, b in zip(seen, seen[1:]))

    class Stop(Exception):
        pass

    def stop(f):
        if f > 0.0:
            raise Stop()
    with pytest.raises(Stop):
        epclutch.simulate(src / SC, ["reference.repeat=40"], progress=stop)


def test_identify_reports_its_iterations(appendix_a_log):
    seen = []
    fit = epclutch.identify(appendix_a_log, progress=lambda it, cost: seen.append((it, cost)))
    assert seen and seen[-1][0] <= fit["iterations"] + 1
    assert all(b[1] <= a[1] * (1 + 1e-12) for a, b in zip(seen, seen[1:]))  # accepted iterates: the cost does not grow


def test_an_exception_in_identifys_progress_stops_the_fit_and_nothing_is_written(appendix_a_log, tmp_path):
    class Enough(Exception):
        pass
    calls = []

    def stop(it, cost):
        calls.append(it)
        if len(calls) == 2:
            raise Enough()
    with pytest.raises(Enough):
        epclutch.identify(appendix_a_log, out=tmp_path / "fit", progress=stop)
    assert len(calls) == 2  # stopped at once, not after the fit
    assert not (tmp_path / "fit").exists()


def test_a_python_controller_sits_on_the_scenarios_kalman_filter(src):
    """simulate(controller=fn) runs the scenario's EKF: the callback gets its estimate at t_k and the
    trace records its columns; replaying the C++ predictive controller's commands gives the C++
    loop's estimates bit for bit (one estimator, one recording instant)."""
    ekf = "scenarios/epclutch-predictive-ekf.toml"
    sets = ["reference.repeat=1"]
    ref = epclutch.simulate(src / ekf, sets)
    seen = []

    def replay(m):
        k = len(seen)
        seen.append(m["estimate"])
        return (ref.trace["u_supply"][k], ref.trace["u_exhaust"][k])

    run = epclutch.simulate(src / ekf, sets, controller=replay)
    assert np.array_equal(run.trace["y_m"], ref.trace["y_m"])
    for column in ("y_hat_m", "v_hat_m_s", "p_a_hat_pa", "theta_hat_1", "d_hat"):
        assert np.array_equal(run.trace[column], ref.trace[column]), column
    assert [e["y_m"] for e in seen] == list(ref.trace["y_hat_m"])
    assert seen[-1]["theta"][0] == ref.trace["theta_hat_1"][-1]
    # the step API alone: the same estimates from the same measurements and commands
    act, est = epclutch.Actuator(src / ekf, sets), epclutch.Estimator(src / ekf, sets)
    assert est.columns[:2] == ["y_hat_m", "v_hat_m_s"]
    p = []
    for k in range(50):
        m = act.sense()
        p.append(est.estimate(m)["p_a_pa"])
        u = (ref.trace["u_supply"][k], ref.trace["u_exhaust"][k])
        est.update(m, u)
        act.actuate(u)
    assert np.array_equal(p, ref.trace["p_a_hat_pa"][:50])


def test_a_python_controller_runs_in_the_loop_of_simulate_faults_and_supervision_included(src):
    """The Python controller is a kind of the one loop: the scenario's injected faults reach it,
    the fault monitor latches and the safe action overrides it, the trace has simulate's columns
    (mode 7 while it commands a valve, the fault column), and a Python exception stops the run."""
    sc = "scenarios/faults/sensor-stuck.toml"
    sets = ["reference.repeat=2"]
    asked = []

    def bang_bang(m):
        asked.append(m["t_s"])
        e = m["ref_m"] - m["y_m"]
        return 0 if abs(e) < 0.5e-3 else (1 if e > 0 else -1)

    run = epclutch.simulate(src / sc, sets, controller=bang_bang)
    ref = epclutch.simulate(src / sc, sets)
    assert list(run.trace) == [c for c in ref.trace if c != "u"] and "fault" in run.trace  # u: a switched law's
    fault = run.trace["fault"]
    assert fault[0] == 0 and fault[-1] != 0  # the monitor latched
    latched = int(np.argmax(fault != 0))
    assert run.trace["t_s"][latched] >= 2.0
    after = slice(latched, None)
    assert np.all(run.trace["u_supply"][after] == 0) and np.all(run.trace["mode"][after] == 0)  # the safe action
    assert set(np.unique(run.trace["mode"][:latched])) <= {0.0, 7.0} and 7.0 in run.trace["mode"]
    assert run.metrics["modes"] == {"0": "off", "7": "callback"}
    assert len(asked) == len(run.trace["t_s"])

    class Broken(Exception):
        pass

    def broken(m):
        if m["t_s"] > 0.5:
            raise Broken("mine")
        return 0
    with pytest.raises(Broken, match="mine"):
        epclutch.simulate(src / sc, sets, controller=broken)
    with pytest.raises(epclutch.InputError, match="duties must be finite"):
        epclutch.simulate(src / sc, sets, controller=lambda m: (2.0, 0.0))


@pytest.mark.parametrize("sc", ["scenarios/thesis-ch6-observer-dual-mode.toml", "scenarios/epclutch-predictive-ekf.toml"])
def test_the_step_apis_by_hand_are_simulate_bit_for_bit(src, sc):
    """Actuator, Estimator and Controller by hand, in the loop's order (sense, estimate, decide,
    update, actuate), give simulate's run bit for bit: the same types, the same instants. A user's
    controller can sit on the toolkit's estimator, and the toolkit's controller on a user's."""
    sets = ["simulation.duration_s=1.5"]
    ref = epclutch.simulate(src / sc, sets)
    act, est, ctl = epclutch.Actuator(src / sc, sets), epclutch.Estimator(src / sc, sets), epclutch.Controller(src / sc, sets)
    assert ctl.uses_state and "Controller(" in repr(ctl)
    y, y_hat, supply, mode = [], [], [], []
    for k in range(act.samples + 1):
        m = act.sense()
        y.append(act.state["y_m"])
        e = est.estimate(m)
        y_hat.append(e["y_m"])
        d = ctl.decide(m["t_s"], m["ref_m"], e, y_m=m["y_m"])
        assert ("u" in d) == ctl.switched_input
        u = (d["u_supply"], d["u_exhaust"])
        supply.append(u[0])
        mode.append(d["mode"])
        if k < act.samples:
            est.update(m, u)
            act.actuate(u)
    assert np.array_equal(y, ref.trace["y_m"]) and np.array_equal(y_hat, ref.trace["y_hat_m"])
    assert np.array_equal(supply, ref.trace["u_supply"]) and np.array_equal(mode, ref.trace["mode"])
    assert max(supply) > 0.0  # it did move
    with pytest.raises(epclutch.InputError, match="estimate.v_m_s"):
        epclutch.Controller(src / sc, sets).decide(0.0, 1e-3, {"y_m": 0.0})
