"""The vortex-lattice solver's numerical settings (:class:`SolverOptions`) and the paper's."""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks
from .geometry import Wing

#: Default ``SolverOptions.bound_core``: with the default step (one row chord) and core (half
#: of it) the bound segments act on free nodes with a core of row_chord / sqrt(12), the
#: root-mean-square half-width of the one-panel strip of vorticity a bound segment stands for.
SHEET_BOUND_CORE = 1.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of the vortex-lattice solver (all lengths relative to the wing).

    Attributes
    ----------
    time_step : float or None
        Chords travelled per step, U dt / c.  None: one chordwise panel length per step
        (row_chord / c), the classical choice that keeps wake and lattice spacing equal.  The
        step also sets the core (in units of U dt) and the leading-edge launch length, so a
        finer step moves the separated loads (docs/method.md, "Time step and vortex core").
    core : float
        Vortex core radius of free elements in units of the shed-row spacing U dt (with the
        default step: half a row chord).  The separated loads fall with it (docs/method.md,
        "Convergence"); a smaller core also leaves more of the high-sideslip coning runs of
        the wing-rock tables unsettled.
    shed_core : float
        Core radius of vorticity when it is shed, as a fraction of ``core``, in (0, 1].  The
        core then grows with the vorticity's age, its square linearly as a diffusing
        Lamb-Oseen vortex's (r_c^2 = r_0^2 + 4 alpha nu t), to ``core`` after ``core_growth``
        chords of travel, and stays there.  1 (default): one core for all free vorticity.
    bound_core : float
        Core radius with which the wing's bound segments act on free nodes, as a fraction of
        ``core``, in [0, 1].  A bound segment stands for the vorticity of a strip one panel
        wide; the default, 1/sqrt(3) (``SHEET_BOUND_CORE``), gives with the default step and
        core a radius of row_chord / sqrt(12), the strip's root-mean-square half-width.  0 is
        the singular law (as the bound lattice acts on its own collocation points), 1 the
        free core.  The separated loads rise with it on a given lattice and all three
        converge to one value as the lattice is refined, 0 from below and 1 from above
        (their gap falls as the row spacing); the default is the nearest to that value from
        10 rows on (docs/method.md, "Status of the separated solution").  The launch velocity on the
        edge always uses ``core`` (``UnsteadyVLM._launch``).
    core_growth : float
        Chords of travel over which the core grows from ``shed_core`` x ``core`` to ``core``
        (ages are counted in nominal steps).
    launch_fraction : float
        Leading-edge shedding: the newest free row lies at edge + launch_fraction dt u, u the
        full local velocity on the edge (kinematic, bound and wake-induced, relative to the
        body), so the newest ring spans the vorticity shed during the step (1, default) and
        leaves the edge in the direction the flow takes.  Trailing and side edges use
        Ansari's rule (``TRAILING_FRACTION``).
    convection : {"heun", "euler"}
        Time integration of the free-wake nodes.
    precision : {"double", "mixed"}
        Arithmetic of the free vorticity's velocity sums (convection, launch, and the wake's
        velocity at the collocation and load points), the bulk of a refined run's cost.
        "double" (default): everything in float64.  "mixed": those sums in float32
        (``kernels.add_velocity(single=True)``, about 2.5 times faster per interaction); the
        bound lattice's own influences, the solve and the loads' assembly stay float64.
        Steady loads move by 1e-6 to 1e-5 of their size and histories by less than 1e-3 of
        their peak (tests/test_stepping.py), but mirror images and runs about another
        reference point no longer agree to round-off, and a flow that amplifies small
        asymmetries (a slender wing near vortex asymmetry) may take another branch.
    mirror : bool
        In symmetric flight (no sideslip, roll or yaw rate, every step so far) on a lattice
        that is its own mirror image, sum the induced velocity of one half of the free nodes
        and of the wing's collocation and load points, and give the other half its mirror
        image (half the cost of the wake's velocity sums; the results
        agree with the full sums to round-off and are exactly symmetric).  False: always sum
        every node, so that round-off can seed an asymmetric flow, as in a physical
        symmetry-breaking study.
    wake_length : float
        Chords of travel a shed row is kept; older rows are dropped (the far wake).
    rollup_length : float
        Chords of travel over which a shed row moves with the local velocity (free-wake
        roll-up); older rows move with the air, a frozen far wake (docs/method.md, "Far
        wake").
    max_wake_speed : float
        Largest admissible speed of a free node relative to the body, in units of U.
    kutta : {"lagged", "implicit"}
        Kutta condition at the shedding edges: the newest wake ring carries its parent's
        circulation of the previous step (lagged, as Katz & Plotkin's Program 16; the edge
        holds the circulation shed in the step as bound vorticity) or of this step
        (implicit, solved together with the wing).  Lagged is the default: its impulsive
        start extrapolates to Wagner's function (tests/test_vlm_reference.py), the implicit
        one does not.
    clearance : float
        Smallest height of a convected free node over the planform, in core radii (its own
        row's): a node that comes closer is lifted back (nodes that cross the wing are
        reflected whatever the value; newly launched nodes are only reflected).  0 turns it
        off (docs/method.md, "The clearance layer").
    """

    time_step: float | None = None
    core: float = 0.5
    shed_core: float = 1.0
    bound_core: float = SHEET_BOUND_CORE
    core_growth: float = 1.0
    launch_fraction: float = 1.0
    convection: str = "heun"
    precision: str = "double"
    mirror: bool = True
    wake_length: float = 4.0
    rollup_length: float = 2.0
    max_wake_speed: float = 10.0
    kutta: str = "lagged"
    clearance: float = 1.0

    def __post_init__(self):
        def number(name, low, high, closed_low=False, closed_high=False):
            _checks.real(name, getattr(self, name), low, high, low_open=not closed_low, high_open=not closed_high)

        if self.time_step is not None:
            number("time_step", 0.0, 10.0)
        number("core", 0.0, 100.0, closed_low=True)
        number("core_growth", 0.0, 1e3)
        number("shed_core", 0.0, 1.0, closed_high=True)  # a fraction of core
        number("bound_core", 0.0, 1.0, closed_low=True, closed_high=True)  # a fraction of core
        number("launch_fraction", 0.0, 2.0)
        number("wake_length", 0.0, 1e3)
        number("rollup_length", 0.0, 1e3)
        number("max_wake_speed", 0.0, 1e6)
        number("clearance", 0.0, 100.0, closed_low=True)
        _checks.choice("kutta", self.kutta, ("lagged", "implicit"))
        _checks.flag("mirror", self.mirror)
        _checks.choice("precision", self.precision, ("double", "mixed"))
        _checks.choice("convection", self.convection, ("heun", "euler"))

    def chords_per_step(self, wing: Wing) -> float:
        return self.time_step if self.time_step is not None else wing.row_chord / wing.root_chord


#: The paper's own resolution (Katz & Schiff): 30 panels and U dt = c / 5 (use with rows=5).
PAPER = SolverOptions(time_step=0.2)
