"""What-if: the wake's velocity sums by a target tree with an interpolated far field.

Run from the repository root (the project installed):

    python benchmarks/bench_treecode.py              # the wake of a 20-row run (about 10 s)
    python benchmarks/bench_treecode.py --rows 40    # a 40-row wake (the run takes minutes)

The question is whether a fast summation method pays at the lattice sizes of a refinement
study.  The method here is kernel-independent, so the Scully core needs no special treatment:
the targets are split by median bisection into a binary tree of boxes; a block of 32
consecutive packed segments that lies wholly beyond ``separation`` circumradii of a box's
centre induces a smooth field in the box, which is summed at the box's ``order``^3 Chebyshev
points only and interpolated to its targets (each block goes to the largest box it is
separated from); what is near every ancestor of a leaf of at most 64 targets is summed
directly.  Only the far field is approximated, with the direct kernel's law and constants.

The wake is that of ``vlm.simulate(delta_wing(rows), Steady(20 deg), travel=10)``; the targets
are the free nodes the convection moves, the sources every packed segment (wake and bound).
For each setting the script prints the error against the double-precision direct sum (as a
fraction of the largest velocity), the interactions evaluated as a fraction of the direct
sum's, and the median wall times of the tree and of ``kernels.add_packed_velocity`` (they take
turns), in float64 and float32.  Figures are in benchmarks/README.md.  The method is not used
by the solver: it does not pay at these sizes.
"""

from __future__ import annotations

import argparse
import time

import numba as nb
import numpy as np

import vlm
from vlm import kernels
from vlm.kernels import _sum_over_segments
from vlm.kinematics import body_velocity

#: Targets per leaf box at most.
LEAF_SIZE = 64
#: Consecutive packed segments per source block (the unit of the near / far test).
SOURCE_BLOCK = 32

_fast = dict(cache=False, nogil=True, error_model="numpy", fastmath={"contract", "reassoc", "nsz"})
_jit = dict(cache=False, nogil=True, error_model="numpy")


