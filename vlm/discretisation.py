"""The lengths and counts a run's numerical settings resolve to on one wing.

:class:`SolverOptions` states the numerics relative to the wing (a step in chords, a core in
units of the step, wake lengths in chords of travel); :class:`Discretisation` is what they come
to on a given planform: the step, the core radii by age, the rows a wake keeps and lets roll
up, and the steps a travel takes.  The solver, :func:`vlm.simulate` and the table build's run
planner all take them from here, so that they count alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .geometry import Wing
from .options import SolverOptions


def _steps_within(length: float, chords_per_step: float) -> int:
    """Steps (or shed rows) that ``length`` chords of travel take, rounded up (a travel that is
    a whole number of steps to round-off counts exactly)."""
    return math.ceil(length / chords_per_step - 1e-9)


@dataclass(frozen=True)
class Discretisation:
    """What :class:`SolverOptions` resolve to on one wing (:meth:`resolve`).

    Attributes
    ----------
    chords_per_step : float
        U dt / c, the shed-row spacing in root chords.
    root_chord : float
        c, m.
    core_radius : float
        Core radius of grown free vorticity, m (``core`` x U dt).
    shed_core_radius : float
        Core radius of vorticity when it is shed, m (``shed_core`` x ``core_radius``).
    bound_core_radius : float
        Core radius with which the bound segments act on free nodes, m.
    core_growth : float
        Chords of travel over which a shed core grows to ``core_radius``.
    kept_rows : int
        Shed rows a wake keeps (``wake_length``), at least 1.
    rollup_rows : int
        Youngest shed rows that move with the local velocity (``rollup_length``), at least 1.
    """

    chords_per_step: float
    root_chord: float
    core_radius: float
    shed_core_radius: float
    bound_core_radius: float
    core_growth: float
    kept_rows: int
    rollup_rows: int

    @classmethod
    def resolve(cls, wing: Wing, options: SolverOptions) -> Discretisation:
        """The discretisation of ``options`` on ``wing``."""
        h, scheme = options.chords_per_step(wing), options.scheme
        core = options.core * (h * wing.root_chord)
        return cls(
            chords_per_step=h,
            root_chord=wing.root_chord,
            core_radius=core,
            shed_core_radius=scheme.shed_core * core,
            bound_core_radius=scheme.bound_core * core,
            core_growth=scheme.core_growth,
            kept_rows=max(1, _steps_within(options.wake_length, h)),
            rollup_rows=max(1, _steps_within(scheme.rollup_length, h)),
        )

    @property
    def step_length(self) -> float:
        """U dt, m: the distance the wing travels in one step."""
        return self.chords_per_step * self.root_chord

    def dt(self, speed: float) -> float:
        """The nominal step at airspeed ``speed`` (m/s), s."""
        return self.chords_per_step * self.root_chord / speed

    def steps(self, travel: float) -> int:
        """Steps that ``travel`` chords take, rounded up."""
        return _steps_within(travel, self.chords_per_step)

    def core_at_age(self, age_steps) -> np.ndarray:
        """Core radius (m) of free vorticity shed ``age_steps`` nominal steps ago: its square
        grows linearly with age, as a diffusing Lamb-Oseen vortex's, from ``shed_core_radius``
        to ``core_radius`` over ``core_growth`` chords, and stays there."""
        grown = np.minimum(np.asarray(age_steps, dtype=float) * self.chords_per_step / self.core_growth, 1.0)
        r0, r1 = self.shed_core_radius, self.core_radius
        return np.sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * grown)
