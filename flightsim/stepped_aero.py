"""Stepped aero blocks: loads that carry state from step to step (the VLM stepped with the
body, :class:`CoupledVLMAero`; the paper's Fig. 1a), behind the interface of
:class:`flightsim.aero_blocks.AeroBlock` (importable from there too).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

import vlm
from vlm import _checks
from vlm import COEFFICIENTS

from ._casadi import Numeric
from .aero_blocks import AeroBlock, AeroLoads, _coefficients_sym
from .aircraft import Aircraft, transfer_sym
from .airdata import AIRDATA, eq1_inputs_sym


@dataclass(frozen=True, eq=False)
class Step:
    """One step of a :class:`SteppedAero`, taken on its own copy of the block's state.

    Attributes
    ----------
    state : object
        The block's history after the step (for the VLM: the solver with its wake).
    time : float
        Time at the end of the step, s.
    history_b : ndarray (6,)
        The history-dependent loads about the centre of mass: force (N) and moment (N m), B.
    wing_coefficients : dict
        The wing's coefficients about its reference point.
    airdata : ndarray (6,)
        :data:`flightsim.airdata.AIRDATA` of the reference point.
    kinematics : (ndarray (3,), ndarray (3,))
        The motion (v_cg_b, omega_b) the step was taken to.
    """

    state: object
    time: float
    history_b: np.ndarray
    wing_coefficients: dict
    airdata: np.ndarray
    kinematics: tuple


class SteppedAero(AeroBlock):
    """A block with history, advanced one fixed step at a time (the coupled mode's interface).

    The loads split into a history part, produced by a step (:meth:`_take_step` on a state
    object that can be copied), and a state-only part (:meth:`instantaneous_sym`: the
    aircraft's increments), which the integrator evaluates at every stage.  A step is taken
    to the motion at its end (as :func:`vlm.simulate` does).  :meth:`advance` steps the block
    itself; :meth:`trial` steps a deep copy of its state and :meth:`commit` keeps such a
    trial (sub-iterations).  Subclasses set :attr:`dt`, :attr:`_state` and :attr:`_r` and
    implement :meth:`_take_step` and :meth:`_state_time`.
    """

    dt: float

    def _setup(self):
        """Numeric helpers of the reference point, the transfer and the increments (call once)."""
        ac = self.aircraft
        self._r = self.r_cg_to_ref_b
        self._last: Step | None = None
        v = ca.SX.sym("v_cg_b", 3)
        w = ca.SX.sym("omega_b", 3)
        r = ca.DM(self._r)
        v_ref = v + ca.vertcat(w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0])
        air = eq1_inputs_sym(v_ref, w, ac.span)
        self._kin = Numeric(ca.Function("reference_point", [v, w], [v_ref, ca.vertcat(*air)]))
        f = ca.SX.sym("f_ref_b", 3)
        m = ca.SX.sym("m_ref_b", 3)
        self._transfer = Numeric(ca.Function("to_cg", [f, m], [ca.vertcat(f, transfer_sym(f, m, r))]))
        u = ca.SX.sym("u", len(self.control_names))
        f_inc, m_inc, _ = ac.increment_loads_sym(v, w, u)
        self._inc = Numeric(ca.Function("increments", [v, w, u], [ca.vertcat(f_inc, m_inc)]))
        self._coef = Numeric(
            ca.Function("coefficients", [v, f, m], [ca.vertcat(*_coefficients_sym(f, m, ca.sqrt(ca.sumsqr(v)), ac))])
        )

    def _take_step(self, state, dt, v_ref_b, omega_b, airdata):  # pragma: no cover - interface
        """Advance ``state`` in place by ``dt`` to the reference point's motion; return
        (force_ref_b (3,), moment_ref_b (3,), wing coefficients dict)."""
        raise NotImplementedError

    def _state_time(self, state) -> float:  # pragma: no cover - interface
        raise NotImplementedError

    @property
    def time(self) -> float:
        """Time of the last step, s (0 at rest)."""
        return float(self._state_time(self._state))

    def instantaneous_sym(self, v_cg_b, omega_b, u):
        """The state-only part of the loads (the aircraft's increments): casadi (force_b, moment_b)."""
        f, m, _ = self.aircraft.increment_loads_sym(v_cg_b, omega_b, u)
        return f, m

    def _step_on(self, state, t, v_cg_b, omega_b) -> Step:
        now = self._state_time(state)
        dt = t - now
        if not dt > 1e-12 * max(1.0, abs(t)):
            raise ValueError(
                f"the block is at t = {now!r} s; a step needs a later time, got {t!r} (its history cannot be re-run)"
            )
        if abs(dt - self.dt) <= 1e-9 * self.dt:
            dt = self.dt  # the nominal step exactly, whatever the rounding of the times
        v_ref, air = self._kin(v_cg_b, omega_b)
        force, moment, wing = self._take_step(state, dt, v_ref, omega_b, air)
        history = self._transfer(force, moment)[0]
        return Step(
            state,
            float(self._state_time(state)),
            history,
            dict(wing),
            air,
            (np.array(v_cg_b, dtype=float), np.array(omega_b, dtype=float)),
        )

    def trial(self, t, v_cg_b, omega_b) -> Step:
        """Take the next step (to time ``t``) on a copy of the state, leaving the block unchanged."""
        return self._step_on(copy.deepcopy(self._state), float(t), v_cg_b, omega_b)

    def commit(self, step: Step):
        """Make a :meth:`trial` step the block's own."""
        self._state = step.state
        self._last = step

    def advance(self, t, v_cg_b, omega_b) -> Step:
        """Advance the block itself by one step, to time ``t``."""
        step = self._step_on(self._state, float(t), v_cg_b, omega_b)
        self._last = step
        return step

    def assemble(self, step: Step, u) -> AeroLoads:
        """Total loads of a step: its history loads plus the increments at its motion."""
        v, w = step.kinematics
        inc = self._inc(v, w, u)[0]
        total = step.history_b + inc
        coeff = self._coef(v, total[:3], total[3:])[0]
        return AeroLoads(
            total[:3].copy(),
            total[3:].copy(),
            dict(zip(COEFFICIENTS, coeff.tolist())),
            dict(step.wing_coefficients),
            dict(zip(AIRDATA, step.airdata.tolist())),
        )

    def loads(self, t, v_cg_b, omega_b, u=None) -> AeroLoads:
        """Advance the block to time ``t`` with this motion and return the loads.

        A call at the time of the last step with the same motion returns that step's loads;
        with another motion it raises ValueError (the step cannot be re-run).
        """
        v = _checks.vector("v_cg_b", v_cg_b, 3, " (m/s, body axes)")
        w = _checks.vector("omega_b", omega_b, 3, " (rad/s, body axes)")
        uu = self._controls(u)
        t = float(t)
        last = self._last
        if last is not None and abs(t - last.time) <= 1e-9 * self.dt:
            if not (np.array_equal(last.kinematics[0], v) and np.array_equal(last.kinematics[1], w)):
                raise ValueError(
                    f"the block already stepped to t = {t!r} s with another motion; its history cannot be re-run"
                )
            return self.assemble(last, uu)
        return self.assemble(self.advance(t, v, w), uu)


class CoupledVLMAero(SteppedAero):
    """The vortex-lattice method advanced step by step with the body (the paper's Fig. 1a).

    Parameters
    ----------
    wing : vlm.Wing
        The planform; its S, b and root chord must be the aircraft's.
    aircraft : Aircraft
    separation : bool
        Leading-edge separation on (default) or off (attached flow).
    options : vlm.SolverOptions
        Numerical settings.  The wing's ``moment_reference`` is the reference point R.
    speed : float
        Reference speed (m/s) of the fixed step ``dt = time_step * c / speed`` (the VLM's
        nominal step at that speed) and of the core radius and wake length.

    Notes
    -----
    The VLM's wake is history: each call of :meth:`loads` at a later time advances it by one
    step (to the motion given, at the end of the step, as :func:`vlm.simulate` does), and a
    call at the same time returns the same loads.  :func:`flightsim.simulate` drives it with
    a fixed step of :attr:`dt` and an explicit or sub-iterated hand-off
    (:class:`flightsim.CouplingOptions`); sub-iterations take trial steps on copies of the
    solver (:meth:`trial`, Python's deepcopy: no access to the solver's internals) and keep
    the accepted one (:meth:`commit`).  The wing loads are about R and transferred to the
    centre of mass; the aircraft's increments are added at every integrator stage.  The VLM
    does not need the air data; they are computed (with
    :func:`flightsim.airdata.eq1_inputs_sym`) for the trajectories.
    """

    def __init__(
        self,
        wing: vlm.Wing,
        aircraft: Aircraft,
        *,
        separation: bool = True,
        options: vlm.SolverOptions | None = None,
        speed: float = 1.0,
    ):
        if not isinstance(wing, vlm.Wing):
            raise TypeError(f"wing must be a vlm.Wing, got {type(wing).__name__}")
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        for name, a, w in (
            ("area", aircraft.area, wing.area),
            ("span", aircraft.span, wing.span),
            ("chord", aircraft.chord, wing.root_chord),
        ):
            if not math.isclose(a, w, rel_tol=1e-9):
                raise ValueError(f"the aircraft's {name} {a:.6g} is not the wing's {w:.6g}")
        _checks.positive("speed", speed, " of m/s")
        self.wing = wing
        self.aircraft = aircraft
        self.separation = bool(separation)
        self.options = options or vlm.SolverOptions()
        self.speed = float(speed)
        self.moment_reference = float(wing.moment_reference)
        self._state = vlm.UnsteadyVLM(
            wing, separation=self.separation, options=self.options, reference_speed=self.speed, density=aircraft.density
        )
        self.dt = float(self._state.dt_nominal)
        self._setup()

    @property
    def solver(self) -> vlm.UnsteadyVLM:
        """The live solver (replaced by :meth:`commit`)."""
        return self._state

    def _state_time(self, state):
        return state.time

    def _take_step(self, state, dt, v_ref_b, omega_b, airdata):
        loads = state.step(v_ref_b, omega_b, dt)
        return loads.force_b, loads.moment_b, loads.coefficients

    def reset(self):
        """Back to rest: no wake, time 0."""
        self._state.reset()
        self._last = None

    def __repr__(self):
        return (
            f"CoupledVLMAero({self.wing.name!r}, separation={self.separation}, dt={self.dt:.4g} s, "
            f"aircraft={self.aircraft.name!r})"
        )