@nb.njit(**_jit)
def _build_tree(targets, leaf_size):
    """Median bisection along each box's longest side.  Returns the target permutation and,
    per node (parents before children), its range [start, end) in it, parent, first child
    (-1 for a leaf), box centre and half-sides."""
    n_t = targets.shape[0]
    cap = 4 * (n_t // max(leaf_size // 2, 1) + 1)
    order = np.arange(n_t)
    start = np.empty(cap, np.int64)
    end = np.empty(cap, np.int64)
    parent = np.empty(cap, np.int64)
    child = np.full(cap, -1, np.int64)
    centre = np.empty((cap, 3))
    half = np.empty((cap, 3))
    start[0], end[0], parent[0] = 0, n_t, -1
    n = 1
    i = 0
    while i < n:
        s, e = start[i], end[i]
        lo = np.full(3, np.inf)
        hi = np.full(3, -np.inf)
        for j in range(s, e):
            for k in range(3):
                v = targets[order[j], k]
                lo[k] = min(lo[k], v)
                hi[k] = max(hi[k], v)
        for k in range(3):
            centre[i, k] = 0.5 * (lo[k] + hi[k])
            half[i, k] = 0.5 * (hi[k] - lo[k])
        if e - s > leaf_size:
            ax = int(np.argmax(half[i]))
            idx = order[s:e].copy()
            keys = np.empty(e - s)
            for j in range(e - s):
                keys[j] = targets[idx[j], ax]
            o = np.argsort(keys, kind="mergesort")  # stable: ties keep index order
            for j in range(e - s):
                order[s + j] = idx[o[j]]
            m = s + (e - s) // 2
            child[i] = n
            start[n], end[n], parent[n] = s, m, i
            start[n + 1], end[n + 1], parent[n + 1] = m, e, i
            n += 2
        i += 1
    return order, start[:n], end[:n], parent[:n], child[:n], centre[:n], half[:n]


@nb.njit(**_jit)
def _source_blocks(packed, count, block):
    """Blocks of ``block`` consecutive segments (the packed order follows the wake's rows and
    the separation line, so a block is a compact piece of a sheet): centre of each block's box
    and the radius about it that holds every point of its segments."""
    n_blocks = (count + block - 1) // block
    centre = np.empty((n_blocks, 3))
    radius = np.empty(n_blocks)
    for i in range(n_blocks):
        s, e = i * block, min((i + 1) * block, count)
        for k in range(3):
            lo, hi = np.inf, -np.inf
            for m in range(s, e):
                lo = min(lo, packed[k, m], packed[3 + k, m])
                hi = max(hi, packed[k, m], packed[3 + k, m])
            centre[i, k] = 0.5 * (lo + hi)
        r = 0.0
        for m in range(s, e):
            for end in (0, 3):
                d = np.sqrt(
                    (packed[end, m] - centre[i, 0]) ** 2
                    + (packed[end + 1, m] - centre[i, 1]) ** 2
                    + (packed[end + 2, m] - centre[i, 2]) ** 2
                )
                r = max(r, d)
        radius[i] = r  # a segment lies in the ball round any centre that holds its two ends
    return centre, radius


@nb.njit(**_jit)
def _interaction_lists(src_centre, src_radius, start, end, child, centre, half, separation, min_proxy):
    """Per target node, the source blocks summed at its proxies (far) and, per leaf, those
    summed directly (near): CSR arrays (pointer per node, block indices).  A block goes to the
    largest box it is wholly beyond ``separation`` circumradii of; the rest passes down."""
    n_nodes = start.size
    n_src = src_radius.size
    cands = [np.arange(n_src)]  # candidates of node i: the near list of its parent
    far_lists = []
    near_lists = []
    for i in range(n_nodes):
        cand = cands[i]
        far = np.empty(cand.size, np.int64)
        near = np.empty(cand.size, np.int64)
        n_far = n_near = 0
        radius = separation * np.sqrt(half[i, 0] ** 2 + half[i, 1] ** 2 + half[i, 2] ** 2)
        proxies = end[i] - start[i] >= min_proxy
        for j in range(cand.size):
            b = cand[j]
            d = np.sqrt(
                (src_centre[b, 0] - centre[i, 0]) ** 2
                + (src_centre[b, 1] - centre[i, 1]) ** 2
                + (src_centre[b, 2] - centre[i, 2]) ** 2
            )
            if proxies and d - src_radius[b] >= radius:
                far[n_far] = b
                n_far += 1
            else:
                near[n_near] = b
                n_near += 1
        far_lists.append(far[:n_far])
        near = near[:n_near]
        if child[i] >= 0:
            near_lists.append(near[:0])
            cands.append(near)
            cands.append(near)
        else:
            near_lists.append(near)
        cands[i] = cand[:0]  # release
    far_ptr = np.zeros(n_nodes + 1, np.int64)
    near_ptr = np.zeros(n_nodes + 1, np.int64)
    for i in range(n_nodes):
        far_ptr[i + 1] = far_ptr[i] + far_lists[i].size
        near_ptr[i + 1] = near_ptr[i] + near_lists[i].size
    far_idx = np.empty(far_ptr[-1], np.int64)
    near_idx = np.empty(near_ptr[-1], np.int64)
    for i in range(n_nodes):
        far_idx[far_ptr[i] : far_ptr[i + 1]] = far_lists[i]
        near_idx[near_ptr[i] : near_ptr[i + 1]] = near_lists[i]
    return far_ptr, far_idx, near_ptr, near_idx


def _cheb_nodes(order):
    return np.cos(np.pi * (2.0 * np.arange(order) + 1.0) / (2.0 * order))


@nb.njit(inline="always", **_jit)
def _gather(packed, count, block, idx, lo, hi):
    """The segments of blocks ``idx[lo:hi]``, contiguous (9, n)."""
    n = 0
    for j in range(lo, hi):
        n += min((idx[j] + 1) * block, count) - idx[j] * block
    seg = np.empty((9, n), packed.dtype)
    k = 0
    for j in range(lo, hi):
        for m in range(idx[j] * block, min((idx[j] + 1) * block, count)):
            for r in range(9):
                seg[r, k] = packed[r, m]
            k += 1
    return seg


@nb.njit(parallel=True, **_fast)
def _evaluate(
    targets, order, start, end, centre, half, packed, block, far_ptr, far_idx, near_ptr, near_idx, nodes, proxy_vel, out
):
    """Far segments at each node's proxies (into ``proxy_vel``), near ones at leaf targets
    (added to ``out``); ``packed`` of the working precision."""
    n_nodes = start.size
    p = nodes.size
    n_prox = p * p * p
    for i in nb.prange(n_nodes):
        pt = np.empty(3, packed.dtype)  # a point in the working precision
        count = packed.shape[1]
        if far_ptr[i + 1] > far_ptr[i]:
            seg = _gather(packed, count, block, far_idx, far_ptr[i], far_ptr[i + 1])
            for q in range(n_prox):
                a, rest = q // (p * p), q % (p * p)
                b, c = rest // p, rest % p
                pt[0] = centre[i, 0] + half[i, 0] * nodes[a]
                pt[1] = centre[i, 1] + half[i, 1] * nodes[b]
                pt[2] = centre[i, 2] + half[i, 2] * nodes[c]
                ux, uy, uz = _sum_over_segments(
                    pt[0], pt[1], pt[2], seg[0], seg[1], seg[2], seg[3], seg[4], seg[5], seg[6], seg[7], seg[8]
                )
                proxy_vel[i, q, 0] = ux
                proxy_vel[i, q, 1] = uy
                proxy_vel[i, q, 2] = uz
        if near_ptr[i + 1] > near_ptr[i]:
            seg = _gather(packed, count, block, near_idx, near_ptr[i], near_ptr[i + 1])
            for j in range(start[i], end[i]):
                t = order[j]
                for k in range(3):
                    pt[k] = targets[t, k]
                ux, uy, uz = _sum_over_segments(
                    pt[0], pt[1], pt[2], seg[0], seg[1], seg[2], seg[3], seg[4], seg[5], seg[6], seg[7], seg[8]
                )
                out[t, 0] += ux
                out[t, 1] += uy
                out[t, 2] += uz


@nb.njit(parallel=True, **_jit)
def _interpolate(targets, order, start, end, parent, child, centre, half, far_ptr, nodes, denom, proxy_vel, out):
    """Add to each target the interpolated far field of every ancestor box (and its own leaf)."""
    n_nodes = start.size
    p = nodes.size
    leaf_of = np.empty(targets.shape[0], np.int64)
    for i in range(n_nodes):
        if child[i] < 0:
            for j in range(start[i], end[i]):
                leaf_of[order[j]] = i
    for t in nb.prange(targets.shape[0]):
        w = np.empty((3, p))
        i = leaf_of[t]
        while i >= 0:
            if far_ptr[i + 1] > far_ptr[i]:
                for k in range(3):
                    h = half[i, k]
                    x = (targets[t, k] - centre[i, k]) / h if h > 0.0 else 0.0
                    for j in range(p):
                        v = 1.0
                        for m in range(p):
                            if m != j:
                                v *= x - nodes[m]
                        w[k, j] = v / denom[j]
                ux = uy = uz = 0.0
                for a in range(p):
                    for b in range(p):
                        wab = w[0, a] * w[1, b]
                        for c in range(p):
                            q = (a * p + b) * p + c
                            f = wab * w[2, c]
                            ux += f * proxy_vel[i, q, 0]
                            uy += f * proxy_vel[i, q, 1]
                            uz += f * proxy_vel[i, q, 2]
                out[t, 0] += ux
                out[t, 1] += uy
                out[t, 2] += uz
            i = parent[i]


def tree_velocity(targets, packed, count, out, single, order, separation, leaf_size=LEAF_SIZE):
    """Add to ``out`` (P, 3) the velocity induced at ``targets`` (P, 3) by the first ``count``
    segments of ``packed`` (as :func:`vlm.kernels.add_packed_velocity` takes them), with the far
    field interpolated; ``single``: segment sums in float32 (``out`` stays float64).  Returns the
    count of point-segment interactions evaluated (proxies and interpolation included)."""
    targets = np.ascontiguousarray(targets, dtype=np.float64)
    seg = packed[:, :count]
    tree = _build_tree(targets, int(leaf_size))
    perm, start, end, parent, child, centre, half = tree
    # A flat box side gets a tiny half-width instead of none, so that its grid is not singular.
    radius = np.sqrt(np.sum(half**2, axis=1))
    half = np.maximum(half, 1e-6 * radius[:, None] + 1e-300)
    # A box interpolates only if it holds twice as many targets as proxies (below that the
    # proxies cost about what the direct sum they replace does).
    order = int(order)
    src_centre, src_radius = _source_blocks(seg, count, SOURCE_BLOCK)
    far_ptr, far_idx, near_ptr, near_idx = _interaction_lists(
        src_centre, src_radius, start, end, child, centre, half, float(separation), 2 * order**3
    )
    nodes = _cheb_nodes(order)
    denom = np.array([np.prod([nodes[j] - nodes[m] for m in range(nodes.size) if m != j]) for j in range(nodes.size)])
    work = np.ascontiguousarray(seg, dtype=np.float32 if single else np.float64)
    proxy_vel = np.zeros((start.size, nodes.size**3, 3))
    _evaluate(
        targets,
        perm,
        start,
        end,
        centre,
        half,
        work,
        SOURCE_BLOCK,
        far_ptr,
        far_idx,
        near_ptr,
        near_idx,
        nodes,
        proxy_vel,
        out,
    )
    _interpolate(targets, perm, start, end, parent, child, centre, half, far_ptr, nodes, denom, proxy_vel, out)
    n_prox = nodes.size**3
    blocks = np.minimum(SOURCE_BLOCK, count - SOURCE_BLOCK * np.arange(src_radius.size))  # segments per block

    def per_node(ptr, idx):  # segments listed per node
        total = np.concatenate([[0], np.cumsum(blocks[idx])])
        return total[ptr[1:]] - total[ptr[:-1]]

    far_segments, near_segments = per_node(far_ptr, far_idx), per_node(near_ptr, near_idx)
    has_far = far_segments > 0
    return int(np.sum(n_prox * far_segments + (end - start) * near_segments) + n_prox * np.sum((end - start)[has_far]))


def steady_wake(rows: int):
    """Targets (the free nodes the convection moves) and packed segments of a 10-chord steady
    separated run at 20 deg on ``rows`` rows."""
    solver = vlm.UnsteadyVLM(vlm.delta_wing(rows=rows), options=vlm.SolverOptions(precision="mixed"))
    v_b = body_velocity(1.0, np.radians(20.0), 0.0)
    for _ in range(round(10.0 / solver.options.chords_per_step(solver.wing))):
        solver.step(v_b, np.zeros(3))
    m = solver.n_rows
    count = solver._pack(solver._buf.wake, m, *solver._wake_strengths(m, include_newest=True), solver.bound_core_radius)
    targets = solver._buf.wake[1 : min(m, solver.rollup_rows) + 1].reshape(-1, 3)
    return np.ascontiguousarray(targets), np.ascontiguousarray(solver._buf.packed[:, :count])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", type=int, default=20, help="lattice rows of the wake's run (default 20)")
    ap.add_argument("--repeats", type=int, default=5, help="timed calls per setting; the median is kept")
    args = ap.parse_args(argv)
    if args.rows < 2:
        ap.error(f"--rows must be at least 2, got {args.rows}")
    targets, packed = steady_wake(args.rows)
    n_t, n_s = targets.shape[0], packed.shape[1]
    exact = np.zeros((n_t, 3))
    kernels.add_packed_velocity(targets, packed, n_s, exact)
    scale = np.abs(exact).max()
    print(f"wake of {args.rows} rows: {n_t} targets x {n_s} segments = {n_t * n_s:.3g} interactions")
    print(
        f"{'precision':>9} {'order':>5} {'sep':>4} {'error':>9} {'interactions':>12} {'tree ms':>8}"
        f" {'direct ms':>9} {'speed-up':>8}"
    )
    for single in (False, True):
        for order, separation in ((3, 3.0), (4, 2.5), (4, 3.0), (5, 3.0)):
            tree_velocity(targets, packed, n_s, np.zeros((n_t, 3)), single, order, separation)  # compile
            times = {"tree": [], "direct": []}
            for _ in range(args.repeats):
                out = np.zeros((n_t, 3))
                t0 = time.perf_counter()
                work = tree_velocity(targets, packed, n_s, out, single, order, separation)
                times["tree"].append(time.perf_counter() - t0)
                direct = np.zeros((n_t, 3))
                t0 = time.perf_counter()
                kernels.add_packed_velocity(targets, packed, n_s, direct, single)
                times["direct"].append(time.perf_counter() - t0)
            tt, td = np.median(times["tree"]), np.median(times["direct"])
            err = np.abs(out - exact).max() / scale
            print(
                f"{'float32' if single else 'float64':>9} {order:5d} {separation:4.1f} {err:9.2e}"
                f" {work / (n_t * n_s):12.3f} {1e3 * tt:8.1f} {1e3 * td:9.1f} {td / tt:8.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
