"""Rigs: how the body may move.  Free flight, the wind-tunnel rigs and forced motion.

One interface (:class:`Rig`) for all: a rig names its states and their units (declared once,
in the class), maps its state to the motion of the centre of mass through the air
(``kinematics_sym``: v_cg_b, omega_b in body axes B) and gives the state's derivative under
the aerodynamic loads (``derivative_sym``: force in B, moment about the centre of mass in B).
Both are casadi expressions; :class:`flightsim.FlightSystem` composes them with an aero block.

* :class:`FreeFlight`: the 6-DOF rigid body of :mod:`flightsim.rigid_body` with flat-earth
  gravity; 13 states.
* :class:`OneAxisRig` (:func:`free_to_roll`, :func:`free_to_pitch`): a wind-tunnel rig that
  lets the body turn about one body axis through a pivot fixed in the tunnel; 2 states (the
  angle turned through and its rate).  The tunnel's air flows at ``speed`` along x_W.
  Gravity is balanced out (a counterweighted model), as on the paper's rigs.
* :class:`Forced`: a prescribed motion (a :class:`vlm.Motion`), no states.

Free-to-roll kinematics (docs/flightsim.md section 5).  The sting lies along x_B at the
sting angle sigma0 to the wind.  The body's orientation is C_b_from_w = R1(psi0) R2(sigma0) at
rest; rolling by phi_r about x_B, the last axis of the aerodynamic Euler sequence, gives
C_b_from_w = R1(phi_r) R1(psi0) R2(sigma0) = R1(psi0 + phi_r) R2(sigma0).  So on this rig
sigma = sigma0 and the coning angle phi = 0 stay fixed and the aerodynamic roll angle is
psi = psi0 + phi_r, with p = psi_dot and q = r = 0: the paper's roll oscillations are its
motions.  (A rig that rolls about the wind axis instead would change phi, not psi.)  The
axis runs along the root chord, so the rolling moment about it is Cl about any point of the
chord; the roll inertia is Ixx about the axis (parallel-axis term when the centre of mass is
off it).

Free-to-pitch: about y_B through a pivot on the root chord; at psi0 = 0 it gives sigma =
sigma0 + theta, q = sigma_dot.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

import vlm
from vlm import _checks
from vlm.kinematics import body_rates, body_velocity

from . import rigid_body
from .aircraft import Aircraft, transfer_sym
from .rigid_body import cross


def _angle(name, value, limit=math.pi / 2):
    value = _checks.real(name, value, what=" (an angle in radians)")
    if abs(value) >= limit:
        raise ValueError(f"{name} = {value!r} must lie within +-{limit:.4g} rad (degrees given? use numpy.radians)")
    return float(value)


class Rig:
    """Interface of the rigs (module docstring).

    Attributes
    ----------
    aircraft : Aircraft
    state_names, state_units : tuple of str
        The rig's states, in state-vector order.
    reference_speed : float
        Airspeed that sets the time scale (chords travelled are ``U t / c``), m/s.
    """

    aircraft: Aircraft
    state_names: tuple = ()
    state_units: tuple = ()
    reference_speed: float = 1.0

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def kinematics_sym(self, x):  # pragma: no cover - interface
        """(v_cg_b, omega_b): casadi (3,) velocity of the centre of mass through the air, m/s,
        and body rates, rad/s, both in body axes."""
        raise NotImplementedError

    def derivative_sym(self, x, force_b, moment_b):  # pragma: no cover - interface
        """dx/dt (casadi) under the aerodynamic force (B, N) and moment about the centre of mass (B, N m)."""
        raise NotImplementedError

    def project_sym(self, x):
        """The state after a fixed integration step, projected onto its manifold (casadi).

        Identity, except for :class:`FreeFlight`, whose quaternion is renormalised.
        """
        return x

    def events_sym(self, x) -> dict:
        """Rig-specific terminal events: ``{name: (expression, direction, message)}``; the event
        fires when the expression crosses 0 in ``direction`` (-1: falling)."""
        return {}

    def check_state(self, x0) -> np.ndarray:
        """Validate an initial state (shape, finite); returns it as a float array."""
        x = np.asarray(x0, dtype=float).reshape(-1)
        if x.shape != (self.n_states,) or not np.all(np.isfinite(x)):
            raise ValueError(f"initial state must be {self.n_states} finite numbers {self.state_names}, got {x0!r}")
        return x


class FreeFlight(Rig):
    """Free flight: the 13-state rigid body of :mod:`flightsim.rigid_body` with gravity.

    Parameters
    ----------
    aircraft : Aircraft
    gravity : float
        m/s^2, along +z_e (flat earth).
    ground : float or None
        Altitude of the ground, m (terminal event when -z_e falls through it); None: no ground.
    """

    state_names = rigid_body.STATE_NAMES
    state_units = rigid_body.STATE_UNITS

    def __init__(self, aircraft: Aircraft, gravity: float = rigid_body.STANDARD_GRAVITY, ground: float | None = 0.0):
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        gravity = _checks.real("gravity", gravity, 0.0, what=" of m/s^2")
        if ground is not None and not (isinstance(ground, (int, float)) and math.isfinite(ground)):
            raise ValueError(f"ground must be an altitude in m or None, got {ground!r}")
        self.aircraft = aircraft
        self.gravity = float(gravity)
        self.ground = None if ground is None else float(ground)
        self.reference_speed = 1.0

    def kinematics_sym(self, x):
        return x[rigid_body.VELOCITY], x[rigid_body.RATES]

    def derivative_sym(self, x, force_b, moment_b):
        ac = self.aircraft
        return rigid_body.derivative_sym(x, force_b, moment_b, ac.mass, ac.inertia, self.gravity)

    def project_sym(self, x):
        q = x[rigid_body.QUATERNION]
        return ca.vertcat(x[: rigid_body.QUATERNION.start], q / ca.sqrt(ca.sumsqr(q)), x[rigid_body.RATES])

    def events_sym(self, x):
        if self.ground is None:
            return {}
        return {"ground": (-x[2] - self.ground, -1, f"ground contact (altitude {self.ground:g} m)")}

    def check_state(self, x0):
        x = super().check_state(x0)
        n = np.linalg.norm(x[rigid_body.QUATERNION])
        if not abs(n - 1.0) < 1e-6:
            raise ValueError(f"the initial quaternion (q0..q3) must be unit, its norm is {n!r}")
        return x

    @staticmethod
    def initial_state(
        speed, sigma=0.0, psi=0.0, *, euler=(0.0, 0.0, 0.0), omega_b=(0.0, 0.0, 0.0), position_e=(0.0, 0.0, -100.0)
    ) -> np.ndarray:
        """A state vector: centre-of-mass velocity from airspeed and aerodynamic angles.

        Parameters
        ----------
        speed : float
            Airspeed of the centre of mass, m/s.
        sigma, psi : float
            Resultant angle of attack and aerodynamic roll of the centre of mass's velocity,
            rad (v_b = U (cos sigma, sin sigma sin psi, sin sigma cos psi)).
        euler : 3 floats
            Attitude as 3-2-1 Euler angles (roll, pitch, yaw), rad.
        omega_b : 3 floats
            Body rates, rad/s.
        position_e : 3 floats
            Position in earth axes (north, east, down), m; default 100 m up.
        """
        x = np.zeros(13)
        x[rigid_body.POSITION] = position_e
        x[rigid_body.VELOCITY] = body_velocity(float(speed), float(sigma), float(psi))
        x[rigid_body.QUATERNION] = rigid_body.quaternion_from_euler(*euler)
        x[rigid_body.RATES] = omega_b
        return x


_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0])}


def _rotation_sym(axis, angle):
    """Passive rotation about the body x or y axis (casadi 3 x 3): R1 or R2 of vlm.kinematics."""
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == "x":
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, s), ca.horzcat(0, -s, c))
    return ca.vertcat(ca.horzcat(c, 0, -s), ca.horzcat(0, 1, 0), ca.horzcat(s, 0, c))


class OneAxisRig(Rig):
    """A wind-tunnel rig with one rotational degree of freedom about a body axis.

    Parameters
    ----------
    aircraft : Aircraft
    axis : {"x", "y"}
        Body axis of rotation: "x" free-to-roll (the sting), "y" free-to-pitch.
    sigma0, psi0 : float
        Orientation at angle 0: C_b_from_w = R1(psi0) R2(sigma0), rad.
    speed : float
        Tunnel airspeed U, m/s.
    pivot : float or None
        The axis passes through the root-chord point at ``pivot`` (x / c aft of the apex);
        None: the centre of mass's x (for "x" any point of the chord gives the same axis).
    inertia : float or None
        Moment of inertia about the axis, kg m^2; None: n . I n + m d_perp^2 from the aircraft.
    damping : float
        Viscous bearing damping, N m s / rad (>= 0).

    States: ``(angle, rate)``: named ``phi_r, p`` (roll) or ``theta_r, q`` (pitch), rad and
    rad/s.  The axis is fixed in the tunnel; its points move through the air at
    C_b_from_w (U, 0, 0).
    """

    def __init__(
        self,
        aircraft: Aircraft,
        axis: str,
        sigma0: float,
        speed: float,
        psi0: float = 0.0,
        *,
        pivot: float | None = None,
        inertia: float | None = None,
        damping: float = 0.0,
    ):
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        if axis not in _AXES:
            raise ValueError(f"axis must be 'x' (free-to-roll) or 'y' (free-to-pitch), got {axis!r}")
        self.aircraft = aircraft
        self.axis = axis
        self.sigma0 = _angle("sigma0", sigma0)
        self.psi0 = _angle("psi0", psi0, math.pi + 1e-12)
        self.speed = self.reference_speed = _checks.positive("speed", speed, " of m/s")
        self.pivot = aircraft.cg if pivot is None else float(pivot)
        if not math.isfinite(self.pivot):
            raise ValueError(f"pivot must be a finite x / c aft of the apex, got {pivot!r}")
        self.n_b = _AXES[axis]
        # centre of mass -> pivot (the pivot on the root chord, z = 0)
        self.r_cg_to_pivot_b = aircraft.r_cg_to_point_b(self.pivot)
        d = self.r_cg_to_pivot_b
        if inertia is None:
            inertia = float(self.n_b @ aircraft.inertia @ self.n_b + aircraft.mass * (d @ d - (d @ self.n_b) ** 2))
        self.inertia = _checks.positive("inertia", inertia, " of kg m^2")
        self.damping = _checks.real("damping", damping, 0.0, what=" of N m s/rad")
        self.v0_b = body_velocity(self.speed, self.sigma0, self.psi0)
        self.state_names = ("phi_r", "p") if axis == "x" else ("theta_r", "q")
        self.state_units = ("rad", "rad/s")

    def kinematics_sym(self, x):
        omega_b = ca.DM(self.n_b) * x[1]
        v_pivot_b = _rotation_sym(self.axis, x[0]) @ ca.DM(self.v0_b)
        v_cg_b = v_pivot_b - cross(omega_b, ca.DM(self.r_cg_to_pivot_b))
        return v_cg_b, omega_b

    def derivative_sym(self, x, force_b, moment_b):
        m_pivot = transfer_sym(force_b, moment_b, ca.DM(-self.r_cg_to_pivot_b))
        moment_axis = ca.dot(ca.DM(self.n_b), m_pivot) - self.damping * x[1]
        return ca.vertcat(x[1], moment_axis / self.inertia)

    def initial_state(self, angle: float = 0.0, rate: float = 0.0) -> np.ndarray:
        """``(angle, rate)`` as a state vector (rad, rad/s)."""
        return np.array([float(angle), float(rate)])

    def __repr__(self):
        kind = "free-to-roll" if self.axis == "x" else "free-to-pitch"
        return (
            f"OneAxisRig({kind}, sigma0 = {math.degrees(self.sigma0):.4g} deg, psi0 = "
            f"{math.degrees(self.psi0):.4g} deg, U = {self.speed:g} m/s, I = {self.inertia:.4g} kg m^2)"
        )


def free_to_roll(aircraft: Aircraft, sigma: float, speed: float, psi0: float = 0.0, **kwargs) -> OneAxisRig:
    """The wing-rock rig: ``aircraft`` free to roll about x_B at the sting angle ``sigma`` (rad)
    in a tunnel flow of ``speed`` (m/s), the sting rolled by ``psi0`` (rad); ``kwargs`` as
    :class:`OneAxisRig` (``damping``, ``inertia``, ...; module docstring)."""
    return OneAxisRig(aircraft, "x", sigma, speed, psi0, **kwargs)


def free_to_pitch(aircraft: Aircraft, sigma0: float, speed: float, psi0: float = 0.0, **kwargs) -> OneAxisRig:
    """``aircraft`` free to pitch about y_B through ``pivot`` (default: the centre of mass's x)
    at the sting angle ``sigma0`` (rad) in a tunnel flow of ``speed`` (m/s), the sting rolled
    by ``psi0`` (rad); ``kwargs`` as :class:`OneAxisRig`."""
    return OneAxisRig(aircraft, "y", sigma0, speed, psi0, **kwargs)


class Forced(Rig):
    """Forced (prescribed) motion: the reference point of the aero block flies ``motion``.

    Parameters
    ----------
    aircraft : Aircraft
    motion : vlm.Motion
        Aerodynamic angles and rates against time (vlm.Steady, vlm.Coning, ...).
    speed : float
        Speed U of the straight flight of the point, m/s.
    point : float or None
        The root-chord point (x / c aft of the apex) whose velocity is U along x_W, as in
        :func:`vlm.simulate`; None: the aero block's moment reference point.

    No states: the motion is known.  The kinematics are those of :func:`vlm.simulate`:
    v = body_velocity(U, sigma, psi), omega_b = body_rates(sigma, psi, rates).
    """

    state_names = ()
    state_units = ()

    def __init__(self, aircraft: Aircraft, motion: vlm.Motion, speed: float, point: float | None = None):
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        if not isinstance(motion, vlm.Motion):
            raise TypeError(f"motion must be a vlm.Motion (vlm.Steady, vlm.Coning, ...), got {type(motion).__name__}")
        self.aircraft = aircraft
        self.motion = motion
        self.speed = self.reference_speed = _checks.positive("speed", speed, " of m/s")
        self.point = None if point is None else float(point)

    def kinematics(self, t, moment_reference: float):
        """(v_cg_b, omega_b) at time ``t`` (s) for a block whose reference is ``moment_reference``."""
        st = self.motion.state(float(t))
        v_point = body_velocity(self.speed, st.sigma, st.psi)
        omega_b = body_rates(st.sigma, st.psi, st.sigma_dot, st.psi_dot, st.phi_dot)
        point = moment_reference if self.point is None else self.point
        r = self.aircraft.r_cg_to_point_b(point)
        if not np.any(r):
            return v_point, omega_b
        return v_point - np.cross(omega_b, r), omega_b

    def kinematics_sym(self, x):  # pragma: no cover - no states
        raise TypeError("a forced motion has no states: simulate() evaluates it along time")

    def derivative_sym(self, x, force_b, moment_b):  # pragma: no cover - no states
        raise TypeError("a forced motion has no states: simulate() evaluates it along time")
