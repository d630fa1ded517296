"""Sums of a flow symmetric about the plane y = 0, done at one half of the points.

In symmetric flight over a lattice that is its own mirror image the wake stays symmetric, so
the velocity it induces at a point's mirror image is the mirror image of the velocity at the
point (u_y reversed): summing at one half of a symmetric point set gives the other half
(``vlm.SolverOptions.mirror``).
"""

from __future__ import annotations

import numpy as np

#: Mirror image of a vector in the plane y = 0.
FLIP = np.array([1.0, -1.0, 1.0])


def mirror_map(points):
    """For a point set that is its own mirror image (y -> -y) exactly: the indices of one half
    (y >= 0), of their images, and whether each lies on the plane."""
    index = {tuple(pt): i for i, pt in enumerate(points)}
    image = np.array([index[tuple(pt * FLIP)] for pt in points])
    half = np.nonzero(np.arange(len(points)) <= image)[0]
    return half, image[half], image[half] == half


def add_mirrored(add, targets, mirror, out):
    """Add to ``out`` what ``add(targets, out)`` would in a flow symmetric about y = 0, summing
    at one half of the targets (``mirror`` from :func:`mirror_map`) and giving each image the
    mirror image of its counterpart's velocity."""
    half, image, on_plane = mirror
    induced = np.zeros((half.size, 3))
    add(np.ascontiguousarray(targets[half]), induced)
    induced[on_plane, 1] = 0.0
    out[half] += induced
    out[image[~on_plane]] += induced[~on_plane] * FLIP
