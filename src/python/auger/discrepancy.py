"""Discrepancy analysis (docs/discrepancy.md; ``auger discrepancy``): what a simulation gets wrong against measured
throughput, which physical mechanism explains it, and the gain on held-out speeds."""
import math
import os

import pandas as pd

from . import _auger
from ._convert import Report, as_frame, input_error, names_list, numeric_columns, speeds

__all__ = ["analyse", "synth", "mechanism_names"]


def mechanism_names():
    """The mechanism library: none, clearance_backflow, intake_saturation, centrifugal_rolloff, ..."""
    return list(_auger.mechanism_names())


def analyse(data, baseline_column=None, model=None, freedom="none", mechanisms=None, alpha=0.01, min_delta_aicc=4.0,
            flight_radius_m=0.06, reference_speed_rpm=100.0, speed_tolerance_rpm=1e-6):
    """Analyses measured data (DataFrame, dict or CSV path: rpm, mass_flow_kg_s, replicate rows allowed; optional
    time_s, hopper_level_m, moisture_percent, std_kg_s; other numeric columns are covariates) against the simulation
    in `baseline_column` or the steady prediction of the reduced-model card `model` (exactly one).

    Returns a Report (dict) with the keys of ``auger discrepancy --format json`` (verdict, selected, candidates,
    base, extended, gain, diagnostics, summary, ...) plus 'residuals', a DataFrame per row of the predictions and
    residuals before and after (residuals.csv of the report directory); ``report.frame('candidates')``."""
    where = os.fspath(data) if isinstance(data, (str, os.PathLike)) else "measured data"
    if (baseline_column is None) == (model is None):
        raise input_error("discrepancy.analyse", "no simulation to judge" if model is None else
                          "both baseline_column and model given",
                          "pass exactly one of baseline_column='NAME' (a column of the data) or model=CARD")
    table = as_frame(data, where)
    required = ["rpm", "mass_flow_kg_s"] + ([baseline_column] if baseline_column else [])
    columns, notes = numeric_columns(table, where, required)
    report, residuals = _auger.analyse_discrepancy(
        columns, where, baseline_column or "", os.fspath(model) if model is not None else "", freedom,
        names_list(mechanisms), float(alpha), float(min_delta_aicc), float(flight_radius_m), float(reference_speed_rpm),
        float(speed_tolerance_rpm), notes)
    result = Report(report)
    result["residuals"] = pd.DataFrame({k: list(v) for k, v in residuals.items()})
    return result


def synth(effect="none", magnitude_sigma=None, magnitude=None, critical_froude=None, noise_sd_kg_s=None, rpm=None,
          replicates=0, covariates=None, seed=1, flight_radius_m=0.06, baseline_card=None):
    """Synthetic measured data with one planted mechanism (or none), seeded: (DataFrame with rpm, mass_flow_kg_s,
    baseline_kg_s and covariates, truth dict), as ``auger discrepancy synth``. Unset fields are drawn at random from
    realistic ranges (docs/discrepancy.md)."""
    nan = math.nan
    columns, truth = _auger.synthesise_measurements(
        effect, nan if magnitude_sigma is None else float(magnitude_sigma), nan if magnitude is None else float(magnitude),
        nan if critical_froude is None else float(critical_froude), nan if noise_sd_kg_s is None else float(noise_sd_kg_s),
        [] if rpm is None else speeds(rpm), int(replicates), names_list(covariates), int(seed), float(flight_radius_m),
        "" if baseline_card is None else os.fspath(baseline_card))
    return pd.DataFrame({name: values for name, values in columns}), truth
