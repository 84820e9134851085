"""auger.reduced against the command line on the same cards and tables (the same C++ code must give the same numbers
bit for bit, so the tolerance is 1e-12 relative: a wrong field, unit or setting in the binding shows at once)."""
import numpy as np
import pandas as pd
import pytest

import auger
from conftest import assert_same, source_path

DEFAULT_CARD = source_path("models", "reduced", "wheat_flour_default.toml")
DEM_CARD = source_path("models", "reduced", "wheat_flour_dem.toml")
TRUTH = source_path("models", "reduced", "truth", "coarse_spheres_periodic.csv")
BASE = source_path("models", "reduced", "coarse_spheres_periodic_base.toml")


def test_predict_matches_the_cli(cli_json):
    expected = cli_json("reduced", "predict", DEFAULT_CARD, "--rpm", "60:140:20")
    frame = auger.reduced.predict(DEFAULT_CARD, rpm="60:140:20")
    assert list(frame.columns) == list(expected["predictions"][0].keys())
    assert_same(expected["predictions"], frame.to_dict("records"))
    profile = auger.reduced.steady_state(DEFAULT_CARD, 100)
    assert_same(expected["fill_profile"][2]["fill"], list(profile["cell_fill"]))
    assert_same(expected["fill_profile"][2]["position_m"], list(profile["position_m"]))


def test_predict_with_contact_inputs_and_a_parameter_matches_the_cli(cli_json):
    card = auger.reduced.read_card(DEM_CARD)
    contact = card.contacts[0]
    settings = {contact["name"]: contact["reference"] + 0.5 * contact["scale"], "max_fill": 0.9}
    sets = []
    for k, v in settings.items():
        sets += ["--set", "%s=%r" % (k, v)]
    expected = cli_json("reduced", "predict", DEM_CARD, "--rpm", "70,110", *sets)
    frame = auger.reduced.predict(card, rpm=[70, 110], settings=settings)
    assert_same(expected["predictions"], frame.to_dict("records"))
    # and the settings matter: without them the flow differs
    plain = auger.reduced.predict(card, rpm=[70, 110])
    assert not np.allclose(plain["mass_flow_kg_s"], frame["mass_flow_kg_s"], rtol=1e-6)


def test_parameters_object_round_trips_through_names():
    p = auger.reduced.parameters(DEFAULT_CARD)
    assert "max_fill" in auger.reduced.Parameters.names()
    q = auger.reduced.parameters(p, {"max_fill": 0.5})
    assert q["max_fill"] == 0.5 and p["max_fill"] != 0.5
    assert_same(auger.reduced.predict(DEFAULT_CARD, 80, {"max_fill": 0.5}).to_dict("records"),
                auger.reduced.predict(q, 80).to_dict("records"))


def test_transient_matches_the_cli(cli_json):
    expected = cli_json("reduced", "transient", DEFAULT_CARD, "--rpm", "60", "--step", "5:120", "--duration", "10",
                        "--interval", "0.5")
    t = auger.reduced.transient(DEFAULT_CARD, rpm=60, steps=[(5, 120)], duration_s=10, interval_s=0.5)
    for key in ("time_s", "rpm", "outflow_kg_s", "intake_kg_s", "holdup_kg"):
        assert_same(expected[key], t.frame[key].tolist())
    assert_same(expected["time_scales"], t.time_scales.to_dict("records"))
    assert_same(expected["steady_state_time_s"], t.steady_state_time_s)
    last = expected["fill_profile"][-1]
    row = int(np.argmin(np.abs(t.frame["time_s"].to_numpy() - last["time_s"])))
    assert_same(last["fill"], list(t.cell_fill[row]))
    # mass balance of the trajectory: inserted = holdup + discharged
    f = t.frame
    assert np.allclose(f["inserted_kg"], f["holdup_kg"] + f["discharged_kg"], rtol=0, atol=1e-9)


def test_fit_on_a_dataframe_matches_the_cli_on_the_csv(cli_json, tmp_path):
    closures = ["max_fill:fill_level", "volumetric_efficiency:speed:fill_level,friction_pp,friction_pw"]
    args = ["reduced", "fit", TRUTH, "--base", BASE, "--out", tmp_path / "cli.toml", "--observe", "flow,fill",
            "--hold-out", "4,8"]
    for c in closures:
        args += ["--closure", c]
    expected = cli_json(*args)
    frame = pd.read_csv(TRUTH, float_precision="round_trip")  # the CLI's decimal-to-double, bit for bit
    result = auger.reduced.fit(frame, closures=closures, base=BASE, observe="flow,fill", hold_out=[4, 8],
                               out_card=tmp_path / "py.toml")
    got = result.coefficients
    assert list(got["name"]) == [c["name"] for c in expected["coefficients"]]
    assert_same([c["estimate"] for c in expected["coefficients"]], got["estimate"].tolist(), rtol=1e-10)
    assert_same([c["std_error"] for c in expected["coefficients"]], got["std_error"].tolist(), rtol=1e-10)
    assert_same([c["ci"][0] for c in expected["coefficients"]], got["ci_low"].tolist(), rtol=1e-10)
    assert result.rss == pytest.approx(expected["rss"], rel=1e-10)
    assert result.degrees_of_freedom == expected["degrees_of_freedom"]
    assert result.converged == expected["converged"]
    assert_same(expected["held_out"], result.held_out.to_dict("records"), rtol=1e-10)
    assert_same(expected["fitted"], result.fitted.to_dict("records"), rtol=1e-10)
    # The written card predicts what the CLI's card predicts.
    assert_same(auger.reduced.predict(tmp_path / "cli.toml", "60,100").to_dict("records"),
                auger.reduced.predict(tmp_path / "py.toml", "60,100").to_dict("records"), rtol=1e-10)


def test_fit_names_a_missing_contact_column():
    frame = pd.read_csv(TRUTH)
    with pytest.raises(auger.InputError) as raised:
        auger.reduced.fit(frame, closures=["volumetric_efficiency:friction_p"], observe="flow")
    assert "friction_p" in raised.value.what and "friction_pp" in raised.value.fix
