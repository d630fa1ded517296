"""The vortex-lattice solver's settings: the user's (:class:`SolverOptions`), the separated-flow
scheme's own (:class:`NumericalScheme`) and the paper's resolution (:data:`PAPER`)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from . import _checks
from .geometry import Wing

#: Default ``NumericalScheme.bound_core``: with the default step (one row chord) and core (half
#: of it) the bound segments act on free nodes with a core of row_chord / sqrt(12), the
#: root-mean-square half-width of the one-panel strip of vorticity a bound segment stands for.
SHEET_BOUND_CORE = 1.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class NumericalScheme:
    """The separated-flow scheme's own lengths and choices (all lengths relative to the wing).

    Each default is the one the validation and convergence studies were run with; a
    sensitivity or ablation study varies them, a user normally leaves them.  They are
    fields rather than module constants so that they reach worker processes and the run
    cache's key like every other setting.

    Attributes
    ----------
    shed_core : float
        Core radius of vorticity when it is shed, as a fraction of ``SolverOptions.core``, in
        (0, 1].  The core then grows with the vorticity's age, its square linearly as a
        diffusing Lamb-Oseen vortex's (r_c^2 = r_0^2 + 4 alpha nu t), to the full core after
        ``core_growth`` chords of travel, and stays there.  1 (default): one core for all
        free vorticity.
    core_growth : float
        Chords of travel over which the core grows from ``shed_core`` x core to the core
        (ages are counted in nominal steps).
    bound_core : float
        Core radius with which the wing's bound segments act on free nodes, as a fraction of
        ``SolverOptions.core``, in [0, 1].  A bound segment stands for the vorticity of a
        strip one panel wide; the default, 1/sqrt(3) (``SHEET_BOUND_CORE``), gives with the
        default step and core a radius of row_chord / sqrt(12), the strip's root-mean-square
        half-width.  0 is the singular law (as the bound lattice acts on its own collocation
        points), 1 the free core.  The separated loads rise with it on a given lattice and
        all three converge to one value as the lattice is refined, 0 from below and 1 from
        above (their gap falls as the row spacing); the default is the nearest to that value
        from 10 rows on (docs/method.md, "Status of the separated solution").  The launch
        velocity on the edge always uses the full core (``UnsteadyVLM._launch``).
    launch_fraction : float
        Leading-edge shedding: the newest free row lies at edge + launch_fraction dt u, u the
        full local velocity on the edge (kinematic, bound and wake-induced, relative to the
        body), so the newest ring spans the vorticity shed during the step (1, default) and
        leaves the edge in the direction the flow takes.  Trailing and side edges use
        Ansari's rule (``TRAILING_FRACTION``).
    clearance : float
        Smallest height of a convected free node over the planform, in core radii (its own
        row's): a node that comes closer is lifted back (nodes that cross the wing are
        reflected whatever the value; newly launched nodes are only reflected).  0 turns it
        off (docs/method.md, "The clearance layer").
    rollup_length : float
        Chords of travel over which a shed row moves with the local velocity (free-wake
        roll-up); older rows move with the air, a frozen far wake (docs/method.md, "Far
        wake").
    kutta : {"lagged", "implicit"}
        Kutta condition at the shedding edges: the newest wake ring carries its parent's
        circulation of the previous step (lagged, as Katz & Plotkin's Program 16; the edge
        holds the circulation shed in the step as bound vorticity) or of this step
        (implicit, solved together with the wing).  Lagged is the default: its impulsive
        start extrapolates to Wagner's function (tests/test_vlm_reference.py), the implicit
        one does not.
    convection : {"heun", "euler"}
        Time integration of the free-wake nodes.
    max_wake_speed : float
        Largest admissible speed of a free node relative to the body, in units of U; a
        faster node stops the run with ``VLMDivergenceError`` (a blow-up detector).
    """

    shed_core: float = 1.0
    core_growth: float = 1.0
    bound_core: float = SHEET_BOUND_CORE
    launch_fraction: float = 1.0
    clearance: float = 1.0
    rollup_length: float = 2.0
    kutta: str = "lagged"
    convection: str = "heun"
    max_wake_speed: float = 10.0

    def __post_init__(self):
        _checks.real("shed_core", self.shed_core, 0.0, 1.0, low_open=True)  # a fraction of the core
        _checks.real("core_growth", self.core_growth, 0.0, 1e3, low_open=True, high_open=True)
        _checks.real("bound_core", self.bound_core, 0.0, 1.0)  # a fraction of the core
        _checks.real("launch_fraction", self.launch_fraction, 0.0, 2.0, low_open=True, high_open=True)
        _checks.real("clearance", self.clearance, 0.0, 100.0, high_open=True)
        _checks.real("rollup_length", self.rollup_length, 0.0, 1e3, low_open=True, high_open=True)
        _checks.choice("kutta", self.kutta, ("lagged", "implicit"))
        _checks.choice("convection", self.convection, ("heun", "euler"))
        _checks.real("max_wake_speed", self.max_wake_speed, 0.0, 1e6, low_open=True, high_open=True)


@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of the vortex-lattice solver (all lengths relative to the wing).

    The few a user turns are fields here; the separated-flow scheme's own lengths and
    choices are in ``scheme`` (:class:`NumericalScheme`).  :meth:`replace` changes either
    kind by name.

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
    wake_length : float
        Chords of travel a shed row is kept; older rows are dropped (the far wake).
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
    scheme : NumericalScheme
        The separated-flow scheme's lengths and choices (default: the validated ones).
    """

    time_step: float | None = None
    core: float = 0.5
    wake_length: float = 4.0
    precision: str = "double"
    mirror: bool = True
    scheme: NumericalScheme = NumericalScheme()

    def __post_init__(self):
        if self.time_step is not None:
            _checks.real("time_step", self.time_step, 0.0, 10.0, low_open=True, high_open=True)
        _checks.real("core", self.core, 0.0, 100.0, high_open=True)
        _checks.real("wake_length", self.wake_length, 0.0, 1e3, low_open=True, high_open=True)
        _checks.choice("precision", self.precision, ("double", "mixed"))
        _checks.flag("mirror", self.mirror)
        if not isinstance(self.scheme, NumericalScheme):
            raise TypeError(f"scheme must be a vlm.NumericalScheme, got {self.scheme!r} ({type(self.scheme).__name__})")

    def replace(self, **changes) -> "SolverOptions":
        """A copy with ``changes``, each a field of :class:`SolverOptions` or of
        :class:`NumericalScheme` by name (``options.replace(core=0.4, bound_core=0.0)``)."""
        mine = {f.name for f in dataclasses.fields(self)}
        theirs = {f.name for f in dataclasses.fields(NumericalScheme)}
        unknown = sorted(set(changes) - mine - theirs)
        if unknown:
            hint = _checks.suggestion(unknown[0], sorted(mine | theirs)) or f"; expected one of {sorted(mine | theirs)}"
            raise TypeError(f"SolverOptions.replace() got an unexpected keyword argument {unknown[0]!r}{hint}")
        new = dataclasses.replace(self, **{k: v for k, v in changes.items() if k in mine})  # checks ``scheme``
        scheme = dataclasses.replace(new.scheme, **{k: v for k, v in changes.items() if k in theirs})
        return dataclasses.replace(new, scheme=scheme)

    def chords_per_step(self, wing: Wing) -> float:
        return self.time_step if self.time_step is not None else wing.row_chord / wing.root_chord


#: The paper's own resolution (Katz & Schiff): 30 panels and U dt = c / 5 (use with rows=5).
PAPER = SolverOptions(time_step=0.2)
