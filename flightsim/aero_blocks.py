"""Aerodynamic blocks: the motion of the body in, body-axis force and moment out.

Every block has one small interface (:class:`AeroBlock`)::

    block.loads(t, v_cg_b, omega_b, u) -> AeroLoads

with ``v_cg_b`` the velocity of the centre of mass through the (still) air and ``omega_b``
the body rates, both in body axes B (x forward, y starboard, z down), and ``u`` the control
inputs (rad).  The loads are the force in B and the moment **about the centre of mass** in B.

* :class:`TableAero` (the paper's Fig. 1b): Eq. (1) through :class:`aero.TobakSchiffModel`.
  Stateless; also available as casadi expressions (:meth:`SymbolicAero.symbolic`), from which
  the simulator builds its compiled right-hand side.
* :class:`CoupledVLMAero` (the paper's Fig. 1a): a live :class:`vlm.UnsteadyVLM` advanced one
  step per call.  Its wake is history, so it is stepped by the fixed-step integrator of
  :mod:`flightsim.integrate`, never re-run for sub-stages (the interface of such blocks is
  :class:`SteppedAero`; both in :mod:`flightsim.stepped_aero`, importable from here).
* :class:`NoAero`: no aerodynamic loads at all (vacuum), for checks of the rigid body.

Moment reference and centre of mass.  The tables and the VLM give loads about their moment
reference point R on the root chord (x / c aft of the apex: ``model.moment_reference``,
``vlm.Wing.moment_reference``).  Both blocks evaluate the aerodynamics with the
velocity of R, v_R = v_cg + omega x r_cg->R (so sigma and psi are those of the point the
tables were built about, and rotation about the centre of mass appears as rotation about R
plus the translation of R), and transfer the resulting loads exactly to the centre of mass:
M_cg = M_R + r_cg->R x F.  Neither block moves the rate terms of the tables.  The aircraft's
coefficient increments (fin, friction drag, effectors; :class:`flightsim.Aircraft`) are
added about the centre of mass.

The inputs of Eq. (1) come from :func:`flightsim.airdata.eq1_inputs_sym` (the one
definition; docs/flightsim.md section 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from vlm import _checks

import aero
from vlm import COEFFICIENTS

from ._casadi import Numeric
from .aircraft import Aircraft, transfer_sym
from .airdata import AIRDATA, SIGMA_FLOOR, eq1_inputs_sym

#: Tolerance of the table-range check (rad for the angles, rate b/2U for the rates): values
#: this close outside the grid are round-off (for example a rig at a grid node) and are
#: clamped silently.
RANGE_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class AeroLoads:
    """Loads of one evaluation.

    Attributes
    ----------
    force_b : ndarray (3,)
        Aerodynamic force, body axes, N (gravity excluded).
    moment_b : ndarray (3,)
        Moment about the centre of mass, body axes, N m.
    coefficients : dict of str -> float
        The six total coefficients of ``force_b`` and ``moment_b`` (about the centre of mass,
        on the centre of mass's airspeed; docs/conventions.md section 5).
    wing_coefficients : dict of str -> float
        The wing's own coefficients about its moment reference point, on that point's
        airspeed: Eq. (1) for :class:`TableAero`, the VLM's for :class:`CoupledVLMAero`.
    airdata : dict of str -> float
        :data:`flightsim.airdata.AIRDATA` of the moment reference point (the Eq. (1) inputs).
    """

    force_b: np.ndarray
    moment_b: np.ndarray
    coefficients: dict
    wing_coefficients: dict
    airdata: dict


def _coefficients_sym(force_b, moment_b, speed, aircraft):
    """The six coefficients (COEFFICIENTS order) of a load about the centre of mass (casadi)."""
    qs = 0.5 * aircraft.density * speed * speed * aircraft.area
    return [
        force_b[0] / qs,
        force_b[1] / qs,
        -force_b[2] / qs,
        moment_b[0] / (qs * aircraft.span),
        moment_b[1] / (qs * aircraft.chord),
        moment_b[2] / (qs * aircraft.span),
    ]


class AeroBlock:
    """Interface of the aerodynamic blocks (see the module docstring).

    Attributes
    ----------
    aircraft : Aircraft
    moment_reference : float
        The wing loads' moment reference point, x / c aft of the apex.
    """

    aircraft: Aircraft
    moment_reference: float

    @property
    def control_names(self) -> tuple:
        """Names of the control inputs u (rad), in order."""
        return self.aircraft.control_names

    @property
    def r_cg_to_ref_b(self) -> np.ndarray:
        """Vector from the centre of mass to the moment reference point, body axes, m."""
        return self.aircraft.r_cg_to_point_b(self.moment_reference)

    def _controls(self, u):
        n = len(self.control_names)
        if u is None:
            return np.zeros(n)
        a = np.asarray(u, dtype=float).reshape(-1)
        if a.shape != (n,) or not np.all(np.isfinite(a)):
            raise ValueError(f"u must be {n} finite control inputs {self.control_names} (rad), got {u!r}")
        return a

    def loads(self, t, v_cg_b, omega_b, u=None) -> AeroLoads:  # pragma: no cover - interface
        raise NotImplementedError


class SymbolicAero(AeroBlock):
    """A stateless block written in casadi: :meth:`symbolic` is its definition.

    Subclasses implement :meth:`_wing_sym` (the wing's own loads about the reference point).
    """

    def _wing_sym(self, v_ref_b, omega_b, airdata):  # pragma: no cover - interface
        """(force_b, moment_about_ref_b, wing coefficients [6]) from the reference point's motion."""
        raise NotImplementedError

    def _airdata_sym(self, v_ref_b, omega_b):
        return eq1_inputs_sym(v_ref_b, omega_b, self.aircraft.span, self.sigma_floor, self.signed)

    sigma_floor = SIGMA_FLOOR
    signed = False

    def symbolic(self, v_cg_b, omega_b, u) -> dict:
        """The block's loads as casadi expressions.

        Parameters
        ----------
        v_cg_b, omega_b : casadi (3,)
            Velocity of the centre of mass (m/s) and body rates (rad/s), body axes.
        u : casadi (n_controls,)
            Control inputs, rad.

        Returns
        -------
        dict with casadi column vectors ``force_b`` (3, N), ``moment_b`` (3, N m, about the
        centre of mass), ``coefficients`` (6, total about the centre of mass),
        ``wing_coefficients`` (6, about the reference point) and ``airdata`` (6,
        :data:`flightsim.airdata.AIRDATA`).
        """
        ac = self.aircraft
        r = ca.DM(self.r_cg_to_ref_b)
        v_ref = v_cg_b + ca.vertcat(
            omega_b[1] * r[2] - omega_b[2] * r[1],
            omega_b[2] * r[0] - omega_b[0] * r[2],
            omega_b[0] * r[1] - omega_b[1] * r[0],
        )
        air = self._airdata_sym(v_ref, omega_b)
        f_wing, m_ref, c_wing = self._wing_sym(v_ref, omega_b, air)
        f_inc, m_inc, _ = ac.increment_loads_sym(v_cg_b, omega_b, u)
        force = f_wing + f_inc
        moment = transfer_sym(f_wing, m_ref, r) + m_inc
        speed = ca.sqrt(ca.sumsqr(v_cg_b))
        return {
            "force_b": force,
            "moment_b": moment,
            "coefficients": ca.vertcat(*_coefficients_sym(force, moment, speed, ac)),
            "wing_coefficients": ca.vertcat(*c_wing),
            "airdata": ca.vertcat(*air),
        }

    def loads_function(self) -> ca.Function:
        """:meth:`symbolic` as a casadi Function ``(v_cg_b, omega_b, u) -> (force_b, moment_b,
        coefficients, wing_coefficients, airdata)``."""
        if getattr(self, "_function", None) is None:
            v = ca.SX.sym("v_cg_b", 3)
            w = ca.SX.sym("omega_b", 3)
            u = ca.SX.sym("u", len(self.control_names))
            out = self.symbolic(v, w, u)
            names = ["force_b", "moment_b", "coefficients", "wing_coefficients", "airdata"]
            self._function = ca.Function(
                type(self).__name__, [v, w, u], [out[n] for n in names], ["v_cg_b", "omega_b", "u"], names
            )
            self._numeric = Numeric(self._function)
        return self._function

    def range_margin(self, airdata) -> float:
        """Distance of the air data (array of :data:`AIRDATA`) inside the valid box: < 0 outside."""
        return math.inf

    def range_margins(self, airdata) -> np.ndarray:
        """:meth:`range_margin` of many points, ``airdata`` (n, 6): (n,)."""
        return np.full(np.asarray(airdata).reshape(-1, len(AIRDATA)).shape[0], math.inf)

    def range_violation(self, airdata) -> str | None:
        """A message naming the air data outside the block's valid box, or None."""
        return None

    def range_edge(self, airdata) -> str:
        """A message naming the air datum closest to the edge of the valid box."""
        return "at the edge of the valid box"

    def loads(self, t, v_cg_b, omega_b, u=None) -> AeroLoads:
        """Loads at one instant (``t`` is not used: the block is stateless).

        Raises ValueError for non-finite input and, for :class:`TableAero`, outside the
        tables' valid box (the message names the variable, its value and the range).
        """
        v = _checks.vector("v_cg_b", v_cg_b, 3, " (m/s, body axes)")
        w = _checks.vector("omega_b", omega_b, 3, " (rad/s, body axes)")
        if not np.linalg.norm(v) > 0:
            raise ValueError("v_cg_b must be non-zero: the aerodynamic angles need an airspeed")
        uu = self._controls(u)
        self.loads_function()
        force, moment, coeff, wing, air = self._numeric(v, w, uu)
        bad = self.range_violation(air)
        if bad:
            raise ValueError(bad)
        return AeroLoads(
            force,
            moment,
            dict(zip(COEFFICIENTS, coeff.tolist())),
            dict(zip(COEFFICIENTS, wing.tolist())),
            dict(zip(AIRDATA, air.tolist())),
        )


class NoAero(SymbolicAero):
    """No aerodynamic loads (vacuum): the wing and the aircraft's increments are left out.

    The air data are still computed (for trajectories), at ``moment_reference`` (x / c aft of
    the apex; default the aircraft's centre of mass); they need a non-zero speed.
    """

    def __init__(self, aircraft: Aircraft, moment_reference: float | None = None):
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        self.aircraft = aircraft
        self.moment_reference = aircraft.cg if moment_reference is None else float(moment_reference)

    def symbolic(self, v_cg_b, omega_b, u) -> dict:
        r = ca.DM(self.r_cg_to_ref_b)
        v_ref = v_cg_b + ca.vertcat(
            omega_b[1] * r[2] - omega_b[2] * r[1],
            omega_b[2] * r[0] - omega_b[0] * r[2],
            omega_b[0] * r[1] - omega_b[1] * r[0],
        )
        zero3, zero6 = ca.DM.zeros(3), ca.DM.zeros(6)
        return {
            "force_b": zero3,
            "moment_b": zero3,
            "coefficients": zero6,
            "wing_coefficients": zero6,
            "airdata": ca.vertcat(*self._airdata_sym(v_ref, omega_b)),
        }


class TableAero(SymbolicAero):
    """Eq. (1) through :class:`aero.TobakSchiffModel` (the paper's Fig. 1b).

    Parameters
    ----------
    model_or_tables : aero.TobakSchiffModel or aero.Tables
        The model, or tables to build one from (with ``interpolation`` and ``max_rate``).
        Give it about the point the tables were built for: the block never transfers the
        rate terms (module docstring).
    aircraft : Aircraft
        Its reference geometry must be geometrically similar to the tables' wing (same b / c
        and S / c^2); the coefficients are used at the aircraft's size.
    sigma_floor : float
        See :mod:`flightsim.airdata` (rad).
    interpolation, max_rate
        Passed to :class:`aero.TobakSchiffModel` when tables are given.

    Notes
    -----
    The block evaluates the model's casadi Function (the definition ``evaluate`` runs), which
    clamps sigma and psi to the grid; :meth:`loads` raises outside the valid box
    (:attr:`bounds`, up to :data:`RANGE_TOLERANCE`), and the integrators stop with a terminal
    event there.  Tables whose sigma grid reaches below 0 are read with a signed sigma and
    psi in [-pi/2, pi/2] (:mod:`flightsim.airdata`).
    """

    def __init__(
        self,
        model_or_tables,
        aircraft: Aircraft,
        *,
        sigma_floor: float = SIGMA_FLOOR,
        interpolation: str = "spline",
        max_rate: float | None = aero.model.DEFAULT_MAX_RATE,
    ):
        if isinstance(model_or_tables, aero.Tables):
            model = aero.TobakSchiffModel(model_or_tables, interpolation=interpolation, max_rate=max_rate)
        elif isinstance(model_or_tables, aero.TobakSchiffModel):
            model = model_or_tables
        else:
            raise TypeError(
                f"model_or_tables must be aero.TobakSchiffModel or aero.Tables, got {type(model_or_tables).__name__}"
            )
        if not isinstance(aircraft, Aircraft):
            raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
        wing = model.tables.wing
        c_t = float(wing["root_chord"])
        ratios = {
            "span / chord": (aircraft.span / aircraft.chord, float(wing["span"]) / c_t),
            "area / chord^2": (aircraft.area / aircraft.chord**2, float(wing["area"]) / c_t**2),
        }
        for name, (a, t) in ratios.items():
            if not math.isclose(a, t, rel_tol=1e-9):
                raise ValueError(
                    f"the aircraft's {name} = {a:.6g} differs from the tables' wing ({t:.6g}): "
                    "the coefficients belong to another planform"
                )
        if not (isinstance(sigma_floor, (int, float)) and 0 < sigma_floor < 0.5):
            raise ValueError(f"sigma_floor must be in (0, 0.5) rad, got {sigma_floor!r}")
        self.model = model
        self.aircraft = aircraft
        self.moment_reference = float(model.moment_reference)
        self.sigma_floor = float(sigma_floor)
        b = model.bounds
        self.signed = bool(b["sigma"][0] < 0)
        self._low = np.array([b[n][0] for n in aero.model.INPUTS])
        self._high = np.array([b[n][1] for n in aero.model.INPUTS])

    def __reduce__(self):
        # the casadi Functions and buffers are rebuilt on load (the model pickles its tables)
        return _table_aero, (self.model, self.aircraft, self.sigma_floor)

    @property
    def bounds(self) -> dict:
        """Valid box of the Eq. (1) inputs, ``{name: (low, high)}`` (the model's bounds)."""
        return self.model.bounds

    def _wing_sym(self, v_ref_b, omega_b, air):
        ac = self.aircraft
        c = self.model.casadi_function()(*air[:5])
        speed = air[5]
        qs = 0.5 * ac.density * speed * speed * ac.area
        force = qs * ca.vertcat(c[0], c[1], -c[2])
        moment = qs * ca.vertcat(ac.span * c[3], ac.chord * c[4], ac.span * c[5])
        return force, moment, list(c)

    def range_margin(self, airdata) -> float:
        x = np.asarray(airdata, dtype=float)[:5]
        return float(min(np.min(x - self._low), np.min(self._high - x))) + RANGE_TOLERANCE

    def range_margins(self, airdata) -> np.ndarray:
        x = np.asarray(airdata, dtype=float).reshape(-1, len(AIRDATA))[:, :5]
        return np.minimum(np.min(x - self._low, axis=1), np.min(self._high - x, axis=1)) + RANGE_TOLERANCE

    def range_edge(self, airdata) -> str:
        x = np.asarray(airdata, dtype=float)[:5]
        margins = np.minimum(x - self._low, self._high - x)
        i = int(np.argmin(margins))
        lo, hi = self._low[i], self._high[i]
        name = aero.model.INPUTS[i]
        if i < 2:
            return (
                f"{name} = {math.degrees(x[i]):.6g} deg reached the edge of the table range "
                f"{math.degrees(lo):.6g}..{math.degrees(hi):.6g} deg"
            )
        return f"{name} = {x[i]:.6g} (rate b/2U) reached the model's max_rate = {hi:.6g}"

    def range_violation(self, airdata) -> str | None:
        x = np.asarray(airdata, dtype=float)[:5]
        for i, name in enumerate(aero.model.INPUTS):
            lo, hi = self._low[i], self._high[i]
            if not (lo - RANGE_TOLERANCE <= x[i] <= hi + RANGE_TOLERANCE):
                if i < 2:
                    return (
                        f"{name} = {math.degrees(x[i]):.6g} deg is outside the table range "
                        f"{math.degrees(lo):.6g}..{math.degrees(hi):.6g} deg"
                    )
                return f"{name} = {x[i]:.6g} (rate b/2U) is beyond the model's max_rate = {hi:.6g}"
        return None

    def __repr__(self):
        return f"TableAero({self.model!r}, aircraft={self.aircraft.name!r})"


def _table_aero(model, aircraft, sigma_floor):
    return TableAero(model, aircraft, sigma_floor=sigma_floor)


# The stepped blocks, in their own module; re-exported here (at the end: they build on the
# interface above).
from .stepped_aero import CoupledVLMAero, Step, SteppedAero  # noqa: E402, F401
