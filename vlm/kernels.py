"""Biot-Savart kernels for straight vortex segments (numba, pure array functions).

No checking is done here: callers pass C-contiguous float64 arrays of consistent shapes.
All positions share one frame (the solver uses body axes); velocities come out in it.

Segment law (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., eq. 10.115) with a Scully
(Vatistas n = 1) core of radius ``core``: for a segment a -> b of circulation Gamma and a
point p, with r1 = p - a, r2 = p - b, l = b - a and h the distance of p from the segment's
line (|r1 x r2| = h |l|),

    u = Gamma / (4 pi) (r1 x r2) (|r1| + |r2|) (|r1||r2| - r1.r2)
        / (|r1||r2| (|r1 x r2|^2 + core^2 |l|^2)),

which is the singular law for core = 0 (then (|r1||r2| - r1.r2) / |r1 x r2|^2 =
1 / (|r1||r2| + r1.r2)) and, for an infinite line, the swirl Gamma h / (2 pi (h^2 + core^2)).
Points on the segment's line (h below 1e-10 m with no core) get no velocity from it, which is
the principal value a segment induces on itself.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_FOUR_PI_INV = 1.0 / (4.0 * np.pi)
_TINY = 1e-20  # squared metres: (1e-10 m)^2

_jit = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")


@nb.njit(inline="always", **_jit)
def _segment(px, py, pz, ax, ay, az, bx, by, bz, core2):
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    lx, ly, lz = bx - ax, by - ay, bz - az
    l2 = lx * lx + ly * ly + lz * lz
    den = cx * cx + cy * cy + cz * cz + core2 * l2
    if den <= _TINY * l2:
        return 0.0, 0.0, 0.0
    n1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    n12 = n1 * n2
    if n12 <= _TINY:
        return 0.0, 0.0, 0.0
    f = (n1 + n2) * (n12 - (r1x * r2x + r1y * r2y + r1z * r2z)) / (n12 * den)
    return f * cx, f * cy, f * cz


# The hot kernel works on components in separate arrays (structure of arrays), with the
# per-segment constants precomputed and no branch in the inner loop, so that LLVM vectorises
# it (measured 4-5x faster than the array-of-structures loop, benchmarks/README.md).  The
# fastmath flags only allow contraction and re-association of the sum: each target's sum is
# still done on one thread in a fixed order, so results do not depend on the thread count.
_fast = dict(cache=True, nogil=True, error_model="numpy", fastmath={"contract", "reassoc", "nsz"})


@nb.njit(inline="always", **_fast)
def _sum_over_segments(px, py, pz, ax, ay, az, bx, by, bz, g4pi, core2_l2, tiny_l2):
    # One function for float64 and float32 arrays: every constant takes the arrays' type (a
    # float64 literal would promote a float32 sum and stop LLVM vectorising it).
    zero = px - px
    one = zero + np.float32(1.0)
    tiny = zero + np.float32(_TINY)
    ux = uy = uz = zero
    for m in range(ax.size):
        r1x, r1y, r1z = px - ax[m], py - ay[m], pz - az[m]
        r2x, r2y, r2z = px - bx[m], py - by[m], pz - bz[m]
        cx = r1y * r2z - r1z * r2y
        cy = r1z * r2x - r1x * r2z
        cz = r1x * r2y - r1y * r2x
        den = cx * cx + cy * cy + cz * cz + core2_l2[m]
        n1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
        n2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
        n12 = n1 * n2
        ok = (den > tiny_l2[m]) & (n12 > tiny)
        d = n12 * den if ok else one
        f = g4pi[m] * (n1 + n2) * (n12 - (r1x * r2x + r1y * r2y + r1z * r2z)) / d
        f = f if ok else zero
        ux += f * cx
        uy += f * cy
        uz += f * cz
    return ux, uy, uz


@nb.njit(**_fast)
def _velocity_serial(tx, ty, tz, ax, ay, az, bx, by, bz, g4pi, core2_l2, tiny_l2, out):
    for p in range(tx.size):
        ux, uy, uz = _sum_over_segments(tx[p], ty[p], tz[p], ax, ay, az, bx, by, bz, g4pi, core2_l2, tiny_l2)
        out[p, 0] += ux
        out[p, 1] += uy
        out[p, 2] += uz


@nb.njit(parallel=True, **_fast)
def _velocity_parallel(tx, ty, tz, ax, ay, az, bx, by, bz, g4pi, core2_l2, tiny_l2, out):
    for p in nb.prange(tx.size):
        ux, uy, uz = _sum_over_segments(tx[p], ty[p], tz[p], ax, ay, az, bx, by, bz, g4pi, core2_l2, tiny_l2)
        out[p, 0] += ux
        out[p, 1] += uy
        out[p, 2] += uz


#: Interactions (targets x segments) above which the threaded kernel is used; measured in
#: benchmarks/bench_vlm.py (below it thread start-up costs more than it saves).
PARALLEL_THRESHOLD = 200_000


@nb.njit(inline="always", **_jit)
def _pack_one(out, k, a, b, g, core):
    lx, ly, lz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    l2 = lx * lx + ly * ly + lz * lz
    for j in range(3):
        out[j, k] = a[j]
        out[3 + j, k] = b[j]
    out[6, k] = g * _FOUR_PI_INV
    out[7, k] = (core * core) * l2
    out[8, k] = _TINY * l2
    return k + 1


@nb.njit(**_jit)
def _pack_segments(a, b, gamma, core):
    """Live segments (gamma != 0) as :func:`pack_lattice_segments` packs them."""
    out = np.empty((9, np.count_nonzero(gamma)))
    k = 0
    for m in range(gamma.size):
        if gamma[m] != 0.0:
            k = _pack_one(out, k, a[m], b[m], gamma[m], core[m])
    return out


def _packed(a, b, gamma, core):
    """(9, live) float64 segment arrays of :func:`_pack_segments` from any array-likes; ``core``
    one radius or one per segment."""
    gamma = np.ascontiguousarray(gamma, dtype=float)
    core = np.ascontiguousarray(np.broadcast_to(np.asarray(core, dtype=float), gamma.shape))
    return _pack_segments(np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float), gamma, core)


def soa_args(targets, a, b, gamma, core, dtype=np.float64):
    """Arguments of the hot kernels: components as separate arrays of ``dtype``, per-segment
    constants gamma / 4 pi, core^2 |l|^2 and 1e-20 |l|^2 (computed in float64); segments of
    zero circulation dropped."""
    packed = _packed(a, b, gamma, core).astype(dtype, copy=False)
    return (*(np.ascontiguousarray(targets[:, k], dtype=dtype) for k in range(3)), *packed)


@nb.njit(**_jit)
def pack_lattice_segments(
    wake, n_rows, sep_a, sep_b, cross_g, stream_g, cross_core, stream_core, bound_a, bound_b, bound_g, bound_core, out
):
    """Pack a wake's net vortex segments and the bound ones into ``out`` (9, capacity), as
    :func:`add_packed_velocity` takes them; returns how many (segments of zero circulation
    are skipped).

    In order: the cross segments at node rows 1..n_rows of ``wake`` (node rows, (R, Q, 3)),
    ``sep_a[s] -> sep_b[s]`` with ``cross_g`` (n_rows, S) and core radii ``cross_core``
    (per segment, row by row); the streamwise segments from node row r to r + 1 of every
    node q, with ``stream_g`` (n_rows, Q) and ``stream_core``; then the segments
    ``bound_a -> bound_b`` (M, 3) with ``bound_g`` and one core radius ``bound_core``
    (``bound_g`` empty: none).  Rows 0-2 of ``out`` take a, 3-5 b, 6 gamma / 4 pi,
    7 core^2 |l|^2 and 8 1e-20 |l|^2, as :func:`soa_args`.
    """
    k = 0
    n_sep, n_q = sep_a.size, wake.shape[1]
    for r in range(n_rows):
        for s in range(n_sep):
            g = cross_g[r, s]
            if g != 0.0:
                k = _pack_one(out, k, wake[r + 1, sep_a[s]], wake[r + 1, sep_b[s]], g, cross_core[r * n_sep + s])
    for r in range(n_rows):
        for q in range(n_q):
            g = stream_g[r, q]
            if g != 0.0:
                k = _pack_one(out, k, wake[r, q], wake[r + 1, q], g, stream_core[r * n_q + q])
    for m in range(bound_g.size):
        if bound_g[m] != 0.0:
            k = _pack_one(out, k, bound_a[m], bound_b[m], bound_g[m], bound_core)
    return k


def add_packed_velocity(targets, packed, count, out, single=False):
    """Add to ``out`` (P, 3) the velocity induced at ``targets`` (P, 3) by the first ``count``
    segments of ``packed`` (:func:`pack_lattice_segments`); ``single`` as in
    :func:`add_velocity`."""
    dtype = np.float32 if single else np.float64
    seg = packed[:, :count]
    if single:
        seg = seg.astype(np.float32)
    args = (*(np.ascontiguousarray(targets[:, k], dtype=dtype) for k in range(3)), *seg)
    if targets.shape[0] * count >= PARALLEL_THRESHOLD:
        _velocity_parallel(*args, out)
    else:
        _velocity_serial(*args, out)


#: Relative error of the single-precision kernel against the double one, as a fraction of
#: the largest velocity in the call (tests/test_kernels.py): positions rounded to float32
#: (7 digits) and float32 sums over up to 1e5 segments.
SINGLE_PRECISION_ERROR = 1e-4


def add_velocity(targets, a, b, gamma, core, out, single=False):
    """Add to ``out`` (P, 3) the velocity induced at ``targets`` (P, 3) by segments a -> b.

    ``a``, ``b``: (M, 3) endpoints, ``gamma``: (M,) circulations (m^2/s), ``core``: core radius
    (m), one for all segments or (M,), one per segment.  Segments of zero circulation are
    skipped.  Each target's sum runs over the segments in index order on one thread, so
    results do not depend on the thread count.  ``single``: positions, kernel and each
    target's sum in float32 (about 2.5 times faster: twice the SIMD width, half the memory
    traffic), to ``SINGLE_PRECISION_ERROR`` of the largest velocity; ``out`` stays float64.
    """
    packed = _packed(a, b, gamma, core)
    add_packed_velocity(targets, packed, packed.shape[1], out, single)


@nb.njit(**_fast)
def iterate_launch(e, u_fixed, w0, w1, w2, with_w2, sep_a, sep_b, le, gamma, core, step, relax, tol, max_iter):
    """Fixed-point iteration of the launch of the newest free node row, in place on ``w1``.

    ``e`` (L, 3): the launched nodes' separation-line positions, ``le`` (L,) their indices in
    the node rows ``w0`` (the separation line), ``w1`` (the newest free row) and ``w2`` (the
    row shed one step earlier, used when ``with_w2``).  The segments that end on ``w1`` (its
    cross segments ``sep_a -> sep_b``, then the streamwise ``w0 -> w1`` and ``w1 -> w2``) carry
    ``gamma`` with core radii ``core``, in that order; ``u_fixed`` (L, 3) is the velocity of
    everything else.  Each pass sets u = u_fixed + the moving segments' velocity at ``e``
    and moves ``w1[le]`` by ``relax`` of ``e + step u - w1[le]``; it stops when that change
    is below ``tol`` in every component, after at most ``max_iter`` passes.  Returns the
    passes made.  Float64 throughout (a few dozen segments: the cost is the call, not the sum).
    """
    n_sep, n_q = sep_a.size, w0.shape[0]
    m = n_sep + n_q * (2 if with_w2 else 1)
    seg = np.empty((9, m))  # the moving segments, packed as pack_lattice_segments packs them
    passes = 0
    for _ in range(max_iter):
        passes += 1
        for s in range(m):
            if s < n_sep:
                pa, pb = w1[sep_a[s]], w1[sep_b[s]]
            elif s < n_sep + n_q:
                pa, pb = w0[s - n_sep], w1[s - n_sep]
            else:
                pa, pb = w1[s - n_sep - n_q], w2[s - n_sep - n_q]
            _pack_one(seg, s, pa, pb, gamma[s], core[s])
        worst = 0.0
        for i in range(le.size):
            ux, uy, uz = _sum_over_segments(
                e[i, 0], e[i, 1], e[i, 2], seg[0], seg[1], seg[2], seg[3], seg[4], seg[5], seg[6], seg[7], seg[8]
            )
            u = (u_fixed[i, 0] + ux, u_fixed[i, 1] + uy, u_fixed[i, 2] + uz)
            for k in range(3):
                change = e[i, k] + step * u[k] - w1[le[i], k]
                w1[le[i], k] += relax * change
                worst = max(worst, abs(change))
        if worst < tol:
            break
    return passes


@nb.njit(**_jit)
def unit_velocities(targets, a, b, core):
    """Velocity at each target (P, 3) per unit circulation of each segment: shape (P, M, 3)."""
    core2 = core * core
    out = np.empty((targets.shape[0], a.shape[0], 3))
    for p in range(targets.shape[0]):
        px, py, pz = targets[p, 0], targets[p, 1], targets[p, 2]
        for m in range(a.shape[0]):
            vx, vy, vz = _segment(px, py, pz, a[m, 0], a[m, 1], a[m, 2], b[m, 0], b[m, 1], b[m, 2], core2)
            out[p, m, 0] = _FOUR_PI_INV * vx
            out[p, m, 1] = _FOUR_PI_INV * vy
            out[p, m, 2] = _FOUR_PI_INV * vz
    return out


@nb.njit(**_jit)
def normal_influence(targets, normals, a, b, core):
    """Normal velocity at each target per unit circulation of each segment: shape (P, M)."""
    core2 = core * core
    out = np.empty((targets.shape[0], a.shape[0]))
    for p in range(targets.shape[0]):
        px, py, pz = targets[p, 0], targets[p, 1], targets[p, 2]
        nx, ny, nz = normals[p, 0], normals[p, 1], normals[p, 2]
        for m in range(a.shape[0]):
            vx, vy, vz = _segment(px, py, pz, a[m, 0], a[m, 1], a[m, 2], b[m, 0], b[m, 1], b[m, 2], core2)
            out[p, m] = _FOUR_PI_INV * (vx * nx + vy * ny + vz * nz)
    return out


@nb.njit(**_jit)
def bare_loop(targets, a, b, gamma, out):
    """Reference loop for the benchmark: singular segment law, no core, no skipping."""
    for p in range(targets.shape[0]):
        px, py, pz = targets[p, 0], targets[p, 1], targets[p, 2]
        ux = uy = uz = 0.0
        for m in range(a.shape[0]):
            r1x, r1y, r1z = px - a[m, 0], py - a[m, 1], pz - a[m, 2]
            r2x, r2y, r2z = px - b[m, 0], py - b[m, 1], pz - b[m, 2]
            cx = r1y * r2z - r1z * r2y
            cy = r1z * r2x - r1x * r2z
            cz = r1x * r2y - r1y * r2x
            n1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
            n2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
            f = gamma[m] * (n1 + n2) / (n1 * n2 * (n1 * n2 + r1x * r2x + r1y * r2y + r1z * r2z))
            ux += f * cx
            uy += f * cy
            uz += f * cz
        out[p, 0] += _FOUR_PI_INV * ux
        out[p, 1] += _FOUR_PI_INV * uy
        out[p, 2] += _FOUR_PI_INV * uz
