"""Prescribed motions in the paper's aerodynamic angles.

A motion gives, at time t (s), the resultant angle of attack sigma, the aerodynamic roll angle
psi, the coning angle phi and their rates (rad, rad/s); see docs/conventions.md.  The centre of
mass (the moment reference point) flies a straight line at constant speed, as the Tobak-Schiff
model assumes; the body's velocity and rotation in body axes follow from
:func:`vlm.kinematics.body_velocity` and :func:`vlm.kinematics.body_rates`.

All motions are frozen dataclasses that validate their parameters once, on construction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np

from . import _checks

_HALF_PI = 0.5 * np.pi


class MotionState(NamedTuple):
    """Angles (rad) and angle rates (rad/s) at one instant (or arrays over instants)."""

    sigma: float
    psi: float
    phi: float
    sigma_dot: float
    psi_dot: float
    phi_dot: float


def _sigma(name, value):
    v = _checks.real(name, value)
    if not -_HALF_PI < v < _HALF_PI:
        raise ValueError(
            f"{name} must be an angle in radians in (-pi/2, pi/2), got {value!r}"
            + (" (degrees given? use numpy.radians)" if abs(v) >= _HALF_PI else "")
        )
    return v


def _psi(name, value):
    v = _checks.real(name, value)
    if not -np.pi <= v <= np.pi:
        raise ValueError(
            f"{name} must be an angle in radians in [-pi, pi], got {value!r} (degrees given? use numpy.radians)"
        )
    return v


def _amplitude(name, value, limit):
    v = _checks.real(name, value)
    if not 0.0 <= v < limit:
        raise ValueError(f"{name} must be an amplitude in radians in [0, {limit:.4g}), got {value!r}")
    return v


def _frequency(name, value):
    v = _checks.real(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be a circular frequency > 0 rad/s, got {value!r}")
    return v


class Motion:
    """Base class: subclasses implement :meth:`state`."""

    #: True when the flow seen from the body is steady (steady flight, steady coning).
    steady_in_body_axes = False

    def state(self, t) -> MotionState:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class Steady(Motion):
    """Steady rectilinear flight at fixed sigma, psi (rad)."""

    sigma: float
    psi: float = 0.0
    steady_in_body_axes = True

    def __post_init__(self):
        object.__setattr__(self, "sigma", _sigma("sigma", self.sigma))
        object.__setattr__(self, "psi", _psi("psi", self.psi))

    def state(self, t):
        z = np.zeros_like(np.asarray(t, dtype=float))
        return MotionState(self.sigma + z, self.psi + z, z, z, z, z)


@dataclass(frozen=True)
class Coning(Motion):
    """Steady coning: rotation at ``rate`` (rad/s) about the velocity vector at fixed sigma, psi."""

    sigma: float
    psi: float
    rate: float
    steady_in_body_axes = True

    def __post_init__(self):
        object.__setattr__(self, "sigma", _sigma("sigma", self.sigma))
        object.__setattr__(self, "psi", _psi("psi", self.psi))
        object.__setattr__(self, "rate", _checks.real("rate", self.rate))

    def state(self, t):
        t = np.asarray(t, dtype=float)
        z = np.zeros_like(t)
        return MotionState(self.sigma + z, self.psi + z, self.rate * t, z, z, self.rate + z)


@dataclass(frozen=True)
class PitchOscillation(Motion):
    """Planar pitch oscillation, the paper's Eq. (2): sigma = sigma0 + amplitude sin(omega t),
    at the fixed roll angle psi0 (angles rad, omega rad/s)."""

    sigma0: float
    psi0: float
    amplitude: float
    omega: float

    def __post_init__(self):
        object.__setattr__(self, "sigma0", _sigma("sigma0", self.sigma0))
        object.__setattr__(self, "psi0", _psi("psi0", self.psi0))
        object.__setattr__(self, "amplitude", _amplitude("amplitude", self.amplitude, _HALF_PI - abs(self.sigma0)))
        object.__setattr__(self, "omega", _frequency("omega", self.omega))

    def state(self, t):
        t = np.asarray(t, dtype=float)
        z = np.zeros_like(t)
        wt = self.omega * t
        return MotionState(
            self.sigma0 + self.amplitude * np.sin(wt),
            self.psi0 + z,
            z,
            self.omega * self.amplitude * np.cos(wt),
            z,
            z,
        )


@dataclass(frozen=True)
class RollOscillation(Motion):
    """Roll oscillation, the paper's Eq. (7): psi = psi0 + amplitude sin(omega t), at the fixed
    incidence sigma0 (angles rad, omega rad/s)."""

    sigma0: float
    psi0: float
    amplitude: float
    omega: float

    def __post_init__(self):
        object.__setattr__(self, "sigma0", _sigma("sigma0", self.sigma0))
        object.__setattr__(self, "psi0", _psi("psi0", self.psi0))
        object.__setattr__(self, "amplitude", _amplitude("amplitude", self.amplitude, np.pi))
        object.__setattr__(self, "omega", _frequency("omega", self.omega))

    def state(self, t):
        t = np.asarray(t, dtype=float)
        z = np.zeros_like(t)
        wt = self.omega * t
        return MotionState(
            self.sigma0 + z,
            self.psi0 + self.amplitude * np.sin(wt),
            z,
            z,
            self.omega * self.amplitude * np.cos(wt),
            z,
        )


@dataclass(frozen=True)
class CombinedMotion(Motion):
    """The paper's Eq. (9): pitch and roll oscillations superimposed on steady coning.

    sigma = sigma0 + sigma1 sin(omega1 t), psi = psi0 + psi1 sin(omega2 t), phi = omega3 t.
    A zero amplitude switches an oscillation off; its frequency is then not used.
    """

    sigma0: float
    sigma1: float
    omega1: float
    psi0: float
    psi1: float
    omega2: float
    omega3: float

    def __post_init__(self):
        object.__setattr__(self, "sigma0", _sigma("sigma0", self.sigma0))
        object.__setattr__(self, "sigma1", _amplitude("sigma1", self.sigma1, _HALF_PI - abs(self.sigma0)))
        object.__setattr__(self, "psi0", _psi("psi0", self.psi0))
        object.__setattr__(self, "psi1", _amplitude("psi1", self.psi1, np.pi))
        for name in ("omega1", "omega2"):
            v = _checks.real(name, getattr(self, name))
            if v < 0:
                raise ValueError(f"{name} must be a circular frequency >= 0 rad/s, got {v!r}")
            object.__setattr__(self, name, v)
        object.__setattr__(self, "omega3", _checks.real("omega3", self.omega3))

    def state(self, t):
        t = np.asarray(t, dtype=float)
        w1, w2 = self.omega1 * t, self.omega2 * t
        return MotionState(
            self.sigma0 + self.sigma1 * np.sin(w1),
            self.psi0 + self.psi1 * np.sin(w2),
            self.omega3 * t,
            self.omega1 * self.sigma1 * np.cos(w1),
            self.omega2 * self.psi1 * np.cos(w2),
            self.omega3 + np.zeros_like(t),
        )


@dataclass(frozen=True)
class PrescribedMotion(Motion):
    """Any motion given by a callable ``function(t) -> (sigma, psi, phi, sigma_dot, psi_dot, phi_dot)``.

    The callable must accept a float time (s) and return six floats (rad, rad/s).  It is
    checked once, at t = 0, on construction.  ``steady_in_body_axes``: the motion is steady in
    body axes (constant angles and rates), so a run may stop by itself once the loads settle.
    """

    function: Callable
    steady_in_body_axes: bool = False

    def __post_init__(self):
        if not callable(self.function):
            raise ValueError(f"function must be callable t -> 6 angles and rates, got {self.function!r}")
        values = np.asarray(self.function(0.0), dtype=float)
        if values.shape != (6,) or not np.all(np.isfinite(values)):
            raise ValueError(
                "function(t) must return six finite floats (sigma, psi, phi, sigma_dot, psi_dot, phi_dot); "
                f"at t = 0 it returned {values!r}"
            )

    def state(self, t):
        t = np.asarray(t, dtype=float)
        if t.ndim == 0:
            return MotionState(*(float(v) for v in self.function(float(t))))
        rows = np.array([self.function(float(ti)) for ti in t.ravel()], dtype=float)
        return MotionState(*(rows[:, i].reshape(t.shape) for i in range(6)))
