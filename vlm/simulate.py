"""Batch runs of a prescribed motion from an impulsive start, and their results."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _checks
from .coefficients import COEFFICIENTS
from .geometry import LEADING, Wing
from .kinematics import body_rates, body_velocity
from .motion import Motion, MotionState
from .options import SolverOptions
from .solver import UnsteadyVLM
from .wake import circulation_centroids, separation_node_incidence, streamwise_crossings


@dataclass(frozen=True, eq=False)
class WakeSnapshot:
    """Wake geometry at one step (body axes, origin at the moment reference point, m).

    Attributes
    ----------
    step, travel : the step number and the chords travelled, U t / c.
    nodes : (rows + 1, n_sep_nodes, 3) free node rows, row 0 on the separation line, m.
    gamma : (rows, n_sep) ring circulations, newest first, m^2/s.
    sep_a, sep_b, sep_kind : (n_sep,) the node columns of each separation segment and its
        edge kind (leading, trailing, side).
    """

    step: int
    travel: float
    nodes: np.ndarray  # (rows + 1, n_sep_nodes, 3); row 0 on the separation line
    gamma: np.ndarray  # (rows, n_sep) ring circulations, newest first
    sep_a: np.ndarray  # (n_sep,) node columns of each separation segment
    sep_b: np.ndarray
    sep_kind: np.ndarray

    def crossflow(self, plane_x: float) -> dict:
        """The leading-edge sheets where they cross the crossflow plane x_B = ``plane_x`` (m).

        Returns, for ``"starboard"`` (y > 0) and ``"port"`` (y < 0):
        ``"trace"``, the (k, 2) points (y, z) in body axes (m) where the sheet's node columns
        cross the plane, in the order the columns leave the edge from the plane forward to the
        apex (the cut of the sheet from its edge inward: a spiral once it rolls up); and
        ``"core"``, ``(y, z, gamma)``: the net circulation of every free sheet crossing the
        plane along +x_B (m^2/s) and its weighted centroid (m), as
        :meth:`UnsteadyVLM.free_vorticity_centroid`.
        """
        incidence = separation_node_incidence(self.sep_a, self.sep_b, self.nodes.shape[1])
        p, hit, gx = streamwise_crossings(self.nodes, self.gamma @ incidence, float(plane_x))
        cores = circulation_centroids(p, gx)
        leading = self.sep_kind == LEADING
        columns = np.unique(np.concatenate([self.sep_a[leading], self.sep_b[leading]]))
        edge = self.nodes[0]
        out = {}
        for side, sign in (("starboard", 1.0), ("port", -1.0)):
            cols = columns[(sign * edge[columns, 1] > 0.0) & hit[:, columns].any(axis=0)]
            cols = cols[np.argsort(edge[cols, 0])]  # from the plane forward to the apex
            first = np.argmax(hit[:, cols], axis=0)
            out[side] = {"trace": p[first, cols][:, 1:3].reshape(-1, 2), "core": cores[side]}
        return out


@dataclass(frozen=True, eq=False)
class VLMResult:
    """Histories of one run, sampled at the end of every step.

    Attributes
    ----------
    wing, motion, separation, speed, options : the run's inputs (``speed`` U, m/s).
    time : (n,) s.   travel : (n,) chords travelled, U t / c.
    sigma, psi, phi : (n,) rad.   sigma_dot, psi_dot, phi_dot : (n,) rad/s.
    coefficients : dict of (n,) arrays, keys CX, CY, CN, Cl, Cm, Cn (docs/conventions.md).
    max_wake_speed : (n,) largest free-node speed relative to the body, in units of U.
    penetrations : (n,) free nodes reflected off the wing that step.
    steady : bool or None; for runs stopped on a steady-state test, whether it was met.
    snapshots : list of WakeSnapshot (those asked for).
    spanwise : ``(eta, cn_c)`` at the last step, :meth:`UnsteadyVLM.spanwise_loading`
        (one strip per chordwise row).
    """

    wing: Wing
    motion: Motion
    separation: bool
    speed: float
    options: SolverOptions
    time: np.ndarray
    travel: np.ndarray
    sigma: np.ndarray
    psi: np.ndarray
    phi: np.ndarray
    sigma_dot: np.ndarray
    psi_dot: np.ndarray
    phi_dot: np.ndarray
    coefficients: dict
    max_wake_speed: np.ndarray
    penetrations: np.ndarray
    steady: bool | None = None
    snapshots: list = field(default_factory=list)
    spanwise: tuple | None = None

    def final(self) -> dict:
        """The six coefficients at the last step."""
        return {k: float(v[-1]) for k, v in self.coefficients.items()}


def steady_state_reached(history: dict, window: int, tolerance: float) -> bool:
    """True when every coefficient varied by less than ``tolerance`` over the last ``window`` steps."""
    for v in history.values():
        if len(v) < window:
            return False
        tail = np.asarray(v[-window:])
        if tail.max() - tail.min() > tolerance:
            return False
    return True


#: Largest |sigma| (deg) the method is validated for: up to where vortex breakdown, which an
#: inviscid sheet does not model (the paper excludes it too), reaches the trailing edge of the
#: slender deltas studied here (about 38-40 deg for a 76 deg sweep in the compilations of
#: breakdown location against sweep, e.g. Nelson & Pelletier, Prog. Aerosp. Sci. 39, 2003;
#: recalled, approximate).  Attached flow is compared with theory at small incidence only.
VALIDATED_SIGMA_DEG = 40.0


class OutsideValidatedRangeWarning(UserWarning):
    """A run or a table build reaches incidences the method is not validated for."""


def validated_range_warning(sigma_max: float, what: str) -> None:
    """Warn (``OutsideValidatedRangeWarning``) if |sigma| reaches ``sigma_max`` (rad) above
    ``VALIDATED_SIGMA_DEG``; ``what`` names the run or the build."""
    if math.degrees(abs(sigma_max)) > VALIDATED_SIGMA_DEG + 1e-9:
        warnings.warn(
            f"{what} reaches |sigma| = {math.degrees(abs(sigma_max)):.4g} deg; the method is validated up "
            f"to {VALIDATED_SIGMA_DEG:g} deg (vlm.simulate.VALIDATED_SIGMA_DEG: vortex breakdown is not "
            "modelled): treat the loads beyond as unvalidated",
            OutsideValidatedRangeWarning,
            stacklevel=3,
        )


def _check_state(state, step: int, t: float) -> None:
    """Stop a run whose motion leaves the angles the solver takes (checked every step: a
    prescribed motion is only checked at t = 0 on construction)."""
    values = tuple(state)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(
            f"the motion's state at step {step} (t = {t:.6g} s) is not finite: {dict(zip(MotionState._fields, values))}"
        )
    if not abs(state.sigma) < 0.5 * math.pi:
        raise ValueError(
            f"the motion's sigma at step {step} (t = {t:.6g} s) is {state.sigma!r} rad "
            f"({math.degrees(state.sigma):.4g} deg), outside (-pi/2, pi/2)"
        )


def simulate(
    wing: Wing,
    motion: Motion,
    travel: float | None = None,
    separation: bool = True,
    speed: float = 1.0,
    options: SolverOptions | None = None,
    snapshots=(),
    steady_tolerance: float = 1e-3,
    max_travel: float = 30.0,
    progress: bool = False,
) -> VLMResult:
    """Run ``motion`` from an impulsive start and return the coefficient histories.

    Parameters
    ----------
    wing : Wing
    motion : Motion
        Prescribed angles and rates (``vlm.Steady``, ``vlm.Coning``, ...).
    travel : float or None
        Chords to travel (U t / c).  None: only for motions steady in body axes (steady
        flight, steady coning): run until every coefficient varies by less than
        ``steady_tolerance`` over one chord of travel, or ``max_travel``.
    separation : bool
        Leading-edge separation on (free sheets from every sharp edge) or off (attached flow,
        trailing-edge wake only).
    speed : float
        Flight speed U, m/s.  With U = 1 m/s and c = 1 m, time equals chords travelled.
    options : SolverOptions
    snapshots : iterable of float
        Chords of travel at which to keep a copy of the wake (the nearest later step).
    progress : bool
        Show a progress bar (tqdm).
    """
    if not isinstance(motion, Motion):
        raise TypeError(f"motion must be a vlm motion (vlm.Steady, vlm.Coning, ...), got {type(motion).__name__}")
    _checks.positive("speed", speed, " of m/s")
    if travel is None and not motion.steady_in_body_axes:
        raise ValueError(
            f"travel (chords) is required for {type(motion).__name__}: only steady motions stop by themselves"
        )
    if travel is not None:
        _checks.positive("travel (chords)", travel)
    _checks.positive("max_travel (chords)", max_travel)
    _checks.positive("steady_tolerance", steady_tolerance)
    _checks.flag("separation", separation)
    _checks.flag("progress", progress)
    try:
        wanted = sorted(float(s) for s in snapshots)
    except (TypeError, ValueError):
        raise ValueError(f"snapshots must be chords of travel (numbers), got {snapshots!r}") from None
    if not all(np.isfinite(w) and w >= 0 for w in wanted):
        raise ValueError(f"snapshots must be finite chords of travel >= 0, got {list(snapshots)!r}")
    options = options or SolverOptions()
    solver = UnsteadyVLM(wing, separation=separation, options=options, reference_speed=speed)
    c = wing.root_chord
    grid = solver.discretisation
    per_step = grid.chords_per_step
    dt = solver.dt_nominal
    n_steps = grid.steps(travel if travel is not None else max_travel)
    window = max(2, int(np.ceil(1.0 / per_step)))

    states = {k: [] for k in ("sigma", "psi", "phi", "sigma_dot", "psi_dot", "phi_dot")}
    history = {k: [] for k in COEFFICIENTS}
    max_speed, penetrations, kept = [], [], []
    steady = None
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_steps, desc=f"VLM {type(motion).__name__}", unit="step", leave=False)
    for n in range(1, n_steps + 1):
        t = n * dt
        st = motion.state(t)
        _check_state(st, n, t)
        v_b = body_velocity(speed, st.sigma, st.psi)
        w_b = body_rates(st.sigma, st.psi, st.sigma_dot, st.psi_dot, st.phi_dot)
        loads = solver.step(v_b, w_b, dt)
        for k, v in zip(states, st):
            states[k].append(float(v))
        for k in COEFFICIENTS:
            history[k].append(loads.coefficients[k])
        max_speed.append(loads.max_wake_speed)
        penetrations.append(loads.penetrations)
        if wanted and n * per_step >= wanted[0] - 1e-9:
            while wanted and n * per_step >= wanted[0] - 1e-9:
                wanted.pop(0)
            lat = solver.lattice
            kept.append(
                WakeSnapshot(n, n * per_step, solver.wake_nodes, solver.wake_gamma, lat.sep_a, lat.sep_b, lat.sep_kind)
            )
        if bar is not None:
            bar.update(1)
        if (
            travel is None
            and n * per_step >= options.wake_length
            and steady_state_reached(history, window, steady_tolerance)
        ):
            steady = True
            break
    else:
        if travel is None:
            steady = False
    if bar is not None:
        bar.close()
    if states["sigma"]:
        validated_range_warning(max(map(abs, states["sigma"])), f"this {type(motion).__name__} run")

    n = len(history["CN"])
    time = dt * np.arange(1, n + 1)
    return VLMResult(
        wing=wing,
        motion=motion,
        separation=bool(separation),
        speed=float(speed),
        options=options,
        time=time,
        travel=time * speed / c,
        **{k: np.array(v) for k, v in states.items()},
        coefficients={k: np.array(v) for k, v in history.items()},
        max_wake_speed=np.array(max_speed),
        penetrations=np.array(penetrations, dtype=int),
        steady=steady,
        snapshots=kept,
        spanwise=solver.spanwise_loading() if n else None,
    )
