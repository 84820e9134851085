"""auger from Python, cell by cell (a notebook-style script: each "# %%" is a cell; run it whole with
PYTHONPATH=build/release/python /usr/bin/python3 docs/examples/python_quickstart.py). Reference: docs/python.md.
tests/python/test_example.py runs it, so it stays in step with the module."""
# %% The model cards: the source tree's models/, or AUGER_MODELS_DIR (an installed tree's share/auger/models)
import os

import numpy as np

import auger

MODELS = os.environ.get("AUGER_MODELS_DIR") or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                                            "models")
card = auger.reduced.read_card(os.path.join(MODELS, "reduced", "wheat_flour_default.toml"))

# %% Steady predictions of the reduced model at five speeds (as `auger reduced predict CARD --rpm 60:140:20`)
steady = auger.reduced.predict(card, rpm="60:140:20")
print(steady[["rpm", "mass_flow_kg_s", "conveying_fill", "mean_residence_time_s"]].to_string(index=False))

# %% Start-up of the empty screw at 100 r/min and a step to 140 r/min after 20 s
run = auger.reduced.transient(card, rpm=100, steps=[(20, 140)], duration_s=40, interval_s=0.5)
print(run.time_scales[["rpm", "half_change_time_s", "settling_time_s", "plug_transit_time_s"]].to_string(index=False))

# %% The reference study's method on the reduced model: a Box-Behnken design in three parameters ...
factors = {"volumetric_efficiency": (0.85, 0.97), "max_fill": (0.8, 1.0), "rpm": (80, 120)}
design = auger.doe.box_behnken(factors, centre=3, seed=1)
runs = auger.doe.frame(design, units="actual")
runs["mass_flow_kg_s"] = [
    auger.reduced.predict(card, rpm=row.rpm, settings={"volumetric_efficiency": row.volumetric_efficiency,
                                                         "max_fill": row.max_fill})["mass_flow_kg_s"][0]
    for row in runs.itertuples()]

# %% ... a quadratic response surface with its ANOVA, reduced by backward elimination ...
surface = auger.rsm.fit(runs, "mass_flow_kg_s", list(factors), model="quadratic", backward=0.05)
print(surface.equation(actual=True))
print(surface.anova[["source", "ss", "df", "f", "p"]].to_string(index=False))

# %% ... and the point nearest the centre that gives the study's measured 0.805 kg/s
best = surface.optimize(target=0.805)
print("optimum:", {k: round(v, 4) for k, v in best["actual"].items()}, "95 % PI", best["pi"])

# %% Discrepancy analysis: synthetic measurements with a planted centrifugal roll-off, judged against the baseline
measured, truth = auger.discrepancy.synth("centrifugal_rolloff", magnitude_sigma=6, seed=3)
report = auger.discrepancy.analyse(measured, baseline_column="baseline_kg_s")
print("verdict:", report["verdict"], report["selected"], "(planted:", truth["effect"] + ")")
print(report.frame("candidates")[["effect", "k", "delta_aicc", "loo_rmse", "p_value"]].to_string(index=False))

# %% DEM run records: a start-up of the full conveyor, its record and its windows of whole revolutions
run_dir = os.path.join(MODELS, "reduced", "truth", "full_conveyor", "startup_100rpm")
record = auger.dem.read_record(run_dir)
windows = auger.dem.read_transient(run_dir, revolutions_per_window=1)
print("DEM:", record.columns["rpm"], "r/min,", len(record.samples), "samples; first windows (kg/s):",
      np.round(windows["mass_flow_kg_s"][:5], 3))

# %% Errors are Python exceptions carrying the command line's message and fix
try:
    auger.reduced.predict(card, rpm=100, settings={"max_fil": 0.9})
except auger.InputError as e:
    print("InputError:", e.where, "|", e.what, "| fix:", e.fix)
