"""Trim: equilibria of a :class:`flightsim.FlightSystem` found with ipopt inside the tables' range.

The equations are the system's own casadi Function dx/dt = f(x, u)
(:meth:`flightsim.FlightSystem.rhs_function`): no second copy of the physics.  Each trim
writes the state and the inputs as casadi expressions of a few unknowns z, and ipopt
solves the equilibrium equations f_i(x(z), u(z)) = 0 (zero objective: a square system)
under bounds:

* on the unknowns themselves (speed > 0, angles in their quadrant, control deflections
  within ``input_bounds``);
* on the Eq. (1) inputs at the tables' moment reference point, sigma and psi computed from
  x(z) by the one definition :func:`flightsim.eq1_inputs_sym` (the system's outputs
  Function), within :attr:`aero.TobakSchiffModel.bounds`.  The casadi model clamps outside
  that box (zero slope there), so without these bounds a solver could converge to a false
  equilibrium on the clamped extension (docs/traps.md).  casadi's ``rootfinder`` is not
  used: it finds such false roots from a guess outside the table.

The result (:class:`TrimResult`) reports the equilibrium, the residual max |f_i| over all the
equilibrium equations (not only those solved for), and ``success``: ipopt converged, the
residual is below ``tol`` and the point lies inside the tables' box.  On failure the message
names the equations not met and the bounds that are active.  A request outside the tables'
range (e.g. a sigma beyond the grid) fails at once with a message naming the bound.

Trims
-----
:func:`trim_glide`
    Free flight (:class:`flightsim.FreeFlight`), steady straight gliding, wings level, at a
    given airspeed *or* a given sigma: unknowns (sigma or speed, pitch attitude theta, the
    pitch input); equations du/dt = dw/dt = dq/dt = 0.  The flight-path angle is
    gamma = theta - sigma.
:func:`trim_spin` (in :mod:`flightsim.spin`, importable from here)
    Free flight, steady spin (steady coning about the earth vertical: a descending helix) at
    a given sigma (unknowns V, psi, spin rate Omega, theta, bank phi and the pitch input,
    the roll input held) or at a given sigma and Omega (the roll input solved for instead of
    Omega); equations du/dt = dv/dt = dw/dt = dp/dt = dq/dt = dr/dt = 0, with the angular
    velocity along the vertical (omega_b = Omega g_b).  Its stability: the linearisation in
    axes turning with the spin (:func:`flightsim.linearize.linearize`).
:func:`trim_rig`, :func:`rig_equilibria`
    A one-axis rig (:func:`flightsim.free_to_roll`, :func:`flightsim.free_to_pitch`) at its
    sting angle: unknown the rig angle (rate 0); equation d(rate)/dt = 0 (zero moment about
    the axis).  Its stability comes from :func:`flightsim.linearize.linearize`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np

from vlm import _checks

from .aero_blocks import TableAero
from .aircraft import centre_of_pressure
from .rigs import FreeFlight, OneAxisRig
from .system import OUTPUTS, FlightSystem

#: Default bound on the control inputs in trim, rad (+-30 deg).
DEFAULT_INPUT_BOUND = math.radians(30.0)
#: Default tolerance on the residual max |f_i| (state units per second).
DEFAULT_TOL = 1e-9

_AIRDATA_ROW = OUTPUTS.index("airdata")


@dataclass(frozen=True)
class TrimResult:
    """An equilibrium of a :class:`flightsim.FlightSystem` (or the best attempt at one).

    Attributes
    ----------
    kind : str
        ``"glide"``, ``"spin"`` or ``"rig"``.
    state : ndarray (n_x,)
        The equilibrium state, in the system's state order and units
        (:attr:`flightsim.FlightSystem.state_names`, ``state_units``).
    inputs : ndarray (n_u,)
        The control inputs, rad (:attr:`flightsim.FlightSystem.input_names`).
    xdot : ndarray (n_x,)
        dx/dt there (free flight: the position rows hold the flight velocity in earth axes).
    residual : float
        max |dx_i/dt| over the equilibrium rows (``equilibrium_rows``), state units / s.
    success : bool
        ipopt converged, ``residual < tol`` and the point is inside the tables' box.
    message : str
        What was solved and, on failure, why: ipopt's status, the equations not met, the
        active bounds.
    airdata : ndarray (6,)
        The Eq. (1) inputs at the moment reference point (:data:`flightsim.AIRDATA`:
        sigma, psi (rad), the three rates (b/2U), airspeed (m/s)).
    variables : mapping str -> float
        The trim's named unknowns and derived quantities (glide: ``speed`` m/s, ``sigma``,
        ``theta``, ``gamma`` rad and the pitch input; spin: see :func:`trim_spin`; rig:
        ``angle`` rad).
    state_names, input_names : tuple of str
    equilibrium_rows : tuple of int
        The rows of dx/dt that vanish at the equilibrium (free flight: all but the position;
        spin: the velocity and rate rows).
    """

    kind: str
    state: np.ndarray
    inputs: np.ndarray
    xdot: np.ndarray
    residual: float
    success: bool
    message: str
    airdata: np.ndarray
    variables: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    state_names: tuple = ()
    input_names: tuple = ()
    equilibrium_rows: tuple = ()

    def __bool__(self):
        return bool(self.success)


def _readonly(a):
    a = np.array(a, dtype=float).reshape(-1)
    a.setflags(write=False)
    return a


def _check_system(system, rig_type):
    if not isinstance(system, FlightSystem):
        raise TypeError(f"system must be a flightsim.FlightSystem, got {type(system).__name__}")
    if not isinstance(system.aero, TableAero):
        raise TypeError(f"trim needs a table block (flightsim.TableAero), got {type(system.aero).__name__}")
    if not isinstance(system.rig, rig_type):
        raise TypeError(f"this trim needs a {rig_type.__name__} rig, got {type(system.rig).__name__}")


def _fmt(name, value, unit):
    if unit == "rad":
        return f"{name} = {math.degrees(value):.6g} deg"
    return f"{name} = {value:.6g} {unit}"


def _box_message(name, value, low, high):
    return (
        f"{_fmt(name, value, 'rad')} is outside the tables' range {math.degrees(low):.6g}..{math.degrees(high):.6g}"
        f" deg (TobakSchiffModel.bounds[{name!r}]): the tables have no data there"
    )


def _fail(system, kind, x, u, message, rows, variables):
    xdot = system.rhs(0.0, x, u)
    air = system.outputs(x, u)["airdata"]
    return TrimResult(
        kind,
        _readonly(x),
        _readonly(u),
        _readonly(xdot),
        float(np.max(np.abs(xdot[list(rows)]))),
        False,
        message,
        _readonly(air),
        MappingProxyType(dict(variables)),
        system.state_names,
        system.input_names,
        tuple(rows),
    )


def _solve(system, kind, z, names, units, x_of_z, u_of_z, lbz, ubz, z0, solve_rows, rows, tol, derived):
    """ipopt on f[solve_rows](x(z), u(z)) = 0 with the unknowns and the air data bounded."""
    f = system.rhs_function()
    outputs = system.outputs_function()
    xdot = f(x_of_z, u_of_z)
    air = outputs(x_of_z, u_of_z)[_AIRDATA_ROW]
    box = system.aero.bounds
    g = ca.vertcat(xdot[list(solve_rows)], air[0], air[1])
    n_eq = len(solve_rows)
    lbg = np.r_[np.zeros(n_eq), box["sigma"][0], box["psi"][0]]
    ubg = np.r_[np.zeros(n_eq), box["sigma"][1], box["psi"][1]]
    nlp = {"x": z, "f": ca.MX(0) if isinstance(z, ca.MX) else ca.SX(0), "g": g}
    opts = {
        "ipopt.print_level": 0,
        "print_time": False,
        "ipopt.sb": "yes",
        "ipopt.tol": 1e-14,
        "ipopt.constr_viol_tol": 1e-13,
        "ipopt.max_iter": 200,
        "ipopt.bound_relax_factor": 0.0,
        "error_on_fail": False,
    }
    solver = ca.nlpsol("trim", "ipopt", nlp, opts)
    sol = solver(x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg)
    status = solver.stats().get("return_status", "unknown")
    zs = np.asarray(sol["x"]).reshape(-1)
    point = ca.Function("point", [z], [x_of_z, u_of_z])
    xs, us = (np.asarray(v).reshape(-1) for v in point(zs))
    xd = system.rhs(0.0, xs, us)
    airs = system.outputs(xs, us)["airdata"]
    residual = float(np.max(np.abs(xd[list(rows)])))
    variables = dict(zip(names, zs.tolist()))
    variables.update(derived(zs, xs, us))
    # which bounds are active (relative 1e-7 of the bound's scale)
    active = []
    for name, unit, v, lo, hi in zip(names, units, zs, lbz, ubz):
        for side, b in (("lower", lo), ("upper", hi)):
            if math.isfinite(b) and abs(v - b) <= 1e-7 * max(1.0, abs(b)):
                active.append(f"{name} at its {side} bound ({_fmt(name, b, unit)})")
    for i, name in enumerate(("sigma", "psi")):
        lo, hi = box[name]
        for side, b in (("lower", lo), ("upper", hi)):
            if abs(airs[i] - b) <= 1e-7 * max(1.0, abs(b)) and lo < hi:
                active.append(
                    f"{name} at the tables' {side} bound ({_fmt(name, b, 'rad')}, TobakSchiffModel.bounds[{name!r}])"
                )
    outside = system.aero.range_violation(airs)
    converged = bool(solver.stats().get("success", False))
    # zero objective, square system: a point inside the box with the residual below tol is an
    # equilibrium whatever ipopt says about its last step (at ipopt.tol 1e-14 it sometimes
    # stops on a vanishing step after it has converged: the mirror spin of one it found)
    accepted = not converged and status == "Search_Direction_Becomes_Too_Small" and residual < tol
    ok = (converged or accepted) and residual < tol and not outside
    unit_of = dict(zip(system.state_names, system.state_units))
    if ok:
        msg = (
            f"{kind} trim: equilibrium found by ipopt ({status}{', accepted: residual below tol' if accepted else ''})"
            f", residual {residual:.2e}"
        )
        if active:
            msg += "; active bounds: " + "; ".join(active)
    else:
        bad = [
            f"d{system.state_names[i]}/dt = {xd[i]:.3e} {unit_of[system.state_names[i]]}/s"
            for i in rows
            if abs(xd[i]) >= tol
        ]
        parts = [f"{kind} trim failed: no equilibrium found (ipopt: {status})"]
        if bad:
            parts.append("equations not met: " + ", ".join(bad))
        else:
            parts.append(f"residual {residual:.2e}")
        if active:
            parts.append("active bounds: " + "; ".join(active))
        if outside:
            parts.append(outside)
        msg = "; ".join(parts)
    return TrimResult(
        kind,
        _readonly(xs),
        _readonly(us),
        _readonly(xd),
        residual,
        ok,
        msg,
        _readonly(airs),
        MappingProxyType(variables),
        system.state_names,
        system.input_names,
        tuple(rows),
    )


def _inputs(system, inputs, free=None):
    """Fixed inputs (dict name -> rad, default 0) as an array; the free one is set later."""
    names = system.input_names
    inputs = {} if inputs is None else dict(inputs)
    for k in inputs:
        if k not in names:
            raise ValueError(f"unknown input {k!r}: the system's inputs are {names}")
        if k == free:
            raise ValueError(f"input {k!r} is the trim's unknown: do not fix it")
    return np.array([_checks.real(f"input {k}", inputs.get(k, 0.0), what=" (rad)") for k in names])


def trim_glide(
    system: FlightSystem,
    *,
    speed: float | None = None,
    sigma: float | None = None,
    pitch_input: str = "delta_e",
    inputs: dict | None = None,
    input_bounds: tuple = (-DEFAULT_INPUT_BOUND, DEFAULT_INPUT_BOUND),
    altitude: float = 100.0,
    tol: float = DEFAULT_TOL,
) -> TrimResult:
    """Steady, straight, wings-level glide in free flight.

    Parameters
    ----------
    system : FlightSystem
        A :class:`flightsim.FreeFlight` rig with a :class:`flightsim.TableAero` block.
    speed : float, optional
        Airspeed of the centre of mass, m/s.  Give exactly one of ``speed`` and ``sigma``
        (neither when ``pitch_input`` is None).
    sigma : float, optional
        Angle of attack of the centre of mass (psi = 0, so alpha = sigma), rad.
    pitch_input : str
        The control input solved for (default the elevons ``delta_e``); None: no pitch
        input: the unknowns are sigma, speed and theta (a centre of mass at the centre of
        pressure of some sigma of the grid trims there).
    inputs : dict, optional
        The other inputs, name -> rad (default 0).
    input_bounds : (float, float)
        Bounds on the pitch input, rad.
    altitude : float
        Altitude of the state returned, m (the air is uniform: it does not matter).
    tol : float
        Largest residual max |f_i| accepted.

    Returns
    -------
    TrimResult
        ``variables``: ``speed`` (m/s), ``sigma``, ``theta`` (pitch attitude), ``gamma``
        (flight-path angle, < 0 descending) in rad and the pitch input (rad).  The state:
        position (0, 0, -altitude), v_b = V (cos sigma, 0, sin sigma), attitude
        (roll 0, pitch theta, yaw 0), rates 0.

    Notes
    -----
    Unknowns z = (speed or sigma, theta, pitch input), or (sigma, speed, theta) without a
    pitch input; equations du/dt = dw/dt = dq/dt = 0
    (the lateral rows vanish by symmetry and are checked in the residual).  Bounds: speed in
    [1e-3, 1e4] m/s, theta in (-pi/2, pi/2), the pitch input in ``input_bounds``, and sigma,
    psi at the moment reference point in the tables' box.  The guess: mid-box sigma, the
    speed at which the normal force balances the weight, theta = sigma / 2.
    """
    _check_system(system, FreeFlight)
    if pitch_input is None and (speed is not None or sigma is not None):
        raise ValueError("without a pitch input the aircraft picks its own sigma and speed: give neither")
    if pitch_input is not None and (speed is None) == (sigma is None):
        raise ValueError("give exactly one of speed (m/s) and sigma (rad)")
    names_in = system.input_names
    if pitch_input is not None and pitch_input not in names_in:
        raise ValueError(f"pitch_input {pitch_input!r} is not an input of the system {names_in}")
    lo_u, hi_u = (_checks.real(f"input_bounds[{i}]", input_bounds[i], what=" (rad)") for i in (0, 1))
    if not lo_u < hi_u:
        raise ValueError(f"input_bounds must be (low, high) with low < high, got {input_bounds!r}")
    u_fixed = _inputs(system, inputs, pitch_input)
    altitude = _checks.real("altitude", altitude, what=" (m)")
    box = system.aero.bounds
    rows = tuple(range(3, 13))
    ac = system.aircraft
    cn = system.aero.model.casadi_function()
    if sigma is not None:
        sigma = _checks.real("sigma", sigma, what=" (rad)")
    if speed is not None:
        speed = _checks.real("speed", speed, what=" (m/s)")
        if speed <= 0:
            raise ValueError(f"speed must be > 0 m/s, got {speed!r}")

    z = ca.SX.sym("z", 3)
    weight = ac.mass * system.rig.gravity
    mid = 0.5 * (box["sigma"][0] + box["sigma"][1])

    def speed_guess(sg):
        c_n = float(cn(min(max(sg, box["sigma"][0]), box["sigma"][1]), 0, 0, 0, 0)[2])
        return math.sqrt(2 * weight / (ac.density * ac.area * max(c_n, 1e-2)))

    # sigma as an unknown is bounded by the tables' box itself (ipopt keeps the unknowns inside
    # their bounds at every iterate; the air-data constraints may be violated on the way)
    v_box, s_box, t_box = (1e-3, 1e4), box["sigma"], (-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6)
    if pitch_input is None:  # no pitch control: the aircraft picks its sigma and speed
        s, v, theta = z[0], z[1], z[2]
        names, units, bnds = ("sigma", "speed", "theta"), ("rad", "m/s", "rad"), (s_box, v_box, t_box)
        z0 = [mid, speed_guess(mid), 0.5 * mid]
    elif sigma is not None:
        s, v, theta = ca.DM(sigma), z[0], z[1]
        names, units, bnds = ("speed", "theta", pitch_input), ("m/s", "rad", "rad"), (v_box, t_box, (lo_u, hi_u))
        z0 = [speed_guess(sigma), 0.5 * sigma, 0.0]
    else:
        s, v, theta = z[0], ca.DM(speed), z[1]
        names, units, bnds = ("sigma", "theta", pitch_input), ("rad", "rad", "rad"), (s_box, t_box, (lo_u, hi_u))
        z0 = [mid, 0.5 * mid, 0.0]
    lbz, ubz = [b[0] for b in bnds], [b[1] for b in bnds]
    x = ca.vertcat(
        0, 0, -altitude, v * ca.cos(s), 0, v * ca.sin(s), ca.cos(theta / 2), 0, ca.sin(theta / 2), 0, 0, 0, 0
    )
    u = ca.DM(u_fixed)
    if pitch_input is not None:
        k = names_in.index(pitch_input)
        u = ca.vertcat(u[:k], z[2], u[k + 1 :]) if len(names_in) > 1 else z[2]
    point = ca.Function("glide_point", [z], [s, theta])

    def derived(zs, xs, us):
        sg, th = (float(v) for v in point(zs))
        return {"speed": float(np.linalg.norm(xs[3:6])), "sigma": sg, "theta": th, "gamma": th - sg}

    if sigma is not None and not box["sigma"][0] <= sigma <= box["sigma"][1]:
        xu = ca.Function("glide_state", [z], [x, u])(z0)
        xf, uf = (np.asarray(v, dtype=float).reshape(-1) for v in xu)
        return _fail(
            system,
            "glide",
            xf,
            uf,
            "glide trim refused: " + _box_message("sigma", sigma, *box["sigma"]),
            rows,
            {**dict(zip(names, z0)), "sigma": sigma},
        )
    result = _solve(system, "glide", z, names, units, x, u, lbz, ubz, z0, (3, 5, 11), rows, tol, derived)
    if not result.success and pitch_input is not None:
        note = _pitch_balance_note(system, float(result.airdata[0]), pitch_input, (lo_u, hi_u))
        if note:
            result = dataclasses.replace(result, message=f"{result.message}; {note}")
    return result


def _pitch_balance_note(system, sigma, pitch_input, bounds):
    """Why a glide cannot be trimmed, in the user's terms, when the static pitch balance is
    the cause: the pitch input that would cancel the static pitching moment about the centre
    of mass, Cm_cg = CN (x_cg - x_cp), lies outside its bounds.  None otherwise."""
    ac, model = system.aircraft, system.aero.model
    cm_input = ac.controls.get(pitch_input, {}).get("Cm", 0.0)
    cn = model.evaluate(sigma, 0.0, 0.0, 0.0, 0.0)["CN"]
    if cm_input == 0.0 or not abs(cn) > 1e-9:
        return None
    x_cp = centre_of_pressure(model, sigma)
    need = -cn * (ac.cg - x_cp) / cm_input
    if bounds[0] <= need <= bounds[1]:
        return None
    where, move = ("aft of", "forward") if ac.cg > x_cp else ("ahead of", "aft")
    return (
        f"at sigma = {math.degrees(sigma):.4g} deg the centre of mass ({ac.cg:.3f} c) lies {where} the tables' "
        f"centre of pressure ({x_cp:.3f} c), so {pitch_input} would need about {math.degrees(need):+.0f} deg "
        f"(bounds {math.degrees(bounds[0]):+.0f} to {math.degrees(bounds[1]):+.0f} deg); move the centre of "
        f"mass {move}, towards {x_cp:.2f} c (--cg, Aircraft.replace(cg=...)), or use tables on a finer lattice "
        f"(a coarse lattice misplaces the separated centre of pressure of the AR 1 delta: near 0.52 c on 5 rows, "
        f"0.60 c from the default 10 on; docs/method.md)"
    )


def trim_rig(
    system: FlightSystem, guess: float = 0.0, *, inputs: dict | None = None, tol: float = DEFAULT_TOL
) -> TrimResult:
    """Equilibrium of a one-axis rig (free-to-roll, free-to-pitch) at its sting angle.

    Parameters
    ----------
    system : FlightSystem
        A :class:`flightsim.OneAxisRig` with a :class:`flightsim.TableAero` block.
    guess : float
        Initial guess of the rig angle (phi_r or theta_r), rad.  With several equilibria
        (wing rock: an unstable one at 0 and a pair of limit points beyond), the one found
        is the one near the guess.
    inputs : dict, optional
        Control inputs, name -> rad (default 0).
    tol : float
        Largest residual accepted.

    Returns
    -------
    TrimResult
        ``variables``: ``angle`` (rad); the state (angle, 0).

    Notes
    -----
    Unknown: the angle; equation: d(rate)/dt = 0 (zero aerodynamic moment about the axis,
    bearing damping vanishes at rest).  Bounds: sigma and psi at the moment reference point
    within the tables' box, on the unknown itself where the rig makes it one of them
    (free-to-roll: psi = psi0 + phi_r; free-to-pitch at psi0 = 0: sigma = sigma0 + theta_r),
    else as constraints with the angle within +-pi/2.
    A sting angle outside the tables' sigma range is refused with a message naming it.
    """
    _check_system(system, OneAxisRig)
    guess = _checks.real("guess", guess, what=" (rad)")
    u_fixed = _inputs(system, inputs)
    rig = system.rig
    box = system.aero.bounds
    z = ca.SX.sym("z", 1)
    x = ca.vertcat(z[0], 0)
    rows = (0, 1)
    name = rig.state_names[0]
    # the unknown's own bounds: free-to-roll psi = psi0 + phi_r inside the psi box; else +-pi/2
    if rig.axis == "x":
        lbz, ubz = [box["psi"][0] - rig.psi0], [box["psi"][1] - rig.psi0]
    elif rig.psi0 == 0.0:  # free-to-pitch at psi0 = 0: sigma = sigma0 + theta_r inside the sigma box
        lbz, ubz = [max(box["sigma"][0] - rig.sigma0, -math.pi / 2)], [min(box["sigma"][1] - rig.sigma0, math.pi / 2)]
    else:
        lbz, ubz = [-math.pi / 2], [math.pi / 2]
    if rig.axis == "x" and not box["sigma"][0] <= rig.sigma0 <= box["sigma"][1]:
        return _fail(
            system,
            "rig",
            np.array([guess, 0.0]),
            u_fixed,
            "rig trim refused: sting " + _box_message("sigma", rig.sigma0, *box["sigma"]),
            rows,
            {"angle": guess},
        )
    return _solve(
        system,
        "rig",
        z,
        (name,),
        ("rad",),
        x,
        ca.DM(u_fixed),
        lbz,
        ubz,
        [min(max(guess, lbz[0]), ubz[0])],
        (1,),
        rows,
        tol,
        lambda zs, xs, us: {"angle": float(zs[0])},
    )


def rig_equilibria(
    system: FlightSystem,
    n_guesses: int = 9,
    *,
    inputs: dict | None = None,
    tol: float = DEFAULT_TOL,
    separation: float = 1e-6,
) -> tuple:
    """All the equilibria of a one-axis rig that :func:`trim_rig` finds from guesses spread over
    the rig angle's bounds (the tables' psi box for free-to-roll).

    Parameters
    ----------
    system : FlightSystem
        As for :func:`trim_rig`.
    n_guesses : int
        Guesses evenly spaced over the bounds, ends included (>= 1).
    inputs, tol
        As for :func:`trim_rig`: the control inputs held, and the residual an equilibrium
        must reach.
    separation : float
        Two equilibria closer than this (rad) are the same one.

    Returns
    -------
    tuple of TrimResult
        The successful trims, sorted by angle (empty if none; then :func:`trim_rig` says why).
        Wing rock: an unstable equilibrium at 0 between a stable pair (or none inside the box).
    """
    _check_system(system, OneAxisRig)
    _checks.integer("n_guesses", n_guesses, 1)
    rig, box = system.rig, system.aero.bounds
    if rig.axis == "x":
        lo, hi = box["psi"][0] - rig.psi0, box["psi"][1] - rig.psi0
    elif rig.psi0 == 0.0:
        lo, hi = max(box["sigma"][0] - rig.sigma0, -math.pi / 2), min(box["sigma"][1] - rig.sigma0, math.pi / 2)
    else:
        lo, hi = -math.pi / 2, math.pi / 2
    guesses = [0.5 * (lo + hi)] if n_guesses == 1 else np.linspace(lo, hi, n_guesses).tolist()
    found = []
    for g in guesses:
        res = trim_rig(system, g, inputs=inputs, tol=tol)
        if res.success and all(abs(res.state[0] - f.state[0]) > separation for f in found):
            found.append(res)
    return tuple(sorted(found, key=lambda r: r.state[0]))


__all__ = ["DEFAULT_INPUT_BOUND", "DEFAULT_TOL", "TrimResult", "rig_equilibria", "trim_glide", "trim_rig", "trim_spin"]


# The steady spin, in its own module; re-exported here (at the end: it imports this module's
# shared solver).
from .spin import trim_spin  # noqa: E402, F401
