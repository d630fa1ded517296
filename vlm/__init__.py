"""Unsteady vortex-lattice method with leading- and trailing-edge separation.

Public entry points: planforms (:func:`delta_wing`, :func:`cropped_delta_wing`,
:func:`rectangular_wing`), prescribed
motions in the paper's aerodynamic angles (:class:`Steady`, :class:`Coning`,
:class:`PitchOscillation`, :class:`RollOscillation`, :class:`CombinedMotion`,
:class:`PrescribedMotion`), the batch run :func:`simulate` and the stepping solver
:class:`UnsteadyVLM`.  Conventions: docs/conventions.md.  Method: docs/method.md.
"""

from .geometry import DEFAULT_ROWS, PAPER_ROWS, Wing, cropped_delta_wing, delta_wing, rectangular_wing
from .motion import (
    CombinedMotion,
    Coning,
    Motion,
    MotionState,
    PitchOscillation,
    PrescribedMotion,
    RollOscillation,
    Steady,
)
from .resources import VLMMemoryError
from .simulate import OutsideValidatedRangeWarning, VLMResult, WakeSnapshot, simulate
from .coefficients import COEFFICIENTS
from .discretisation import Discretisation
from .options import PAPER, NumericalScheme, SolverOptions
from .solver import StepLoads, UnsteadyVLM, VLMDivergenceError

__all__ = [
    "Wing",
    "delta_wing",
    "DEFAULT_ROWS",
    "PAPER_ROWS",
    "cropped_delta_wing",
    "rectangular_wing",
    "Motion",
    "MotionState",
    "Steady",
    "Coning",
    "PitchOscillation",
    "RollOscillation",
    "CombinedMotion",
    "PrescribedMotion",
    "simulate",
    "VLMResult",
    "WakeSnapshot",
    "OutsideValidatedRangeWarning",
    "UnsteadyVLM",
    "SolverOptions",
    "NumericalScheme",
    "Discretisation",
    "StepLoads",
    "VLMDivergenceError",
    "VLMMemoryError",
    "COEFFICIENTS",
    "PAPER",
]
