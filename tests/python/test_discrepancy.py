"""auger.discrepancy against the command line: the same synthetic data (same seed), and the same report from a
DataFrame as from the CSV path (the whole JSON, numbers to 1e-12 relative)."""
import pandas as pd
import pytest

import auger
from conftest import assert_same, source_path


def test_synth_matches_the_cli(cli_json, tmp_path):
    out = tmp_path / "rolloff.csv"
    truth = cli_json("discrepancy", "synth", "--effect", "centrifugal_rolloff", "--magnitude-sigma", "6",
                     "--rpm", "40:160:20", "--replicates", "3", "--seed", "5", "--out", out)
    frame, got = auger.discrepancy.synth("centrifugal_rolloff", magnitude_sigma=6, rpm="40:160:20", replicates=3, seed=5)
    cli_frame = pd.read_csv(out, float_precision="round_trip")
    assert list(cli_frame.columns) == list(frame.columns)
    assert_same(cli_frame.to_dict("list"), frame.to_dict("list"))
    assert_same(truth["parameters"], got["parameters"])
    assert got["rows"] == truth["rows"] == 21


@pytest.mark.parametrize("effect,freedom", [("centrifugal_rolloff", "none"), ("none", "scale")])
def test_report_from_a_dataframe_matches_the_cli_on_the_csv(cli_json, tmp_path, effect, freedom):
    out = tmp_path / "data.csv"
    cli_json("discrepancy", "synth", "--effect", effect, "--magnitude-sigma", "6", "--seed", "9",
             "--covariates", "time_s", "--out", out)
    expected = cli_json("discrepancy", out, "--baseline-column", "baseline_kg_s", "--freedom", freedom)
    frame = pd.read_csv(out, float_precision="round_trip")
    report = auger.discrepancy.analyse(frame, baseline_column="baseline_kg_s", freedom=freedom)
    residuals = report.pop("residuals")
    expected["source"] = report["source"]  # the CLI names the file, the DataFrame is "measured data"
    assert_same(expected, dict(report))
    assert len(residuals) == len(frame)
    before = residuals["measured_kg_s"] - residuals["predicted_before_kg_s"]
    assert before.tolist() == pytest.approx(residuals["residual_before_kg_s"].tolist(), abs=1e-15)
    if effect != "none":
        assert report["verdict"] == "explained" and report["selected"] == effect


def test_report_with_a_model_card_matches_the_cli(cli_json, tmp_path):
    card = source_path("models", "reduced", "wheat_flour_default.toml")
    out = tmp_path / "data.csv"
    cli_json("discrepancy", "synth", "--baseline", card, "--effect", "clearance_backflow", "--magnitude-sigma", "8",
             "--seed", "2", "--out", out)
    expected = cli_json("discrepancy", out, "--model", card, "--mechanisms", "none,clearance_backflow")
    report = auger.discrepancy.analyse(out, model=card, mechanisms=["none", "clearance_backflow"])
    report.pop("residuals")
    assert_same(expected, dict(report))


def test_non_numeric_columns_become_notes_and_bad_arguments_raise():
    frame, _ = auger.discrepancy.synth("none", seed=4)
    frame["operator"] = "ann"
    report = auger.discrepancy.analyse(frame, baseline_column="baseline_kg_s", mechanisms="none")
    assert any("operator" in n for n in report["notes"])
    with pytest.raises(auger.InputError):
        auger.discrepancy.analyse(frame)
    with pytest.raises(auger.InputError) as raised:
        auger.discrepancy.analyse(frame, baseline_column="baseline")
    assert "baseline_kg_s" in str(raised.value) and raised.value.fix
