"""Linearisation at an equilibrium by casadi automatic differentiation, and the modes.

A = df/dx and B = df/du of the system's own casadi Function dx/dt = f(x, u)
(:meth:`flightsim.FlightSystem.rhs_function`) at a trim point (:mod:`flightsim.trim`), in
a :class:`Linearization` holding a ``control.StateSpace`` (named states, inputs and outputs;
the outputs are the states) and the modes.

Modes (:class:`Mode`, one per real eigenvalue or complex-conjugate pair, the member with
Im >= 0): eigenvalue lambda (1/s), natural frequency omega_n = |lambda| (rad/s), damping
ratio zeta = -Re(lambda) / |lambda|, period 2 pi / Im(lambda) (s, inf if real), time to half
amplitude ln 2 / -Re(lambda) (stable) or to double amplitude ln 2 / Re(lambda) (unstable),
the eigenvector, and a classical name where one is identifiable:

* free flight (13 states) at a wings-level trim: the longitudinal (u, w, q, q0, q2) and
  lateral (v, p, r, q1, q3) sets decouple (a mode is placed in a set when 99 % of its
  eigenvector weight, velocities divided by V, is there; otherwise ``coupled oscillation`` /
  ``coupled real root``).  The zero roots of position and heading are
  ``neutral (position, heading)``; the root -2 k of the quaternion norm stabilisation
  (:data:`flightsim.rigid_body.QUATERNION_GAIN`) is ``quaternion norm`` (not a flight mode).
  The classical names come from the **eigenvectors**, not from the ordering of the roots
  (:func:`mode_shape` turns an eigenvector into dV/V, d sigma, beta = dv/V, the Euler-angle
  perturbations bank, pitch, heading, and p, q, r):

  - **longitudinal**: rho = |dV/V| / |d sigma|, the relative speed change per radian of
    angle-of-attack change.  The short-period approximation holds the speed (rho = 0), the
    Lanchester phugoid the angle of attack (rho = inf).  A root is short-period-like when
    rho <= 0.25 (:data:`SHORT_PERIOD_MAX_SPEED_RATIO`), phugoid-like when rho >= 0.75
    (:data:`PHUGOID_MIN_SPEED_RATIO`); in between it is neither (the thresholds leave room for
    a light model, whose phugoid and short-period time scales lie closer together than a
    transport's, so that its phugoid moves sigma too).  Each name goes to one pair, or to up
    to two real roots when no candidate is a pair, the best matches first (largest rho for
    the phugoid, smallest for the short period):
    ``short period`` / ``short period (real root)`` / ``pitch divergence (short period, real
    root)`` (Re > 0), ``phugoid`` / ``phugoid (real root)`` / ``divergence (phugoid, real
    root)``; the others are ``longitudinal oscillation``, ``longitudinal real root`` or
    ``longitudinal divergence (real root)``.  So an unstable phugoid-like pair is the phugoid
    even when it is faster than the short period.
  - **lateral**: a pair is the ``Dutch roll`` when it carries sideslip, |beta| >= 0.1 times
    the larger of |bank| and |heading| (:data:`DUTCH_ROLL_MIN_SIDESLIP`; the one with the
    largest share if several).  At high alpha a roll about x_B *is* a sideslip oscillation:
    it turns the aerodynamic roll angle psi, and beta = asin(sin sigma sin psi), about 0.4 rad
    of beta per rad of bank at 25 deg; so the roll-dominated pair of the default aircraft
    (|p| ~ 7 |r|, the wing's Cl_psi) is its Dutch roll (beta / bank = 0.5-0.7), while a bank
    oscillation about the velocity vector (no sideslip) would not be.  A real root whose
    rotation is mostly bank (|bank| >= |heading|) is the ``roll subsidence`` (``roll
    divergence`` when Re > 0); a real root mostly heading, with |beta| < 0.1 |heading|
    (:data:`SPIRAL_MAX_SIDESLIP`), is the ``spiral`` (stable or not); one of each, the best
    match.  The others are ``lateral oscillation`` / ``lateral real root``.  The flat plate
    has no directional stiffness: the lateral modes exist only with the aircraft's fin
    increments (:func:`flightsim.default_aircraft` has them).

  Reference check (tests/test_trim.py): the Boeing 747 at 40,000 ft, M 0.8 of Etkin & Reid,
  *Dynamics of Flight: Stability and Control*, 3rd ed. (Wiley, 1996), ch. 6: A (u, w, q,
  theta; ft, s) = [[-0.006868, 0.01395, 0, -32.2], [-0.09055, -0.3151, 773.98, 0],
  [0.0001187, -0.001026, -0.4285, 0], [0, 0, 1, 0]], published roots short period
  -0.3719 +- 0.8875i, phugoid -0.003289 +- 0.06723i; embedded in the 13 states it is named
  so, with rho = 0.027 (short period) and 17 (phugoid).
* a steady spin (:func:`flightsim.trim.trim_spin`, Omega != 0) is not a fixed point of the
  13 states: its attitude turns about the vertical.  Since f is invariant under turning the
  whole motion about the vertical, perturbations in axes turning with the spin obey
  d eta/dt = (A - Omega G) eta, G the generator of that turn (:func:`yaw_generator`); ``A``
  and the StateSpace of a spin's :class:`Linearization` are that matrix (B unchanged).
  Tested: it predicts the nonlinear growth of perturbations along every mode to 1e-6 of
  their size over 1 s, where A alone misses the slow modes by 20 %.  A spin couples all the
  motions, so its modes are ``spin oscillation``, ``spin real root`` or ``spin divergence``
  (real, Re > 0), besides the neutral and quaternion-norm roots.
* one-axis rigs: ``roll oscillation`` (free-to-roll) / ``pitch oscillation`` for a pair,
  ``roll subsidence`` / ``roll divergence`` (pitch likewise) for real roots.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import control
import numpy as np

from . import rigid_body
from .rigs import FreeFlight, OneAxisRig
from .system import FlightSystem
from .trim import TrimResult

_LONG = ("u", "w", "q", "q0", "q2")
_LAT = ("v", "p", "r", "q1", "q3")

#: Longitudinal naming: a root is short-period-like when rho = |dV/V| / |d sigma| <= this.
SHORT_PERIOD_MAX_SPEED_RATIO = 0.25
#: ... and phugoid-like when rho >= this (between the two: neither, a descriptive name).
PHUGOID_MIN_SPEED_RATIO = 0.75
#: Lateral naming: a pair is the Dutch roll when |beta| >= this times the larger of |bank|, |heading|.
DUTCH_ROLL_MIN_SIDESLIP = 0.1
#: ... and a heading-dominated real root is the spiral when |beta| < this times |heading|.
SPIRAL_MAX_SIDESLIP = 0.1


@dataclass(frozen=True)
class Mode:
    """One mode of a :class:`Linearization`.

    Attributes
    ----------
    name : str
        Classical name, or ``"mode"`` / a generic description when not identifiable.
    eigenvalue : complex
        1/s (for a pair the member with Im >= 0).
    natural_frequency : float
        |lambda|, rad/s.
    damping_ratio : float
        -Re(lambda) / |lambda| (1 or -1 for real roots, nan at 0).
    period : float
        2 pi / Im(lambda), s (inf for a real root).
    time_to_half : float
        ln 2 / -Re(lambda), s: time to half amplitude (inf unless Re < 0).
    time_to_double : float
        ln 2 / Re(lambda), s: time to double amplitude (inf unless Re > 0).
    eigenvector : ndarray (n_x,) complex
        Right eigenvector, unit 2-norm, largest component real and positive.
    """

    name: str
    eigenvalue: complex
    natural_frequency: float
    damping_ratio: float
    period: float
    time_to_half: float
    time_to_double: float
    eigenvector: np.ndarray

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0

    @property
    def oscillatory(self) -> bool:
        return self.eigenvalue.imag > 0


@dataclass(frozen=True)
class Linearization:
    """The linear model at an equilibrium.

    Attributes
    ----------
    system : control.StateSpace
        dx = A dx + B du, y = dx; states, inputs and outputs named by the FlightSystem
        (outputs: the states).
    A, B : ndarray (n_x, n_x), (n_x, n_u)
        Jacobians by casadi AD (1/s; B in state units per s per rad).
    state, inputs : ndarray
        The equilibrium (state units; rad).
    state_names, state_units, input_names : tuple of str
    eigenvalues : ndarray (n_x,) complex
        All eigenvalues of A, 1/s.
    eigenvectors : ndarray (n_x, n_x) complex
        Columns: the right eigenvectors.
    modes : tuple of Mode
        One per real root or conjugate pair, fastest first within a name group (module docstring).
    """

    system: control.StateSpace
    A: np.ndarray
    B: np.ndarray
    state: np.ndarray
    inputs: np.ndarray
    state_names: tuple
    state_units: tuple
    input_names: tuple
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    modes: tuple

    def mode(self, name: str) -> Mode:
        """The mode called ``name`` (KeyError naming the modes found otherwise)."""
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"no mode {name!r}; the modes are {[m.name for m in self.modes]}")

    @property
    def stable(self) -> bool:
        """All flight modes (not the neutral or quaternion-norm roots) have Re < 0."""
        return all(m.stable for m in self.modes if not m.name.startswith(("neutral", "quaternion")))


def _ro(a):
    a = np.array(a)
    a.setflags(write=False)
    return a


def jacobians(system: FlightSystem, x, u) -> tuple:
    """A = df/dx, B = df/du of ``system`` (casadi AD of :meth:`FlightSystem.rhs_function`) at
    numbers (x, u)."""
    f = system.rhs_function()
    xs, us = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", f.size1_in(1))
    xdot = f(xs, us)
    jac = ca.Function("rhs_jacobians", [xs, us], [ca.jacobian(xdot, xs), ca.jacobian(xdot, us)])
    a, b = jac(np.asarray(x, dtype=float), np.asarray(u, dtype=float))
    return np.array(a, dtype=float).reshape(f.size1_in(0), f.size1_in(0)), np.array(b, dtype=float).reshape(
        f.size1_in(0), f.size1_in(1)
    )


def _mode(name, lam, vec):
    lam = complex(lam)
    wn = abs(lam)
    zeta = -lam.real / wn if wn > 0 else math.nan
    period = 2 * math.pi / lam.imag if lam.imag > 0 else math.inf
    half = math.log(2) / -lam.real if lam.real < 0 else math.inf
    double = math.log(2) / lam.real if lam.real > 0 else math.inf
    v = np.asarray(vec, dtype=complex)
    v = v / np.linalg.norm(v)
    k = int(np.argmax(np.abs(v)))
    v = v * (abs(v[k]) / v[k])
    return Mode(name, lam, wn, zeta, period, half, double, _ro(v))


def _pairs(eigenvalues, eigenvectors):
    """Indices of the real roots and of the Im > 0 member of each pair."""
    scale = max(1.0, float(np.max(np.abs(eigenvalues))))
    return [i for i, lam in enumerate(eigenvalues) if lam.imag > 1e-10 * scale or abs(lam.imag) <= 1e-10 * scale]


def _qmul(a, b):
    """Hamilton product of quaternions (scalar first), complex entries allowed."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array(
        [
            a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
        ]
    )


