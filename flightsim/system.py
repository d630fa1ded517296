"""A rig and an aerodynamic block composed into one system of ordinary differential equations.

:class:`FlightSystem` builds, once, the casadi expression of dx/dt for a rig
(:mod:`flightsim.rigs`) under the loads of an aero block (:mod:`flightsim.aero_blocks`):

    dx/dt = rig.derivative(x, loads(rig.kinematics(x), u))

and evaluates it with numbers through the same casadi Function.  For a stateless block
(:class:`flightsim.TableAero`, :class:`flightsim.NoAero`) this is the complete right-hand
side, a pure function ``rhs(t, x, u, params)`` that drops into ``control.nlsys``
(:meth:`FlightSystem.nlsys`).  For the coupled block the VLM's loads are an input (history,
supplied by the fixed-step integrator) and only the state-dependent increments are inside.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ._casadi import Numeric, jit
from .aero_blocks import AeroBlock, SteppedAero, SymbolicAero
from .rigs import Forced, Rig

#: Points per mapped evaluation of the outputs along a trajectory.
_BLOCK = 64
#: Names of the rows of :meth:`FlightSystem.outputs_function` (in order).
OUTPUTS = ("v_cg_b", "omega_b", "force_b", "moment_b", "coefficients", "wing_coefficients", "airdata", "events")


class FlightSystem:
    """A rig driven by an aero block: dx/dt = f(x, u) as one casadi Function.

    Parameters
    ----------
    rig : flightsim.rigs.Rig
        Any rig with states (not :class:`flightsim.Forced`).
    aero : AeroBlock
        :class:`flightsim.TableAero`, :class:`flightsim.NoAero` or :class:`flightsim.CoupledVLMAero`.

    Attributes
    ----------
    state_names, state_units, input_names : tuple of str
        The rig's states and the aircraft's control inputs (rad).
    event_names : tuple of str
        Terminal events of the rig (e.g. ``ground``), then ``table range`` for a table block.
    """

    def __init__(self, rig: Rig, aero: AeroBlock):
        if not isinstance(rig, Rig) or isinstance(rig, Forced):
            raise TypeError(
                f"rig must be a flightsim rig with states (FreeFlight, OneAxisRig), got {type(rig).__name__}"
            )
        if not isinstance(aero, AeroBlock):
            raise TypeError(
                f"aero must be a flightsim aero block (TableAero, CoupledVLMAero, NoAero), got {type(aero).__name__}"
            )
        if not aero.aircraft.same_as(rig.aircraft):
            raise ValueError("the rig and the aero block describe different aircraft")
        self.rig, self.aero = rig, aero
        self.aircraft = aero.aircraft
        self.state_names, self.state_units = tuple(rig.state_names), tuple(rig.state_units)
        self.input_names = aero.control_names
        self.coupled = isinstance(aero, SteppedAero)
        n, m = rig.n_states, len(self.input_names)
        x, u, h = ca.SX.sym("x", n), ca.SX.sym("u", m), ca.SX.sym("history_b", 6)
        v, w = rig.kinematics_sym(x)
        if self.coupled:
            f_inc, m_inc = aero.instantaneous_sym(v, w, u)
            force, moment = f_inc + h[:3], m_inc + h[3:]
            xdot = rig.derivative_sym(x, force, moment)
            self._rhs = ca.Function("rhs_coupled", [x, u, h], [xdot], ["x", "u", "history_b"], ["xdot"])
            # which of the six history loads the state responds to at all (structural Jacobian):
            # the sub-iterations judge convergence on those (a rig takes the others up)
            jac = ca.jacobian(xdot, h).sparsity()
            self.history_coupled = np.array([jac.colind()[j + 1] > jac.colind()[j] for j in range(6)])
            self._kinematics = Numeric(ca.Function("kinematics", [x], [v, w]))
            self._project = Numeric(ca.Function("project", [x], [rig.project_sym(x)]))
            events = rig.events_sym(x)
            self.event_names = tuple(events)
            self._events = Numeric(
                ca.Function("events", [x], [ca.vertcat(*[e[0] for e in events.values()]) if events else ca.DM.zeros(0)])
            )
            self._event_info = events
        else:
            if not isinstance(aero, SymbolicAero):  # pragma: no cover - guarded above
                raise TypeError("aero block has no symbolic form")
            out = aero.symbolic(v, w, u)
            xdot = rig.derivative_sym(x, out["force_b"], out["moment_b"])
            self._rhs = ca.Function("rhs", [x, u], [xdot], ["x", "u"], ["xdot"])
            events = rig.events_sym(x)
            self.event_names = tuple(events)
            self._event_info = events
            ev = ca.vertcat(*[e[0] for e in events.values()]) if events else ca.DM.zeros(0)
            self._outputs = ca.Function(
                "outputs",
                [x, u],
                [
                    v,
                    w,
                    out["force_b"],
                    out["moment_b"],
                    out["coefficients"],
                    out["wing_coefficients"],
                    out["airdata"],
                    ev,
                ],
                ["x", "u"],
                list(OUTPUTS),
            )
            self._outputs_numeric = Numeric(self._outputs)
            self._outputs_block = Numeric(self._outputs.map(_BLOCK))
        self._rhs_numeric = Numeric(self._rhs)
        self._x_sym, self._u_sym = x, u
        self._rk4 = {}

    def events_crossed(self, before, after) -> np.ndarray:
        """Which of the rig's terminal events fired between two samples: ``before`` and
        ``after`` are (n, n_events) event values (``outputs()["events"]``), the result (n,
        n_events) booleans.  An event fires when its value crosses zero in its direction (a
        value that reaches zero from the allowed side counts), as solve_ivp's events do."""
        before, after = np.atleast_2d(np.asarray(before, dtype=float)), np.atleast_2d(np.asarray(after, dtype=float))
        falling = np.array([self._event_info[name][1] < 0 for name in self.event_names], dtype=bool)
        return np.where(falling, (before > 0) & (after <= 0), (before < 0) & (after >= 0))

    # ------------------------------------------------------------------ functions
    def rhs_function(self) -> ca.Function:
        """dx/dt as a casadi Function: ``(x, u) -> xdot`` (coupled: ``(x, u, history_b) -> xdot``)."""
        return self._rhs

    def outputs_function(self) -> ca.Function:
        """``(x, u) ->`` :data:`OUTPUTS` (stateless blocks): the kinematics, loads, air data and
        the rig's event expressions."""
        if self.coupled:
            raise TypeError("the coupled block's loads are history: they have no function of the state")
        return self._outputs

    def rhs(self, t, x, u=None, params=None) -> np.ndarray:
        """dx/dt at (t, x, u): the python-control ``updfcn(t, x, u, params)`` signature.

        Pure: the result depends on x and u only (t and params are not used; the system is
        autonomous and its data are fixed at construction).  Outside the tables' range the
        model clamps (see :class:`flightsim.TableAero`); :meth:`check` raises there.
        """
        if self.coupled:
            raise TypeError("the coupled block's loads are history: use simulate() (fixed step), not rhs()")
        uu = np.zeros(len(self.input_names)) if u is None else u
        return self._rhs_numeric(x, uu)[0]

    def rhs_with_history(self, x, u, history_b) -> np.ndarray:
        """dx/dt of the coupled system with the VLM's loads about the centre of mass (6,) given."""
        return self._rhs_numeric(x, u, history_b)[0]

    def outputs(self, x, u=None) -> dict:
        """Kinematics, loads and air data at one state (stateless blocks): dict of :data:`OUTPUTS`."""
        uu = np.zeros(len(self.input_names)) if u is None else u
        return dict(zip(OUTPUTS, self._outputs_numeric(x, uu)))

    def outputs_along(self, states, inputs) -> dict:
        """:meth:`outputs` along a trajectory: ``states`` (n, n_x), ``inputs`` (n, n_u);
        each entry an array (n, size)."""
        states = np.asarray(states, dtype=float).reshape(-1, self.rig.n_states)
        inputs = np.asarray(inputs, dtype=float).reshape(states.shape[0], len(self.input_names))
        n = states.shape[0]
        parts = {k: [] for k in OUTPUTS}
        for start in range(0, n, _BLOCK):
            stop = min(start + _BLOCK, n)
            xs = np.zeros((_BLOCK, self.rig.n_states))
            us = np.zeros((_BLOCK, len(self.input_names)))
            xs[: stop - start], us[: stop - start] = states[start:stop], inputs[start:stop]
            if stop - start < _BLOCK:  # pad with a valid point so that the model never sees zeros
                xs[stop - start :], us[stop - start :] = states[start], inputs[start]
            out = self._outputs_block(xs, us)
            for k, o in zip(OUTPUTS, out):
                o = o.reshape(_BLOCK, -1)
                parts[k].append(o[: stop - start])
        return {k: np.concatenate(v, axis=0) if v else np.zeros((0, 0)) for k, v in parts.items()}

    def check(self, x, u=None):
        """Raise ValueError if (x, u) lies outside the aero block's valid range (message names it)."""
        out = self.outputs(x, u)
        bad = self.aero.range_violation(out["airdata"])
        if bad:
            raise ValueError(bad)

    def rk4_function(self, n_steps: int, compiled: bool = True) -> Numeric:
        """``n_steps`` classical Runge-Kutta steps and the outputs after each, as one Function.

        ``(x0, u, h) -> (X, *OUTPUTS)``: ``u`` (n_u x n_steps) holds the input of each step
        (held over it), ``h`` is the step (s); ``X`` (n_x x n_steps) is the state after each
        step (projected by ``rig.project_sym``: a unit quaternion) and the :data:`OUTPUTS`
        are evaluated there (each size x n_steps).  Returned
        wrapped for numeric calls (rows = steps); ``.function`` is the casadi Function.
        ``compiled`` compiles it with casadi's jit and a C compiler (built once per system
        and size; without a compiler the virtual machine is used).
        """
        key = (int(n_steps), bool(compiled))
        if key not in self._rk4:
            if self.coupled:
                raise TypeError("the coupled block's loads are history: no compiled integrator")
            n = int(n_steps)
            x, u = self._x_sym, self._u_sym
            h = ca.SX.sym("h")
            f = self._rhs
            k1 = f(x, u)
            k2 = f(x + 0.5 * h * k1, u)
            k3 = f(x + 0.5 * h * k2, u)
            k4 = f(x + h * k3, u)
            step = ca.Function(
                "rk4_step",
                [x, u, h],
                [self.rig.project_sym(x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4))],
                ["x", "u", "h"],
                ["xf"],
            )
            X0 = ca.MX.sym("x0", x.shape[0])
            U = ca.MX.sym("u", u.shape[0], n)
            H = ca.MX.sym("h")
            # mapaccum maps the non-accumulated inputs: h is given per step (a 1 x n row)
            X = step.mapaccum("rk4", n)(X0, U, ca.repmat(H, 1, n))
            outs = self._outputs.map(n)(X, U)
            fun = ca.Function("rk4_steps", [X0, U, H], [X, *outs], ["x0", "u", "h"], ["X", *OUTPUTS])
            self._rk4[key] = Numeric(jit(fun) if compiled else fun)
        return self._rk4[key]

    # ------------------------------------------------------------------ python-control
    def nlsys(self, name: str = "flightsim", **kwargs):
        """This system as a ``control.NonlinearIOSystem``: states and inputs named, outputs the states.

        Extra keyword arguments go to ``control.nlsys``.
        """
        import control

        if self.coupled:
            raise TypeError("the coupled block's loads are history: it is not an ODE system")
        return control.nlsys(
            self.rhs,
            None,
            states=list(self.state_names),
            inputs=list(self.input_names) or 0,
            outputs=list(self.state_names),
            name=name,
            **kwargs,
        )

    def __repr__(self):
        return f"FlightSystem({self.rig!r}, {self.aero!r})"
