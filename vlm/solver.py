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

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse

from . import _checks, kernels
from .diagnostics import SolverDiagnostics
from .discretisation import Discretisation
from .geometry import Wing
from .lattice import build_lattice
from .operators import bound_operators, separation_line
from .options import SolverOptions
from .resources import check_run_resources
from .symmetry import FLIP, add_mirrored, mirror_map
from .wake import cross as _cross
from .wake import ring_areas

__all__ = ["UnsteadyVLM", "StepLoads", "VLMDivergenceError"]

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
_NO_SEGMENTS = np.zeros(0)  # no bound segments to pack


class VLMDivergenceError(RuntimeError):
    """A run blew up: names the ``step`` and the ``quantity`` that went wrong, with an optional
    ``detail`` (the value, the limit)."""

    def __init__(self, step: int, quantity: str, detail: str = ""):
        self.step = step
        self.quantity = quantity
        super().__init__(f"VLM diverged at step {step}: {quantity}" + (f" ({detail})" if detail else ""))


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


class UnsteadyVLM(SolverDiagnostics):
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

    def __init__(
        self,
        wing: Wing,
        separation: bool = True,
        options: SolverOptions | None = None,
        reference_speed: float = 1.0,
        density: float = 1.0,
    ):
        if not isinstance(wing, Wing):
            raise TypeError(f"wing must be a vlm.Wing (from vlm.delta_wing, ...), got {type(wing).__name__}")
        options = options or SolverOptions()
        if not isinstance(options, SolverOptions):
            raise TypeError(f"options must be a vlm.SolverOptions, got {type(options).__name__}")
        _checks.flag("separation", separation)
        _checks.positive("reference_speed", reference_speed, " of m/s")
        _checks.positive("density", density, " of kg/m^3")
        check_run_resources(wing, options)  # the step, and the memory, before anything large is allocated
        self.wing = wing
        self.separation = bool(separation)
        self.options = options
        self.reference_speed = float(reference_speed)
        self.density = float(density)
        c = wing.root_chord
        self.lattice = lat = build_lattice(wing, self.separation, -wing.moment_reference * c)
        self.discretisation = grid = Discretisation.resolve(wing, options)
        self.dt_nominal = grid.dt(reference_speed)
        self.core_radius, self.shed_core_radius, self.bound_core_radius = (
            grid.core_radius,
            grid.shed_core_radius,
            grid.bound_core_radius,
        )
        self.max_rows, self.rollup_rows = grid.kept_rows, grid.rollup_rows

        # Constant bound-lattice operators and separation-line data.
        self._lagged = options.scheme.kutta == "lagged"
        self._single = options.precision == "mixed"
        self._ops = ops = bound_operators(lat, self._lagged)
        self._sep = separation_line(lat)
        n_sep = lat.sep_parent.size
        n_q = lat.sep_nodes.size
        self._init_mirror()

        rows = self.max_rows
        # Core radius by age: node row r (cross segments, clearance) was shed r steps ago, the
        # streamwise segments between node rows r and r + 1 r + 1/2 steps ago.
        self._node_row_core = grid.core_at_age(np.arange(rows + 2))
        self._stream_core = grid.core_at_age(np.arange(rows + 1) + 0.5)
        # The same, one per packed segment / free node of rows 1.. (sliced to the rows present).
        self._cross_seg_core = np.repeat(self._node_row_core[1:], n_sep)
        self._stream_seg_core = np.repeat(self._stream_core, n_q)
        self._free_node_core = np.repeat(self._node_row_core[1:], n_q)
        n_seg_max = rows * n_sep + rows * n_q + ops.seg_a.shape[0]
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
        e = self._sep.nodes

        def symmetric(points):  # the point set is its own mirror image, exactly
            return np.array_equal(np.unique(points, axis=0), np.unique(points * FLIP, axis=0))

        mid = 0.5 * (self._ops.seg_a + self._ops.seg_b)
        self._mirror_ok = bool(
            self.options.mirror and symmetric(e) and symmetric(mid) and symmetric(self.lattice.collocation)
        )
        self._mirrored = False
        if not self._mirror_ok:
            return
        half, image, on_plane = mirror_map(e)
        offsets = len(e) * np.arange(self.max_rows + 1)[None, :]  # (1, node rows)
        self._mirror_half = half[:, None] + offsets  # (half nodes, node rows): flat indices
        self._mirror_image = image[:, None] + offsets
        self._mirror_on_plane = np.broadcast_to(on_plane[:, None], self._mirror_half.shape)
        # The wake's velocity at the collocation and load points (step 3, _loads).
        self._mirror_col = mirror_map(self.lattice.collocation)
        self._mirror_mid = mirror_map(self._ops.mid)
        n_col = self.lattice.n_rings
        (ch, ci, cp), (mh, mi, mp) = self._mirror_col, self._mirror_mid
        self._mirror_col_and_mid = (
            np.concatenate([ch, mh + n_col]),
            np.concatenate([ci, mi + n_col]),
            np.concatenate([cp, mp]),
        )

    # ------------------------------------------------------------------ state
    def reset(self):
        """Return to rest: no wake, zero circulation."""
        b = self._buf
        b.wake[:] = 0.0
        b.wake[0] = self._sep.nodes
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
        return g[:n_rows] - g[1 : n_rows + 1], np.ascontiguousarray(g[:n_rows] @ self._sep.node_incidence)

    def _pack(self, wake, n_rows, cross, stream, bound_core=None):
        """Pack the wake's segments of circulations ``(cross, stream)`` and, with ``bound_core``
        (m), the bound segments with their current net circulation into the buffer; returns
        the count of live segments."""
        lat = self.lattice
        bound_g = _NO_SEGMENTS if bound_core is None else self._bound_strengths(self.gamma)
        return kernels.pack_lattice_segments(
            wake,
            n_rows,
            lat.sep_a,
            lat.sep_b,
            cross,
            stream,
            self._cross_seg_core,
            self._stream_seg_core,
            self._ops.seg_a,
            self._ops.seg_b,
            bound_g,
            0.0 if bound_core is None else float(bound_core),
            self._buf.packed,
        )

    def _bound_strengths(self, gamma):
        """Net circulation of every bound segment (lagged: edges net of the newest wake ring)."""
        g = self._ops.incidence @ gamma
        if self._lagged:
            g[self._ops.n_load :] -= self._buf.gamma_wake[0]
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
        mirror = (
            self._mirror_half[:, :free_rows].ravel(),
            self._mirror_image[:, :free_rows].ravel(),
            self._mirror_on_plane[:, :free_rows].ravel(),
        )
        add_mirrored(lambda t, o: self._add_induced(t, wake, n_rows, o, self.bound_core_radius), pts, mirror, out)
        return out[: pts.shape[0]]

    def _add_packed(self, targets, count, out, mirror):
        """Add the velocity of the first ``count`` packed segments at ``targets`` to ``out``;
        in symmetric flight summed at one half of them (``mirror``, :func:`vlm.symmetry.mirror_map`)."""

        def add(t, o):
            kernels.add_packed_velocity(t, self._buf.packed, count, o, self._single)

        if self._mirrored:
            add_mirrored(add, targets, mirror, out)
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
        ansari = self._sep.ansari
        if n_rows > 1:
            wake[1, ansari] = edge[ansari] + TRAILING_FRACTION * (wake[2, ansari] - edge[ansari])
        else:
            wake[1, ansari] = edge[ansari] + 0.5 * dt * speed * self._sep.outward[ansari]
        le = self._sep.leading
        if not le.size:
            return
        e = np.ascontiguousarray(edge[le])
        u_kin = -(v_b + _cross(omega_b, e))
        step = self.options.scheme.launch_fraction * dt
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
        kernels.iterate_launch(
            e,
            u_fixed,
            wake[0],
            wake[1],
            w2,
            n_rows > 1,
            lat.sep_a,
            lat.sep_b,
            le,
            g_moving,
            core_moving,
            step,
            LAUNCH_RELAXATION,
            tol,
            LAUNCH_ITERATIONS,
        )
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
            if opt.scheme.convection == "heun":
                b.wake_scratch[: m + 1] = b.wake[: m + 1]
                b.wake_scratch[1 : m + 1] = (pts0 + dt * u1).reshape(m, -1, 3)
                u2 = self._free_velocity(b.wake_scratch, m, v_b, omega_b, b.vel2)
                step_vel = 0.5 * (u1 + u2)
            else:
                step_vel = u1
            max_speed = float(np.sqrt(np.max(np.sum(step_vel**2, axis=1)))) / speed
            if not np.isfinite(max_speed) or max_speed > opt.scheme.max_wake_speed:
                raise VLMDivergenceError(
                    n, "wake node speed", f"max |u| = {max_speed:.3g} U > {opt.scheme.max_wake_speed} U"
                )
            new = pts0 + dt * step_vel
            penetrations = self._keep_off_wing(pts0, new, self._free_node_core)
            b.wake[1 : m + 1] = new.reshape(m, -1, 3)

        # 2. Shed a new row: shift the rings, give the newest its parents' circulation (the
        # lagged Kutta condition; the implicit one overwrites it after the solve), launch it.
        keep = min(m, self.max_rows - 1)
        if keep < m:  # the oldest ring row is dropped: keep its impulse for vortex_impulse()
            self._dropped_impulse = self._dropped_impulse + (
                b.gamma_wake[m - 1, :, None] * ring_areas(b.wake[m - 1 : m + 1], lat.sep_a, lat.sep_b)
            ).sum(axis=(0, 1))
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
        targets = self._ops.col_and_mid if self._lagged else lat.collocation
        u_w = np.zeros_like(targets)
        if k:
            self._add_packed(
                targets,
                k,
                u_w,
                (self._mirror_col_and_mid if self._lagged else self._mirror_col) if self._mirror_ok else None,
            )
            rhs -= np.sum(u_w[:n_col] * lat.normals, axis=1)
        if self._lagged:
            rhs += self._ops.edge_normal @ b.gamma_wake[0]
        gamma_old = self.gamma
        if not np.all(np.isfinite(rhs)):
            raise VLMDivergenceError(n, "boundary-condition right-hand side", "non-finite wake-induced velocity")
        if self._lagged:
            gamma = scipy.linalg.lu_solve(self._ops.lu, rhs)
        else:
            try:
                gamma = scipy.linalg.solve(self._ops.influence + self._implicit_columns(b.wake), rhs)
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
        sides = kernels.normal_influence(
            col, nrm, np.concatenate([a0, b1]), np.concatenate([a1, b0]), self._stream_core[0]
        )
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
        clearance = self.options.scheme.clearance * core[: old.shape[0]]
        near = (z0 * z1 < 0.0) | (np.abs(z1) < clearance)
        if not np.any(near):
            return 0
        idx = np.nonzero(near)[0]
        apex_x = new[idx, 0] - self.wing.moment_reference * self.wing.root_chord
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
        mid = self._ops.mid
        vel = self._ops.mid_from_rings @ gamma - (v_b + _cross(omega_b, mid))
        if self._lagged:
            vel -= self._ops.mid_from_edge @ b.gamma_wake[0]
        if u_wake_mid is not None:
            vel += u_wake_mid
        else:
            k = self._pack(b.wake, self.n_rows, *self._wake_strengths(self.n_rows, include_newest=True))
            if k:
                self._add_packed(mid, k, vel, self._mirror_mid if self._mirror_ok else None)
        g_seg = (self._ops.incidence @ gamma)[: self._ops.n_load]
        f_seg = rho * g_seg[:, None] * _cross(vel, self._ops.vec)
        if self.separation:
            f_seg[:, :2] = 0.0  # separated edges: no leading-edge suction, normal force only
        f_unst = -rho * ((gamma - gamma_old) / dt)[:, None] * lat.ring_area
        self._last_normal_forces = (-f_seg[:, 2], -f_unst[:, 2], self._reference_force(np.linalg.norm(v_b)))
        force = f_seg.sum(axis=0) + f_unst.sum(axis=0)
        moment = _cross(mid, f_seg).sum(axis=0) + _cross(lat.ring_centroid, f_unst).sum(axis=0)
        return force, moment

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
