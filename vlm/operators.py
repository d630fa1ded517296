"""The bound lattice's constant operators and the separation line's fixed data.

The wing is rigid, so in body axes the bound lattice and everything built on it stay
constant through a run: the influence matrix, the velocity the bound rings induce at the
load points, and which separation-line nodes shed how.  :func:`bound_operators` and
:func:`separation_line` build them once per solver.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse

from . import kernels
from .geometry import LEADING
from .lattice import Lattice
from .wake import separation_node_incidence


@dataclass(frozen=True, eq=False)
class BoundOperators:
    """Constant operators of the bound lattice (body axes, per unit ring circulation).

    Attributes
    ----------
    seg_a, seg_b : (M, 3) ends of every bound segment, m: the ``n_load`` load-carrying ones
        first, then (lagged Kutta condition) the shedding edges, which stay bound and carry
        what the step sheds.
    n_load : number of load-carrying segments.
    incidence : (M, n_rings) sparse segment-to-ring incidence (a segment's net circulation).
    mid, vec : (n_load, 3) midpoints and vectors b - a of the load-carrying segments, m.
    col_and_mid : (n_rings + n_load, 3) collocation points, then the load points.
    influence : (n_rings, n_rings) normal velocity at the collocation points per unit ring
        circulation (singular law).
    mid_from_rings : (n_load, 3, n_rings) velocity at the load points per unit ring circulation.
    lu : LU factors of ``influence`` (lagged condition: the wake is known before the solve),
        else None.
    edge_normal : (n_rings, n_sep) normal velocity at the collocation points per unit
        circulation of the shedding edges (lagged), else None.
    mid_from_edge : (n_load, 3, n_sep) velocity at the load points per unit circulation of
        the shedding edges (lagged), else None.
    """

    seg_a: np.ndarray
    seg_b: np.ndarray
    n_load: int
    incidence: scipy.sparse.csr_matrix
    mid: np.ndarray
    vec: np.ndarray
    col_and_mid: np.ndarray
    influence: np.ndarray
    mid_from_rings: np.ndarray
    lu: tuple | None
    edge_normal: np.ndarray | None
    mid_from_edge: np.ndarray | None


def bound_operators(lat: Lattice, lagged: bool) -> BoundOperators:
    """The operators of lattice ``lat``; ``lagged``: the Kutta condition of that name
    (``NumericalScheme.kutta``), whose shedding edges count among the bound segments."""
    seg_nodes, incidence = lat.seg_nodes, lat.seg_incidence
    nl = seg_nodes.shape[0]
    if lagged:
        sep_pairs = np.stack([lat.sep_nodes[lat.sep_a], lat.sep_nodes[lat.sep_b]], axis=1)
        sep_inc = np.zeros((sep_pairs.shape[0], lat.n_rings))
        sep_inc[np.arange(sep_pairs.shape[0]), lat.sep_parent] = 1.0
        seg_nodes = np.concatenate([seg_nodes, sep_pairs])
        incidence = np.concatenate([incidence, sep_inc])
    incidence = scipy.sparse.csr_matrix(incidence)  # each segment borders at most two rings
    sa = np.ascontiguousarray(lat.nodes[seg_nodes[:, 0]])
    sb = np.ascontiguousarray(lat.nodes[seg_nodes[:, 1]])
    mid = np.ascontiguousarray(0.5 * (sa + sb)[:nl])
    infl_seg = kernels.normal_influence(lat.collocation, lat.normals, sa, sb, 0.0)
    influence = (incidence.T @ infl_seg.T).T
    # Velocity at load-carrying segment midpoints per unit ring circulation (self-induction is zero).
    unit = kernels.unit_velocities(mid, sa, sb, 0.0)
    by_segment = unit.transpose(1, 0, 2).reshape(unit.shape[1], -1)  # (segments, P * 3)
    mid_from_rings = np.ascontiguousarray((incidence.T @ by_segment).T).reshape(unit.shape[0], 3, -1)
    lu = edge_normal = mid_from_edge = None
    if lagged:
        # The newest wake ring's edge segment coincides with the bound edge segment: it is
        # evaluated with the bound (core-free) law, as part of the edge's net circulation.
        lu = scipy.linalg.lu_factor(influence)
        edge_normal = infl_seg[:, nl:]
        mid_from_edge = np.ascontiguousarray(unit[:, nl:, :].transpose(0, 2, 1))
    return BoundOperators(
        seg_a=sa,
        seg_b=sb,
        n_load=nl,
        incidence=incidence,
        mid=mid,
        vec=(sb - sa)[:nl],
        col_and_mid=np.ascontiguousarray(np.concatenate([lat.collocation, mid])),
        influence=influence,
        mid_from_rings=mid_from_rings,
        lu=lu,
        edge_normal=edge_normal,
        mid_from_edge=mid_from_edge,
    )


@dataclass(frozen=True, eq=False)
class SeparationLine:
    """Fixed data of the separation line (its n_q nodes, n_sep segments).

    Attributes
    ----------
    nodes : (n_q, 3) node positions, body axes, m (node row 0 of the wake).
    node_incidence : (n_sep, n_q) ring circulations to those of the streamwise segments
        leaving the nodes (:func:`vlm.wake.separation_node_incidence`).
    leading : indices of the nodes on a leading edge (launched along the local flow).
    ansari : indices of the other nodes (trailing and side edges: Ansari's rule).
    outward : (n_q, 3) unit outward in-plane normal of the line at each node.
    """

    nodes: np.ndarray
    node_incidence: np.ndarray
    leading: np.ndarray
    ansari: np.ndarray
    outward: np.ndarray


def separation_line(lat: Lattice) -> SeparationLine:
    """The separation line of lattice ``lat``."""
    le = np.zeros(lat.sep_nodes.size, dtype=bool)
    is_le = lat.sep_kind == LEADING
    le[lat.sep_a[is_le]] = le[lat.sep_b[is_le]] = True
    # Outward in-plane normal at each node (loops run counter-clockwise about +z, so the
    # outward normal of an edge d is d x z).
    d = lat.nodes[lat.sep_nodes[lat.sep_b]] - lat.nodes[lat.sep_nodes[lat.sep_a]]
    out_seg = np.cross(d, [0.0, 0.0, 1.0])
    out_seg /= np.linalg.norm(out_seg, axis=1)[:, None]
    outward = np.zeros((lat.sep_nodes.size, 3))
    np.add.at(outward, lat.sep_a, out_seg)
    np.add.at(outward, lat.sep_b, out_seg)
    return SeparationLine(
        nodes=lat.nodes[lat.sep_nodes],
        node_incidence=separation_node_incidence(lat.sep_a, lat.sep_b, lat.sep_nodes.size),
        leading=np.nonzero(le)[0],
        ansari=np.nonzero(~le)[0],
        outward=outward / np.linalg.norm(outward, axis=1)[:, None],
    )