def mode_shape(state, eigenvector) -> dict:
    """The physical amplitudes of a free-flight eigenvector at a wings-level, psi = 0 state.

    Parameters
    ----------
    state : ndarray (13,)
        The equilibrium (flightsim state order and units), sideslip-free.
    eigenvector : ndarray (13,) complex
        A right eigenvector (any scaling).

    Returns
    -------
    dict of complex
        ``speed`` dV/V, ``sigma`` d sigma (rad), ``beta`` dv/V (rad), ``bank``, ``pitch``,
        ``heading`` (the perturbations of the 3-2-1 Euler angles, rad) and ``p``, ``q``, ``r``
        (rad/s), all of the same eigenvector.  The attitude perturbation is the small body-axes
        rotation delta_a = 2 vec(quat* (x) d quat) (d quat = 1/2 quat (x) (0, delta_a)),
        turned into Euler-angle perturbations with the Euler kinematic relations
        (p = phi' - psi' sin theta, q = theta' cos phi + psi' sin phi cos theta,
        r = -theta' sin phi + psi' cos phi cos theta).
    """
    x = np.asarray(state, dtype=float)
    e = np.asarray(eigenvector, dtype=complex)
    v_b = x[rigid_body.VELOCITY]
    speed = float(np.linalg.norm(v_b))
    u0, w0 = v_b[0] / speed, v_b[2] / speed
    dv = e[rigid_body.VELOCITY] / speed
    quat = x[rigid_body.QUATERNION] / np.linalg.norm(x[rigid_body.QUATERNION])
    conj = quat * np.array([1.0, -1.0, -1.0, -1.0])
    da = 2.0 * _qmul(conj, e[rigid_body.QUATERNION])[1:]
    roll, pitch, _ = rigid_body.euler_from_quaternion(quat)
    heading = (math.sin(roll) * da[1] + math.cos(roll) * da[2]) / math.cos(pitch)
    return {
        "speed": u0 * dv[0] + w0 * dv[2],
        "sigma": u0 * dv[2] - w0 * dv[0],
        "beta": dv[1],
        "bank": da[0] + math.sin(pitch) * heading,
        "pitch": math.cos(roll) * da[1] - math.sin(roll) * da[2],
        "heading": heading,
        "p": e[10],
        "q": e[11],
        "r": e[12],
    }


