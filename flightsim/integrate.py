"""Integration: :func:`simulate` for every rig and aero block, with terminal events.

* **Table mode** (a stateless block: :class:`flightsim.TableAero`, :class:`flightsim.NoAero`):
  ``scipy.integrate.solve_ivp`` on the compiled right-hand side (``method="solve_ivp"``,
  default), with terminal events for ground contact, leaving the table's range and
  divergence located by the solver; or classical fixed-step Runge-Kutta, all steps in one
  casadi Function compiled to machine code (``method="rk4"``: the fast path, ~2 us per step
  for a rig, outputs included), with the same events detected at the step resolution.
* **Coupled mode** (:class:`flightsim.CoupledVLMAero`): a fixed step equal to the VLM's,
  one committed VLM step per step (docs/flightsim.md section 6):

  - ``scheme="explicit"``: the VLM loads over [t_n, t_n+1] are extrapolated from the last
    two steps, F(t) = F_n + (t - t_n)(F_n - F_n-1)/h (``extrapolation=1``; 0 holds F_n), the
    rigid body advances by one RK4 step with them (the aircraft's increments, gravity and
    inertia terms evaluated exactly at every stage), then the VLM steps once to the new
    state.  Second order in h with extrapolation (first without).  Stable while the
    aerodynamic stiffness and damping are resolved by the step (omega h below ~0.7
    extrapolated, ~0.3 held) and the added mass of the air is small against the body's: an
    added-inertia ratio mu is amplified per step by -mu (hold) or by the roots of
    z^2 + 2 mu z - mu (extrapolated), unstable from mu = 1 and mu = 1/3
    (docs/flightsim.md section 7 gives the measurements).
  - ``scheme="iterated"``: strong coupling.  The step is repeated with the VLM's loads taken
    linear between F_n and a guess of F_n+1, the VLM stepping on a copy, until the loads it
    returns equal the guess (Aitken-relaxed fixed point); the converged copy is kept.  An
    implicit, second-order hand-off that stays stable with large added mass.

  The first step starts both schemes with one trial step of the VLM (its impulsive start).
* **Forced motion**: the motion's kinematics at each sample, table block evaluated or VLM
  stepped (coupled: exactly :func:`vlm.simulate`'s steps).

Every run returns a :class:`flightsim.Trajectory` with ``status`` and ``message``; nothing
returns NaN silently: non-finite states end the run with status -1 and a message.  The table
mode is in :mod:`flightsim.table_mode`, the coupled and forced modes in
:mod:`flightsim.coupled_mode`; this module holds the entry point, the options and the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vlm import COEFFICIENTS

from .aero_blocks import AeroBlock, SteppedAero
from .airdata import AIRDATA
from .rigs import Forced, FreeFlight, Rig
from .system import FlightSystem
from .trajectory import Trajectory

METHODS = ("solve_ivp", "rk4")
SCHEMES = ("explicit", "iterated")


@dataclass(frozen=True)
class Limits:
    """Divergence limits: crossing one is the terminal event ``divergence``.

    Attributes
    ----------
    max_rate : float
        Largest |p|, |q|, |r|, rad/s.
    speed_range : (float, float)
        Smallest and largest airspeed of the centre of mass, as factors of the initial one.
    """

    max_rate: float = 500.0
    speed_range: tuple = (0.05, 20.0)

    def __post_init__(self):
        if not (isinstance(self.max_rate, (int, float)) and self.max_rate > 0):
            raise ValueError(f"max_rate must be a positive number of rad/s, got {self.max_rate!r}")
        lo, hi = self.speed_range
        if not (0 <= lo < 1 < hi):
            raise ValueError(
                f"speed_range must be (low < 1, high > 1) factors of the initial airspeed, got {self.speed_range!r}"
            )


@dataclass(frozen=True)
class IntegrationOptions:
    """Settings of the table-mode integration.

    Attributes
    ----------
    method : {"solve_ivp", "rk4"}
        Adaptive scipy integration with located events, or compiled fixed-step RK4.
    solver : str
        ``solve_ivp``'s method (default "DOP853").
    rtol, atol : float
        ``solve_ivp`` tolerances.
    max_step : float
        ``solve_ivp``'s largest step, s.
    dt : float or None
        Sampling interval of the trajectory, s (``solve_ivp``: None keeps the solver's own
        steps); for ``rk4`` the step itself (None: c / (50 U), U the reference speed).
    compiled : bool
        ``rk4``: compile the steps to machine code (casadi jit; needs a C compiler).
    """

    method: str = "solve_ivp"
    solver: str = "DOP853"
    rtol: float = 1e-9
    atol: float = 1e-10
    max_step: float = math.inf
    dt: float | None = None
    compiled: bool = True

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        for name in ("rtol", "atol", "max_step"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        if self.dt is not None and not (isinstance(self.dt, (int, float)) and math.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt must be a positive number of seconds or None, got {self.dt!r}")


@dataclass(frozen=True)
class CouplingOptions:
    """Settings of the coupled (VLM) mode; the step is the VLM's (module docstring).

    Attributes
    ----------
    scheme : {"explicit", "iterated"}
    extrapolation : {0, 1}
        Explicit scheme: hold the last loads (0, first order) or extrapolate them linearly
        from the last two steps (1, second order).  Also the first guess of "iterated".
    max_iterations : int
        Iterated scheme: sub-iterations per step before the run stops with a message.
    tolerance : float
        Iterated scheme: converged when the loads the VLM returns differ from those the
        step used by less than this, in coefficient units (force / q S, moment / q S b or c).
    relaxation : float
        Iterated scheme: first relaxation factor of the Aitken-accelerated fixed point.
    """

    scheme: str = "explicit"
    extrapolation: int = 1
    max_iterations: int = 20
    tolerance: float = 1e-8
    relaxation: float = 0.5

    def __post_init__(self):
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if self.extrapolation not in (0, 1):
            raise ValueError(f"extrapolation must be 0 or 1, got {self.extrapolation!r}")
        if not (isinstance(self.max_iterations, int) and self.max_iterations >= 1):
            raise ValueError(f"max_iterations must be an integer >= 1, got {self.max_iterations!r}")
        if not (isinstance(self.tolerance, (int, float)) and self.tolerance > 0):
            raise ValueError(f"tolerance must be positive, got {self.tolerance!r}")
        if not (isinstance(self.relaxation, (int, float)) and 0 < self.relaxation <= 1):
            raise ValueError(f"relaxation must be in (0, 1], got {self.relaxation!r}")


# ---------------------------------------------------------------------------- helpers
def _controls(u, names):
    """A callable t -> (n_u,) from None, a constant or a callable; validated once at t = 0."""
    n = len(names)
    if u is None:
        zero = np.zeros(n)
        return lambda t: zero, True
    if callable(u):
        first = np.asarray(u(0.0), dtype=float).reshape(-1)
        if first.shape != (n,) or not np.all(np.isfinite(first)):
            raise ValueError(f"u(t) must return {n} finite inputs {names} (rad); at t = 0 it returned {first!r}")
        return (lambda t: np.asarray(u(t), dtype=float).reshape(n)), False
    a = np.asarray(u, dtype=float).reshape(-1)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"u must be {n} finite inputs {names} (rad) or a callable u(t), got {u!r}")
    return (lambda t: a), True


def _duration(duration, travel, chord, speed):
    if (duration is None) == (travel is None):
        raise ValueError("give exactly one of duration (s) and travel (chords)")
    if travel is not None:
        if not (isinstance(travel, (int, float)) and math.isfinite(travel) and travel > 0):
            raise ValueError(f"travel must be a positive number of chords, got {travel!r}")
        return float(travel) * chord / speed
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
    return float(duration)


def _reference_speed(rig, system, x0):
    if isinstance(rig, FreeFlight):
        return float(np.linalg.norm(x0[3:6]))
    return float(rig.reference_speed)


def _divergence_margin(limits, omega_b, speed, speed0):
    """> 0 inside the limits (min over the rate and speed margins, relative)."""
    rate = limits.max_rate - float(np.max(np.abs(omega_b)))
    lo, hi = limits.speed_range
    return min(rate / limits.max_rate, speed / speed0 - lo, hi - speed / speed0)


def _divergence_message(limits, omega_b, speed, speed0):
    if float(np.max(np.abs(omega_b))) > limits.max_rate:
        return (
            f"divergence: a body rate of {float(np.max(np.abs(omega_b))):.4g} rad/s exceeds {limits.max_rate:g} rad/s"
        )
    return (
        f"divergence: airspeed {speed:.4g} m/s left {limits.speed_range[0]:g}..{limits.speed_range[1]:g} "
        f"times the initial {speed0:.4g} m/s"
    )


def _trajectory(
    system_or_none,
    times,
    states,
    inputs,
    outs,
    status,
    message,
    event,
    mode,
    chord,
    speed,
    info,
    x0,
    state_names,
    state_units,
    input_names,
):
    return Trajectory(
        time=np.asarray(times, dtype=float),
        states=np.asarray(states, dtype=float).reshape(len(times), len(state_names)),
        state_names=tuple(state_names),
        state_units=tuple(state_units),
        inputs=np.asarray(inputs, dtype=float).reshape(len(times), len(input_names)),
        input_names=tuple(input_names),
        v_cg_b=outs["v_cg_b"],
        omega_b=outs["omega_b"],
        force_b=outs["force_b"],
        moment_b=outs["moment_b"],
        coefficients={k: outs["coefficients"][:, i].copy() for i, k in enumerate(COEFFICIENTS)},
        wing_coefficients={k: outs["wing_coefficients"][:, i].copy() for i, k in enumerate(COEFFICIENTS)},
        airdata={k: outs["airdata"][:, i].copy() for i, k in enumerate(AIRDATA)},
        status=status,
        message=message,
        event=event,
        mode=mode,
        chord=chord,
        reference_speed=speed,
        info=info,
        initial_state=None if x0 is None else np.asarray(x0, dtype=float).copy(),
    )


def _empty_outputs(n):
    return {
        "v_cg_b": np.zeros((n, 3)),
        "omega_b": np.zeros((n, 3)),
        "force_b": np.zeros((n, 3)),
        "moment_b": np.zeros((n, 3)),
        "coefficients": np.zeros((n, 6)),
        "wing_coefficients": np.zeros((n, 6)),
        "airdata": np.zeros((n, 6)),
    }


def _stack_loads(loads_list, kin_list):
    n = len(loads_list)
    out = _empty_outputs(n)
    for i, (ld, (v, w)) in enumerate(zip(loads_list, kin_list)):
        out["v_cg_b"][i], out["omega_b"][i] = v, w
        out["force_b"][i], out["moment_b"][i] = ld.force_b, ld.moment_b
        out["coefficients"][i] = [ld.coefficients[k] for k in COEFFICIENTS]
        out["wing_coefficients"][i] = [ld.wing_coefficients[k] for k in COEFFICIENTS]
        out["airdata"][i] = [ld.airdata[k] for k in AIRDATA]
    return out


# ---------------------------------------------------------------------------- entry point
def simulate(
    rig,
    aero: AeroBlock | None = None,
    x0=None,
    duration: float | None = None,
    *,
    travel: float | None = None,
    u=None,
    options: IntegrationOptions | None = None,
    coupling: CouplingOptions | None = None,
    limits: Limits | None = None,
    progress: bool = False,
) -> Trajectory:
    """Simulate a rig under an aero block.

    Parameters
    ----------
    rig : Rig or FlightSystem
        :class:`flightsim.FreeFlight`, a :class:`flightsim.OneAxisRig`, a
        :class:`flightsim.Forced` motion, or a prebuilt :class:`flightsim.FlightSystem`
        (then ``aero`` is None; reuse one to keep its compiled functions).
    aero : AeroBlock
        :class:`flightsim.TableAero`, :class:`flightsim.NoAero` or :class:`flightsim.CoupledVLMAero`
        (a coupled block is advanced in place: give a fresh one, or ``reset()`` it).
    x0 : array_like (n_x,)
        Initial state (not for forced motion).
    duration : float
        Seconds; or ``travel``, chords (U t / c at the rig's speed, or the initial airspeed
        in free flight).
    u : None, array_like (n_u,) or callable t -> (n_u,)
        Control inputs, rad (``rk4`` and the coupled mode hold u(t_n) over each step).
    options : IntegrationOptions
        Table mode and forced-table sampling.
    coupling : CouplingOptions
        Coupled mode.
    limits : Limits
        Divergence limits (terminal event ``divergence``).
    progress : bool
        Progress bar for the coupled mode (tqdm).

    Returns
    -------
    Trajectory
        With ``status`` 0 (finished), 1 (terminal event: ``event`` names it, ``message`` says
        where) or -1 (failure, message).

    Raises
    ------
    ValueError
        Bad arguments, or an initial state outside the aero block's valid range.
    """
    options = options or IntegrationOptions()
    coupling = coupling or CouplingOptions()
    limits = limits or Limits()
    if not isinstance(options, IntegrationOptions):
        raise TypeError(f"options must be IntegrationOptions, got {type(options).__name__}")
    if not isinstance(coupling, CouplingOptions):
        raise TypeError(f"coupling must be CouplingOptions, got {type(coupling).__name__}")
    if isinstance(rig, FlightSystem):
        if aero is not None and aero is not rig.aero:
            raise ValueError("a FlightSystem carries its aero block: pass aero=None")
        system = rig
        rig, aero = system.rig, system.aero
    elif isinstance(rig, Rig):
        if not isinstance(aero, AeroBlock):
            raise TypeError(f"aero must be a flightsim aero block, got {type(aero).__name__}")
        if not aero.aircraft.same_as(rig.aircraft):
            raise ValueError("the rig and the aero block describe different aircraft")
        system = None if isinstance(rig, Forced) else FlightSystem(rig, aero)
    else:
        raise TypeError(f"rig must be a flightsim rig or FlightSystem, got {type(rig).__name__}")
    names = aero.control_names
    u_of_t, constant_u = _controls(u, names)
    chord = aero.aircraft.chord

    if isinstance(rig, Forced):
        if x0 is not None:
            raise ValueError("a forced motion has no state: leave x0 out")
        T = _duration(duration, travel, chord, rig.speed)
        if isinstance(aero, SteppedAero):
            return _forced_coupled(rig, aero, T, u_of_t, progress)
        return _forced_table(rig, aero, T, u_of_t, options)

    if x0 is None:
        raise ValueError(f"x0 (initial state {rig.state_names}) is required")
    x0 = rig.check_state(x0)
    speed_ref = _reference_speed(rig, system, x0)
    if not speed_ref > 0:
        raise ValueError("the initial airspeed must be > 0")
    T = _duration(duration, travel, chord, speed_ref)
    if system.coupled:
        return _coupled(system, x0, T, u_of_t, coupling, limits, speed_ref, progress)
    # check the initial state once, at the public boundary
    out0 = system.outputs(x0, u_of_t(0.0))
    if not all(np.all(np.isfinite(v)) for v in out0.values()):
        raise ValueError(f"the initial state gives non-finite loads or air data: {out0}")
    bad = aero.range_violation(out0["airdata"])
    if bad:
        raise ValueError("initial state outside the aero block's range: " + bad)
    if options.method == "rk4":
        return _table_rk4(system, x0, T, u_of_t, constant_u, options, limits, speed_ref, out0)
    return _table_ivp(system, x0, T, u_of_t, options, limits, speed_ref)


# The modes, in their own modules (imported at the end: they use the helpers above).
from .coupled_mode import _coupled, _forced_coupled, _forced_table  # noqa: E402
from .table_mode import _table_ivp, _table_rk4  # noqa: E402
