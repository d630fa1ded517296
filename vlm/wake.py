"""Geometry of a wake's node rows and segments: ring areas, where the streamwise segments
cross a crossflow plane, and the circulation-weighted centroid of each half's sheet.

A wake is stored as node rows (rows + 1, n_q, 3), row 0 on the separation line, and ring
circulations (rows, n_sep); ring s of a row spans node columns sep_a[s] and sep_b[s].
"""

from __future__ import annotations

import math

import numpy as np


def cross(a, b):
    """Row-wise cross product of (..., 3) arrays (np.cross costs more than the arithmetic here)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def separation_node_incidence(sep_a, sep_b, n_nodes):
    """(n_sep, n_nodes) matrix taking the separation segments' ring circulations to the
    circulations of the streamwise segments leaving their nodes (+1 at a, -1 at b)."""
    m = np.zeros((sep_a.size, n_nodes))
    np.add.at(m, (np.arange(sep_a.size), sep_a), 1.0)
    np.add.at(m, (np.arange(sep_a.size), sep_b), -1.0)
    return m


def streamwise_crossings(nodes, stream_gamma, plane_x):
    """Where the free sheets' streamwise segments cross the crossflow plane x = ``plane_x``.

    ``nodes``: (rows + 1, n_q, 3) wake node rows, body axes (m); the streamwise segment of
    column j between rows r and r + 1 has circulation ``stream_gamma[r, j]`` (m^2/s).
    Returns the crossing points (rows, n_q, 3), whether each segment crosses, and its
    circulation along +x_B (0 where it does not cross).
    """
    a, b = nodes[:-1], nodes[1:]
    dx = b[..., 0] - a[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (plane_x - a[..., 0]) / dx
    hit = (t >= 0.0) & (t < 1.0) & (dx != 0.0)
    p = a + np.where(hit, t, 0.0)[..., None] * (b - a)
    return p, hit, np.where(hit, stream_gamma * np.sign(dx), 0.0)


def circulation_centroids(points, gamma_x) -> dict:
    """Net circulation along +x_B and its weighted centroid (y, z) of each half (starboard
    y > 0, port y < 0) of the crossing points of :func:`streamwise_crossings`; NaN where none."""
    out = {"starboard": (math.nan, math.nan, 0.0), "port": (math.nan, math.nan, 0.0)}
    for side, sel in (("starboard", points[..., 1] > 0.0), ("port", points[..., 1] < 0.0)):
        wgt = np.where(sel, gamma_x, 0.0)
        total = float(wgt.sum())
        if total != 0.0:
            out[side] = (
                float((wgt * points[..., 1]).sum() / total),
                float((wgt * points[..., 2]).sum() / total),
                total,
            )
    return out


def ring_areas(nodes, sep_a, sep_b):
    """Vector areas (rows, n_sep, 3) of the wake rings between consecutive node rows of
    ``nodes`` (rows + 1, n_q, 3), ring s spanning node columns ``sep_a[s]`` and ``sep_b[s]``."""
    loop = (nodes[:-1, sep_b], nodes[:-1, sep_a], nodes[1:, sep_a], nodes[1:, sep_b])
    return 0.5 * sum(cross(loop[i], loop[(i + 1) % 4]) for i in range(4))
