"""The reduced screw-throughput model (docs/reduced-model.md): cards, steady predictions, transients, calibration.

A model is given as a card path, a ``Card`` (``read_card``) or a ``Parameters`` object; ``settings`` set a card's
contact inputs or model parameters by name, as ``auger reduced ... --set NAME=VALUE`` does.
"""
import os
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import _auger
from ._auger import Card, Parameters
from ._convert import as_frame, names_list, numeric_columns, settings_list, speeds

__all__ = ["Card", "Parameters", "read_card", "parameters", "steady_state", "predict", "transient", "Transient",
           "fit", "FitResult"]

PREDICTION_COLUMNS = ["rpm", "mass_flow_kg_s", "full_fill_capacity_kg_s", "conveying_fill", "axial_velocity_m_s",
                      "mean_residence_time_s", "backflow_kg_s", "froude"]


def read_card(path):
    """Reads and validates a reduced-model card (TOML); InputError naming the key when it is not valid."""
    return _auger.read_card(os.fspath(path))


def parameters(model, settings=None):
    """The model parameters of a card path, a Card or a Parameters object, with `settings` applied
    (a dict {name: value}: contact inputs of a calibrated card or model parameters, e.g. {'max_fill': 0.9})."""
    if isinstance(model, Parameters):
        p = model.copy()
        for name, value in settings_list(settings):
            p[name] = value
        p.validate()
        return p
    card = model if isinstance(model, Card) else read_card(model)
    return card.parameters(settings_list(settings))


def steady_state(model, rpm, settings=None):
    """The steady state at one speed (r/min) as a dict: the prediction's columns plus total_holdup_kg,
    newton_iterations and, per cell from the hopper end, position_m, cell_fill and cell_holdup_kg (NumPy arrays)."""
    return _auger.steady_state(parameters(model, settings), float(rpm))


def predict(model, rpm="60:140:20", settings=None):
    """Steady mass flow, fill, residence time and back-flow at each speed, one row per speed: the columns of
    ``auger reduced predict --format json`` (rpm, mass_flow_kg_s, full_fill_capacity_kg_s, conveying_fill,
    axial_velocity_m_s, mean_residence_time_s, backflow_kg_s, froude).

    rpm: a number, a sequence, or the command line's grammar ('60,80,100', '60:140:20')."""
    p = parameters(model, settings)
    rows = [_auger.steady_state(p, r) for r in speeds(rpm)]
    return pd.DataFrame([{k: row[k] for k in PREDICTION_COLUMNS} for row in rows], columns=PREDICTION_COLUMNS)


@dataclass
class Transient:
    """A transient run: ``frame`` (time_s, rpm, outflow_kg_s, intake_kg_s, holdup_kg, inserted_kg, discharged_kg per
    output time), ``time_scales`` (per speed segment: half-change and 2 % settling times beside the plug transit
    time), ``steady_state_time_s`` (per segment, NaN when not reached), ``position_m`` and ``cell_fill`` (output
    times x cells)."""
    frame: pd.DataFrame
    time_scales: pd.DataFrame
    steady_state_time_s: list
    position_m: np.ndarray
    cell_fill: np.ndarray = field(repr=False)


def transient(model, rpm=100.0, steps=(), duration_s=30.0, interval_s=0.1, settings=None):
    """Start-up of an empty screw at `rpm` and speed steps [(time_s, rpm), ...], integrated with CVODE (BDF), as
    ``auger reduced transient CARD --rpm R --step T:R --duration D --interval I``."""
    start_times, rpms = [0.0], [float(rpm)]
    for step in steps:
        t, r = step
        start_times.append(float(t))
        rpms.append(float(r))
    d = _auger.transient(parameters(model, settings), start_times, rpms, float(duration_s), float(interval_s))
    columns = ["time_s", "rpm", "outflow_kg_s", "intake_kg_s", "holdup_kg", "inserted_kg", "discharged_kg"]
    frame = pd.DataFrame({c: d[c] for c in columns}, columns=columns)
    return Transient(frame, pd.DataFrame(d["time_scales"]), list(d["steady_state_time_s"]), np.asarray(d["position_m"]),
                     np.asarray(d["cell_fill"]))


