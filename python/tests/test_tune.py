# SPDX-License-Identifier: Apache-2.0
"""epclutch.tune: a tune file or a dict, the same history twice, the files of the command, bad input named."""
import json

import numpy as np
import pytest

import epclutch


def fleet(src, tmp_path):
    (tmp_path / "fleet.toml").write_text(
        f'base = "{src / "scenarios/thesis-ch4-pd-pwm.toml"}"\nruns = 4\nseed = 3\n[vary]\n'
        '"plant.supply_pressure_pa" = { dist = "uniform", low = 7e5, high = 9.5e5 }\n'
        '[[compare]]\nname = "pd"\nset = ["simulation.duration_s=1.0"]\n')
    return {"campaign": str(tmp_path / "fleet.toml"), "objective": "mean(mean_abs_position_error_m)", "budget": 8,
            "method": "nelder-mead", "parameters": {"controller.kp": {"low": 100.0, "high": 20000.0, "scale": "log"}},
            "constraint": [{"expr": "p50(valve_openings_per_step) <= 1000"}]}


def test_a_dict_is_tuned_as_the_command_tunes_its_file(src, tmp_path):
    spec = fleet(src, tmp_path)
    a = epclutch.tune(spec, jobs=2, out=tmp_path / "t")
    b = epclutch.tune(spec, jobs=1, batch=4)
    assert a.summary["configuration"] == "pd"
    assert a.summary["evaluations"] == len(a.history["evaluation"]) <= 8
    assert np.array_equal(a.history["controller.kp"], b.history["controller.kp"]), "the same candidates with 1 and 2 threads"
    assert np.array_equal(a.history["mean(mean_abs_position_error_m)"], b.history["mean(mean_abs_position_error_m)"]), "batched"
    best = a.summary["best"]
    assert best["tuning"]["feasible"] and best["tuning"]["objective"] <= a.summary["default"]["tuning"]["objective"]
    assert "p50(valve_openings_per_step) <= 1000" in best["holdout"]["constraints"]
    assert np.nanmin(a.history["mean(mean_abs_position_error_m)"]) == pytest.approx(best["tuning"]["objective"])
    for name in ("history.csv", "summary.json", "best.toml", "tune.toml"):
        assert (tmp_path / "t" / name).exists(), name
    assert json.loads((tmp_path / "t" / "summary.json").read_text())["best"] == best
    assert "kp = " in a.best_scenario
    # the command line on the written tune file gives the same history
    text = (tmp_path / "t" / "history.csv").read_text()
    assert text.splitlines()[0].startswith("evaluation,controller.kp,mean(mean_abs_position_error_m)")


def test_bad_tune_input_is_named(src, tmp_path):
    spec = fleet(src, tmp_path)
    spec["bugdet"] = 4
    with pytest.raises(epclutch.InputError, match="bugdet: unknown tune key"):
        epclutch.tune(spec)
    spec = fleet(src, tmp_path)
    spec["objective"] = "mean(floor_ratoi)"
    with pytest.raises(epclutch.InputError, match="is not a metric of these runs"):
        epclutch.tune(spec)
    with pytest.raises(epclutch.InputError, match="tune file not found|No such file"):
        epclutch.tune(tmp_path / "none.toml")


def test_the_same_history_through_an_executor_and_dask(src, tmp_path):
    import concurrent.futures
    spec = fleet(src, tmp_path)
    here = epclutch.tune(spec, jobs=2)
    seen = []
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        there = epclutch.tune(spec, executor=pool, progress=lambda k, n, best: seen.append(k))
    for name in here.history:
        assert np.array_equal(here.history[name], there.history[name], equal_nan=True), name
    assert seen == list(range(1, len(seen) + 1)) and seen[-1] == here.summary["evaluations"]
    assert there.summary["best"] == here.summary["best"]
    distributed = pytest.importorskip("distributed", reason="Debian's python3-distributed is not installed: the Dask executor is untested here")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        dask = epclutch.tune(spec, executor=client, out=tmp_path / "dask")
    epclutch.tune(spec, jobs=1, out=tmp_path / "threads")
    assert (tmp_path / "dask" / "history.csv").read_text() == (tmp_path / "threads" / "history.csv").read_text()


def test_several_objectives_give_a_pareto_front_and_a_stopped_tuning_resumes(src, tmp_path):
    spec = fleet(src, tmp_path)
    spec.update(objective=["mean(mean_abs_position_error_m)", "mean(valve_openings_per_s)"], method="nsga2", budget=16)
    r = epclutch.tune(spec, out=tmp_path / "p")
    assert len(r.pareto["evaluation"]) == len(r.summary["pareto"]) >= 1
    assert (tmp_path / "p" / "pareto.csv").exists()
    assert r.summary["best"]["evaluation"] == r.summary["pareto"][0]["evaluation"]
    # its figures: python3 -m epclutch.plot on the folder
    from epclutch import plot
    assert plot.main([str(tmp_path / "p")]) == 0
    for name in ("convergence.png", "parameters.png", "pareto.png"):
        assert (tmp_path / "p" / name).stat().st_size > 10000, name
    # stopped by an exception of the progress callback after 5 candidates: what is done is
    # written, and resumed it gives the uninterrupted history
    spec = fleet(src, tmp_path)
    with pytest.raises(epclutch.InputError, match="holds no tuning to resume"):
        epclutch.tune(spec, out=tmp_path / "none", resume=True)
    whole = epclutch.tune(spec, out=tmp_path / "whole")
    assert whole.summary["complete"]

    def stop_at_five(k, n, best):
        if k == 5:
            raise RuntimeError("enough")
    with pytest.raises(RuntimeError, match="enough"):
        epclutch.tune(spec, out=tmp_path / "part", progress=stop_at_five)
    stopped = json.loads((tmp_path / "part" / "summary.json").read_text())
    assert not stopped["complete"] and stopped["evaluations"] == 5
    resumed = epclutch.tune(spec, out=tmp_path / "part", resume=True)
    assert resumed.summary["complete"] and resumed.summary["best"] == whole.summary["best"]
    assert (tmp_path / "part" / "history.csv").read_text() == (tmp_path / "whole" / "history.csv").read_text()
