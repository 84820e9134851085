"""auger.doe and auger.rsm: closed forms (a noise-free quadratic is recovered exactly) and the command line's JSON on
the same data (DataFrame in, the CSV path of the CLI out: same numbers to 1e-12 relative)."""
import numpy as np
import pandas as pd
import pytest

import auger
from conftest import assert_same

FACTORS = {"A": (10.0, 30.0), "B": (0.2, 0.6), "C": (100.0, 140.0)}


def cli_factors(factors):
    out = []
    for name, (low, high) in factors.items():
        out += ["--factor", "%s:%r:%r" % (name, low, high)]
    return out


def test_quadratic_surface_on_noise_free_data_recovers_its_coefficients():
    design = auger.doe.central_composite(FACTORS, alpha="face", centre=3)
    x = design.coded
    planted = {"Intercept": 2.0, "A": 0.7, "B": -1.3, "C": 0.25, "A:B": 0.4, "A:C": -0.15, "B:C": 0.05,
               "A^2": -0.6, "B^2": 0.35, "C^2": 0.9}
    a, b, c = x[:, 0], x[:, 1], x[:, 2]
    y = (planted["Intercept"] + planted["A"] * a + planted["B"] * b + planted["C"] * c + planted["A:B"] * a * b +
         planted["A:C"] * a * c + planted["B:C"] * b * c + planted["A^2"] * a * a + planted["B^2"] * b * b +
         planted["C^2"] * c * c)
    frame = auger.doe.frame(design, units="actual")
    frame["y"] = y
    fit = auger.rsm.fit(frame, "y", ["A", "B", "C"], model="quadratic")
    got = dict(zip(fit.term_names, fit.beta))
    assert set(got) == set(planted)
    for term, value in planted.items():
        assert got[term] == pytest.approx(value, abs=1e-10), term
    assert np.max(np.abs(fit.residuals)) < 1e-10


def test_design_matches_the_cli(cli_json):
    expected = cli_json("doe", "design", "bbd", *cli_factors(FACTORS), "--centre", "2", "--randomise", "--seed", "7")
    design = auger.doe.box_behnken(FACTORS, centre=2, seed=7)
    assert design.n_runs == expected["n_runs"]
    assert design.standard_order == [r["std_order"] for r in expected["runs"]]
    assert design.run_order == [r["run_order"] for r in expected["runs"]]
    for i, name in enumerate(design.names):
        assert design.coded[:, i].tolist() == [r["coded"][name] for r in expected["runs"]]
        assert design.actual[:, i].tolist() == pytest.approx([r["actual"][name] for r in expected["runs"]], rel=1e-15)
    frac = cli_json("doe", "design", "factorial", *cli_factors({**FACTORS, "D": (0, 1)}), "--fraction", "2")
    d = auger.doe.fractional_factorial({**FACTORS, "D": (0, 1)}, p=1)
    assert d.defining_relation == frac["defining_relation"] and d.resolution == frac["resolution"]


def screening_data(tmp_path):
    factors = {name: (0.0, 1.0) for name in "ABCDEFG"}
    design = auger.doe.plackett_burman(factors, runs=12, centre=2)
    rng = np.random.default_rng(3)
    x = design.coded
    frame = auger.doe.frame(design, units="coded")
    frame["y"] = 5 + 1.5 * x[:, 0] - 0.8 * x[:, 2] + 0.3 * x[:, 4] + rng.normal(0, 0.1, design.n_runs)
    path = tmp_path / "pb.csv"
    frame.to_csv(path, index=False)
    return frame, path, design


def test_screening_matches_the_cli(cli_json, tmp_path):
    frame, path, design = screening_data(tmp_path)
    dummies = [n for n, d in zip(design.names, design.is_dummy) if d]
    expected = cli_json("doe", "screen", path, "--response", "y", "--factors", "A,B,C,D,E,F,G",
                        "--dummies", ",".join(dummies))
    report = auger.doe.screen(pd.read_csv(path, float_precision="round_trip"), "y", "A,B,C,D,E,F,G", dummies=dummies)
    assert_same(expected, dict(report))
    effects = report.frame("effects")
    assert effects.set_index("factor").loc["A", "rank"] == 1