@dataclass
class FitResult:
    """A calibration: ``coefficients`` (name, estimate, std_error, ci_low, ci_high, identified), the fitted ``card``,
    ``rss``, ``degrees_of_freedom``, ``condition_number``, ``converged``, ``findings``, ``report`` (Markdown),
    ``covariance``/``correlation`` of the coefficients, and per data row (1-based ``row``) the card's prediction
    against the DEM for the rows in the fit (``fitted``) and those held out (``held_out``)."""
    coefficients: pd.DataFrame
    card: Card
    rss: float
    degrees_of_freedom: int
    condition_number: float
    converged: bool
    findings: list
    report: str
    covariance: np.ndarray = field(repr=False)
    correlation: np.ndarray = field(repr=False)
    fitted: pd.DataFrame = field(repr=False)
    held_out: pd.DataFrame = field(repr=False)


def _row_predictions(card, frame, rows, contact_names):
    out = []
    for r in rows:
        row = frame.iloc[r - 1]
        p = card.parameters([(c, float(row[c])) for c in contact_names])
        predicted = _auger.steady_state(p, float(row["rpm"]))["mass_flow_kg_s"]
        dem = float(row["mass_flow_kg_s"])
        out.append({"row": r, "rpm": float(row["rpm"]), "dem_mass_flow_kg_s": dem,
                    "predicted_mass_flow_kg_s": predicted, "relative_error": (predicted - dem) / dem})
    return pd.DataFrame(out, columns=["row", "rpm", "dem_mass_flow_kg_s", "predicted_mass_flow_kg_s", "relative_error"])


def fit(truth, closures=None, contacts=None, speed_term=False, observe="flow,fill,velocity,backflow", base=None,
        flow_sd_kg_s=0.005, fill_sd=0.01, hold_out=None, name="fitted", out_card=None):
    """Calibrates the model on a table of averaged DEM runs (a DataFrame, dict or CSV path with columns rpm,
    mass_flow_kg_s and optionally fill_ratio, axial_velocity_m_s, backflow_kg_s and contact columns), as
    ``auger reduced fit TRUTH.csv``: GSL weighted nonlinear least squares on the steady state.

    closures: 'PARAM[:speed][:CONTACT,...]' strings (CONTACT^2, CONTACT^3, A*B, speed*CONTACT); without them the
    volumetric efficiency with `contacts` and `speed_term` (plus a constant back-flow coefficient when the table has
    backflow_kg_s and it is observed). base: card/Parameters of the fixed parameters. hold_out: 1-based rows kept out
    of the fit. out_card: also write the fitted card there."""
    frame = as_frame(truth, "truth table")
    source = os.fspath(truth) if isinstance(truth, (str, os.PathLike)) else "truth table"
    columns, _ = numeric_columns(frame, source)
    closures = [closures] if isinstance(closures, str) else list(closures or [])
    base_parameters = Parameters() if base is None else parameters(base)
    d = _auger.fit(columns, source, base_parameters, closures, names_list(contacts), bool(speed_term),
                   names_list(observe), float(flow_sd_kg_s), float(fill_sd), [int(r) for r in (hold_out or [])], name)
    card = d["card"]
    if out_card is not None:
        card.write(os.fspath(out_card))
    contact_names = d["contact_names"]
    return FitResult(pd.DataFrame(d["coefficients"]), card, d["rss"], d["degrees_of_freedom"], d["condition_number"],
                     d["converged"], list(d["findings"]), d["report"], np.asarray(d["covariance"]),
                     np.asarray(d["correlation"]), _row_predictions(card, frame, d["fitted_rows"], contact_names),
                     _row_predictions(card, frame, d["held_out_rows"], contact_names))