def _speed_ratio(shape):
    """rho = |dV/V| / |d sigma| (inf for a mode without angle-of-attack change)."""
    ds = abs(shape["sigma"])
    return abs(shape["speed"]) / ds if ds > 0 else math.inf


def _fill(candidates, eigenvalues, key):
    """The roots that take a classical name: the best-matching pair (by ``key``, smallest
    first) if any candidate is a pair, else the two best real roots."""
    pairs = sorted((i for i in candidates if eigenvalues[i].imag > 0), key=key)
    if pairs:
        return pairs[:1]
    return sorted(candidates, key=key)[:2]


def _longitudinal_names(lin_x, eigenvalues, eigenvectors, indices) -> dict:
    """Index -> name for the longitudinal roots (rule in the module docstring)."""
    rho = {i: _speed_ratio(mode_shape(lin_x, eigenvectors[:, i])) for i in indices}
    phugoid = _fill([i for i in indices if rho[i] >= PHUGOID_MIN_SPEED_RATIO], eigenvalues, lambda i: -rho[i])
    short = _fill([i for i in indices if rho[i] <= SHORT_PERIOD_MAX_SPEED_RATIO], eigenvalues, lambda i: rho[i])
    names = {}
    for i in indices:
        lam = eigenvalues[i]
        if i in phugoid:
            family, divergence = "phugoid", "divergence (phugoid, real root)"
        elif i in short:
            family, divergence = "short period", "pitch divergence (short period, real root)"
        else:
            family, divergence = None, "longitudinal divergence (real root)"
        if lam.imag > 0:
            names[i] = family or "longitudinal oscillation"
        elif lam.real > 0:
            names[i] = divergence
        else:
            names[i] = f"{family} (real root)" if family else "longitudinal real root"
    return names


