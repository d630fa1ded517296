"""Unsteady vortex-lattice time stepping with leading- and trailing-edge separation.

Body axes (x forward, y starboard, z down), origin at the moment reference point.  The wing
is rigid, so the bound lattice and its influence matrix are constant in body axes; the body's
translation and rotation enter through the kinematic velocity ``-(v_b + omega_b x r)`` and
free vortices move, in body axes, with ``u_induced(r) - (v_b + omega_b x r)``.

One step (t_{n-1} -> t_n), after Katz & Plotkin, *Low-Speed Aerodynamics* 2nd ed., sec. 13.12,
with the separation-line treatment of docs/method.md:

1. convect every free wake node with the local velocity (Heun's method by default) and keep
   the nodes off the wing (reflection, clearance layer);
2. shed: the newest free row is launched from the separation line (the physical edge) along
   the local velocity there, ``launch_fraction`` dt u, so the sheet leaves the edge in the
   direction the flow takes;
3. solve for the bound ring circulations with the newest wake rings carrying their parent
   rings' circulation of the previous step (lagged Kutta condition, default) or of this
   step (implicit);
4. loads: Kutta-Joukowski on every bound segment with the full local velocity (kinematic,
   bound and wake-induced), plus the unsteady term rho dGamma/dt A per ring.  With separated
   edges there is no leading-edge suction: only the component normal to the plate is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse

from . import kernels
from .geometry import LEADING, Wing
from .lattice import build_lattice
from .resources import check_run_resources, rows_within

#: Trailing- and side-edge shedding: the newest row a third of the way from the edge to the
#: row shed one step earlier (Ansari, Zbikowski & Knowles 2006; the attached impulsive start
#: then converges to Wagner's function, tests/test_vlm_reference.py).
TRAILING_FRACTION = 1.0 / 3.0
#: Leading-edge launch (UnsteadyVLM._launch): the velocity on the edge depends on where the
#: newest row lies (through the older sheet's segments that end there), so the launch is
#: found by under-relaxed fixed-point iteration to a tolerance in units of U dt.
LAUNCH_ITERATIONS = 30
LAUNCH_TOLERANCE = 1e-4
LAUNCH_RELAXATION = 0.5
#: Default ``SolverOptions.bound_core``: with the default step (one row chord) and core (half
#: of it) the bound segments act on free nodes with a core of row_chord / sqrt(12), the
#: root-mean-square half-width of the one-panel strip of vorticity a bound segment stands for.
SHEET_BOUND_CORE = 1.0 / math.sqrt(3.0)

_NO_SEGMENTS = np.zeros(0)  # no bound segments to pack


def _cross(a, b):
    """Row-wise cross product of (..., 3) arrays (np.cross costs more than the arithmetic here)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


_FLIP = np.array([1.0, -1.0, 1.0])  # mirror image of a vector in the plane y = 0


def _mirror_map(points):
    """For a point set that is its own mirror image (y -> -y) exactly: the indices of one half
    (y >= 0), of their images, and whether each lies on the plane."""
    index = {tuple(pt): i for i, pt in enumerate(points)}
    image = np.array([index[tuple(pt * _FLIP)] for pt in points])
    half = np.nonzero(np.arange(len(points)) <= image)[0]
    return half, image[half], image[half] == half


def _add_mirrored(add, targets, mirror, out):
    """Add to ``out`` what ``add(targets, out)`` would in a flow symmetric about y = 0, summing
    at one half of the targets (``mirror`` from :func:`_mirror_map`) and giving each image the
    mirror image of its counterpart's velocity."""
    half, image, on_plane = mirror
    induced = np.zeros((half.size, 3))
    add(np.ascontiguousarray(targets[half]), induced)
    induced[on_plane, 1] = 0.0
    out[half] += induced
    out[image[~on_plane]] += induced[~on_plane] * _FLIP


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
            out[side] = (float((wgt * points[..., 1]).sum() / total), float((wgt * points[..., 2]).sum() / total), total)
    return out


class VLMDivergenceError(RuntimeError):
    """A run blew up: names the ``step`` and the ``quantity`` that went wrong, with an optional
    ``detail`` (the value, the limit)."""

    def __init__(self, step: int, quantity: str, detail: str = ""):
        self.step = step
        self.quantity = quantity
        super().__init__(f"VLM diverged at step {step}: {quantity}" + (f" ({detail})" if detail else ""))


