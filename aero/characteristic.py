"""The paper's four characteristic motions and the extraction of the Eq. (1) terms from them.

Katz & Schiff evaluate the Tobak-Schiff model (the paper's Eq. 1, ``aero.tables``) from four
*characteristic motions* at every grid point (sigma0, psi0):

==========  ==========================================  =====================================
kind        motion (vlm)                                term it gives
==========  ==========================================  =====================================
"steady"    ``vlm.Steady(sigma0, psi0)`` until steady   C_k(inf; sigma0, psi0)       "static"
"coning"    ``vlm.Coning(sigma0, psi0, rate)``          dC_k/d(phi_dot b/2U) at 0    "phi_dot"
"pitch"     ``vlm.PitchOscillation``, Eq. (2)           C_k,sigmadot, Eq. (6)        "sigma_dot"
"roll"      ``vlm.RollOscillation``, Eq. (7)            C_k,psidot, Eq. (8)          "psi_dot"
==========  ==========================================  =====================================

This module holds the motion parameters (:class:`CharacteristicMotions`), the resolved plan of
runs for a wing and solver (:func:`plan_runs`, :class:`CharacteristicRun`) and the record of a
finished run (:class:`RunRecord`); the extraction of the terms from the records is in
:mod:`aero.extraction` (its names are importable from here too).  It runs nothing:
``aero.build`` executes the runs.

Conventions (docs/conventions.md): angles in radians, rates rad/s inside vlm motions; the rate
terms are per unit *dimensionless* rate, rate b / 2U with b the span; reduced frequency
k = omega b / 2U.  Time is seconds of the run (t = 0 the impulsive start); travel is chords,
U t / c.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

import vlm
from vlm import _checks
from vlm import COEFFICIENTS

KINDS = ("steady", "coning", "pitch", "roll")
#: Chords at the end of a steady or coning run that did not pass the steady-state test over
#: which its loads are averaged (:meth:`RunRecord.settled`).  The separated 30-panel delta
#: at sigma 25-26 deg, psi 5 deg settles into a self-sustained oscillation of period 1.2
#: chords (CN 1.982-2.035): the last sample is one phase of it, the mean of 5 chords (about
#: four periods) is within 0.3 % of the cycle's mean.
UNSETTLED_WINDOW = 5.0
#: The paper's limit on the oscillation amplitudes ("less than 2 deg"), rad.
MAX_AMPLITUDE = math.radians(2.0)
#: Largest dimensionless coning rate accepted for the slope at zero rate (the paper's rates
#: reach 0.15; far beyond that a slope "at zero" is meaningless).
MAX_CONING_RATE = 0.5
#: Fewest time steps per oscillation cycle (the Fourier sums resolve the first harmonic with
#: 3; 8 keeps the motion itself reasonably sampled).
MIN_STEPS_PER_CYCLE = 8
#: Start-up transient of oscillation runs with separation, chords: long enough that a longer
#: one moves the terms far less than their uncertainty from the lattice (docs/tables.md,
#: "Chosen motion parameters"; docs/results.md, "Characteristic-motion parameters").
SEPARATED_TRANSIENT = 8.0
#: Start-up transient of attached-flow runs beyond the wake length, chords: the far wake is
#: dropped after ``SolverOptions.wake_length`` chords, so the attached solution forgets the
#: impulsive start then (docs/tables.md, "Chosen motion parameters").
ATTACHED_TRANSIENT_MARGIN = 1.0


def _deg(x: float) -> str:
    return f"{math.degrees(x):.6g} deg"


# ---------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class CharacteristicMotions:
    """Parameters of the characteristic motions (the paper gives only sigma1 < 2 deg).

    Attributes
    ----------
    coning_rates : tuple of float
        Dimensionless coning rates phi_dot b / 2U, each in (0, 0.5].  Default (0.05,): one rate,
        the slope taken against the steady run, as the paper's run count (36 = 9 points x 4
        motions) implies.  0.05 is a third of the paper's largest rate (0.15, over which it
        reports linear responses), small enough that the one-sided difference's curvature
        error is small (docs/results.md, "Characteristic-motion parameters"), and large enough
        that the coning increment (0.05 x slope) stands well above the steady-state tolerance.  Give several
        rates for a least-squares fit through them and the steady point, with its linearity
        (R^2, residual) in the diagnostics.
    pitch_amplitude, roll_amplitude : float
        sigma1 of Eq. (2) and psi1 of Eq. (7), rad, in (0, 2 deg).  Default 1 deg each: the
        Fourier reduction drops O(amplitude^2) terms (the mean is off the steady value by
        amplitude^2 / 4 d2C/dsigma2, 8e-5 d2C/dsigma2 at 1 deg), while the rate signal grows
        with the amplitude against the solver's cycle-to-cycle noise.
    pitch_frequency, roll_frequency : float
        Reduced frequencies k = omega b / 2U (b the span), > 0.  Each is moved to the nearest k
        whose period is a whole number of time steps, so that the Fourier sums over one period
        are exact quadratures (:func:`plan_runs` records the k used).  Default 0.2 (omega c/2U =
        0.4 on the paper's AR 1 wing): slow enough for the quasi-steady form of Eq. (1)
        (docs/results.md, "Characteristic-motion parameters"), while a cycle (pi b / (k c) = 7.9 chords, 39 steps at c/5) keeps a run of transient
        plus two cycles short.
    transient : float or None
        Chords travelled before the first analysed cycle of an oscillation run.  None:
        ``SEPARATED_TRANSIENT`` (8 chords) with separation, the wake length plus one chord
        (``ATTACHED_TRANSIENT_MARGIN``) without (docs/tables.md, "Chosen motion parameters").
    cycles : int
        Cycles analysed after the transient (>= 2): the terms come from the last one, and the
        change from the one before is the convergence check.
    steady_tolerance : float
        Steady-state test of the steady and coning runs (``vlm.simulate``): every coefficient
        varies by less than this over one chord.  Default 1e-3, vlm's own.
    max_travel : float
        Chords after which a steady or coning run stops whether or not it passed the test (the
        diagnostics record which did).  Default 30 chords.
    """

    coning_rates: tuple = (0.05,)
    pitch_amplitude: float = math.radians(1.0)
    roll_amplitude: float = math.radians(1.0)
    pitch_frequency: float = 0.2
    roll_frequency: float = 0.2
    transient: float | None = None
    cycles: int = 2
    steady_tolerance: float = 1e-3
    max_travel: float = 30.0

    def __post_init__(self):
        rates = self.coning_rates
        if isinstance(rates, (int, float, np.integer, np.floating)) and not isinstance(rates, bool):
            rates = (rates,)
        try:
            rates = tuple(rates)
        except TypeError:
            raise ValueError(
                f"coning_rates must be a sequence of dimensionless rates phi_dot b/2U in (0, {MAX_CONING_RATE}], "
                f"got {self.coning_rates!r}"
            ) from None
        if not rates:
            raise ValueError(
                "coning_rates must hold at least one dimensionless rate phi_dot b/2U, got an empty sequence"
            )
        rates = tuple(
            _checks.real(
                "coning_rates",
                r,
                0.0,
                MAX_CONING_RATE,
                low_open=True,
                what=" (dimensionless phi_dot b/2U; negative rates are the mirror image of psi -> -psi)",
            )
            for r in rates
        )
        if len(set(rates)) != len(rates):
            raise ValueError(f"coning_rates must be distinct, got {rates!r}")
        object.__setattr__(self, "coning_rates", tuple(sorted(rates)))
        for name in ("pitch_amplitude", "roll_amplitude"):
            v = getattr(self, name)
            hint = " rad (below the paper's 2 deg)"
            if isinstance(v, (int, float)) and not isinstance(v, bool) and 1.0 <= abs(v) < 90.0:
                hint += "; degrees given? use numpy.radians"
            object.__setattr__(
                self, name, _checks.real(name, v, 0.0, MAX_AMPLITUDE, low_open=True, high_open=True, what=hint)
            )
        for name in ("pitch_frequency", "roll_frequency"):
            object.__setattr__(
                self,
                name,
                _checks.real(
                    name, getattr(self, name), 0.0, None, low_open=True, what=" (reduced frequency omega b/2U)"
                ),
            )
        if self.transient is not None:
            object.__setattr__(
                self,
                "transient",
                _checks.real("transient", self.transient, 0.0, None, what=" chords (or None for the default)"),
            )
        object.__setattr__(self, "cycles", _checks.integer("cycles (the last two are compared)", self.cycles, 2))
        object.__setattr__(
            self, "steady_tolerance", _checks.real("steady_tolerance", self.steady_tolerance, 0.0, None, low_open=True)
        )
        object.__setattr__(
            self, "max_travel", _checks.real("max_travel", self.max_travel, 0.0, None, low_open=True, what=" chords")
        )

    def to_dict(self) -> dict:
        """JSON-friendly copy of the parameters (tables record it)."""
        d = dataclasses.asdict(self)
        d["coning_rates"] = list(self.coning_rates)
        return d

    def transient_chords(self, separation: bool, options: vlm.SolverOptions) -> float:
        """The transient actually used, chords (resolves ``transient=None``)."""
        if self.transient is not None:
            return self.transient
        return SEPARATED_TRANSIENT if separation else options.wake_length + ATTACHED_TRANSIENT_MARGIN


# ---------------------------------------------------------------------------- the plan
@dataclass(frozen=True)
class OscillationPlan:
    """A pitch or roll oscillation resolved on the solver's time step.

    Attributes
    ----------
    axis : {"pitch", "roll"}
    amplitude : float
        sigma1 or psi1, rad.
    requested_frequency, reduced_frequency : float
        The reduced frequency asked for and the one used, k = omega b / 2U: the nearest with a
        period of exactly ``steps_per_cycle`` time steps.
    omega : float
        Circular frequency, rad/s.
    time_step : float
        Step of the run, s (``SolverOptions.chords_per_step`` c / U).
    steps_per_cycle, transient_steps, cycles : int
        The run is ``transient_steps + cycles * steps_per_cycle`` steps long.
    """

    axis: str
    amplitude: float
    requested_frequency: float
    reduced_frequency: float
    omega: float
    time_step: float
    steps_per_cycle: int
    transient_steps: int
    cycles: int

    @property
    def total_steps(self) -> int:
        return self.transient_steps + self.cycles * self.steps_per_cycle

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def plan_oscillation(
    axis: str,
    amplitude: float,
    reduced_frequency: float,
    transient: float,
    cycles: int,
    wing: vlm.Wing,
    options: vlm.SolverOptions,
    speed: float,
) -> OscillationPlan:
    """Put an oscillation on the time grid: a whole number of steps per period.

    The period of k = omega b / 2U is T = pi b / (k U); with U dt = h c (h chords per step) it
    spans pi b / (k h c) steps.  Rounding that to the nearest integer N and using
    k = pi b / (N h c) makes N samples cover exactly one period, so the Fourier sums of
    :func:`fourier_integrals` are exact quadratures (no bias from the sampling).

    Raises ValueError when N < MIN_STEPS_PER_CYCLE (frequency too high for the time step).
    """
    grid = vlm.Discretisation.resolve(wing, options)
    h = grid.chords_per_step
    c, b = wing.root_chord, wing.span
    exact = math.pi * b / (reduced_frequency * h * c)
    n = round(exact)
    if n < MIN_STEPS_PER_CYCLE:
        raise ValueError(
            f"{axis}_frequency = {reduced_frequency!r} (omega b/2U) gives {exact:.3g} time steps per cycle at "
            f"U dt = {h:.4g} c; at least {MIN_STEPS_PER_CYCLE} are needed (lower the frequency or the time step)"
        )
    k = math.pi * b / (n * h * c)
    transient_steps = grid.steps(transient)
    return OscillationPlan(
        axis,
        float(amplitude),
        float(reduced_frequency),
        k,
        2.0 * k * speed / b,
        grid.dt(speed),
        n,
        transient_steps,
        int(cycles),
    )


@dataclass(frozen=True, eq=False)
class CharacteristicRun:
    """One VLM run of a build: a characteristic motion at one grid point.

    Attributes
    ----------
    kind : {"steady", "coning", "pitch", "roll"}
    index : (int, int)
        Grid indices (i_sigma, i_psi) of the point.
    sigma0, psi0 : float
        The grid point, rad.
    motion : vlm.Motion
        The prescribed motion (rates in rad/s).
    travel : float or None
        Chords to run; None: until the loads are steady (or ``max_travel``).
    steady_tolerance, max_travel : float
        The steady-state test of runs with ``travel=None`` (unused otherwise).
    rate : float
        Dimensionless coning rate phi_dot b / 2U ("coning"), else 0.
    plan : OscillationPlan or None
        The resolved oscillation ("pitch", "roll").
    """

    kind: str
    index: tuple
    sigma0: float
    psi0: float
    motion: vlm.Motion
    travel: float | None
    steady_tolerance: float
    max_travel: float
    rate: float = 0.0
    plan: OscillationPlan | None = None

    def describe(self) -> str:
        """Human-readable name of the run (used in error messages and logs)."""
        where = f"sigma = {_deg(self.sigma0)}, psi = {_deg(self.psi0)}"
        if self.kind == "steady":
            return f"steady run at {where}"
        if self.kind == "coning":
            return f"steady coning at {where}, phi_dot b/2U = {self.rate:.6g}"
        p = self.plan
        return (
            f"{self.kind} oscillation at {where}, amplitude {_deg(p.amplitude)}, k = {p.reduced_frequency:.6g}, "
            f"{p.total_steps} steps"
        )

    def identity(self) -> dict:
        """What determines the run besides the wing, solver and flight speed (JSON-friendly)."""
        fixed = self.travel is not None
        return {
            "motion": type(self.motion).__name__,
            "parameters": {k: float(v) for k, v in dataclasses.asdict(self.motion).items()},
            "travel": self.travel,
            # the steady-state test only matters for runs that stop on it
            "steady_tolerance": None if fixed else self.steady_tolerance,
            "max_travel": None if fixed else self.max_travel,
        }

    def expected_steps(self, wing: vlm.Wing, options: vlm.SolverOptions) -> int:
        """Upper bound of the run's step count (used to start the longest runs first)."""
        travel = self.travel if self.travel is not None else self.max_travel
        return vlm.Discretisation.resolve(wing, options).steps(travel)


def plan_runs(
    wing: vlm.Wing,
    sigma,
    psi,
    motions: CharacteristicMotions,
    options: vlm.SolverOptions,
    separation: bool,
    speed: float = 1.0,
) -> tuple[list, dict]:
    """Every run of a build, in grid order, and the resolved oscillation plans.

    Parameters
    ----------
    wing : vlm.Wing
    sigma, psi : (n_sigma,), (n_psi,) float
        Grid, rad (validated by the caller).
    motions : CharacteristicMotions
    options : vlm.SolverOptions
    separation : bool
    speed : float
        Flight speed U, m/s.

    Returns
    -------
    runs : list of CharacteristicRun
        Per grid point (sigma outer, psi inner): steady, one coning run per rate, pitch, roll.
    plans : dict
        "pitch", "roll": OscillationPlan.
    """
    transient = motions.transient_chords(separation, options)
    plans = {
        "pitch": plan_oscillation(
            "pitch", motions.pitch_amplitude, motions.pitch_frequency, transient, motions.cycles, wing, options, speed
        ),
        "roll": plan_oscillation(
            "roll", motions.roll_amplitude, motions.roll_frequency, transient, motions.cycles, wing, options, speed
        ),
    }
    h = options.chords_per_step(wing)
    rate_scale = 2.0 * speed / wing.span  # rad/s per unit phi_dot b/2U
    runs = []
    for i, s0 in enumerate(np.asarray(sigma, dtype=float)):
        for j, p0 in enumerate(np.asarray(psi, dtype=float)):
            s0, p0 = float(s0), float(p0)
            common = {
                "index": (i, j),
                "sigma0": s0,
                "psi0": p0,
                "steady_tolerance": motions.steady_tolerance,
                "max_travel": motions.max_travel,
            }
            runs.append(CharacteristicRun("steady", motion=vlm.Steady(s0, p0), travel=None, **common))
            for rate in motions.coning_rates:
                runs.append(
                    CharacteristicRun(
                        "coning", motion=vlm.Coning(s0, p0, rate * rate_scale), travel=None, rate=rate, **common
                    )
                )
            for axis, motion_type in (("pitch", vlm.PitchOscillation), ("roll", vlm.RollOscillation)):
                p = plans[axis]
                runs.append(
                    CharacteristicRun(
                        axis,
                        motion=motion_type(s0, p0, p.amplitude, p.omega),
                        travel=p.total_steps * h,
                        plan=p,
                        **common,
                    )
                )
    return runs, plans


# ---------------------------------------------------------------------------- records
@dataclass(frozen=True, eq=False)
class RunRecord:
    """What the extraction needs of one run: its coefficient histories.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Time of each sample (end of each step), s.
    travel : ndarray, shape (n,)
        Chords travelled, U t / c.
    coefficients : dict of str -> ndarray, shape (n,)
        CX, CY, CN, Cl, Cm, Cn (docs/conventions.md).
    steady : bool or None
        For runs stopped on the steady-state test: whether it was met (None otherwise).
    """

    time: np.ndarray
    travel: np.ndarray
    coefficients: dict
    steady: bool | None = None

    @classmethod
    def from_result(cls, result: vlm.VLMResult) -> RunRecord:
        return cls(
            np.asarray(result.time, dtype=float),
            np.asarray(result.travel, dtype=float),
            {k: np.asarray(result.coefficients[k], dtype=float) for k in COEFFICIENTS},
            result.steady,
        )

    def final(self, k: str) -> float:
        return float(self.coefficients[k][-1])

    def settled(self, k: str) -> float:
        """The run's settled value of coefficient ``k``: its last sample, or, for a run that
        stopped without passing the steady-state test (``steady`` False), the mean over its
        last :data:`UNSETTLED_WINDOW` chords (a self-sustained oscillation, not a transient)."""
        c = self.coefficients[k]
        if self.steady is False:
            return float(np.mean(c[self.travel >= self.travel[-1] - UNSETTLED_WINDOW]))
        return float(c[-1])
