"""Conversions between pandas / NumPy objects and the plain lists and arrays of the compiled module."""
import numpy as np
import pandas as pd

from ._auger import InputError


def input_error(where, what, fix=""):
    """An auger.InputError built on the Python side, with the C++ message format."""
    message = (where + ": " if where else "") + what + (" (fix: " + fix + ")" if fix else "")
    error = InputError(message)
    error.where, error.what, error.fix = where, what, fix
    return error


def as_frame(data, where):
    """A DataFrame from a DataFrame, a dict of columns or a path to a CSV file."""
    if isinstance(data, pd.DataFrame):
        return data
    if isinstance(data, dict):
        return pd.DataFrame(data)
    if isinstance(data, (str, bytes)) or hasattr(data, "__fspath__"):
        return pd.read_csv(data, float_precision="round_trip")  # decimal to double as the CLI reads it
    raise input_error(where, "expected a pandas DataFrame, a dict of columns or a CSV path, got " + type(data).__name__,
                      "pass a DataFrame")


def numeric_columns(frame, where, required=()):
    """[(name, float values), ...] of the frame's numeric columns, and notes on the columns left out.

    A column in `required` that is not numeric raises InputError naming it."""
    columns, notes = [], []
    for name in frame.columns:
        values = pd.to_numeric(frame[name], errors="coerce")
        bad = values.isna() & frame[name].notna()
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            what = "'%s' is not a number" % frame[name].iloc[row]
            if name in required:
                raise input_error("%s: row %d, column '%s'" % (where, row + 1, name), what, "write a number")
            notes.append("column '%s' is not numeric and is not used as a covariate (%s)" % (name, what))
            continue
        columns.append((str(name), values.to_numpy(dtype=float).tolist()))
    return columns, notes


def matrix(frame, names, where):
    """The named columns of the frame as a float matrix (runs x columns)."""
    missing = [n for n in names if n not in frame.columns]
    if missing:
        raise input_error(where, "no column '%s'" % missing[0], "columns are: " + ", ".join(map(str, frame.columns)))
    return frame[list(names)].to_numpy(dtype=float)


def names_list(names):
    """A list of names from 'A,B,C' or an iterable."""
    if names is None:
        return []
    if isinstance(names, str):
        return [n.strip() for n in names.split(",") if n.strip()]
    return [str(n) for n in names]


def factor_tuples(factors, where="factors"):
    """(name, low, high, unit) tuples from a dict {name: (low, high[, unit])}, 'NAME:LOW:HIGH[:UNIT]' strings or
    tuples."""
    items = factors.items() if isinstance(factors, dict) else [(None, f) for f in factors]
    out = []
    for name, spec in items:
        if isinstance(spec, str):
            parts = spec.split(":")
            if name is None:
                name, parts = parts[0], parts[1:]
        else:
            parts = list(spec)
            if name is None:
                name, parts = parts[0], parts[1:]
        if len(parts) not in (2, 3):
            raise input_error("%s: %r" % (where, spec), "a factor is NAME:LOW:HIGH[:UNIT]", "e.g. 'JKR:0.1:0.5'")
        try:
            low, high = float(parts[0]), float(parts[1])
        except (TypeError, ValueError):
            raise input_error("%s: %r" % (where, spec), "low and high must be numbers", "e.g. 'JKR:0.1:0.5'") from None
        out.append((str(name), low, high, str(parts[2]) if len(parts) == 3 else ""))
    return out


def speeds(rpm):
    """Speeds in r/min from a number, an iterable or the command line's grammar '60,80:140:20'."""
    from ._auger import speed_list
    if isinstance(rpm, str):
        return speed_list(rpm)
    if np.isscalar(rpm):
        return [float(rpm)]
    return [float(v) for v in rpm]


def settings_list(settings):
    """[(name, value), ...] from a dict or an iterable of pairs."""
    if settings is None:
        return []
    items = settings.items() if isinstance(settings, dict) else settings
    return [(str(k), float(v)) for k, v in items]


class Report(dict):
    """A result as the command line's JSON (a dict); ``frame(key)`` turns a list of records into a DataFrame."""

    def frame(self, key):
        """The list of records under `key` as a DataFrame."""
        return pd.DataFrame(self[key])
