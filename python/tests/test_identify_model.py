# SPDX-License-Identifier: Apache-2.0
"""epclutch.identify with fit=[...]: any keys from several logs as arrays, the ModelWarning where the
load alone does not explain a worn clutch, and bad keys named."""
import warnings

import numpy as np
import pytest

import epclutch

WORN = ["plant.coulomb_friction_n=254", "plant.viscous_damping=4350", "reference.repeat=6"]


@pytest.fixture(scope="module")
def logs(src):
    out = []
    for seed in (1, 2):
        run = epclutch.simulate(str(src / "scenarios/thesis-appendix-a-log.toml"), overrides=WORN, seed=seed)
        out.append({k: run.trace[k] for k in ("t_s", "y_meas_m", "u_supply", "u_exhaust")})
    return out


def test_the_load_alone_warns_and_names_what_to_add(logs):
    with pytest.warns(epclutch.ModelWarning, match=r"does not explain the log.*try --fit theta,plant\."):
        fit = epclutch.identify(logs[0])
    assert fit["model_explains_log"] is False and fit["residual_to_noise"] > 1.1
    assert fit["suggested_keys"] and fit["suggested_keys"][0]["share_of_residual"] > 0.05


def test_any_keys_from_several_logs(logs):
    with warnings.catch_warnings():
        warnings.simplefilter("error", epclutch.ModelWarning)
        fit = epclutch.identify(logs, fit=["theta", "plant.coulomb_friction_n", "plant.viscous_damping", "sensor.offset_m"],
                                bounds={"plant.viscous_damping": (1000.0, 9000.0)})
    p = {x["key"]: x for x in fit["parameters"]}
    assert p["plant.coulomb_friction_n"]["value"] == pytest.approx(254.0, rel=0.05)
    assert p["plant.viscous_damping"]["lower"] == 1000.0 and p["plant.viscous_damping"]["upper"] == 9000.0
    assert fit["model_explains_log"] is True
    assert len(fit["traces"]) == 2 and len(fit["traces"][1]["y_sim_m"]) == len(logs[1]["t_s"])
    assert np.all(np.isfinite(fit["traces"][0]["y_sim_m"]))
    assert "coulomb_friction_n = 25" in fit["model_toml"]


def test_bad_keys_are_named(logs):
    with pytest.raises(epclutch.InputError, match="plant.stroke_m: not a key the fit can move"):
        epclutch.identify(logs[0], fit=["plant.stroke_m"])
    with pytest.raises(epclutch.InputError, match="apply to the load fit without fit"):
        epclutch.identify(logs[0], fit=["theta"], theta0=[1.0, 2.0, 3.0])
    with pytest.raises(TypeError):
        epclutch.identify(logs[0], fit="theta")


def test_the_residual_figure_of_a_fit(logs, tmp_path):
    from epclutch import plot
    with pytest.warns(epclutch.ModelWarning):
        epclutch.identify(logs[0], out=tmp_path / "fit")
    assert plot.main([str(tmp_path / "fit")]) == 0
    assert (tmp_path / "fit" / "residual.png").stat().st_size > 10000


def test_a_profile_and_the_bootstrap_say_whose_intervals_and_a_fit_of_two_logs_has_its_figures(logs, tmp_path):
    from epclutch import plot
    with warnings.catch_warnings():
        warnings.simplefilter("error", epclutch.ModelWarning)
        fit = epclutch.identify(logs, fit=["theta", "plant.coulomb_friction_n", "plant.viscous_damping", "sensor.offset_m"],
                                profile=["plant.coulomb_friction_n"], bootstrap=4, out=tmp_path / "fit")
    p = {x["key"]: x for x in fit["parameters"]}
    f = p["plant.coulomb_friction_n"]
    assert f["profile_low"] < f["value"] < f["profile_high"]
    assert f["bootstrap_low"] <= f["bootstrap_high"]
    assert all(x["interval_from"] in ("jacobian", "bootstrap", "profile") for x in fit["parameters"])
    assert fit["intervals_why"]
    (prof,) = fit["profiles"]
    assert prof["key"] == "plant.coulomb_friction_n" and len(prof["value"]) == len(prof["cost"]) == 11
    assert np.argmin(prof["cost"]) == 5, "the fit is the profile's lowest point"
    assert len(fit["correlation"]) == len(fit["parameters"])
    with pytest.raises(epclutch.InputError, match="--profile: plant.mass_kg: is not a fitted key"):
        epclutch.identify(logs[0], fit=["theta"], profile=["plant.mass_kg"])
    with pytest.raises(epclutch.InputError, match="bootstrap and profile apply to a fit of keys"):
        epclutch.identify(logs[0], bootstrap=10)
    # the figures of the folder: the two logs overlaid, the load's band, the profile
    assert plot.main([str(tmp_path / "fit")]) == 0
    for kind in ("position", "residual", "load_band", "profile"):
        assert (tmp_path / "fit" / f"{kind}.png").stat().st_size > 10000, kind
