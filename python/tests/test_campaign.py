# SPDX-License-Identifier: Apache-2.0
"""Campaigns from Python: every executor gives the CLI's runs.csv, byte for byte; Dask on a real
LocalCluster of 2 worker processes on loopback; scenarios and campaigns pickle."""
import concurrent.futures
import json
import pickle

import numpy as np
import pytest

import epclutch
from conftest import cli


def spec(src, runs=4):
    return {
        "runs": runs,
        "seed": 5,
        "vary": {
            "plant.theta": {"dist": "uniform", "low": [2.4, 5.0], "high": [4.0, 7.5]},
            "plant.supply_pressure_pa": {"dist": "normal", "mean": 9.0e5, "std": 0.3e5, "low": 8.0e5, "high": 10.0e5},
            "valves.supply_delay_s": {"values": [0.002, 0.003]},
        },
        "compare": [
            {"name": "thesis", "base": str(src / "scenarios/thesis-ch6-observer-dual-mode.toml"), "set": ["simulation.duration_s=1.0"]},
            {"name": "ours", "base": str(src / "scenarios/epclutch-predictive-ekf.toml"), "set": ["simulation.duration_s=1.0"]},
        ],
    }


@pytest.fixture(scope="module")
def campaign_file(src, tmp_path_factory):
    p = tmp_path_factory.mktemp("campaign") / "c.toml"
    p.write_text(epclutch.campaigns.campaign_toml(spec(src)))
    return p


@pytest.fixture(scope="module")
def serial(campaign_file):
    return epclutch.campaign(campaign_file, jobs=1)


def test_the_result_is_the_clis_runs_csv(campaign_file, serial, tmp_path):
    cli("campaign", campaign_file, "--out", tmp_path / "cli", "--quiet", "--jobs", "2")
    assert (tmp_path / "cli" / "runs.csv").read_text() == serial.runs_csv
    # 4 runs x 2 configurations, columns as numpy arrays
    assert len(serial.runs["run"]) == 8
    assert list(serial.runs["configuration"][:2]) == ["thesis", "ours"]
    assert serial.runs["floor_ratio"].dtype == float and np.all(serial.runs["floor_ratio"] > 1.0)
    # common random numbers: both configurations of a run share its clutch and its seed
    t, o = serial.configuration("thesis"), serial.configuration("ours")
    assert np.array_equal(t["plant.theta_1"], o["plant.theta_1"]) and np.array_equal(t["seed"], o["seed"])
    conf = {c["name"]: c for c in serial.summary["configurations"]}
    assert conf["thesis"]["runs"] == 4 and conf["thesis"]["failed"] == 0
    assert conf["ours"]["metrics"]["floor_ratio"]["max"] == pytest.approx(float(np.max(o["floor_ratio"])), rel=0, abs=0)
    assert "CampaignResult(8 of 8 tasks" in repr(serial)


def test_threads_and_executors_give_the_same_runs_csv(campaign_file, serial):
    assert epclutch.campaign(campaign_file, jobs=3).runs_csv == serial.runs_csv
    # runs of a configuration stepped together: the same rows
    assert epclutch.campaign(campaign_file, jobs=2, batch=3).runs_csv == serial.runs_csv
    with pytest.raises(ValueError, match="batch"):
        epclutch.campaign(campaign_file, batch=9)
    seen = []
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        r = epclutch.campaign(campaign_file, executor=pool, progress=lambda k, n: seen.append((k, n)))
    assert r.runs_csv == serial.runs_csv
    assert seen[-1] == (8, 8) and all(a <= b for (a, _), (b, _) in zip(seen, seen[1:]))
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        assert epclutch.campaign(campaign_file, executor=pool).runs_csv == serial.runs_csv


def test_dask_local_cluster_gives_the_same_runs_csv(campaign_file, serial):
    distributed = pytest.importorskip("distributed", reason="Debian's python3-distributed is not installed: the Dask executor is untested here")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        r = epclutch.campaign(campaign_file, executor=client)
    assert r.runs_csv == serial.runs_csv


def test_a_dict_campaign_writes_the_commands_files(src, tmp_path, serial):
    r = epclutch.campaign(spec(src), out=tmp_path / "out", jobs=2)
    assert r.runs_csv == serial.runs_csv  # the same campaign as the file
    assert (tmp_path / "out" / "runs.csv").read_text() == r.runs_csv
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["complete"] and summary["fingerprint"] == r.summary["fingerprint"]
    assert [c["name"] for c in summary["configurations"]] == ["thesis", "ours"]


def test_bad_campaigns_raise_input_error_naming_the_key(src):
    bad = spec(src)
    bad["vary"]["plant.theta"] = {"dist": "uniform", "low": [4.0, 5.0], "high": [2.4, 7.5]}
    with pytest.raises(epclutch.InputError, match="vary.plant.theta.low"):
        epclutch.campaign(bad)
    with pytest.raises(epclutch.InputError, match="runs"):
        epclutch.campaign(spec(src), overrides=["runs=0"])
    with pytest.raises(TypeError):
        epclutch.campaign(spec(src), overrides="runs=2")


def test_scenarios_and_campaigns_pickle(src, campaign_file):
    s = epclutch.load_scenario(src / "scenarios/thesis-ch6-observer-dual-mode.toml", ["simulation.duration_s=1.0"], seed=7)
    t = pickle.loads(pickle.dumps(s))
    assert t.to_toml() == s.to_toml()
    a, b = epclutch.simulate(s), epclutch.simulate(t)
    assert np.array_equal(a.trace["y_m"], b.trace["y_m"])
    c = epclutch.campaigns.load(campaign_file)
    d = pickle.loads(pickle.dumps(c))
    assert d.tasks == c.tasks and d.configurations == c.configurations
    assert d.run([3, 0]) == c.run([3, 0])
