"""auger from Python: the reduced screw-throughput model, the DOE/RSM engine, the discrepancy analysis and DEM run
records, on pandas DataFrames and NumPy arrays.

Submodules (each function has a docstring; reference page: docs/python.md):

- ``auger.reduced``: model cards, steady predictions (``predict``), transients (``transient``), calibration on a
  table of averaged DEM runs (``fit``);
- ``auger.doe``: designs (Plackett-Burman, factorials, Box-Behnken, central composite), screening (``screen``) and
  steepest-ascent paths (``path``);
- ``auger.rsm``: response-surface fits with ANOVA and backward elimination (``fit``), prediction and optimisation;
- ``auger.discrepancy``: where a simulation cannot be trusted and why (``analyse``), synthetic data (``synth``);
- ``auger.dem``: DEM run records (``read_record``, ``read_records``, ``read_transient``).

Errors arrive as ``auger.InputError`` (bad input; attributes ``where``, ``what``, ``fix``), ``auger.ModelError``,
``auger.NumericalError`` and ``auger.IoError``, all subclasses of ``auger.Error``; the message is the command line's.
"""
from . import _auger
from ._auger import Error, InputError, IoError, ModelError, NumericalError
from . import dem, discrepancy, doe, reduced, rsm

__all__ = ["Error", "InputError", "ModelError", "NumericalError", "IoError",
           "reduced", "doe", "rsm", "discrepancy", "dem"]
