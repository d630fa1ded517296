"""Checks of user input shared by every layer (vlm, aero, flightsim, scenarios).

One rule throughout: a value of the wrong type raises ``TypeError`` and a value of the right
type outside what is accepted raises ``ValueError``; both messages name the parameter, the
value given and what was expected.  Each public call checks its own inputs once, at the
outermost layer that takes them from the user.
"""

from __future__ import annotations

import difflib
import math

import numpy as np


def _is_real(value) -> bool:
    if isinstance(value, np.ndarray):  # a 0-d array of a real dtype counts as its number
        return value.ndim == 0 and value.dtype.kind in "iuf"
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _interval(low, high, low_open, high_open) -> str:
    lo = "-inf" if low is None else f"{low:.6g}"
    hi = "inf" if high is None else f"{high:.6g}"
    return ("(" if low_open or low is None else "[") + f"{lo}, {hi}" + (")" if high_open or high is None else "]")


def real(
    name: str, value, low=None, high=None, *, low_open: bool = False, high_open: bool = False, what: str = ""
) -> float:
    """``value`` as a float: a finite real number (not a bool) in the interval from ``low`` to
    ``high`` (None: unbounded; ``low_open`` / ``high_open``: the bound itself excluded).
    ``what`` follows "a finite number" in the message (units, a hint)."""
    if not _is_real(value):
        raise TypeError(f"{name} must be a finite number{what}, got {value!r} ({type(value).__name__})")
    v = float(value)
    ok = math.isfinite(v)
    if ok and low is not None:
        ok = v > low if low_open else v >= low
    if ok and high is not None:
        ok = v < high if high_open else v <= high
    if not ok:
        bounds = "" if low is None and high is None else f" in {_interval(low, high, low_open, high_open)}"
        raise ValueError(f"{name} must be a finite number{bounds}{what}, got {value!r}")
    return v


def positive(name: str, value, what: str = "") -> float:
    """``value`` as a float: a finite real number > 0."""
    return real(name, value, 0.0, None, low_open=True, what=what)


def integer(name: str, value, low=None, high=None) -> int:
    """``value`` as an int: an integer (not a bool; a float with an integral value is refused)
    in [``low``, ``high``] (None: unbounded)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        bounds = (
            f"in [{low}, {high}]"
            if low is not None and high is not None
            else f">= {low}"
            if low is not None
            else f"<= {high}"
        )
        raise ValueError(f"{name} must be an integer {bounds}, got {value!r}")
    return v


def flag(name: str, value) -> bool:
    """``value`` as a bool: True or False (numpy's too), nothing else."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def suggestion(value, known) -> str:
    """`` (did you mean 'x'?)`` for the closest of the strings ``known`` to ``value``, or ""."""
    close = difflib.get_close_matches(str(value), list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def choice(name: str, value, choices) -> str:
    """``value``: one of the strings ``choices`` (a close match is suggested)."""
    choices = tuple(choices)
    if not isinstance(value, str):
        raise TypeError(
            f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r} ({type(value).__name__})"
        )
    if value not in choices:
        raise ValueError(
            f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}{suggestion(value, choices)}"
        )
    return value


def vector(name: str, value, size: int = 3, what: str = "") -> np.ndarray:
    """``value`` as a float array of shape (``size``,), every entry finite."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {size} finite numbers{what}, got {value!r}") from None
    if a.shape != (size,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be {size} finite numbers{what}, got {value!r}")
    return a


def increasing_grid(name: str, values, what: str = "") -> np.ndarray:
    """``values`` as a float array: 1-D, finite and strictly increasing."""
    try:
        g = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} grid must be numbers{what}, got {values!r}") from None
    if g.ndim != 1 or g.size == 0 or not np.all(np.isfinite(g)):
        raise ValueError(f"{name} grid must be a non-empty 1-D array of finite numbers{what}, got {values!r}")
    if np.any(np.diff(g) <= 0.0):
        raise ValueError(f"{name} grid must be strictly increasing{what}, got {g.tolist()}")
    return g
