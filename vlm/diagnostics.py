"""Diagnostics of a live solution, a base of :class:`vlm.UnsteadyVLM`: where the free sheets
cross a crossflow plane, the vortex impulse, and the spanwise loading.  Nothing in the
solution uses them.
"""

from __future__ import annotations

import math

import numpy as np

from . import _checks
from .wake import circulation_centroids, ring_areas, streamwise_crossings


class SolverDiagnostics:
    """What :class:`vlm.UnsteadyVLM` offers beyond its loads (it holds the state they read)."""

    def free_vorticity_centroid(self, x_from_apex: float) -> dict:
        """Where the free sheets' streamwise vorticity crosses a crossflow plane.

        The wake's streamwise segments (between consecutive rows of one sheet column) that
        cross the plane ``x_from_apex`` metres behind the apex (normal to the root chord) are
        cut there; their net circulation along +x_B, summed per half, and its weighted
        centroid locate the rolled-up leading-edge vortex of each side (a diagnostic of where
        the sheets sit, docs/method.md).  A plane over the wing sees only the leading- and
        side-edge sheets.

        Returns
        -------
        dict
            ``"starboard"`` (y > 0) and ``"port"`` (y < 0): ``(y, z, gamma)``, body axes, m, m
            and m^2/s (gamma the net circulation crossing the plane along +x_B; y, z NaN where
            none crosses).
        """
        x = float(x_from_apex)
        if not math.isfinite(x):
            raise ValueError(f"x_from_apex must be a finite distance behind the apex (m), got {x_from_apex!r}")
        n = self.n_rows
        if n == 0:
            return circulation_centroids(np.zeros((0, 3)), np.zeros(0))
        g = self._buf.gamma_wake[:n] @ self._sep.node_incidence  # (n, n_q): streamwise segment circulations
        plane = self.wing.moment_reference * self.wing.root_chord - x
        p, _, gx = streamwise_crossings(self._buf.wake[: n + 1], g, plane)
        return circulation_centroids(p, gx)

    def vortex_impulse(self, include_dropped: bool = True) -> np.ndarray:
        """Vortex impulse per unit density of the bound and free rings, body axes, m^4/s.

        Sum of circulation times vector area over every ring (Saffman, *Vortex Dynamics*,
        sec. 3.2).  For a body in pure translation the force on it is -rho dI/dt if every
        free element is force-free, an independent check of the pressure loads (docs/method.md,
        "Momentum check", for where the discrete wake is not force-free).  With
        ``include_dropped`` the rings dropped from the far wake (``wake_length``) count with
        the impulse they had when dropped (a frozen ring translates rigidly, so its impulse
        would have stayed constant); without it -rho dI/dt jumps by the dropped ring's impulse
        at every step once rows are dropped.  Diagnostic only: nothing in the solution uses it.
        """
        lat, b = self.lattice, self._buf
        impulse = (self.gamma[:, None] * lat.ring_area).sum(axis=0)
        m = self.n_rows
        if m:
            impulse = impulse + (b.gamma_wake[:m, :, None] * ring_areas(b.wake[: m + 1], lat.sep_a, lat.sep_b)).sum(
                axis=(0, 1)
            )
        if include_dropped:
            impulse = impulse + self._dropped_impulse
        return impulse

    def spanwise_loading(self, bins: int | None = None) -> tuple:
        """Spanwise distribution of the normal force at the last step.

        The normal force of every load-carrying segment (spread evenly over its spanwise
        extent) and every ring's unsteady term (at its centroid) is summed over ``bins`` equal
        strips of the span and divided by the strip's width: N'(y), N/m.  A point on a strip
        boundary is shared equally between its two strips, so that a symmetric flow gives a
        symmetric loading.  Returned as ``(eta, cn_c)``: the strips'
        centres eta = 2 y / b and c_n c / c_mean = N' / (q c_mean) with c_mean = S / b, whose
        mean over the strips is CN (its integral over eta in [-1, 1] is 2 CN).  Default
        ``bins``: one strip per chordwise row (finer strips alias the lattice's segments).
        """
        if bins is None:
            bins = max(1, round(self.wing.root_chord / self.wing.row_chord))
        _checks.integer("bins", bins, 1, 10_000)
        if self.step_count == 0:
            raise ValueError("spanwise_loading needs at least one step")
        f_seg, f_ring, q_area = self._last_normal_forces
        semispan = 0.5 * self.wing.span
        edges = np.linspace(-1.0, 1.0, bins + 1)
        edges = 0.5 * (edges - edges[::-1])  # exactly antisymmetric
        ya = (self._ops.mid[:, 1] - 0.5 * self._ops.vec[:, 1]) / semispan
        yb = (self._ops.mid[:, 1] + 0.5 * self._ops.vec[:, 1]) / semispan
        lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
        spread = hi - lo > 1e-12
        overlap = np.clip(
            np.minimum(hi[spread, None], edges[None, 1:]) - np.maximum(lo[spread, None], edges[None, :-1]), 0.0, None
        )
        total = (f_seg[spread, None] * overlap / (hi - lo)[spread, None]).sum(axis=0)
        points = np.concatenate([lo[~spread], self.lattice.ring_centroid[:, 1] / semispan])
        weights = np.concatenate([f_seg[~spread], f_ring])
        for shift in (-1e-9, 1e-9):  # a point on a boundary (to round-off): half to each strip
            k = np.clip(np.searchsorted(edges, points + shift, side="right") - 1, 0, bins - 1)
            total += np.bincount(k, weights=0.5 * weights, minlength=bins)
        width = 2.0 * semispan / bins
        c_mean = self.wing.area / self.wing.span
        return 0.5 * (edges[1:] + edges[:-1]), total / width / (q_area / self.wing.area * c_mean)
