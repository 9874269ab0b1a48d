"""The declared layout of a results file (results_layout.toml, shared with memtube's C++ reader):
every numeric dataset's exact type, its shape in symbols bound across datasets, and the values it
may hold. `check(h5, symbols, where)` refuses the first dataset that breaks it with the C++
reader's message."""

import os
import tomllib

import numpy as np

from .errors import ResultsError

_TYPES = {"float64": np.dtype("<f8"), "int32": np.dtype("<i4"), "int64": np.dtype("<i8"), "uint32": np.dtype("<u4")}


def _load():
    with open(os.path.join(os.path.dirname(__file__), "results_layout.toml"), "rb") as f:
        layout = tomllib.load(f)
    return {"results": layout["dataset"], "snapshot": layout["snapshot"]}


_RULES = _load()


def shortest(value: float) -> str:
    """The shortest %g text that reads back as `value` (the C++ reader's number_text)."""
    for digits in range(1, 18):
        text = "%.*g" % (digits, value)
        if float(text) == value:
            return text
    return "%.17g" % value


def _extent(item):
    """(symbol, offset, text) of an axis length or a bound."""
    if isinstance(item, int):
        return "", item, str(item)
    for k, ch in enumerate(item):
        if ch in "+-":
            return item[:k], int(item[k:]), item
    return item, 0, item


def _declared(shape) -> str:
    return "(" + ", ".join(_extent(a)[2] for a in shape) + ("," if len(shape) == 1 else "") + ")"


def _actual(dims) -> str:
    return "(" + ", ".join(str(d) for d in dims) + ("," if len(dims) == 1 else "") + ")"


def _bound(rule, key, symbols):
    if key not in rule:
        return None
    value = rule[key]
    if isinstance(value, str):
        symbol, offset, _ = _extent(value)
        return float(symbols[symbol] + offset) if symbol in symbols else None
    return float(value)


def _bounds_text(rule) -> str:
    parts = []
    for key, word in (("min", ">="), ("above", ">"), ("max", "<="), ("below", "<")):
        if key in rule:
            value = rule[key]
            parts.append(f"{word} {value if isinstance(value, str) else shortest(float(value))}")
    return " and ".join(parts)


def _check_shape(name, rule, dims, symbols):
    shape = rule["shape"]
    wrong = f"{name}: shape {_actual(dims)}, expected {_declared(shape)}"
    if len(dims) != len(shape):
        raise ResultsError(wrong)
    for length, axis in zip(dims, shape):
        symbol, offset, _ = _extent(axis)
        if not symbol:
            if length != offset:
                raise ResultsError(wrong)
        elif symbol not in symbols:
            if length - offset < 0:
                raise ResultsError(wrong)
            symbols[symbol] = length - offset
        elif symbols[symbol] + offset != length:
            raise ResultsError(f"{wrong} with {symbol} = {symbols[symbol]}")


def _outside(rule, values, symbols):
    """Mask of the finite values outside the bounds."""
    bad = np.zeros(values.shape, dtype=bool)
    for key, compare in (("min", np.less), ("max", np.greater), ("above", np.less_equal), ("below", np.greater_equal)):
        limit = _bound(rule, key, symbols)
        if limit is not None:
            with np.errstate(invalid="ignore"):
                bad |= compare(values.astype(np.float64), limit)
    return bad


def _check_values(name, rule, values, symbols):
    flat = values.reshape(-1)
    if rule["type"] == "float64":
        inf = rule.get("inf", "")
        nan_bad = np.isnan(flat) & (not rule.get("nan", False))
        plus_bad = np.isposinf(flat) & (inf not in ("+", "both"))
        minus_bad = np.isneginf(flat) & (inf not in ("-", "both"))
        finite = np.isfinite(flat)
        bad = nan_bad | plus_bad | minus_bad | (finite & _outside(rule, np.where(finite, flat, 0.0), symbols))
    else:
        bad = _outside(rule, flat.astype(np.int64), symbols)
    if not bad.any():
        return
    i = int(np.argmax(bad))
    v = flat[i]
    where = f"{name}: index {i}: "
    if rule["type"] == "float64":
        if np.isnan(v):
            raise ResultsError(where + "NaN, expected a number")
        if np.isinf(v):
            raise ResultsError(where + ("+inf" if v > 0 else "-inf") + ", expected a finite number")
        raise ResultsError(where + f"{shortest(float(v))}, expected {_bounds_text(rule)}")
    raise ResultsError(where + f"{int(v)}, expected {_bounds_text(rule)}")


def check(h5, symbols: dict, where: str, table: str = "results") -> None:
    """Every declared dataset present in the h5py group `h5`, in the table's order (`table`:
    "results" for a results file or history segment, "snapshot" for a snapshot file)."""
    import h5py

    for rule in _RULES[table]:
        path = rule["path"]
        name = f"damaged results file: {where}{path}"
        if path not in h5:
            continue
        dataset = h5[path]
        if not isinstance(dataset, h5py.Dataset):
            raise ResultsError(f"{name}: not a dataset")
        if dataset.dtype != _TYPES[rule["type"]]:
            raise ResultsError(f"{name}: not stored as {rule['type']}")
        dims = dataset.shape
        if not (len(dims) == 1 and dims[0] == 0 and rule.get("empty_ok", False)):
            _check_shape(name, rule, dims, symbols)
        if dataset.size == 0:
            continue
        try:
            values = dataset[()]
        except (OSError, ValueError) as error:
            raise ResultsError(f"{name}: cannot read") from None
        _check_values(name, rule, np.asarray(values), symbols)
