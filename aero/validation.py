"""The paper's validation: the Eq. (1) model against direct VLM runs of complex motions.

Katz & Schiff compare, for motions of the form of their Eq. (9) (pitch and roll oscillations
superimposed on steady coning), the coefficient histories predicted by the model from its
tables with those of the VLM run directly on the same motion (their Figs. 9-14).  Both use
the same VLM at the same resolution, so any difference is the model's.  Here:

* :func:`paper_cases` defines the six complex motions of Figs. 9-14.  The paper gives sigma0 =
  25 deg, psi0 (5 deg, or 0 for Figs. 11-12), the 3 deg pitch amplitude and "rates up to 0.15";
  it gives no frequencies, roll amplitude or coning rate.  Chosen here (documented in
  docs/validation.md): pitch amplitude 3 deg and roll amplitude 5 deg (so psi stays inside a
  0..10 deg grid), reduced frequencies k = omega b / 2U of 0.10 (pitch) and 0.08 (roll) for
  the first set of each pair and 0.20 and 0.14 for the second, and a coning rate
  phi_dot b / 2U of 0.10 and 0.15.
* :func:`compare` runs one case both ways and measures the difference after the impulsive-
  start transient (which the model, built for slowly varying motions, does not describe).

Angles in radians, rates in rad/s (dimensionless rates, rate b / 2U, only where named so);
time as chords travelled, U t / c.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

import vlm
from vlm import COEFFICIENTS


@dataclass(frozen=True)
class ValidationCase:
    """One complex motion of the validation.

    Attributes
    ----------
    name : str
        Short identifier ("fig09", ...), used for file names.
    title : str
        What the motion is, for figure titles.
    motion : vlm.CombinedMotion
        The motion (the paper's Eq. 9), rad and rad/s.
    travel : float
        Chords of travel of the direct run.
    transient : float
        Chords at the start excluded from the error measures (impulsive start).
    """

    name: str
    title: str
    motion: vlm.CombinedMotion
    travel: float
    transient: float

    def __post_init__(self):
        if not isinstance(self.motion, vlm.Motion):
            raise ValueError(f"motion must be a vlm motion, got {type(self.motion).__name__}")
        if not (np.isfinite(self.travel) and self.travel > 0):
            raise ValueError(f"travel must be a positive number of chords, got {self.travel!r}")
        if not (np.isfinite(self.transient) and 0 <= self.transient < self.travel):
            raise ValueError(f"transient must lie in [0, travel = {self.travel}) chords, got {self.transient!r}")


PAPER_SIGMA0 = np.radians(25.0)


def paper_cases(
    wing: vlm.Wing, speed: float = 1.0, travel: float = 25.0, transient: float = 5.0, sigma0: float = PAPER_SIGMA0
) -> tuple[ValidationCase, ...]:
    """The six complex motions of the paper's Figs. 9-14 (frequencies chosen, see the module).

    Parameters
    ----------
    wing : vlm.Wing
        Sets b / 2U, which converts the reduced frequencies and the coning-rate parameter.
    speed : float
        Flight speed U, m/s.
    travel, transient : float
        Chords of travel of each run and the start-up part excluded from the errors.
    sigma0 : float
        Mean resultant angle of attack, rad (paper: 25 deg).
    """
    half_span_time = wing.span / (2.0 * speed)  # b / 2U, s

    def omega(k):
        return k / half_span_time

    pitch, roll = np.radians(3.0), np.radians(5.0)
    psi0 = np.radians(5.0)
    sets = (("A", 0.10, 0.08, 0.10), ("B", 0.20, 0.14, 0.15))
    cases = []
    for i, (label, k1, k2, cone) in enumerate(sets):
        cases.append(
            ValidationCase(
                f"fig{9 + i:02d}",
                f"pitch and roll oscillations, set {label} (k = {k1}, {k2})",
                vlm.CombinedMotion(sigma0, pitch, omega(k1), psi0, roll, omega(k2), 0.0),
                travel,
                transient,
            )
        )
    for i, (label, k1, _k2, cone) in enumerate(sets):
        cases.append(
            ValidationCase(
                f"fig{11 + i:02d}",
                f"pitch oscillation and coning, set {label} (k = {k1}, coning {cone})",
                vlm.CombinedMotion(sigma0, pitch, omega(k1), 0.0, 0.0, 0.0, omega(cone)),
                travel,
                transient,
            )
        )
    for i, (label, k1, k2, cone) in enumerate(sets):
        cases.append(
            ValidationCase(
                f"fig{13 + i:02d}",
                f"pitch and roll oscillations and coning, set {label} (k = {k1}, {k2}, coning {cone})",
                vlm.CombinedMotion(sigma0, pitch, omega(k1), psi0, roll, omega(k2), omega(cone)),
                travel,
                transient,
            )
        )
    return tuple(cases)


@dataclass(frozen=True, eq=False)
class Comparison:
    """A complex motion run through the model and directly through the VLM.

    Attributes
    ----------
    case : ValidationCase
    travel : ndarray, shape (n,)
        Chords travelled at each sample.
    direct, model : dict of str -> ndarray, shape (n,)
        The six coefficients from the direct VLM run and from Eq. (1).
    window : ndarray of bool, shape (n,)
        Samples used for the error measures (travel >= case.transient).
    rms, max_abs : dict of str -> float
        RMS and largest absolute difference model - direct over the window.
    spread : dict of str -> float
        Peak-to-peak of the direct history over the window (the scale the errors compare with).
    """

    case: ValidationCase
    travel: np.ndarray
    direct: dict
    model: dict
    window: np.ndarray
    rms: dict
    max_abs: dict
    spread: dict

    def summary(self) -> dict:
        """JSON-friendly error summary."""
        w = self.travel[self.window]
        return {
            "case": self.case.name,
            "title": self.case.title,
            "window_chords": [float(w[0]), float(w[-1])],
            "rms": dict(self.rms),
            "max_abs": dict(self.max_abs),
            "spread": dict(self.spread),
        }


def model_history(model, result: vlm.VLMResult) -> dict:
    """Eq. (1) along the angles and rates of a VLM run (the same samples)."""
    scale = result.wing.span / (2.0 * result.speed)  # b / 2U: rates -> dimensionless rates
    return model.evaluate(
        result.sigma, result.psi, result.sigma_dot * scale, result.psi_dot * scale, result.phi_dot * scale
    )


def _run(wing, case, separation, speed, options):
    return vlm.simulate(wing, case.motion, travel=case.travel, separation=separation, speed=speed, options=options)


def comparison_from_run(model, case: ValidationCase, result: vlm.VLMResult) -> Comparison:
    """The :class:`Comparison` of ``model`` with an existing direct run of ``case``."""
    predicted = model_history(model, result)
    window = result.travel >= case.transient - 1e-9
    rms, max_abs, spread = {}, {}, {}
    for k in COEFFICIENTS:
        d = np.asarray(result.coefficients[k])[window]
        m = np.asarray(predicted[k], dtype=float).reshape(-1)[window]
        rms[k] = float(np.sqrt(np.mean((m - d) ** 2)))
        max_abs[k] = float(np.max(np.abs(m - d)))
        spread[k] = float(np.ptp(d))
    return Comparison(
        case,
        result.travel,
        dict(result.coefficients),
        {k: np.asarray(v, dtype=float).reshape(-1) for k, v in predicted.items()},
        window,
        rms,
        max_abs,
        spread,
    )


def compare(
    model,
    wing: vlm.Wing,
    case: ValidationCase,
    *,
    separation: bool = True,
    speed: float = 1.0,
    options: vlm.SolverOptions | None = None,
) -> Comparison:
    """Run ``case`` directly with the VLM on ``wing`` and through ``model``; measure the difference.

    The VLM settings (``wing``, ``separation``, ``options``) must be those the model's tables
    were built with, or the comparison measures the settings, not the model; ``speed`` is the
    flight speed U of the direct run, m/s (the model's rates are made dimensionless with it).
    """
    _check_wing(model, wing)
    return comparison_from_run(model, case, _run(wing, case, separation, speed, options))


def compare_cases(
    model,
    wing: vlm.Wing,
    cases,
    *,
    executor: Executor | None = None,
    separation: bool = True,
    speed: float = 1.0,
    options: vlm.SolverOptions | None = None,
    progress: bool = True,
) -> list:
    """:func:`compare` of ``model`` for several ``cases`` on ``wing`` (with ``separation``,
    ``speed`` and ``options`` as there); the direct runs go through ``executor`` if given,
    with a progress bar unless ``progress`` is False."""
    _check_wing(model, wing)
    cases = list(cases)
    if executor is None:
        bar = _bar(len(cases), progress)
        results = []
        for case in cases:
            results.append(_run(wing, case, separation, speed, options))
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    else:
        results = gather([executor.submit(_run, wing, case, separation, speed, options) for case in cases], progress)
    return [comparison_from_run(model, case, r) for case, r in zip(cases, results)]


def gather(futures, progress: bool = True, label: str = "direct VLM runs") -> list:
    """The futures' results in submission order (results do not depend on scheduling), with a
    progress bar (``label``) over the ones still running."""
    bar = _bar(len(futures), progress, label)
    results = []
    for f in futures:
        results.append(f.result())
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return results


def _bar(total, progress, label="direct VLM runs"):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=label, unit="run")


def _check_wing(model, wing):
    tables = getattr(model, "tables", None)
    if tables is not None:
        tables.check_wing(wing)
