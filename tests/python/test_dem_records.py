"""auger.dem reads the DEM run records shipped with the reduced cards (models/reduced/truth/full_conveyor): run.json
against run.csv of the same run, and the windowed start-up against an independent average of samples.csv."""
import json
import math
import os

import numpy as np
import pandas as pd
import pytest

import auger
from conftest import source_path

RUNS = source_path("models", "reduced", "truth", "full_conveyor")


def run_dirs():
    return sorted(os.path.join(RUNS, d) for d in os.listdir(RUNS) if os.path.isdir(os.path.join(RUNS, d)))


def test_record_columns_equal_the_run_csv():
    for d in run_dirs():
        record = auger.dem.read_record(d)
        csv = pd.read_csv(os.path.join(d, "run.csv"), float_precision="round_trip").iloc[0]
        assert record.labels["mode"] == "full"
        assert set(record.columns) <= set(csv.index)
        for key, value in record.columns.items():
            if value is None:
                assert math.isnan(csv[key]), key
            else:
                assert float(csv[key]) == value, key
        assert len(record.samples) > 10 and "mass_flow_kg_s" in record.samples
        assert record.holdup_per_pitch_kg


def test_records_make_one_table():
    table = auger.dem.read_records(run_dirs())
    speeds = [json.load(open(os.path.join(d, "run.json")))["columns"]["rpm"] for d in run_dirs()]
    assert len(speeds) >= 2 and sorted(table["rpm"]) == sorted(speeds)
    assert {"case", "mass_flow_kg_s", "friction_pp"} <= set(table.columns)


def test_transient_windows_are_the_duration_weighted_sample_means():
    d = run_dirs()[0]
    t = auger.dem.read_transient(d, contacts=["friction_pp"], revolutions_per_window=2)
    record = auger.dem.read_record(d)
    assert t["speeds_rpm"] == [record.columns["rpm"]]
    assert t["contact_settings"] == [("friction_pp", record.columns["friction_pp"])]
    s = record.samples
    end = s["time_s"].to_numpy()
    start = np.concatenate([[0.0], end[:-1]])
    flow = s["mass_flow_kg_s"].to_numpy()
    previous = 0.0
    for window_end, window_flow in zip(t["window_end_s"], t["mass_flow_kg_s"]):
        inside = (end > previous + 1e-12) & (end <= window_end + 1e-12)
        weights = end[inside] - start[inside]
        assert window_flow == pytest.approx(np.sum(weights * flow[inside]) / np.sum(weights), rel=1e-9)
        previous = window_end
    assert t["window_s"] == pytest.approx(2 * 60.0 / record.columns["rpm"], rel=1e-12)


def test_a_directory_without_a_run_raises_with_the_fix(tmp_path):
    with pytest.raises(auger.InputError) as raised:
        auger.dem.read_record(tmp_path)
    assert "auger dem run" in raised.value.fix
    with pytest.raises(auger.IoError) as raised:
        auger.dem.read_transient(tmp_path)
    assert "(fix: " in str(raised.value)
