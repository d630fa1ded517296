"""The 6-DOF equations of a rigid aircraft over a flat, non-rotating earth, in still air.

Frames (docs/conventions.md; docs/flightsim.md section 2)
--------------------------------------------------------
E (earth axes, inertial): x north, y east, z down; origin on the ground.
B (body axes): x forward along the root chord, y to starboard, z down.  In this module the
origin of B is the **centre of mass** (the aerodynamic blocks transfer their loads to it).

State (:data:`STATES`, declared once, here, beside the equations)
-----------------------------------------------------------------
    x_e, y_e, z_e   position of the centre of mass in E, m (altitude is -z_e)
    u, v, w         velocity of the centre of mass in B, m/s (still air: also the airspeed)
    q0, q1, q2, q3  attitude quaternion (q0 scalar), unit; it gives C_b_from_e
    p, q, r         body angular velocity omega_b in B, rad/s (inertial)

Equations (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., sec. 1.7-1.8)
-----------------------------------------------------------------------------------------------
    d r_e / dt     = C_b_from_e^T v_b
    d v_b / dt     = F_b / m + C_b_from_e g_e - omega_b x v_b,      g_e = (0, 0, g)
    d quat / dt    = 1/2 Omega(omega_b) quat + k (1 - |quat|^2) quat
    d omega_b / dt = I^-1 (M_b - omega_b x I omega_b)

F_b is the external force other than gravity and M_b the moment about the centre of mass,
both in B; I the inertia tensor about the centre of mass in B (full, products included).
The last term of the quaternion equation (gain k, :data:`QUATERNION_GAIN`) pulls the norm
back to 1 (Baumgarte stabilisation); it vanishes on the unit sphere, so it changes neither
the motion nor a linearisation there, and the DCM is built from the normalised quaternion.

Every expression is built once from casadi primitives (SX or MX); numbers go through the same
:class:`casadi.Function` (``flightsim._casadi.Numeric``).  The small numeric helpers at the
end (Euler angles, quaternions) are for setting up states and reading results.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

#: Standard gravity, m/s^2 (flat earth).
STANDARD_GRAVITY = 9.80665
#: Gain k of the quaternion norm stabilisation, 1/s.
QUATERNION_GAIN = 1.0

#: The 13 states: (name, unit, description), in state-vector order.
STATES = (
    ("x_e", "m", "north position of the centre of mass"),
    ("y_e", "m", "east position of the centre of mass"),
    ("z_e", "m", "down position of the centre of mass (altitude = -z_e)"),
    ("u", "m/s", "velocity of the centre of mass along x_B"),
    ("v", "m/s", "velocity of the centre of mass along y_B"),
    ("w", "m/s", "velocity of the centre of mass along z_B"),
    ("q0", "1", "attitude quaternion, scalar part"),
    ("q1", "1", "attitude quaternion, x part"),
    ("q2", "1", "attitude quaternion, y part"),
    ("q3", "1", "attitude quaternion, z part"),
    ("p", "rad/s", "roll rate, about x_B"),
    ("q", "rad/s", "pitch rate, about y_B"),
    ("r", "rad/s", "yaw rate, about z_B"),
)
STATE_NAMES = tuple(s[0] for s in STATES)
STATE_UNITS = tuple(s[1] for s in STATES)
#: Slices of the state vector.
POSITION, VELOCITY, QUATERNION, RATES = slice(0, 3), slice(3, 6), slice(6, 10), slice(10, 13)


# ---------------------------------------------------------------------------- one definition
def _dcm_entries(q0, q1, q2, q3):
    """Entries of C_b_from_e (rows) of a unit quaternion: arithmetic only (numpy or casadi)."""
    return (
        (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)),
        (2 * (q1 * q2 - q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 + q0 * q1)),
        (2 * (q1 * q3 + q0 * q2), 2 * (q2 * q3 - q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3),
    )


def _quaternion_rate_entries(q0, q1, q2, q3, p, q, r):
    """1/2 Omega(omega) quat: arithmetic only (Stevens, Lewis & Johnson eq. 1.8-15)."""
    return (
        0.5 * (-p * q1 - q * q2 - r * q3),
        0.5 * (p * q0 + r * q2 - q * q3),
        0.5 * (q * q0 - r * q1 + p * q3),
        0.5 * (r * q0 + q * q1 - p * q2),
    )


def cross(a, b):
    """a x b of two casadi 3-vectors."""
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def C_b_from_e_sym(quat):
    """C_b_from_e (3 x 3 casadi matrix) of a quaternion, normalised first."""
    n = ca.sqrt(ca.sumsqr(quat))
    rows = _dcm_entries(quat[0] / n, quat[1] / n, quat[2] / n, quat[3] / n)
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])


def derivative_sym(x, force_b, moment_b, mass, inertia_b, gravity=STANDARD_GRAVITY):
    """d x / dt of the 13-state rigid body (casadi expression).

    Parameters
    ----------
    x : casadi (13,) state, :data:`STATES`.
    force_b : casadi (3,) external force on the body other than gravity, B, N.
    moment_b : casadi (3,) external moment about the centre of mass, B, N m.
    mass : float, kg.
    inertia_b : (3, 3) array, inertia tensor about the centre of mass in B, kg m^2.
    gravity : float, m/s^2 (along +z_e).
    """
    inertia_b = np.asarray(inertia_b, dtype=float)
    inv = np.linalg.inv(inertia_b)
    v_b, quat, omega_b = x[VELOCITY], x[QUATERNION], x[RATES]
    C = C_b_from_e_sym(quat)
    r_dot = C.T @ v_b
    v_dot = force_b / mass + C[:, 2] * gravity - cross(omega_b, v_b)
    norm2 = ca.sumsqr(quat)
    q_dot = ca.vertcat(*_quaternion_rate_entries(*[quat[i] for i in range(4)], *[omega_b[i] for i in range(3)]))
    q_dot = q_dot + QUATERNION_GAIN * (1 - norm2) * quat
    h_b = ca.DM(inertia_b) @ omega_b
    w_dot = ca.DM(inv) @ (moment_b - cross(omega_b, h_b))
    return ca.vertcat(r_dot, v_dot, q_dot, w_dot)


# ---------------------------------------------------------------------------- numeric helpers
def C_b_from_e(quat) -> np.ndarray:
    """C_b_from_e of quaternions ``quat`` (..., 4), normalised first: shape (..., 3, 3)."""
    quat = np.asarray(quat, dtype=float)
    quat = quat / np.linalg.norm(quat, axis=-1, keepdims=True)
    rows = _dcm_entries(*np.moveaxis(quat, -1, 0))
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def quaternion_rate(quat, omega_b) -> np.ndarray:
    """1/2 Omega(omega_b) quat without stabilisation: (..., 4), for checks."""
    quat, omega_b = np.asarray(quat, dtype=float), np.asarray(omega_b, dtype=float)
    return np.stack(_quaternion_rate_entries(*np.moveaxis(quat, -1, 0), *np.moveaxis(omega_b, -1, 0)), axis=-1)


def euler_quaternion_entries(roll, pitch, yaw, cos=np.cos, sin=np.sin):
    """The four entries (q0, q1, q2, q3) of :func:`quaternion_from_euler`, arithmetic only:
    numpy arrays with the default ``cos``/``sin``, casadi expressions with ``ca.cos``/``ca.sin``."""
    cr, sr, cp, sp = cos(0.5 * roll), sin(0.5 * roll), cos(0.5 * pitch), sin(0.5 * pitch)
    cy, sy = cos(0.5 * yaw), sin(0.5 * yaw)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quaternion_from_euler(roll, pitch, yaw) -> np.ndarray:
    """Unit quaternion of the 3-2-1 Euler angles (rad): C_b_from_e = R1(roll) R2(pitch) R3(yaw).

    ``roll`` phi about x_B, ``pitch`` theta about the intermediate y, ``yaw`` psi about z_E
    (the classical aircraft angles; not the aerodynamic phi, sigma, psi of the wind frame).
    Scalars or arrays that broadcast; returns (..., 4).
    """
    roll, pitch, yaw = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (roll, pitch, yaw)))
    return np.stack(euler_quaternion_entries(roll, pitch, yaw), axis=-1)


def euler_from_quaternion(quat):
    """3-2-1 Euler angles (roll, pitch, yaw), rad, of quaternions (..., 4)."""
    C = C_b_from_e(quat)
    roll = np.arctan2(C[..., 1, 2], C[..., 2, 2])
    pitch = -np.arcsin(np.clip(C[..., 0, 2], -1.0, 1.0))
    yaw = np.arctan2(C[..., 0, 1], C[..., 0, 0])
    return roll, pitch, yaw


def quaternion_from_dcm(C_b_from_e) -> np.ndarray:
    """Unit quaternion (q0 >= 0) of a direction-cosine matrix C_b_from_e (3, 3).

    Shepperd's method: the largest of the four squared components is taken first, so the
    result is accurate for every rotation.
    """
    C = np.asarray(C_b_from_e, dtype=float)
    tr = np.trace(C)
    squares = np.array([1 + tr, 1 + 2 * C[0, 0] - tr, 1 + 2 * C[1, 1] - tr, 1 + 2 * C[2, 2] - tr])
    i = int(np.argmax(squares))
    q = np.empty(4)
    q[i] = 0.5 * np.sqrt(squares[i])
    f = 0.25 / q[i]
    # off-diagonal relations of the passive DCM of _dcm_entries
    if i == 0:
        q[1], q[2], q[3] = f * (C[1, 2] - C[2, 1]), f * (C[2, 0] - C[0, 2]), f * (C[0, 1] - C[1, 0])
    elif i == 1:
        q[0], q[2], q[3] = f * (C[1, 2] - C[2, 1]), f * (C[0, 1] + C[1, 0]), f * (C[0, 2] + C[2, 0])
    elif i == 2:
        q[0], q[1], q[3] = f * (C[2, 0] - C[0, 2]), f * (C[0, 1] + C[1, 0]), f * (C[1, 2] + C[2, 1])
    else:
        q[0], q[1], q[2] = f * (C[0, 1] - C[1, 0]), f * (C[0, 2] + C[2, 0]), f * (C[1, 2] + C[2, 1])
    return q if q[0] >= 0 else -q
