"""Tobak–Schiff aerodynamic model from characteristic motions (the paper's Eq. 1).

* :mod:`aero.tables`: :class:`Tables`, the Eq. (1) terms on a (sigma, psi) grid, and their file.
* :mod:`aero.characteristic`: the four characteristic motions; :mod:`aero.extraction`, the
  extraction maths (Fourier integrals, Eqs. 4-6 and 8; coning slope).
* :mod:`aero.build`: :func:`build_tables`, the runs through any executor, with a resumable cache
  (:mod:`aero.cache`; the executors: :mod:`aero.executors`).
* :mod:`aero.model`: :class:`TobakSchiffModel`, Eq. (1) as one casadi Function, evaluated
  numerically or symbolically.
* :mod:`aero.validation`: the model against direct VLM runs of complex motions (Figs. 9-14).

Only :mod:`aero.build` and :mod:`aero.validation` run the VLM.  Conventions: docs/conventions.md.
"""

from .characteristic import CharacteristicMotions
from .extraction import summarize_diagnostics
from .model import (
    ModelOptions,
    OutOfRangeWarning,
    TobakSchiffModel,
    transfer_moments,
    transfer_tables,
)
from .tables import PARITY, TERMS, Tables
from .validation import Comparison, ValidationCase, compare, compare_cases, paper_cases

#: Names of :mod:`aero.build`, imported on first use, so that ``python -m aero.build`` runs
#: the module once (an eager import here would load it before runpy executes it as __main__).
_BUILD_NAMES = (
    "RunDivergedError",
    "RunEvent",
    "SerialExecutor",
    "build_tables",
    "default_cache_dir",
    "default_executor",
)


def __getattr__(name):
    if name in _BUILD_NAMES:
        from . import build

        return getattr(build, name)
    raise AttributeError(f"module 'aero' has no attribute {name!r}")


def __dir__():
    return sorted([*globals(), *_BUILD_NAMES])


__all__ = [
    "PARITY",
    "TERMS",
    "CharacteristicMotions",
    "Comparison",
    "ModelOptions",
    "OutOfRangeWarning",
    "RunDivergedError",
    "RunEvent",
    "SerialExecutor",
    "Tables",
    "TobakSchiffModel",
    "ValidationCase",
    "build_tables",
    "compare",
    "compare_cases",
    "default_cache_dir",
    "default_executor",
    "paper_cases",
    "summarize_diagnostics",
    "transfer_moments",
    "transfer_tables",
]
