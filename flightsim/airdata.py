"""Air data: the inputs of the Eq. (1) model from the body's motion, in one function.

This module is the **one definition** of how a 6-DOF state is mapped to the Tobak-Schiff
model's inputs (sigma, psi and the three rates sigma_dot, psi_dot, phi_dot).  The table block
(:class:`flightsim.TableAero`), the coupled block's outputs, the trajectories, and later the
casadi trim and the JSBSim export all call :func:`eq1_inputs_sym`.  docs/flightsim.md
section 4 gives the reasoning; in short:

* **Angles.**  sigma and psi are those of the velocity ``v_ref_b`` of the tables' moment
  reference point through the air, in body axes (docs/conventions.md section 3)::

      sigma = atan2(sqrt(v^2 + w^2), u),   psi = atan2(v, w),   U = |v_ref_b|.

  With ``signed=True`` (tables whose sigma grid reaches below 0), psi is folded into
  [-pi/2, pi/2] and sigma carries the sign of w: (sigma, psi) and (-sigma, psi -+ pi) are the
  same orientation.

* **Rates: the inertial body rates, decomposed as in a rectilinear motion.**  The three
  rates are the solution of the kinematic relations of docs/conventions.md section 4 for
  the body's angular velocity omega_b relative to the (still) air, i.e. the inertial rates::

      sigma_dot = q cos psi - r sin psi
      phi_dot   = (q sin psi + r cos psi) / sin sigma
      psi_dot   = p - phi_dot cos sigma

  made dimensionless with b / 2U.  On a rectilinear path they are exactly the rates of the
  aerodynamic angles (the paper's definition).  On a curved path they are the rates of the
  rectilinear motion that has the same instantaneous sigma, psi and angular velocity, which
  is what the flow around a rigid body responds to (its velocity and rotation relative to the
  air); the curvature of the path is not a rate the model knows.  The rates of the velocity
  direction are *not* subtracted: that would need dv_b/dt, hence the aerodynamic force
  itself (an algebraic loop in the right-hand side and in trim), and it would remove all
  rotary damping from a steady turn or pull-up.  The vortex-lattice method takes the same
  (v_b, omega_b), so the table and coupled blocks see the same motion.

* **sigma -> 0.**  phi_dot is undefined at sigma = 0 (the coning axis and x_B coincide, and
  psi itself is undefined).  Below ``sigma_floor`` the divisor sin sigma is held at
  sin(sigma_floor) (signed: with the sign of sin sigma), so phi_dot stays finite and
  continuous; psi_dot = p - phi_dot cos sigma keeps p exact.  The decomposition is then no
  longer exact (q sin psi + r cos psi is not reproduced).  Tables that start above
  ``sigma_floor`` (the paper's 20-30 deg) never reach it: the block leaves the table range
  first, and the integrators stop there with a message.

Frames: body axes B (x forward, y starboard, z down).  Angles rad, rates dimensionless.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

#: The model's inputs, in aero.model.INPUTS order, and the airspeed: the air-data vector.
AIRDATA = ("sigma", "psi", "sigma_dot", "psi_dot", "phi_dot", "airspeed")
AIRDATA_UNITS = ("rad", "rad", "rate b/2U", "rate b/2U", "rate b/2U", "m/s")
#: Default sigma_floor, rad (0.5 deg).
SIGMA_FLOOR = np.radians(0.5)


def eq1_inputs_sym(v_ref_b, omega_b, span, sigma_floor=SIGMA_FLOOR, signed=False):
    """The Eq. (1) inputs and the airspeed from the motion (casadi expressions; the definition).

    Parameters
    ----------
    v_ref_b : casadi (3,)
        Velocity of the moment reference point through the air, body axes, m/s (non-zero).
    omega_b : casadi (3,)
        Body angular velocity (p, q, r) relative to the air (inertial, still air), rad/s.
    span : float
        Reference span b, m (the rates are made dimensionless with b / 2U).
    sigma_floor : float
        Smallest |sigma| (rad) at which sin sigma divides; see the module docstring.
    signed : bool
        Fold psi into [-pi/2, pi/2] with a signed sigma (tables with sigma < 0).

    Returns
    -------
    list of 6 casadi scalars
        sigma (rad), psi (rad), sigma_dot, psi_dot, phi_dot (rate b / 2U), airspeed U (m/s),
        the order of :data:`AIRDATA`.
    """
    u, v, w = v_ref_b[0], v_ref_b[1], v_ref_b[2]
    p, q, r = omega_b[0], omega_b[1], omega_b[2]
    speed = ca.sqrt(u * u + v * v + w * w)
    cross_flow = ca.sqrt(v * v + w * w)
    if signed:
        s = ca.if_else(w >= 0, 1.0, -1.0)
        sigma = ca.atan2(s * cross_flow, u)
        psi = ca.atan2(s * v, s * w)
    else:
        sigma = ca.atan2(cross_flow, u)
        psi = ca.atan2(v, w)
    ss, cs = ca.sin(sigma), ca.cos(sigma)
    sp, cp = ca.sin(psi), ca.cos(psi)
    floor = float(np.sin(sigma_floor))
    if signed:
        divisor = ca.if_else(ss >= 0, ca.fmax(ss, floor), ca.fmin(ss, -floor))
    else:
        divisor = ca.fmax(ss, floor)
    sigma_dot = q * cp - r * sp
    phi_dot = (q * sp + r * cp) / divisor
    psi_dot = p - phi_dot * cs
    scale = span / (2 * speed)
    return [sigma, psi, sigma_dot * scale, psi_dot * scale, phi_dot * scale, speed]


def airdata_function(span, sigma_floor=SIGMA_FLOOR, signed=False) -> ca.Function:
    """:func:`eq1_inputs_sym` as a casadi Function ``(v_ref_b[3], omega_b[3]) -> airdata[6]``."""
    v = ca.SX.sym("v_ref_b", 3)
    w = ca.SX.sym("omega_b", 3)
    return ca.Function(
        "airdata",
        [v, w],
        [ca.vertcat(*eq1_inputs_sym(v, w, span, sigma_floor, signed))],
        ["v_ref_b", "omega_b"],
        ["airdata"],
    )


def airdata(v_ref_b, omega_b, span, sigma_floor=SIGMA_FLOOR, signed=False) -> dict:
    """Numeric :func:`eq1_inputs_sym` over many points.

    Parameters
    ----------
    v_ref_b, omega_b : array_like, shape (n, 3) or (3,)
        Velocity of the reference point (m/s) and body rates (rad/s), body axes.
    span : float
        b, m.
    sigma_floor, signed
        As in :func:`eq1_inputs_sym`.

    Returns
    -------
    dict of str -> ndarray (n,) (or floats for (3,) inputs), keys :data:`AIRDATA`.
    """
    v = np.atleast_2d(np.asarray(v_ref_b, dtype=float))
    w = np.atleast_2d(np.asarray(omega_b, dtype=float))
    v, w = np.broadcast_arrays(v, w)
    f = airdata_function(span, sigma_floor, signed)
    out = np.asarray(f.map(v.shape[0])(v.T, w.T))
    if np.ndim(v_ref_b) == 1 and np.ndim(omega_b) == 1:
        return {k: float(out[i, 0]) for i, k in enumerate(AIRDATA)}
    return {k: out[i].copy() for i, k in enumerate(AIRDATA)}