def _lateral_names(lin_x, eigenvalues, eigenvectors, indices) -> dict:
    """Index -> name for the lateral roots (rule in the module docstring)."""
    shapes = {i: mode_shape(lin_x, eigenvectors[:, i]) for i in indices}
    tiny = 1e-300

    def sideslip(i):  # |beta| per rad of the larger of bank and heading
        s = shapes[i]
        return abs(s["beta"]) / max(abs(s["bank"]), abs(s["heading"]), tiny)

    def bank_share(i):  # |bank| / |heading|
        return abs(shapes[i]["bank"]) / max(abs(shapes[i]["heading"]), tiny)

    pairs = [i for i in indices if eigenvalues[i].imag > 0]
    real = [i for i in indices if i not in pairs]
    dutch = sorted((i for i in pairs if sideslip(i) >= DUTCH_ROLL_MIN_SIDESLIP), key=lambda i: -sideslip(i))[:1]
    roll = sorted((i for i in real if bank_share(i) >= 1.0), key=lambda i: -bank_share(i))[:1]
    spiral = sorted((i for i in real if bank_share(i) < 1.0 and sideslip(i) < SPIRAL_MAX_SIDESLIP), key=bank_share)[:1]
    names = {}
    for i in indices:
        if i in dutch:
            names[i] = "Dutch roll"
        elif i in roll:
            names[i] = "roll subsidence" if eigenvalues[i].real < 0 else "roll divergence"
        elif i in spiral:
            names[i] = "spiral"
        else:
            names[i] = "lateral oscillation" if i in pairs else "lateral real root"
    return names