@dataclass(frozen=True)
class SolverOptions:
    """Numerical settings of the vortex-lattice solver (all lengths relative to the wing).

    Attributes
    ----------
    time_step : float or None
        Chords travelled per step, U dt / c.  None: one chordwise panel length per step
        (row_chord / c), the classical choice that keeps wake and lattice spacing equal.  The
        step also sets the core (in units of U dt) and the leading-edge launch length, so a
        finer step moves the separated loads (docs/method.md, "Time step and vortex core").
    core : float
        Vortex core radius of free elements in units of the shed-row spacing U dt (with the
        default step: half a row chord).  The separated loads fall with it (docs/method.md,
        "Convergence"); a smaller core also leaves more of the high-sideslip coning runs of
        the wing-rock tables unsettled.
    shed_core : float
        Core radius of vorticity when it is shed, as a fraction of ``core``, in (0, 1].  The
        core then grows with the vorticity's age, its square linearly as a diffusing
        Lamb-Oseen vortex's (r_c^2 = r_0^2 + 4 alpha nu t), to ``core`` after ``core_growth``
        chords of travel, and stays there.  1 (default): one core for all free vorticity.
    bound_core : float
        Core radius with which the wing's bound segments act on free nodes, as a fraction of
        ``core``, in [0, 1].  A bound segment stands for the vorticity of a strip one panel
        wide; the default, 1/sqrt(3) (``SHEET_BOUND_CORE``), gives with the default step and
        core a radius of row_chord / sqrt(12), the strip's root-mean-square half-width.  0 is
        the singular law (as the bound lattice acts on its own collocation points), 1 the
        free core.  The separated loads rise with it on a given lattice and all three
        converge to one value as the lattice is refined, 0 from below and 1 from above
        (their gap falls as the row spacing); the default is the nearest to that value from
        10 rows on (docs/method.md, "Status of the separated solution").  The launch velocity on the
        edge always uses ``core`` (``UnsteadyVLM._launch``).
    core_growth : float
        Chords of travel over which the core grows from ``shed_core`` x ``core`` to ``core``
        (ages are counted in nominal steps).
    launch_fraction : float
        Leading-edge shedding: the newest free row lies at edge + launch_fraction dt u, u the
        full local velocity on the edge (kinematic, bound and wake-induced, relative to the
        body), so the newest ring spans the vorticity shed during the step (1, default) and
        leaves the edge in the direction the flow takes.  Trailing and side edges use
        Ansari's rule (``TRAILING_FRACTION``).
    convection : {"heun", "euler"}
        Time integration of the free-wake nodes.
    precision : {"double", "mixed"}
        Arithmetic of the free vorticity's velocity sums (convection, launch, and the wake's
        velocity at the collocation and load points), the bulk of a refined run's cost.
        "double" (default): everything in float64.  "mixed": those sums in float32
        (``kernels.add_velocity(single=True)``, about 2.5 times faster per interaction); the
        bound lattice's own influences, the solve and the loads' assembly stay float64.
        Steady loads move by 1e-6 to 1e-5 of their size and histories by less than 1e-3 of
        their peak (tests/test_stepping.py), but mirror images and runs about another
        reference point no longer agree to round-off, and a flow that amplifies small
        asymmetries (a slender wing near vortex asymmetry) may take another branch.
    mirror : bool
        In symmetric flight (no sideslip, roll or yaw rate, every step so far) on a lattice
        that is its own mirror image, sum the induced velocity of one half of the free nodes
        and of the wing's collocation and load points, and give the other half its mirror
        image (half the cost of the wake's velocity sums; the results
        agree with the full sums to round-off and are exactly symmetric).  False: always sum
        every node, so that round-off can seed an asymmetric flow, as in a physical
        symmetry-breaking study.
    wake_length : float
        Chords of travel a shed row is kept; older rows are dropped (the far wake).
    rollup_length : float
        Chords of travel over which a shed row moves with the local velocity (free-wake
        roll-up); older rows move with the air, a frozen far wake (docs/method.md, "Far
        wake").
    moment_reference : float
        Moment reference point, x / c aft of the apex on the root chord (paper: 0.5).
    max_wake_speed : float
        Largest admissible speed of a free node relative to the body, in units of U.
    kutta : {"lagged", "implicit"}
        Kutta condition at the shedding edges: the newest wake ring carries its parent's
        circulation of the previous step (lagged, as Katz & Plotkin's Program 16; the edge
        holds the circulation shed in the step as bound vorticity) or of this step
        (implicit, solved together with the wing).  Lagged is the default: its impulsive
        start extrapolates to Wagner's function (tests/test_vlm_reference.py), the implicit
        one does not.
    clearance : float
        Smallest height of a convected free node over the planform, in core radii (its own
        row's): a node that comes closer is lifted back (nodes that cross the wing are
        reflected whatever the value; newly launched nodes are only reflected).  0 turns it
        off (docs/method.md, "The clearance layer").
    """

    time_step: float | None = None
    core: float = 0.5
    shed_core: float = 1.0
    bound_core: float = SHEET_BOUND_CORE
    core_growth: float = 1.0
    launch_fraction: float = 1.0
    convection: str = "heun"
    precision: str = "double"
    mirror: bool = True
    wake_length: float = 4.0
    rollup_length: float = 2.0
    moment_reference: float = 0.5
    max_wake_speed: float = 10.0
    kutta: str = "lagged"
    clearance: float = 1.0

    def __post_init__(self):
        def positive(name, low=0.0, high=np.inf, closed_low=False, closed_high=False):
            v = getattr(self, name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            ok = ok and (v >= low if closed_low else v > low) and (v <= high if closed_high else v < high)
            if not ok:
                bound = ("[" if closed_low else "(") + f"{low}, {high}" + ("]" if closed_high else ")")
                raise ValueError(f"{name} must be a number in {bound}, got {v!r}")

        if self.time_step is not None:
            positive("time_step", 0.0, 10.0)
        positive("core", 0.0, 100.0, closed_low=True)
        positive("core_growth", 0.0, 1e3)
        positive("shed_core", 0.0, 1.0, closed_high=True)  # a fraction of core
        positive("bound_core", 0.0, 1.0, closed_low=True, closed_high=True)  # a fraction of core
        positive("launch_fraction", 0.0, 2.0)
        positive("wake_length", 0.0, 1e3)
        positive("rollup_length", 0.0, 1e3)
        positive("moment_reference", -10.0, 10.0)
        positive("max_wake_speed", 0.0, 1e6)
        positive("clearance", 0.0, 100.0, closed_low=True)
        if self.kutta not in ("implicit", "lagged"):
            raise ValueError(f"kutta must be 'lagged' or 'implicit', got {self.kutta!r}")
        if not isinstance(self.mirror, bool):
            raise ValueError(f"mirror must be True or False, got {self.mirror!r}")
        if self.precision not in ("double", "mixed"):
            raise ValueError(f"precision must be 'double' or 'mixed', got {self.precision!r}")
        if self.convection not in ("heun", "euler"):
            raise ValueError(f"convection must be 'heun' or 'euler', got {self.convection!r}")

    def chords_per_step(self, wing: Wing) -> float:
        return self.time_step if self.time_step is not None else wing.row_chord / wing.root_chord


#: The paper's own resolution (Katz & Schiff): 30 panels and U dt = c / 5 (use with rows=5).
PAPER = SolverOptions(time_step=0.2)


@dataclass
class StepLoads:
    """Loads of one step: ``force_b``, the body-axis force (N), ``moment_b``, the moment about
    the reference point (N m), their ``coefficients`` (dict CX .. Cn), ``max_wake_speed``
    (the largest free-node speed relative to the body, in units of U) and ``penetrations``
    (free nodes kept off the wing that step)."""

    force_b: np.ndarray
    moment_b: np.ndarray
    coefficients: dict
    max_wake_speed: float
    penetrations: int


@dataclass
class _Buffers:
    wake: np.ndarray  # (rows + 1, n_sep_nodes, 3) node rows, newest at 1, edge at 0
    wake_scratch: np.ndarray
    gamma_wake: np.ndarray  # (rows, n_sep) ring circulations, newest at 0
    packed: np.ndarray  # (9, capacity) live segments as kernels.pack_lattice_segments packs them
    vel: np.ndarray
    vel2: np.ndarray


class UnsteadyVLM:
    """A live unsteady vortex-lattice solution that is advanced one step at a time.

    Parameters
    ----------
    wing : Wing
        The planform.
    separation : bool
        Shed free sheets from the leading (and side) edges as well as the trailing edge.
    options : SolverOptions
        Numerical settings.
    reference_speed : float
        Speed U (m/s) that sets the core radius and the wake length in steps (with
        ``options.time_step``); the step size itself is whatever :meth:`step` is given.
    density : float
        Air density, kg/m^3 (loads scale with it; coefficients do not).

    The state starts at rest (no wake): the first :meth:`step` is an impulsive start.
    """

    def __init__(self, wing: Wing, separation: bool = True, options: SolverOptions | None = None,
                 reference_speed: float = 1.0, density: float = 1.0):
        if not isinstance(wing, Wing):
            raise ValueError(f"wing must be a vlm.Wing (from vlm.delta_wing, ...), got {type(wing).__name__}")
        options = options or SolverOptions()
        if not (np.isfinite(reference_speed) and reference_speed > 0):
            raise ValueError(f"reference_speed must be > 0 m/s, got {reference_speed!r}")
        if not (np.isfinite(density) and density > 0):
            raise ValueError(f"density must be > 0 kg/m^3, got {density!r}")
        check_run_resources(wing, options)  # the step, and the memory, before anything large is allocated
        self.wing = wing
        self.separation = bool(separation)
        self.options = options
        self.reference_speed = float(reference_speed)
        self.density = float(density)
        c = wing.root_chord
        self.lattice = lat = build_lattice(wing, self.separation, -options.moment_reference * c)
        self.dt_nominal = options.chords_per_step(wing) * c / reference_speed
        spacing = options.chords_per_step(wing) * c
        self.core_radius = options.core * spacing
        self.shed_core_radius = options.shed_core * self.core_radius
        self.bound_core_radius = options.bound_core * self.core_radius
        self.max_rows = rows_within(options.wake_length, wing, options)
        self.rollup_rows = rows_within(options.rollup_length, wing, options)

        # Constant bound-lattice operators.  With the lagged Kutta condition the shedding
        # segments stay bound (they carry what the step sheds); loads act on the others only.
        self._lagged = options.kutta == "lagged"
        self._single = options.precision == "mixed"
        seg_nodes, incidence = lat.seg_nodes, lat.seg_incidence
        self._n_load_seg = seg_nodes.shape[0]
        if self._lagged:
            sep_pairs = np.stack([lat.sep_nodes[lat.sep_a], lat.sep_nodes[lat.sep_b]], axis=1)
            sep_inc = np.zeros((sep_pairs.shape[0], lat.n_rings))
            sep_inc[np.arange(sep_pairs.shape[0]), lat.sep_parent] = 1.0
            seg_nodes = np.concatenate([seg_nodes, sep_pairs])
            incidence = np.concatenate([incidence, sep_inc])
        incidence = scipy.sparse.csr_matrix(incidence)  # each segment borders at most two rings
        self._bseg_incidence = incidence
        sa = np.ascontiguousarray(lat.nodes[seg_nodes[:, 0]])
        sb = np.ascontiguousarray(lat.nodes[seg_nodes[:, 1]])
        self._bseg_a, self._bseg_b = sa, sb
        nl = self._n_load_seg
        self._bseg_mid = np.ascontiguousarray(0.5 * (sa + sb)[:nl])
        self._bseg_vec = (sb - sa)[:nl]
        self._col_and_mid = np.ascontiguousarray(np.concatenate([lat.collocation, self._bseg_mid]))
        infl_seg = kernels.normal_influence(lat.collocation, lat.normals, sa, sb, 0.0)
        self._A_bound = (incidence.T @ infl_seg.T).T
        # Velocity at load-carrying segment midpoints per unit ring circulation (self-induction is zero).
        unit = kernels.unit_velocities(self._bseg_mid, sa, sb, 0.0)
        by_segment = unit.transpose(1, 0, 2).reshape(unit.shape[1], -1)  # (segments, P * 3)
        self._mid_from_rings = np.ascontiguousarray((incidence.T @ by_segment).T).reshape(unit.shape[0], 3, -1)
        if self._lagged:
            # The newest wake ring's edge segment coincides with the bound edge segment: it is
            # evaluated with the bound (core-free) law, as part of the edge's net circulation.
            self._lu = scipy.linalg.lu_factor(self._A_bound)
            self._edge_normal = infl_seg[:, nl:]
            self._mid_from_edge = np.ascontiguousarray(unit[:, nl:, :].transpose(0, 2, 1))
        # Segment-to-ring incidence of the shedding segments' newest rings, for the implicit columns.
        n_sep = lat.sep_parent.size
        n_q = lat.sep_nodes.size
        self._sep_node_incidence = separation_node_incidence(lat.sep_a, lat.sep_b, n_q)
        self._edge_nodes = lat.nodes[lat.sep_nodes]
        self._init_mirror()
        # Separation-line nodes launched along the flow (leading edges) or by Ansari's rule.
        le = np.zeros(lat.sep_nodes.size, dtype=bool)
        is_le = lat.sep_kind == LEADING
        le[lat.sep_a[is_le]] = le[lat.sep_b[is_le]] = True
        self._le_nodes, self._ansari_nodes = np.nonzero(le)[0], np.nonzero(~le)[0]
        # Outward in-plane normal of the separation line at each of its nodes (loops run
        # counter-clockwise about +z, so the outward normal of an edge d is d x z).
        d = lat.nodes[lat.sep_nodes[lat.sep_b]] - lat.nodes[lat.sep_nodes[lat.sep_a]]
        out_seg = np.cross(d, [0.0, 0.0, 1.0])
        out_seg /= np.linalg.norm(out_seg, axis=1)[:, None]
        outward = np.zeros((lat.sep_nodes.size, 3))
        np.add.at(outward, lat.sep_a, out_seg)
        np.add.at(outward, lat.sep_b, out_seg)
        self._outward = outward / np.linalg.norm(outward, axis=1)[:, None]

        rows = self.max_rows
        # Core radius by age: node row r (cross segments, clearance) was shed r steps ago, the
        # streamwise segments between node rows r and r + 1 r + 1/2 steps ago.
        self._node_row_core = self._core_at_age(np.arange(rows + 2))
        self._stream_core = self._core_at_age(np.arange(rows + 1) + 0.5)
        # The same, one per packed segment / free node of rows 1.. (sliced to the rows present).
        self._cross_seg_core = np.repeat(self._node_row_core[1:], n_sep)
        self._stream_seg_core = np.repeat(self._stream_core, n_q)
        self._free_node_core = np.repeat(self._node_row_core[1:], n_q)
        n_seg_max = rows * n_sep + rows * n_q + sa.shape[0]
        self._buf = _Buffers(
            wake=np.zeros((rows + 2, n_q, 3)),
            wake_scratch=np.zeros((rows + 2, n_q, 3)),
            gamma_wake=np.zeros((rows + 1, n_sep)),
            packed=np.zeros((9, n_seg_max)),
            vel=np.zeros(((rows + 1) * n_q, 3)),
            vel2=np.zeros(((rows + 1) * n_q, 3)),
        )
        self.reset()

    def _init_mirror(self):
        """Mirror map of the separation-line nodes (y -> -y), if the lattice has one exactly:
        per free node row (1..max_rows + 1), the flat indices of one half of the nodes, of
        their images, and whether a node lies on the plane of symmetry."""
        e = self._edge_nodes
        image = np.array([int(np.argmin(np.sum((e - e[j] * _FLIP) ** 2, axis=1))) for j in range(len(e))])

        def symmetric(points):  # the point set is its own mirror image, exactly
            return np.array_equal(np.unique(points, axis=0), np.unique(points * _FLIP, axis=0))

        mid = 0.5 * (self._bseg_a + self._bseg_b)
        self._mirror_ok = bool(self.options.mirror and np.array_equal(e[image], e * _FLIP)
                               and np.array_equal(image[image], np.arange(len(e)))
                               and symmetric(mid) and symmetric(self.lattice.collocation))
        self._mirrored = False
        if not self._mirror_ok:
            return
        half = np.nonzero(np.arange(len(e)) <= image)[0]
        offsets = len(e) * np.arange(self.max_rows + 1)[None, :]  # (1, node rows)
        self._mirror_half = half[:, None] + offsets  # (half nodes, node rows): flat indices
        self._mirror_image = image[half][:, None] + offsets
        self._mirror_on_plane = np.broadcast_to((image[half] == half)[:, None], self._mirror_half.shape)
        # The wake's velocity at the collocation and load points (step 3, _loads).
        self._mirror_col = _mirror_map(self.lattice.collocation)
        self._mirror_mid = _mirror_map(self._bseg_mid)
        n_col = self.lattice.n_rings
        (ch, ci, cp), (mh, mi, mp) = self._mirror_col, self._mirror_mid
        self._mirror_col_and_mid = (np.concatenate([ch, mh + n_col]), np.concatenate([ci, mi + n_col]),
                                    np.concatenate([cp, mp]))

    # ------------------------------------------------------------------ state
    def reset(self):
        """Return to rest: no wake, zero circulation."""
        b = self._buf
        b.wake[:] = 0.0
        b.wake[0] = self._edge_nodes
        b.gamma_wake[:] = 0.0
        self.n_rows = 0  # free node rows (1..n_rows) and ring rows (0..n_rows-1)
        self.gamma = np.zeros(self.lattice.n_rings)
        self.step_count = 0
        self.time = 0.0
        self._last_kinematics = None
        self._mirrored = self._mirror_ok  # at rest the flow is symmetric (if the lattice is)
        self._dropped_impulse = np.zeros(3)  # impulse of the far-wake rings dropped so far (diagnostic)

    @property
    def wake_nodes(self) -> np.ndarray:
        """Copy of the wake node rows (n_rows + 1, n_sep_nodes, 3); row 0 on the separation line."""
        return self._buf.wake[: self.n_rows + 1].copy()

    @property
    def wake_gamma(self) -> np.ndarray:
        """Copy of the wake ring circulations (n_rows, n_sep), newest first."""
        return self._buf.gamma_wake[: self.n_rows].copy()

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
        g = self._buf.gamma_wake[:n] @ self._sep_node_incidence  # (n, n_q): streamwise segment circulations
        plane = self.options.moment_reference * self.wing.root_chord - x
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
            impulse = impulse + (b.gamma_wake[:m, :, None] * self._wake_ring_areas(b.wake[: m + 1])).sum(axis=(0, 1))
        if include_dropped:
            impulse = impulse + self._dropped_impulse
        return impulse

    def _wake_ring_areas(self, w):
        """Vector areas (rows, n_sep, 3) of the wake rings between consecutive node rows of ``w``."""
        lat = self.lattice
        loop = (w[:-1, lat.sep_b], w[:-1, lat.sep_a], w[1:, lat.sep_a], w[1:, lat.sep_b])
        return 0.5 * sum(_cross(loop[i], loop[(i + 1) % 4]) for i in range(4))

    # -------------------------------------------------------------- segments
    def _wake_strengths(self, n_rows, include_newest):
        """Circulations of the wake's net segments: ``(cross, stream)``.

        Cross segments at node row r (1..n_rows) carry G[r-1] - G[r] (``cross`` (n_rows,
        n_sep)); streamwise segments of node q between rows r and r+1 carry sum_s G[r, s]
        (d_{q,a(s)} - d_{q,b(s)}) (``stream`` (n_rows, n_q)).  With ``include_newest`` False
        ring row 0 counts as zero (it is the implicit part).  The edge segment of ring row 0
        is never included: it cancels the bound edge (implicit Kutta condition) or is folded
        into the bound edge's net circulation (lagged).
        """
        g = self._buf.gamma_wake[: n_rows + 1].copy()
        g[n_rows] = 0.0
        if not include_newest:
            g[0] = 0.0
        return g[:n_rows] - g[1 : n_rows + 1], np.ascontiguousarray(g[:n_rows] @ self._sep_node_incidence)

    def _pack(self, wake, n_rows, cross, stream, bound_core=None):
        """Pack the wake's segments of circulations ``(cross, stream)`` and, with ``bound_core``
        (m), the bound segments with their current net circulation into the buffer; returns
        the count of live segments."""
        lat = self.lattice
        bound_g = _NO_SEGMENTS if bound_core is None else self._bound_strengths(self.gamma)
        return kernels.pack_lattice_segments(wake, n_rows, lat.sep_a, lat.sep_b, cross, stream, self._cross_seg_core,
                                             self._stream_seg_core, self._bseg_a, self._bseg_b, bound_g,
                                             0.0 if bound_core is None else float(bound_core), self._buf.packed)

    def _core_at_age(self, age_steps):
        """Core radius (m) of free vorticity shed ``age_steps`` nominal steps ago (SolverOptions.shed_core)."""
        opt = self.options
        grown = np.minimum(np.asarray(age_steps, dtype=float) * opt.chords_per_step(self.wing) / opt.core_growth, 1.0)
        r0, r1 = self.shed_core_radius, self.core_radius
        return np.sqrt(r0 * r0 + (r1 * r1 - r0 * r0) * grown)

    def _bound_strengths(self, gamma):
        """Net circulation of every bound segment (lagged: edges net of the newest wake ring)."""
        g = self._bseg_incidence @ gamma
        if self._lagged:
            g[self._n_load_seg :] -= self._buf.gamma_wake[0]
        return g

    def _free_velocity(self, wake, n_rows, v_b, omega_b, out):
        """Velocity of free nodes rows 1..n_rows relative to the body (into ``out``).

        Rows younger than ``rollup_length`` move with the local velocity; older ones with the
        air (the frozen far wake): only the kinematic part is evaluated for them.
        """
        pts = wake[1 : n_rows + 1].reshape(-1, 3)
        out[: pts.shape[0]] = -(v_b + _cross(omega_b, pts))
        free_rows = min(n_rows, self.rollup_rows)
        n_free = free_rows * wake.shape[1]
        if not self._mirrored:
            self._add_induced(np.ascontiguousarray(pts[:n_free]), wake, n_rows, out[:n_free], self.bound_core_radius)
            return out[: pts.shape[0]]
        # Symmetric flight, symmetric wake: the induced velocity of each node's mirror image
        # is the mirror image of its own (u_y reversed), so only one half is summed.
        mirror = (self._mirror_half[:, :free_rows].ravel(), self._mirror_image[:, :free_rows].ravel(),
                  self._mirror_on_plane[:, :free_rows].ravel())
        _add_mirrored(lambda t, o: self._add_induced(t, wake, n_rows, o, self.bound_core_radius), pts, mirror, out)
        return out[: pts.shape[0]]

    def _add_packed(self, targets, count, out, mirror):
        """Add the velocity of the first ``count`` packed segments at ``targets`` to ``out``;
        in symmetric flight summed at one half of them (``mirror``, :func:`_mirror_map`)."""
        def add(t, o):
            kernels.add_packed_velocity(t, self._buf.packed, count, o, self._single)
        if self._mirrored:
            _add_mirrored(add, targets, mirror, out)
        else:
            add(targets, out)

    def _add_induced(self, targets, wake, n_rows, out, bound_core):
        """Add the velocity induced at ``targets`` by the wake (rows 0..n_rows-1) and the bound
        segments (with core radius ``bound_core``, m) to ``out``."""
        k = self._pack(wake, n_rows, *self._wake_strengths(n_rows, include_newest=True), bound_core)
        kernels.add_packed_velocity(targets, self._buf.packed, k, out, self._single)

    def _launch(self, wake, n_rows, v_b, omega_b, dt, speed):
        """Place node row 1, the free side of the newest rings, shed from the separation line
        ``wake[0]``; rows 2..n_rows hold the older sheet, already convected.

        Leading-edge nodes (with separation): x1 = e + f dt u(e), where a fluid particle
        leaving the edge goes in ``launch_fraction`` (f) steps, u the full local velocity on
        the edge (kinematic, bound and wake-induced, relative to the body; the segments that
        end on the edge node induce nothing there) in the flow of the new body motion, the
        convected sheet and the previous circulations.  The edge is where the bound lattice
        is singular, so there the bound segments act with the free vorticity's core: u is the
        flow over a core round the edge, and its direction does not hang on the next ring's
        segments a fraction of a panel away (with a near-singular law there the sheet jumps to
        a second, much higher branch at 30 deg: docs/method.md, "The bound-on-free core").
        Other nodes (trailing and side edges): a third of the way from the edge to the row
        shed one step earlier (Ansari, Zbikowski & Knowles 2006), the rule validated in
        attached flow against Wagner's function and Katz & Plotkin's Program 16; at the first
        step half a step's travel along the edge's in-plane outward normal.
        """
        edge = wake[0]
        ansari = self._ansari_nodes
        if n_rows > 1:
            wake[1, ansari] = edge[ansari] + TRAILING_FRACTION * (wake[2, ansari] - edge[ansari])
        else:
            wake[1, ansari] = edge[ansari] + 0.5 * dt * speed * self._outward[ansari]
        le = self._le_nodes
        if not le.size:
            return
        e = np.ascontiguousarray(edge[le])
        u_kin = -(v_b + _cross(omega_b, e))
        step = self.options.launch_fraction * dt
        wake[1, le] = e + step * u_kin  # first guess
        tol = LAUNCH_TOLERANCE * speed * dt
        # Only the segments that end on node row 1 move during the iteration: the rest of the
        # sheet and the bound lattice induce a fixed velocity, summed once.
        lat = self.lattice
        cross, stream = self._wake_strengths(n_rows, include_newest=True)
        n_sep, n_q, moving_rows = lat.sep_parent.size, lat.sep_nodes.size, min(n_rows, 2)
        g_moving = np.concatenate([cross[0], stream[:moving_rows].ravel()])
        core_moving = np.concatenate([self._cross_seg_core[:n_sep], self._stream_seg_core[: moving_rows * n_q]])
        cross[0], stream[:moving_rows] = 0.0, 0.0
        u_fixed = u_kin.copy()
        k = self._pack(wake, n_rows, cross, stream, self.core_radius)
        kernels.add_packed_velocity(e, self._buf.packed, k, u_fixed, self._single)
        w2 = wake[2] if n_rows > 1 else wake[1]
        kernels.iterate_launch(e, u_fixed, wake[0], wake[1], w2, n_rows > 1, lat.sep_a, lat.sep_b, le, g_moving,
                               core_moving, step, LAUNCH_RELAXATION, tol, LAUNCH_ITERATIONS)
        # Where the flow puts it: a node launched across the wing is reflected, but none is
        # lifted to the clearance layer (a lift at every launch is a non-smooth constraint on
        # the young sheet that makes the tables' rate terms depend on the amplitude:
        # docs/method.md, "The clearance layer").
        x1 = wake[1, le]
        self._keep_off_wing(e, x1, np.zeros(le.size))
        wake[1, le] = x1

    # ------------------------------------------------------------------ step
    def step(self, v_b, omega_b, dt: float | None = None) -> StepLoads:
        """Advance one step to the new body velocity and rates; return the loads.

        Parameters
        ----------
        v_b : (3,) velocity of the reference point through the air, body axes, m/s.
        omega_b : (3,) body angular velocity (p, q, r), rad/s.
        dt : step, s (default: the nominal step ``time_step * c / reference_speed``).
        """
        v_b = np.asarray(v_b, dtype=float).reshape(3)
        omega_b = np.asarray(omega_b, dtype=float).reshape(3)
        dt = self.dt_nominal if dt is None else float(dt)
        if not (np.all(np.isfinite(v_b)) and np.all(np.isfinite(omega_b)) and np.isfinite(dt) and dt > 0):
            raise ValueError(f"step needs finite v_b, omega_b and dt > 0; got v_b={v_b}, omega_b={omega_b}, dt={dt}")
        lat, b, opt = self.lattice, self._buf, self.options
        n = self.step_count + 1
        speed = float(np.linalg.norm(v_b))
        if speed <= 0:
            raise ValueError("step needs a non-zero body speed |v_b|")

        # Symmetric flight so far keeps the wake symmetric (``SolverOptions.mirror``).
        self._mirrored = self._mirrored and v_b[1] == 0.0 and omega_b[0] == 0.0 and omega_b[2] == 0.0

        # 1. Convect free nodes (rows 1..n_rows).
        penetrations = 0
        max_speed = 0.0
        m = self.n_rows
        if m > 0:
            v_old, w_old = self._last_kinematics
            pts0 = b.wake[1 : m + 1].reshape(-1, 3).copy()
            u1 = self._free_velocity(b.wake, m, v_old, w_old, b.vel)
            if opt.convection == "heun":
                b.wake_scratch[: m + 1] = b.wake[: m + 1]
                b.wake_scratch[1 : m + 1] = (pts0 + dt * u1).reshape(m, -1, 3)
                u2 = self._free_velocity(b.wake_scratch, m, v_b, omega_b, b.vel2)
                step_vel = 0.5 * (u1 + u2)
            else:
                step_vel = u1
            max_speed = float(np.sqrt(np.max(np.sum(step_vel**2, axis=1)))) / speed
            if not np.isfinite(max_speed) or max_speed > opt.max_wake_speed:
                raise VLMDivergenceError(n, "wake node speed", f"max |u| = {max_speed:.3g} U > {opt.max_wake_speed} U")
            new = pts0 + dt * step_vel
            penetrations = self._keep_off_wing(pts0, new, self._free_node_core)
            b.wake[1 : m + 1] = new.reshape(m, -1, 3)

        # 2. Shed a new row: shift the rings, give the newest its parents' circulation (the
        # lagged Kutta condition; the implicit one overwrites it after the solve), launch it.
        keep = min(m, self.max_rows - 1)
        if keep < m:  # the oldest ring row is dropped: keep its impulse for vortex_impulse()
            self._dropped_impulse = self._dropped_impulse + (
                b.gamma_wake[m - 1, :, None] * self._wake_ring_areas(b.wake[m - 1 : m + 1])).sum(axis=(0, 1))
        b.wake[2 : keep + 2] = b.wake[1 : keep + 1].copy()
        b.gamma_wake[1 : keep + 1] = b.gamma_wake[0:keep].copy()
        b.gamma_wake[0] = self.gamma[lat.sep_parent]
        self.n_rows = keep + 1
        self._launch(b.wake, self.n_rows, v_b, omega_b, dt, speed)

        # 3. Solve (implicit Kutta condition: the newest wake rings share the unknowns).  With
        # the lagged condition the wake is known before the solve, so its velocity at the
        # collocation points and at the load points comes from one kernel call.
        k = self._pack(b.wake, self.n_rows, *self._wake_strengths(self.n_rows, include_newest=self._lagged))
        rhs = np.einsum("ij,ij->i", v_b + _cross(omega_b, lat.collocation), lat.normals)
        n_col = lat.n_rings
        targets = self._col_and_mid if self._lagged else lat.collocation
        u_w = np.zeros_like(targets)
        if k:
            self._add_packed(targets, k, u_w, (self._mirror_col_and_mid if self._lagged else self._mirror_col)
                             if self._mirror_ok else None)
            rhs -= np.sum(u_w[:n_col] * lat.normals, axis=1)
        if self._lagged:
            rhs += self._edge_normal @ b.gamma_wake[0]
        gamma_old = self.gamma
        if not np.all(np.isfinite(rhs)):
            raise VLMDivergenceError(n, "boundary-condition right-hand side", "non-finite wake-induced velocity")
        if self._lagged:
            gamma = scipy.linalg.lu_solve(self._lu, rhs)
        else:
            try:
                gamma = scipy.linalg.solve(self._A_bound + self._implicit_columns(b.wake), rhs)
            except (ValueError, np.linalg.LinAlgError) as exc:
                raise VLMDivergenceError(n, "bound circulation", str(exc)) from None
        if not np.all(np.isfinite(gamma)):
            raise VLMDivergenceError(n, "bound circulation", "non-finite solution")
        self.gamma = gamma
        if not self._lagged:
            b.gamma_wake[0] = gamma[lat.sep_parent]

        # 4. Loads.
        force, moment = self._loads(v_b, omega_b, gamma, gamma_old, dt, u_w[n_col:] if self._lagged else None)
        if not (np.all(np.isfinite(force)) and np.all(np.isfinite(moment))):
            raise VLMDivergenceError(n, "loads", "non-finite force or moment")
        self.step_count = n
        self.time += dt
        self._last_kinematics = (v_b, omega_b)
        coefficients = self.coefficients(force, moment, speed)
        return StepLoads(force, moment, coefficients, max_speed, penetrations)

    def _implicit_columns(self, wake):
        """Influence of the newest wake rings (their three free sides) on the bound columns."""
        lat = self.lattice
        a0, b0 = wake[0, lat.sep_a], wake[0, lat.sep_b]
        a1, b1 = wake[1, lat.sep_a], wake[1, lat.sep_b]
        col, nrm = lat.collocation, lat.normals
        sides = kernels.normal_influence(col, nrm, np.concatenate([a0, b1]), np.concatenate([a1, b0]), self._stream_core[0])
        cross = kernels.normal_influence(col, nrm, a1, b1, self._node_row_core[1])
        n_sep = lat.sep_parent.size
        per_sep = sides[:, :n_sep] + cross + sides[:, n_sep:]
        cols = np.zeros((lat.n_rings, lat.n_rings))
        np.add.at(cols.T, lat.sep_parent, per_sep.T)
        return cols

    def _keep_off_wing(self, old, new, core):
        """Keep free nodes off the wing; returns how many were moved.

        A node whose step crossed the wing plane inside the planform is reflected back to its
        side; a node over the planform closer to the plane than the clearance (the core
        radius) is lifted to it, on the side it came from.  The lattice only enforces the
        boundary condition at collocation points, so a sheet allowed to lie on the wing
        between them produces spurious loads.
        """
        z0, z1 = old[:, 2], new[:, 2]
        clearance = self.options.clearance * core[: old.shape[0]]
        near = (z0 * z1 < 0.0) | (np.abs(z1) < clearance)
        if not np.any(near):
            return 0
        idx = np.nonzero(near)[0]
        apex_x = new[idx, 0] - self.options.moment_reference * self.wing.root_chord
        hit = idx[self.wing.contains(apex_x, new[idx, 1])]
        side = np.where(z0[hit] != 0.0, np.sign(z0[hit]), np.sign(z1[hit]))
        side[side == 0.0] = -1.0
        new[hit, 2] = side * np.maximum(np.abs(z1[hit]), clearance[hit])
        return int(hit.size)

    def _loads(self, v_b, omega_b, gamma, gamma_old, dt, u_wake_mid=None):
        """Force (N) and moment (N m) on the wing; ``u_wake_mid``: wake-induced velocity at the
        load points, if known."""
        lat, b = self.lattice, self._buf
        rho = self.density
        mid = self._bseg_mid
        vel = self._mid_from_rings @ gamma - (v_b + _cross(omega_b, mid))
        if self._lagged:
            vel -= self._mid_from_edge @ b.gamma_wake[0]
        if u_wake_mid is not None:
            vel += u_wake_mid
        else:
            k = self._pack(b.wake, self.n_rows, *self._wake_strengths(self.n_rows, include_newest=True))
            if k:
                self._add_packed(mid, k, vel, self._mirror_mid if self._mirror_ok else None)
        g_seg = (self._bseg_incidence @ gamma)[: self._n_load_seg]
        f_seg = rho * g_seg[:, None] * _cross(vel, self._bseg_vec)
        if self.separation:
            f_seg[:, :2] = 0.0  # separated edges: no leading-edge suction, normal force only
        f_unst = -rho * ((gamma - gamma_old) / dt)[:, None] * lat.ring_area
        self._last_normal_forces = (-f_seg[:, 2], -f_unst[:, 2], self._reference_force(np.linalg.norm(v_b)))
        force = f_seg.sum(axis=0) + f_unst.sum(axis=0)
        moment = _cross(mid, f_seg).sum(axis=0) + _cross(lat.ring_centroid, f_unst).sum(axis=0)
        return force, moment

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
        if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 10_000:
            raise ValueError(f"bins must be an integer in [1, 10000], got {bins!r}")
        if self.step_count == 0:
            raise ValueError("spanwise_loading needs at least one step")
        f_seg, f_ring, q_area = self._last_normal_forces
        semispan = 0.5 * self.wing.span
        edges = np.linspace(-1.0, 1.0, bins + 1)
        edges = 0.5 * (edges - edges[::-1])  # exactly antisymmetric
        ya = (self._bseg_mid[:, 1] - 0.5 * self._bseg_vec[:, 1]) / semispan
        yb = (self._bseg_mid[:, 1] + 0.5 * self._bseg_vec[:, 1]) / semispan
        lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
        spread = hi - lo > 1e-12
        overlap = np.clip(np.minimum(hi[spread, None], edges[None, 1:]) - np.maximum(lo[spread, None], edges[None, :-1]),
                          0.0, None)
        total = (f_seg[spread, None] * overlap / (hi - lo)[spread, None]).sum(axis=0)
        points = np.concatenate([lo[~spread], self.lattice.ring_centroid[:, 1] / semispan])
        weights = np.concatenate([f_seg[~spread], f_ring])
        for shift in (-1e-9, 1e-9):  # a point on a boundary (to round-off): half to each strip
            k = np.clip(np.searchsorted(edges, points + shift, side="right") - 1, 0, bins - 1)
            total += np.bincount(k, weights=0.5 * weights, minlength=bins)
        width = 2.0 * semispan / bins
        c_mean = self.wing.area / self.wing.span
        return 0.5 * (edges[1:] + edges[:-1]), total / width / (q_area / self.wing.area * c_mean)

    def _reference_force(self, speed) -> float:
        """Dynamic pressure times wing area at airspeed ``speed``, N (the coefficients' divisor)."""
        return 0.5 * self.density * speed**2 * self.wing.area

    def coefficients(self, force_b, moment_b, speed) -> dict:
        """Six coefficients (docs/conventions.md) from body-axis loads at airspeed ``speed``."""
        w = self.wing
        qS = self._reference_force(speed)
        return {
            "CX": force_b[0] / qS,
            "CY": force_b[1] / qS,
            "CN": -force_b[2] / qS,
            "Cl": moment_b[0] / (qS * w.span),
            "Cm": moment_b[1] / (qS * w.root_chord),
            "Cn": moment_b[2] / (qS * w.span),
        }
