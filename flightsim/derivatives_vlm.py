"""Stability derivatives from the VLM: central differences of steady vortex-lattice runs in
steady curvilinear flight (body-axis velocity and rates held), as AVL defines its quasi-steady
rate derivatives.  The result object, the axes and the scalings are in
:mod:`flightsim.derivatives` (importable from there too).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

import vlm
from vlm import _checks
from aero.build import RunDivergedError
from aero.characteristic import UNSETTLED_WINDOW, RunRecord
from aero.validation import gather
from vlm import COEFFICIENTS
from vlm.simulate import steady_state_reached

from .derivatives import (
    DEFAULT_ANGLE_STEP,
    DEFAULT_MAX_TRAVEL,
    DEFAULT_RATE_STEP,
    DEFAULT_STEADY_TOLERANCE,
    VARIABLES,
    StabilityDerivatives,
    flight_condition,
    velocity_from_alpha_beta,
)


def _steady_run(wing, v_b, omega_b, separation, options, speed, steady_tolerance, max_travel, name) -> RunRecord:
    """Step the VLM at constant (v_b, omega_b) from an impulsive start until its loads are
    steady (vlm.simulate's test, from the wake length on) or ``max_travel`` chords."""
    solver = vlm.UnsteadyVLM(wing, separation=separation, options=options, reference_speed=speed)
    per_step = options.chords_per_step(wing)
    dt = per_step * wing.root_chord / speed
    window = max(2, math.ceil(1.0 / per_step))
    history = {k: [] for k in COEFFICIENTS}
    steady = False
    for n in range(1, math.ceil(max_travel / per_step - 1e-9) + 1):
        try:
            loads = solver.step(v_b, omega_b, dt)
        except vlm.VLMDivergenceError as exc:
            raise RunDivergedError(name, exc.step, exc.quantity, str(exc)) from None
        for k in COEFFICIENTS:
            history[k].append(loads.coefficients[k])
        if n * per_step >= options.wake_length and steady_state_reached(history, window, steady_tolerance):
            steady = True
            break
    time = dt * np.arange(1, len(history["CN"]) + 1)
    return RunRecord(time, time * speed / wing.root_chord, {k: np.array(v) for k, v in history.items()}, steady)


class _Deferred:
    """A call made when its result is asked for: :func:`aero.validation.gather` then shows the
    progress of runs made one after the other."""

    def __init__(self, fn, *args):
        self._fn, self._args = fn, args

    def result(self):
        return self._fn(*self._args)


def derivatives_from_vlm(
    wing: vlm.Wing,
    sigma: float,
    beta: float = 0.0,
    *,
    separation: bool = True,
    options: vlm.SolverOptions | None = None,
    speed: float = 1.0,
    angle_step: float = DEFAULT_ANGLE_STEP,
    rate_step: float = DEFAULT_RATE_STEP,
    steady_tolerance: float = DEFAULT_STEADY_TOLERANCE,
    max_travel: float = DEFAULT_MAX_TRAVEL,
    executor=None,
    progress: bool = False,
) -> StabilityDerivatives:
    """Quasi-steady stability derivatives of the wing from central differences of steady VLM runs.

    Eleven runs: the condition itself and each of :data:`VARIABLES` perturbed by +-step
    (alpha, beta by ``angle_step`` rad; p, q, r by ``rate_step`` of rate b/2V), each at
    constant body velocity and rates until steady.  The moments and the rotations are about
    the wing's ``moment_reference`` (x / c; default 0.5).

    Parameters
    ----------
    wing : vlm.Wing
    sigma, beta : float
        The flight condition, rad (:func:`flight_condition`).
    separation : bool
        Leading-edge separation (True) or attached flow.
    options : vlm.SolverOptions, optional
    speed : float
        Flight speed V, m/s (coefficients do not depend on it).
    angle_step, rate_step : float
        Central-difference steps, rad and rate b/2V (defaults justified in docs/flightsim.md
        section 15).
    steady_tolerance, max_travel : float
        Steady-state test (every coefficient within this over one chord) and the chords after
        which a run stops regardless; an unsettled run's loads are the mean of its last chords
        (warned; ``settings["runs"]``).
    executor : concurrent.futures.Executor, optional
        Where the runs go (e.g. ``aero.default_executor(2)``); default: here, one after the other.
    progress : bool
        A progress bar over the runs.
    """
    if not isinstance(wing, vlm.Wing):
        raise TypeError(f"wing must be a vlm.Wing (vlm.delta_wing, ...), got {type(wing).__name__}")
    options = options or vlm.SolverOptions()
    if not isinstance(options, vlm.SolverOptions):
        raise TypeError(f"options must be vlm.SolverOptions, got {type(options).__name__}")
    _checks.flag("separation", separation)
    _checks.flag("progress", progress)
    psi, alpha = flight_condition(sigma, beta)
    sigma, beta = float(sigma), float(beta)
    speed = _checks.real("speed", speed, what=" (m/s)")
    angle_step = _checks.real("angle_step", angle_step, what=" (rad)")
    rate_step = _checks.real("rate_step", rate_step, what=" (rate b/2V)")
    steady_tolerance = _checks.real("steady_tolerance", steady_tolerance)
    max_travel = _checks.real("max_travel", max_travel, what=" (chords)")
    for name, v, high in (
        ("speed", speed, math.inf),
        ("angle_step", angle_step, math.radians(10.0)),
        ("rate_step", rate_step, 0.3),
        ("steady_tolerance", steady_tolerance, 1.0),
        ("max_travel", max_travel, math.inf),
    ):
        if not 0.0 < v <= high:
            raise ValueError(f"{name} must be in (0, {high:.6g}], got {v!r}")
    if max_travel <= options.wake_length:
        raise ValueError(
            f"max_travel = {max_travel:g} chords must exceed the wake length "
            f"({options.wake_length:g} chords), where the steady-state test starts"
        )
    if abs(alpha) + angle_step >= 0.5 * math.pi or abs(beta) + angle_step >= 0.5 * math.pi:
        raise ValueError(f"angle_step = {math.degrees(angle_step):.6g} deg takes alpha or beta beyond 90 deg")

    x0 = np.array([alpha, beta, 0.0, 0.0, 0.0])
    steps = np.array([angle_step, angle_step, rate_step, rate_step, rate_step])
    cases = [("condition", x0)]
    for i, v in enumerate(VARIABLES):
        for sign in (1.0, -1.0):
            x = x0.copy()
            x[i] += sign * steps[i]
            cases.append((f"{v} {'+' if sign > 0 else '-'}{steps[i]:.6g}", x))
    rate = 2.0 * speed / wing.span  # rad/s per unit rate b/2V
    where = f"at sigma = {math.degrees(sigma):.6g} deg, beta = {math.degrees(beta):.6g} deg"
    args = [
        (
            wing,
            np.array(velocity_from_alpha_beta(x[0], x[1], speed)),
            rate * x[2:],
            bool(separation),
            options,
            speed,
            steady_tolerance,
            max_travel,
            f"derivative run {name} {where}",
        )
        for name, x in cases
    ]
    if executor is None:
        futures = [_Deferred(_steady_run, *a) for a in args]
    else:
        futures = [executor.submit(_steady_run, *a) for a in args]
    records = gather(futures, progress, "VLM runs for the derivatives")

    values = np.array([[r.settled(k) for k in COEFFICIENTS] for r in records])
    jac = np.empty((6, 5))
    for i in range(5):
        jac[:, i] = (values[1 + 2 * i] - values[2 + 2 * i]) / (2.0 * steps[i])
    unsettled = [name for (name, _), r in zip(cases, records) if not r.steady]
    if unsettled:
        warnings.warn(
            f"{len(unsettled)} of {len(cases)} derivative runs {where} stopped at {max_travel:g} chords "
            f"without varying by less than {steady_tolerance:g} over a chord ({', '.join(unsettled)}); "
            f"their loads are the mean of the last {UNSETTLED_WINDOW:g} chords",
            RuntimeWarning,
            stacklevel=2,
        )
    flow = "separated" if separation else "attached"
    settings = {
        "description": f"the VLM (quasi-steady, {flow} flow), {wing.describe()['name']}",
        "separation": bool(separation),
        "wing": wing.describe(),
        "solver_options": dataclasses.asdict(options),
        "angle_step_deg": math.degrees(angle_step),
        "rate_step": rate_step,
        "steady_tolerance": steady_tolerance,
        "max_travel_chords": max_travel,
        "runs": [
            {"run": name, "steady": bool(r.steady), "chords": float(r.travel[-1])}
            for (name, _), r in zip(cases, records)
        ],
        "notes": [
            "quasi-steady: each rate held constant in a steady run (AVL's definition); no alpha_dot, beta_dot terms"
        ],
    }
    return StabilityDerivatives(
        "vlm",
        sigma,
        beta,
        psi,
        alpha,
        float(wing.moment_reference),
        float(wing.area),
        float(wing.span),
        float(wing.root_chord),
        dict(zip(COEFFICIENTS, values[0])),
        jac,
        settings,
    )