def _classify_free(lin_x, eigenvalues, eigenvectors, names):
    idx = {n: i for i, n in enumerate(names)}
    quat = np.asarray(lin_x[rigid_body.QUATERNION], dtype=float)
    speed = float(np.linalg.norm(lin_x[rigid_body.VELOCITY])) or 1.0
    scale = max(1.0, float(np.max(np.abs(eigenvalues))))
    weights = np.ones(len(names))
    weights[rigid_body.VELOCITY] = 1.0 / speed  # velocities as angles (rad)
    groups = {"long": [], "lat": []}
    modes = []
    for i in _pairs(eigenvalues, eigenvectors):
        lam, v = eigenvalues[i], eigenvectors[:, i]
        vw = np.abs(v) * weights
        q_part = v[rigid_body.QUATERNION]
        if abs(lam) <= 1e-9 * scale:
            modes.append(_mode("neutral (position, heading)", 0j, v))  # round-off reported as 0
            continue
        if abs(np.vdot(quat, q_part)) >= 0.9 * np.linalg.norm(v):
            modes.append(_mode("quaternion norm", lam, v))
            continue
        long = sum(vw[idx[n]] ** 2 for n in _LONG)
        lat = sum(vw[idx[n]] ** 2 for n in _LAT)
        total = long + lat
        if total == 0:
            modes.append(_mode("mode", lam, v))
        elif long >= 0.99 * total:
            groups["long"].append(i)
        elif lat >= 0.99 * total:
            groups["lat"].append(i)
        else:
            modes.append(_mode("coupled oscillation" if lam.imag > 0 else "coupled real root", lam, v))
    for key, namer in (("long", _longitudinal_names), ("lat", _lateral_names)):
        ordered = sorted(groups[key], key=lambda i: -abs(eigenvalues[i]))  # fastest first
        given = namer(lin_x, eigenvalues, eigenvectors, ordered) if ordered else {}
        modes.extend(_mode(given[i], eigenvalues[i], eigenvectors[:, i]) for i in ordered)
    return modes


def free_flight_modes(state, A) -> tuple:
    """The named modes of a free-flight Jacobian ``A`` (13, 13) at ``state`` (13,).

    What :func:`linearize` does for a :class:`flightsim.FreeFlight` system, for any A in
    flightsim's state order (e.g. a textbook model embedded in the 13 states); the rules are
    in the module docstring.
    """
    x = np.asarray(state, dtype=float).reshape(-1)
    a = np.asarray(A, dtype=float)
    if x.shape != (13,) or a.shape != (13, 13):
        raise ValueError(f"state must be (13,) and A (13, 13), got {x.shape} and {a.shape}")
    lam, vec = np.linalg.eig(a)
    return tuple(_classify_free(x, lam, vec, rigid_body.STATE_NAMES))


def yaw_generator() -> np.ndarray:
    """G (13, 13): d/d(eps) of the free-flight state turned by eps about the earth vertical.

    Turning the whole motion by eps about z_E maps the quaternion to q_z(eps) (x) quat
    (q_z = (cos eps/2, 0, 0, sin eps/2)), so G quat = 1/2 (0, 0, 0, 1) (x) quat =
    1/2 (-q3, -q2, q1, q0).  The velocity and rate rows (body axes) do not change.  The
    position rows are left out (zero): nothing depends on position, so they only add zero
    roots.  A steady spin at rate Omega is x(t) = exp(Omega G t) x0 and its perturbations
    obey d eta/dt = (A - Omega G) eta in axes turning with it (f is invariant under the
    turn), so A - Omega G is the spin's time-invariant Jacobian; at Omega = 0 it is A.
    """
    g = np.zeros((13, 13))
    q0, q1, q2, q3 = range(6, 10)
    g[q0, q3], g[q1, q2], g[q2, q1], g[q3, q0] = -0.5, -0.5, 0.5, 0.5
    return g


def _classify_spin(lin_x, eigenvalues, eigenvectors):
    """A spin couples every motion: neutral, quaternion norm, and spin modes by their kind."""
    quat = np.asarray(lin_x[rigid_body.QUATERNION], dtype=float)
    scale = max(1.0, float(np.max(np.abs(eigenvalues))))
    modes = []
    for i in sorted(_pairs(eigenvalues, eigenvectors), key=lambda i: -abs(eigenvalues[i])):
        lam, v = eigenvalues[i], eigenvectors[:, i]
        if abs(lam) <= 1e-9 * scale:
            name, lam = "neutral (position, heading)", 0j
        elif abs(np.vdot(quat, v[rigid_body.QUATERNION])) >= 0.9 * np.linalg.norm(v):
            name = "quaternion norm"
        elif lam.imag > 0:
            name = "spin oscillation"
        else:
            name = "spin real root" if lam.real < 0 else "spin divergence"
        modes.append(_mode(name, lam, v))
    return modes