def test_steepest_path_matches_the_cli(cli_json, tmp_path):
    frame, path, design = screening_data(tmp_path)
    dummies = [n for n, d in zip(design.names, design.is_dummy) if d]
    expected = cli_json("doe", "path", path, "--response", "y", "--factors", "A,B,C,D,E,F,G", "--dummies",
                        ",".join(dummies), "--level", "A:10:30", "--level", "C:0.2:0.6", "--step", "2", "--steps", "4")
    got = auger.doe.path(pd.read_csv(path, float_precision="round_trip"), "y", "A,B,C,D,E,F,G",
                         levels=["A:10:30", "C:0.2:0.6"], step=2, steps=4, dummies=dummies)
    assert len(got) == len(expected["points"])
    for row, point in zip(got.to_dict("records"), expected["points"]):
        assert row["step"] == point["step"]
        assert_same(point["actual"], {k: row[k] for k in ("A", "C")})
        assert_same(point["coded"], {k: row[k + "_coded"] for k in ("A", "C")})
    assert_same(expected["coefficients"], got.attrs["coefficients"])


def rsm_data(tmp_path):
    design = auger.doe.box_behnken(FACTORS, centre=4)
    x = design.coded
    rng = np.random.default_rng(11)
    frame = auger.doe.frame(design, units="actual")
    frame["y"] = (1 + 0.5 * x[:, 0] - 0.2 * x[:, 1] + 0.1 * x[:, 0] * x[:, 1] - 0.3 * x[:, 0] ** 2 +
                  rng.normal(0, 0.02, design.n_runs))
    path = tmp_path / "bbd.csv"
    frame.to_csv(path, index=False)
    return pd.read_csv(path, float_precision="round_trip"), path


def test_rsm_fit_with_backward_elimination_matches_the_cli(cli_json, tmp_path):
    frame, path = rsm_data(tmp_path)
    expected = cli_json("rsm", "fit", path, "--response", "y", "--factors", "A,B,C", "--model", "quadratic",
                        "--backward", "0.1", "--coding", "C:90:150")
    fit = auger.rsm.fit(frame, "y", ["A", "B", "C"], model="quadratic", backward=0.1, coding={"C": (90, 150)})
    assert_same(expected, dict(fit.to_dict()))
    assert list(fit.coefficients["term"]) == fit.term_names
    sequential = cli_json("rsm", "fit", path, "--response", "y", "--factors", "A,B,C", "--sequential")
    assert_same(sequential, dict(auger.rsm.fit(frame, "y", "A,B,C", sequential=True).to_dict()))


def test_rsm_optimize_and_predict_match_the_cli(cli_json, tmp_path):
    frame, path = rsm_data(tmp_path)
    fit = auger.rsm.fit(frame, "y", ["A", "B", "C"], model="2fi")
    expected = cli_json("rsm", "optimize", path, "--response", "y", "--factors", "A,B,C", "--model", "2fi",
                        "--target", "1.2", "--rule", "least-variance")
    got = fit.optimize(target=1.2, rule="least-variance")
    assert_same(expected, dict(got), rtol=1e-10)
    best = cli_json("rsm", "optimize", path, "--response", "y", "--factors", "A,B,C", "--model", "2fi", "--goal", "max")
    assert_same(best, dict(fit.optimize(goal="max")), rtol=1e-10)
    p = fit.predict(got["actual"])
    assert p["predicted"] == pytest.approx(1.2, abs=1e-8)


def test_rsm_unknown_term_is_an_input_error_with_a_suggestion(tmp_path):
    frame, _ = rsm_data(tmp_path)
    with pytest.raises(auger.InputError) as raised:
        auger.rsm.fit(frame, "y", ["A", "B", "C"], model="A, B, A:D")
    assert "D" in str(raised.value)
