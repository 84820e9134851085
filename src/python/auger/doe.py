"""Design of experiments (docs/campaigns.md; ``auger doe``): designs in coded and actual units, screening of two-level
designs and paths of steepest ascent.

Factors are given as a dict {name: (low, high[, unit])}, as 'NAME:LOW:HIGH[:UNIT]' strings or as (name, low, high)
tuples; low and high are actual units and map to coded -1 and +1.
"""
import pandas as pd

from . import _auger
from ._auger import Design
from ._convert import Report, as_frame, factor_tuples, input_error, matrix, names_list

__all__ = ["Design", "plackett_burman", "full_factorial", "fractional_factorial", "box_behnken", "central_composite",
           "foldover", "randomise", "frame", "screen", "path"]


def _finish(design, seed):
    return design if seed is None else _auger.randomise_run_order(design, int(seed))


def plackett_burman(factors, runs=12, centre=0, foldover=False, dummy_prefix="V", seed=None):
    """Plackett-Burman design with 12, 20 or 24 runs; unassigned columns are dummies V1, V2, ... (the error estimate).
    seed: randomise the run order reproducibly (as ``--randomise --seed``)."""
    return _finish(_auger.plackett_burman(factor_tuples(factors), int(runs), int(centre), bool(foldover), dummy_prefix),
                   seed)


def full_factorial(factors, centre=0, seed=None):
    """Two-level full factorial 2^k in standard (Yates) order."""
    return _finish(_auger.full_factorial(factor_tuples(factors), int(centre)), seed)


def fractional_factorial(factors, p=None, generators=None, centre=0, seed=None):
    """Two-level fractional factorial 2^(k-p): `generators` such as ['D=ABC'], or the standard minimum-aberration
    generators for p."""
    generators = list(generators or [])
    if p is None:
        if not generators:
            raise input_error("fractional_factorial", "neither p nor generators given", "pass p=1 or generators=['D=ABC']")
        p = len(generators)
    return _finish(_auger.fractional_factorial(factor_tuples(factors), int(p), generators, int(centre)), seed)


def box_behnken(factors, centre=3, seed=None):
    """Box-Behnken design for 3 to 7 factors."""
    return _finish(_auger.box_behnken(factor_tuples(factors), int(centre)), seed)


def central_composite(factors, alpha="face", centre=3, seed=None):
    """Central composite design, alpha 'face' (face-centred) or 'rotatable'."""
    if alpha not in ("face", "rotatable"):
        raise input_error("alpha=%r" % (alpha,), "unknown axial distance", "use 'face' or 'rotatable'")
    return _finish(_auger.central_composite(factor_tuples(factors), alpha == "rotatable", int(centre)), seed)


def foldover(design):
    """The design with the sign-reversed copy of every non-centre run appended."""
    return _auger.foldover(design)


def randomise(design, seed):
    """The design with its run order randomised reproducibly (Fisher-Yates on mt19937_64 seeded with `seed`)."""
    return _auger.randomise_run_order(design, int(seed))


def frame(design, units="both"):
    """The design as a DataFrame in run order: std_order, run_order and per factor its coded column (NAME) and, with
    units 'both', its actual column (NAME_actual); units 'coded' or 'actual' for one of them (``doe design`` CSV)."""
    if units not in ("both", "coded", "actual"):
        raise input_error("units=%r" % (units,), "unknown units", "use 'both', 'coded' or 'actual'")
    data = {"std_order": design.standard_order, "run_order": design.run_order}
    coded, actual = design.coded, design.actual
    for i, name in enumerate(design.names):
        if units != "actual":
            data[name] = coded[:, i]
        if units == "both":
            data[name + "_actual"] = actual[:, i]
        if units == "actual":
            data[name] = actual[:, i]
    return pd.DataFrame(data)


_ERRORS = ("dummies", "pool-smallest", "pool-nonsignificant", "none")


def _screen_args(data, response, factors, dummies, where):
    table = as_frame(data, where)
    names = names_list(factors)
    dummies = names_list(dummies)
    if not names:
        raise input_error("factors", "no factors named", "e.g. factors=['A', 'B', 'C']")
    all_names = names + dummies
    coded = matrix(table, all_names, where)
    y = matrix(table, [response], where)[:, 0]
    return all_names, [False] * len(names) + [True] * len(dummies), coded, y


def screen(data, response, factors, dummies=None, error="dummies", pool=0, pool_alpha=0.05):
    """Main effects of a two-level design (coded -1/0/+1 factor columns, centre runs all 0) as ``auger doe screen
    --format json``: a Report (dict) with 'effects', 'dummies', the error estimate and the curvature test;
    ``report.frame('effects')`` is the effects table."""
    where = data if isinstance(data, str) else "screening data"
    names, is_dummy, coded, y = _screen_args(data, response, factors, dummies, where)
    return Report(_auger.screen(names, is_dummy, coded, y, error, int(pool), float(pool_alpha), str(where)))


def path(data, response, factors, levels, step, base=None, steps=5, direction="ascent", dummies=None, error="dummies",
         pool=0, pool_alpha=0.05):
    """Path of steepest ascent/descent from the screening coefficients of `levels`' factors (``auger doe path``):
    a DataFrame with step, each factor in actual units and its coded value (NAME_coded). levels: the path's
    factors with their actual levels at coded -1/+1; step: the base factor's step in actual units."""
    where = data if isinstance(data, str) else "screening data"
    names, is_dummy, coded, y = _screen_args(data, response, factors, dummies, where)
    d = _auger.steepest_path(names, is_dummy, coded, y, error, int(pool), float(pool_alpha), str(where),
                             factor_tuples(levels, "levels"), base or "", float(step), int(steps), direction)
    rows = []
    for number, coded_point, actual_point in d["points"]:
        row = {"step": number}
        row.update({n: v for n, v in zip(d["names"], actual_point)})
        row.update({n + "_coded": v for n, v in zip(d["names"], coded_point)})
        rows.append(row)
    result = pd.DataFrame(rows)
    result.attrs["base_factor"] = d["base_factor"]
    result.attrs["coefficients"] = dict(zip(d["names"], d["coefficients"]))
    result.attrs["step_actual"] = dict(zip(d["names"], d["step_actual"]))
    return result