def _classify_rig(rig, eigenvalues, eigenvectors):
    word = "roll" if rig.axis == "x" else "pitch"
    modes = []
    for i in sorted(_pairs(eigenvalues, eigenvectors), key=lambda i: -abs(eigenvalues[i])):
        lam = eigenvalues[i]
        if lam.imag > 0:
            name = f"{word} oscillation"
        else:
            name = f"{word} subsidence" if lam.real < 0 else (f"{word} divergence" if lam.real > 0 else "neutral")
        modes.append(_mode(name, lam, eigenvectors[:, i]))
    return modes


def linearize(system: FlightSystem, trim=None, *, state=None, inputs=None, name: str = "linear") -> Linearization:
    """Linearise ``system`` at a trim point (or at any state and inputs).

    Parameters
    ----------
    system : FlightSystem
        A stateless block (TableAero, NoAero) on any rig with states.
    trim : TrimResult, optional
        The equilibrium (:mod:`flightsim.trim`); a failed trim is refused (its message is
        repeated).  A spin (``kind`` ``"spin"``) is linearised in axes turning with it
        (A - Omega G, module docstring).  Or give ``state`` (n_x,) and ``inputs`` (n_u,) directly (then the
        caller vouches that it is an equilibrium; the modes of a non-equilibrium mean little).
    name : str
        Name of the ``control.StateSpace``.

    Returns
    -------
    Linearization
    """
    if not isinstance(system, FlightSystem) or system.coupled:
        raise TypeError("linearize needs a flightsim.FlightSystem with a stateless aero block (TableAero, NoAero)")
    if trim is not None:
        if not isinstance(trim, TrimResult):
            raise TypeError(f"trim must be a flightsim TrimResult, got {type(trim).__name__}")
        if not trim.success:
            raise ValueError(f"cannot linearise at a failed trim: {trim.message}")
        if trim.state_names != system.state_names:
            raise ValueError("the trim belongs to another system (its states differ)")
        x, u = np.array(trim.state), np.array(trim.inputs)
    else:
        if state is None:
            raise ValueError("give a trim result or the state (and inputs)")
        x = system.rig.check_state(state)
        u = np.zeros(len(system.input_names)) if inputs is None else np.asarray(inputs, dtype=float).reshape(-1)
        if u.shape != (len(system.input_names),) or not np.all(np.isfinite(u)):
            raise ValueError(f"inputs must be {len(system.input_names)} finite numbers {system.input_names}")
    a, b = jacobians(system, x, u)
    spin_rate = float(trim.variables.get("spin_rate", 0.0)) if trim is not None and trim.kind == "spin" else 0.0
    if spin_rate != 0.0:
        a = a - spin_rate * yaw_generator()
    n = a.shape[0]
    ss = control.ss(
        a,
        b,
        np.eye(n),
        np.zeros(b.shape),
        states=list(system.state_names),
        inputs=list(system.input_names) or 0,
        outputs=list(system.state_names),
        name=name,
    )
    lam, vec = np.linalg.eig(a)
    if isinstance(system.rig, FreeFlight) and spin_rate != 0.0:
        modes = _classify_spin(x, lam, vec)
    elif isinstance(system.rig, FreeFlight):
        modes = _classify_free(x, lam, vec, system.state_names)
    elif isinstance(system.rig, OneAxisRig):
        modes = _classify_rig(system.rig, lam, vec)
    else:  # pragma: no cover - every rig with states is one of the two
        modes = [_mode("mode", lam[i], vec[:, i]) for i in _pairs(lam, vec)]
    return Linearization(
        ss,
        _ro(a),
        _ro(b),
        _ro(x),
        _ro(u),
        system.state_names,
        system.state_units,
        system.input_names,
        _ro(lam),
        _ro(vec),
        tuple(modes),
    )


__all__ = [
    "DUTCH_ROLL_MIN_SIDESLIP",
    "PHUGOID_MIN_SPEED_RATIO",
    "SHORT_PERIOD_MAX_SPEED_RATIO",
    "SPIRAL_MAX_SIDESLIP",
    "Linearization",
    "Mode",
    "free_flight_modes",
    "jacobians",
    "linearize",
    "mode_shape",
    "yaw_generator",
]
