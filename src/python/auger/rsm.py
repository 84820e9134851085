"""Response surfaces (``auger rsm``): least-squares polynomial fits in coded units with ANOVA, fit statistics and
hierarchical backward elimination; prediction with intervals and optimisation inside the design region."""
import numpy as np
import pandas as pd

from . import _auger
from ._convert import Report, as_frame, factor_tuples, matrix, names_list

__all__ = ["fit", "Fit"]


class Fit:
    """A fitted response surface. ``to_dict()`` is ``auger rsm fit --format json``; ``coefficients`` and ``anova``
    are its tables as DataFrames; ``predict`` and ``optimize`` work in actual units unless told otherwise."""

    def __init__(self, native):
        self._native = native
        self._dict = Report(native.to_dict())

    def to_dict(self):
        """Everything ``auger rsm fit --format json`` writes (coefficients, actual_coefficients, equations, anova,
        fit statistics, backward_elimination)."""
        return self._dict

    @property
    def coefficients(self):
        """Coded coefficients: term, estimate, std_error, t, p, vif."""
        return self._dict.frame("coefficients")

    @property
    def anova(self):
        """The ANOVA table (Model, each term, Residual, [Lack of Fit, Pure Error], Cor Total)."""
        return self._dict.frame("anova")

    @property
    def term_names(self):
        return list(self._native.term_names)

    @property
    def factor_names(self):
        return list(self._native.factor_names)

    @property
    def beta(self):
        """Coded coefficients in term order (NumPy)."""
        return np.asarray(self._native.beta)

    @property
    def fitted(self):
        return np.asarray(self._native.fitted)

    @property
    def residuals(self):
        return np.asarray(self._native.residuals)

    def equation(self, actual=False, digits=6):
        """The fitted equation in coded (default) or actual units."""
        return self._native.equation(bool(actual), int(digits))

    def _point(self, point):
        if isinstance(point, dict):
            return np.array([float(point[n]) for n in self.factor_names])
        return np.asarray(point, dtype=float)

    def predict(self, point, coded=False, confidence=0.95):
        """Prediction at a point (dict {factor: value} or a sequence in factor order): coded, actual, predicted,
        std_error_mean, confidence, ci and pi ([low, high])."""
        return Report(self._native.predict(self._point(point), bool(coded), float(confidence)))

    def optimize(self, target=None, goal=None, rule="nearest-centre", region="box", confidence=0.95):
        """The point inside the design region that hits `target` (chosen by `rule`: 'nearest-centre' or
        'least-variance'), or with goal 'min'/'max' the extreme; region 'box' or 'sphere' in coded units. As
        ``auger rsm optimize --format json``."""
        goal = goal or ("target" if target is not None else "max")
        return Report(self._native.optimize(goal, target, rule, region, float(confidence)))

    def __repr__(self):
        return "<auger.rsm.Fit %s>" % self.equation()


def fit(data, response, factors, model="quadratic", backward=None, coding=None, sequential=False):
    """Fits `response` on `factors` (actual units) of a DataFrame, dict or CSV path, as ``auger rsm fit``.

    model: 'linear', '2fi', 'quadratic', 'cubic' or terms such as 'A,B,A:B,A^2'. backward: alpha-out of hierarchical
    backward elimination. coding: {factor: (low, high)} coded -1/+1 (default: the data's min/max). sequential: type I
    instead of partial (type III) sums of squares."""
    where = data if isinstance(data, str) else "data"
    table = as_frame(data, where)
    names = names_list(factors)
    actual = matrix(table, names, where)
    y = matrix(table, [response], where)[:, 0]
    codings = [(n, lo, hi) for n, lo, hi, _ in factor_tuples(coding or {}, "coding")]
    return Fit(_auger.rsm_fit(names, actual, y, response, model, float(backward or 0.0), codings, bool(sequential)))
