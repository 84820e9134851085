"""DEM run records (docs/conveyor.md): the output directory of ``auger dem run`` (run.json, run.csv, samples.csv) as
Python objects, a set of runs as one table (the reduced model is calibrated on it: ``auger.reduced.fit``), and a
full-conveyor start-up as the windowed transient the reduced model is compared with."""
import json
import os
from dataclasses import dataclass, field

import pandas as pd

from . import _auger
from ._convert import input_error, names_list

__all__ = ["RunRecord", "read_record", "read_records", "read_transient"]


@dataclass
class RunRecord:
    """One DEM run: ``labels`` (text columns: case, mode, handedness, ...), ``columns`` (numeric columns, SI units in
    the names, None where the run wrote null), the per-pitch profiles at the end, the steady-state estimate, the
    mass balance, and ``samples`` (samples.csv as a DataFrame, None without it)."""
    path: str
    labels: dict
    columns: dict
    holdup_per_pitch_kg: list = field(repr=False)
    fill_ratio_per_pitch: list = field(repr=False)
    steady_state: dict = field(repr=False)
    mass_balance: dict = field(repr=False)
    samples: pd.DataFrame = field(default=None, repr=False)

    def row(self):
        """Labels and numeric columns as one flat dict (NaN for null), the run.csv row."""
        row = dict(self.labels)
        row.update({k: (float("nan") if v is None else v) for k, v in self.columns.items()})
        return row


def read_record(run_dir):
    """Reads a run directory (run.json and, when present, samples.csv); InputError when it is not a DEM run's."""
    run_dir = os.fspath(run_dir)
    path = os.path.join(run_dir, "run.json")
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except FileNotFoundError:
        raise input_error(path, "no such file", "give the output directory of a finished DEM run (auger dem run "
                          "CASE --out DIR)") from None
    except json.JSONDecodeError as e:
        raise input_error(path, "not valid JSON: %s" % e, "rerun the DEM case") from None
    if not isinstance(data, dict) or not isinstance(data.get("columns"), dict):
        raise input_error(path + ": columns", "missing", "use the run.json of a conveyor run (auger dem run)")
    labels = {k: v for k, v in data.items() if isinstance(v, str)}
    samples_path = os.path.join(run_dir, "samples.csv")
    samples = pd.read_csv(samples_path) if os.path.exists(samples_path) else None
    return RunRecord(run_dir, labels, dict(data["columns"]), list(data.get("holdup_per_pitch_kg", [])),
                     list(data.get("fill_ratio_per_pitch", [])), dict(data.get("steady_state", {})),
                     dict(data.get("mass_balance", {})), samples)


def read_records(run_dirs):
    """Several run directories as one DataFrame, one row per run (the columns of run.csv): a truth table for
    ``auger.reduced.fit``."""
    return pd.DataFrame([read_record(d).row() for d in run_dirs])


def read_transient(run_dir, contacts=(), revolutions_per_window=1):
    """A full-conveyor start-up run as the reduced model's calibration reads it (``auger reduced dem-transient``):
    a dict with the speed schedule, window_end_s, the mean mass_flow_kg_s and conveying_holdup_kg per window of
    whole revolutions, and the run's values of the named contact parameters."""
    return _auger.read_dem_transient(os.fspath(run_dir), names_list(contacts), int(revolutions_per_window))
