"""Aerodynamic angles, frames and body kinematics (the conventions of docs/conventions.md).

Frames
------
B (body axes): x forward along the root chord, y to starboard, z down; origin at the moment
reference point.  W (wind frame): x along the flight velocity.  The body's orientation relative
to W is the aerodynamic Euler sequence phi (coning angle) about x_W, sigma (resultant angle of
attack) about the new y, psi (aerodynamic roll) about x_B, so that, with passive rotation
matrices, ``C_b_from_w = R1(psi) @ R2(sigma) @ R1(phi)``.

All angles in radians, rates in rad/s.  Every function accepts scalars or numpy arrays
(broadcast elementwise) and does no validation: callers validate at the public boundary.
"""

from __future__ import annotations

import numpy as np


def R1(angle):
    """Passive rotation about x by ``angle`` (rad): components in the rotated frame."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def R2(angle):
    """Passive rotation about y by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def R3(angle):
    """Passive rotation about z by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def C_b_from_w(phi, sigma, psi):
    """Direction-cosine matrix taking wind-frame components to body-axis components.

    ``v_b = C_b_from_w(phi, sigma, psi) @ v_w``; the sequence is phi about x_W, sigma about
    the intermediate y, psi about x_B.
    """
    return R1(psi) @ R2(sigma) @ R1(phi)


def body_velocity(speed, sigma, psi):
    """Velocity of the body through the air in body axes, m/s.

    (u, v, w) = U (cos sigma, sin sigma sin psi, sin sigma cos psi): the wind-frame velocity
    (U, 0, 0) seen in body axes.  Returns an array of shape ``np.broadcast(...).shape + (3,)``.
    """
    speed, sigma, psi = np.broadcast_arrays(speed, sigma, psi)
    ss = np.sin(sigma)
    return np.stack([speed * np.cos(sigma), speed * ss * np.sin(psi), speed * ss * np.cos(psi)], axis=-1)


def body_rates(sigma, psi, sigma_dot, psi_dot, phi_dot):
    """Body-axis angular velocity (p, q, r), rad/s, from the aerodynamic angle rates.

    p = psi_dot + phi_dot cos sigma
    q = sigma_dot cos psi + phi_dot sin sigma sin psi
    r = -sigma_dot sin psi + phi_dot sin sigma cos psi
    """
    sigma, psi, sigma_dot, psi_dot, phi_dot = np.broadcast_arrays(sigma, psi, sigma_dot, psi_dot, phi_dot)
    ss, cs = np.sin(sigma), np.cos(sigma)
    sp, cp = np.sin(psi), np.cos(psi)
    return np.stack(
        [psi_dot + phi_dot * cs, sigma_dot * cp + phi_dot * ss * sp, -sigma_dot * sp + phi_dot * ss * cp],
        axis=-1,
    )


def angle_rates(sigma, psi, p, q, r):
    """Inverse of :func:`body_rates`: (sigma_dot, psi_dot, phi_dot) from body rates.

    Singular at sigma = 0, where the coning axis and the body x axis coincide.
    """
    ss, cs = np.sin(sigma), np.cos(sigma)
    sp, cp = np.sin(psi), np.cos(psi)
    sigma_dot = q * cp - r * sp
    phi_dot = (q * sp + r * cp) / ss
    psi_dot = p - phi_dot * cs
    return sigma_dot, psi_dot, phi_dot


def aero_angles(v_b):
    """Resultant angle of attack and aerodynamic roll (sigma, psi) from body velocity ``v_b``.

    ``v_b`` has shape (..., 3) in body axes.  sigma in [0, pi], psi in (-pi, pi].
    """
    v_b = np.asarray(v_b, dtype=float)
    u, v, w = v_b[..., 0], v_b[..., 1], v_b[..., 2]
    sigma = np.arctan2(np.hypot(v, w), u)
    psi = np.arctan2(v, w)
    return sigma, psi


def alpha_beta(sigma, psi):
    """Classical angle of attack and sideslip from (sigma, psi).

    alpha = atan(tan sigma cos psi) (as atan2(w, u)), beta = asin(sin sigma sin psi).
    """
    return (
        np.arctan2(np.sin(sigma) * np.cos(psi), np.cos(sigma)),
        np.arcsin(np.sin(sigma) * np.sin(psi)),
    )
