"""Steady spins: free flight coning steadily about the earth vertical (a descending helix).

:func:`trim_spin` at a given sigma (unknowns V, psi, spin rate Omega, theta, bank phi and the
pitch input, the roll input held) or at a given sigma and Omega (the roll input solved for
instead of Omega); equations du/dt = dv/dt = dw/dt = dp/dt = dq/dt = dr/dt = 0, with the
angular velocity along the vertical (omega_b = Omega g_b).  It shares the solver, the bounds
and the result of :mod:`flightsim.trim` (importable from there too); its stability is the
linearisation in axes turning with the spin (:func:`flightsim.linearize.linearize`).
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np

from vlm import _checks

from .rigid_body import euler_quaternion_entries
from .rigs import FreeFlight
from .system import FlightSystem
from .trim import (
    DEFAULT_INPUT_BOUND,
    DEFAULT_TOL,
    TrimResult,
    _box_message,
    _check_system,
    _fail,
    _inputs,
    _solve,
    trim_glide,
)


def _spin_problem(system, sigma, coning_rate, rate_box, pitch_input, roll_input, u_fixed, u_box, altitude):
    """x(z), u(z), bounds and derived quantities of a steady spin (see :func:`trim_spin`).

    ``coning_rate`` given: z = (V, psi, pitch input, theta, phi, roll input); else
    z = (V, psi, Omega, theta, phi, pitch input) with Omega in ``rate_box``.
    """
    box = system.aero.bounds
    names_in = system.input_names
    z = ca.SX.sym("z", 6)
    v, psi, theta, phi = z[0], z[1], z[3], z[4]
    v_box, half = (1e-3, 1e4), (-math.pi / 2 + 1e-6, math.pi / 2 - 1e-6)
    if coning_rate is not None:
        omega = ca.DM(coning_rate)
        names = ("speed", "psi", pitch_input, "theta", "phi", roll_input)
        units = ("m/s", "rad", "rad", "rad", "rad", "rad")
        bnds = (v_box, box["psi"], u_box, half, half, u_box)
        u_free = {pitch_input: z[2], roll_input: z[5]}
    else:
        omega = z[2]
        names = ("speed", "psi", "spin_rate", "theta", "phi", pitch_input)
        units = ("m/s", "rad", "rad/s", "rad", "rad", "rad")
        bnds = (v_box, box["psi"], rate_box, half, half, u_box)
        u_free = {pitch_input: z[5]}
    # the angular velocity is along the earth vertical: omega_b = Omega g_b
    g_b = ca.vertcat(-ca.sin(theta), ca.sin(phi) * ca.cos(theta), ca.cos(phi) * ca.cos(theta))
    w_b = omega * g_b
    # attitude: bank phi, pitch theta, heading 0
    quat = euler_quaternion_entries(phi, theta, 0, ca.cos, ca.sin)
    x = ca.vertcat(
        0,
        0,
        -altitude,
        v * ca.cos(sigma),
        v * ca.sin(sigma) * ca.sin(psi),
        v * ca.sin(sigma) * ca.cos(psi),
        *quat,
        w_b[0],
        w_b[1],
        w_b[2],
    )
    if names_in:
        u = ca.vertcat(*[u_free[k] if k in u_free else ca.DM(u_fixed[i]) for i, k in enumerate(names_in)])
    else:
        u = ca.DM.zeros(0, 1)
    rate_of = ca.Function("spin_rate_of", [z], [omega])

    def derived(zs, xs, us):
        om = float(rate_of(zs))
        xd = system.rhs(0.0, xs, us)  # the position rows: the flight velocity in earth axes
        air = system.outputs(xs, us)["airdata"]
        horizontal = math.hypot(xd[0], xd[1])
        return {
            "sigma": sigma,
            "spin_rate": om,
            "radius": horizontal / abs(om) if om != 0 else math.inf,
            "descent_rate": float(xd[2]),
            "gamma": math.atan2(-xd[2], horizontal),
            "sigma_ref": float(air[0]),
            "psi_ref": float(air[1]),
            "sigma_dot_hat": float(air[2]),
            "psi_dot_hat": float(air[3]),
            "phi_dot_hat": float(air[4]),
        }

    return z, names, units, x, u, [b[0] for b in bnds], [b[1] for b in bnds], derived


def _clip(z0, lbz, ubz):
    return [min(max(float(g), lo), hi) for g, lo, hi in zip(z0, lbz, ubz)]


def trim_spin(
    system: FlightSystem,
    *,
    sigma: float,
    coning_rate: float | None = None,
    direction: int = 1,
    rate_bounds: tuple = (0.05, 10.0),
    n_scan: int = 30,
    pitch_input: str = "delta_e",
    roll_input: str = "delta_a",
    inputs: dict | None = None,
    input_bounds: tuple = (-DEFAULT_INPUT_BOUND, DEFAULT_INPUT_BOUND),
    altitude: float = 100.0,
    tol: float = DEFAULT_TOL,
) -> TrimResult:
    """Steady spin (steady coning about the earth vertical: a descending helix) in free flight.

    In a steady spin the body sees a constant velocity, constant rates and a constant gravity
    direction; the last needs d g_b/dt = -omega_b x g_b = 0, so the angular velocity is along
    the vertical: omega_b = Omega g_b, g_b = C_b_from_e (0, 0, 1) = (-sin theta,
    sin phi cos theta, cos phi cos theta).  Omega > 0 turns the heading to the right
    (clockwise seen from above).

    Parameters
    ----------
    system : FlightSystem
        A :class:`flightsim.FreeFlight` rig with a :class:`flightsim.TableAero` block.
    sigma : float
        Resultant angle of attack of the centre of mass, rad.
    coning_rate : float, optional
        The spin rate Omega about the vertical, rad/s (signed).  Given: the roll input is an
        unknown as well (a steady turn of a spirally unstable aircraft needs one); 0 gives the
        glide of :func:`trim_glide` at the same sigma.  Not given: Omega is the unknown, of
        sign ``direction`` and |Omega| within ``rate_bounds``, with the roll input held
        (``inputs``, default 0).
    direction : {1, -1}
        Spin to the right (1) or to the left (-1), when ``coning_rate`` is not given.
    rate_bounds : (float, float)
        Bounds on |Omega|, rad/s (``coning_rate`` not given).  The lower bound keeps the solver
        off the glide, which solves the same equations at Omega = 0.
    n_scan : int
        Rates of the scan that brackets the spin (``coning_rate`` not given; see Notes).
    pitch_input, roll_input : str
        The inputs solved for (the roll input only with a given ``coning_rate``; without one
        it is held, and it drives the scan).
    inputs : dict, optional
        The inputs held, name -> rad (default 0).
    input_bounds : (float, float)
        Bounds on the inputs solved for, rad.
    altitude, tol
        As for :func:`trim_glide`.

    Returns
    -------
    TrimResult
        ``kind`` ``"spin"``; ``equilibrium_rows`` the velocity and rate rows (the attitude
        turns about the vertical at Omega and the position follows the helix).  ``variables``:
        ``speed`` (m/s), ``sigma``, ``psi`` (of the centre of mass), ``theta``, ``phi`` (pitch
        and bank attitude), ``spin_rate`` (Omega, rad/s), the inputs solved for (rad),
        ``radius`` R = |v_horizontal| / |Omega| (m, inf at Omega = 0), ``descent_rate`` (m/s,
        > 0 down), ``gamma`` (flight-path angle of the helix, rad), and at the tables' moment
        reference point ``sigma_ref``, ``psi_ref`` (rad) and the Eq. (1) reduced rates
        ``sigma_dot_hat``, ``psi_dot_hat``, ``phi_dot_hat`` (b/2U; the air data of
        :func:`flightsim.eq1_inputs_sym`).

    Notes
    -----
    State: v_b = V (cos sigma, sin sigma sin psi, sin sigma cos psi), attitude (bank phi,
    pitch theta, heading 0), omega_b = Omega g_b.  Unknowns (V, psi, Omega, theta, phi, pitch
    input) at a given sigma, or (V, psi, theta, phi, pitch input, roll input) at a given
    sigma and Omega; equations du/dt = dv/dt = dw/dt = dp/dt = dq/dt = dr/dt = 0 of the
    system's own casadi Function (:func:`_solve`).  The angular velocity is along the
    vertical, not along the velocity, so all three Eq. (1) rates are present
    (docs/flightsim.md section 4).  Bounds: V in [1e-3, 1e4] m/s, theta and phi within
    +-90 deg, psi of the centre of mass in the tables' psi box, the inputs in
    ``input_bounds``, and sigma, psi at the moment reference point in the tables' box.

    Guesses.  A given Omega: from the glide at the same sigma (:func:`trim_glide`), banked for
    a level turn (tan phi = Omega V / g); if that fails, by continuation in Omega from the
    glide (steps of at most 0.25 rad/s).  Omega not given: ipopt from a single guess slides
    back to the glide (Omega at its lower bound), so the spin is bracketed first: the
    given-rate trim at ``n_scan`` rates spread geometrically over ``rate_bounds`` (each from
    the last) gives the roll input that each steady turn needs; where it crosses the held
    value, the free problem is solved from the interpolated point.  The first crossing (the
    slowest spin) is returned; the message says when there is none.
    """
    _check_system(system, FreeFlight)
    sigma = _checks.real("sigma", sigma, what=" (rad)")
    names_in = system.input_names
    given = coning_rate is not None
    if pitch_input not in names_in:
        raise ValueError(f"pitch_input {pitch_input!r} is not an input of the system {names_in}")
    if roll_input not in names_in:
        raise ValueError(f"roll_input {roll_input!r} is not an input of the system {names_in}")
    if pitch_input == roll_input:
        raise ValueError("pitch_input and roll_input must be different inputs")
    if isinstance(direction, bool) or direction not in (1, -1):
        raise ValueError(f"direction must be 1 (right) or -1 (left), got {direction!r}")
    lo_u, hi_u = (_checks.real(f"input_bounds[{i}]", input_bounds[i], what=" (rad)") for i in (0, 1))
    if not lo_u < hi_u:
        raise ValueError(f"input_bounds must be (low, high) with low < high, got {input_bounds!r}")
    lo_r, hi_r = (_checks.real(f"rate_bounds[{i}]", rate_bounds[i], what=" (rad/s)") for i in (0, 1))
    if not 0 < lo_r < hi_r:
        raise ValueError(f"rate_bounds must be (low, high) with 0 < low < high, got {rate_bounds!r}")
    _checks.integer("n_scan", n_scan, 2)
    if given:
        coning_rate = _checks.real("coning_rate", coning_rate, what=" (rad/s)")
    fixed = {} if inputs is None else dict(inputs)
    for k in fixed:
        if k == pitch_input or (given and k == roll_input):
            raise ValueError(f"input {k!r} is the trim's unknown: do not fix it")
    u_fixed = _inputs(system, fixed)
    altitude = _checks.real("altitude", altitude, what=" (m)")
    box = system.aero.bounds
    rows = (3, 4, 5, 10, 11, 12)
    u_box = (lo_u, hi_u)
    k_roll = names_in.index(roll_input)
    rate_box = (lo_r, hi_r) if direction > 0 else (-hi_r, -lo_r)

    def solve_at(rate, z0):
        """The given-rate spin (unknowns V, psi, pitch input, theta, phi, roll input)."""
        z, names, units, x, u, lbz, ubz, derived = _spin_problem(
            system, sigma, rate, rate_box, pitch_input, roll_input, u_fixed, u_box, altitude
        )
        return _solve(system, "spin", z, names, units, x, u, lbz, ubz, _clip(z0, lbz, ubz), rows, rows, tol, derived)

    def z_of(res):  # the given-rate unknowns of a result
        v = res.variables
        return [v["speed"], v["psi"], v[pitch_input], v["theta"], v["phi"], v[roll_input]]

    if not box["sigma"][0] <= sigma <= box["sigma"][1]:
        z, names, units, x, u, lbz, ubz, _ = _spin_problem(
            system, sigma, coning_rate if given else None, rate_box, pitch_input, roll_input, u_fixed, u_box, altitude
        )
        z0 = _clip([1.0, 0.0, 0.0, 0.5 * sigma, 0.0, 0.0], lbz, ubz)
        xu = ca.Function("spin_state", [z], [x, u])(z0)
        xf, uf = (np.asarray(val, dtype=float).reshape(-1) for val in xu)
        return _fail(
            system,
            "spin",
            xf,
            uf,
            "spin trim refused: " + _box_message("sigma", sigma, *box["sigma"]),
            rows,
            {**dict(zip(names, z0)), "sigma": sigma},
        )

    glide = trim_glide(
        system,
        sigma=sigma,
        pitch_input=pitch_input,
        inputs={k: float(u_fixed[i]) for i, k in enumerate(names_in) if k != pitch_input},
        input_bounds=u_box,
        altitude=altitude,
        tol=tol,
    )
    gv = glide.variables
    start = [gv["speed"], 0.0, gv[pitch_input], gv["theta"], 0.0, float(u_fixed[k_roll])]
    gravity = system.rig.gravity

    def banked(rate, z0):
        z0 = list(z0)
        z0[4] = max(min(math.atan(rate * z0[0] / gravity), 1.2), -1.2)
        return z0

    if given:
        res = solve_at(coning_rate, banked(coning_rate, start))
        if res.success or coning_rate == 0.0:
            return res
        steps = max(1, math.ceil(abs(coning_rate) / 0.25))
        z0, last = start, None
        for rate in np.linspace(0.0, coning_rate, steps + 1)[1:]:
            last = solve_at(float(rate), z0)
            if not last.success:
                break
            z0 = z_of(last)
        return last if last.success else res

    # Omega not given: bracket the spin with the given-rate trims
    held = float(u_fixed[k_roll])
    scan, z0 = [], start
    scan_rates = [float(r) for r in direction * np.geomspace(lo_r, hi_r, n_scan)]
    for rate in scan_rates:
        res = solve_at(rate, z0 if scan else banked(rate, start))
        if not res.success and scan:  # from the glide, banked, when the last turn is too far
            res = solve_at(rate, banked(rate, start))
        if res.success:
            scan.append((rate, res))
            z0 = z_of(res)
    need = [r.variables[roll_input] - held for _, r in scan]
    guesses = []
    for j in range(1, len(scan)):  # crossings of the held roll input between neighbours of the scan
        if need[j - 1] * need[j] <= 0:
            (r0, a), (r1, b) = scan[j - 1], scan[j]
            t = need[j - 1] / (need[j - 1] - need[j]) if need[j - 1] != need[j] else 0.0
            za, zb = np.array(z_of(a)), np.array(z_of(b))
            zg = za + t * (zb - za)
            guesses.append([zg[0], zg[1], r0 + t * (r1 - r0), zg[3], zg[4], zg[2]])
    # a crossing next to a rate that did not trim (a bound in the way) leaves no bracket: also
    # try the turns at the ends of each run of the scan that trimmed, least roll input first
    # (not the slowest rate of the scan: from there ipopt slides to the glide)
    ends = [
        j
        for j in range(len(scan))
        if scan[j][0] != scan_rates[0]
        and (
            j == 0
            or j == len(scan) - 1
            or scan_rates.index(scan[j - 1][0]) != scan_rates.index(scan[j][0]) - 1
            or scan_rates.index(scan[j + 1][0]) != scan_rates.index(scan[j][0]) + 1
        )
    ]
    for j in sorted(ends, key=lambda j: abs(need[j])):
        zj = z_of(scan[j][1])
        guesses.append([zj[0], zj[1], scan[j][0], zj[3], zj[4], zj[2]])
    z, names, units, x, u, lbz, ubz, derived = _spin_problem(
        system, sigma, None, rate_box, pitch_input, roll_input, u_fixed, u_box, altitude
    )
    attempt = None
    for guess in guesses:
        attempt = _solve(
            system, "spin", z, names, units, x, u, lbz, ubz, _clip(guess, lbz, ubz), rows, rows, tol, derived
        )
        if attempt.success:
            return attempt
    # no crossing: report the closest steady turn of the scan, or the glide
    if scan:
        j = int(np.argmin(np.abs(need)))
        rate, closest = scan[j]
        span = (min(need) + held, max(need) + held)
        why = (
            f"spin trim failed: no steady spin with {roll_input} = {math.degrees(held):.6g} deg at sigma = "
            f"{math.degrees(sigma):.6g} deg: the steady turns found for |Omega| in {abs(scan[0][0]):.3g}.."
            f"{abs(scan[-1][0]):.3g} rad/s (direction {direction:+d}) need {roll_input} from "
            f"{math.degrees(span[0]):.4g} to {math.degrees(span[1]):.4g} deg (the other rates are outside the "
            f"tables' box or the input bounds); give coning_rate to trim a turn with {roll_input}"
        )
        if attempt is not None:
            why += f" (the free spin from the nearest turn: {attempt.message.removeprefix('spin trim failed: ')})"
        return dataclasses.replace(closest, success=False, message=why)
    return dataclasses.replace(
        glide,
        kind="spin",
        success=False,
        equilibrium_rows=rows,
        message=f"spin trim failed: no steady turn found at sigma = {math.degrees(sigma):.6g} deg for |Omega| >= "
        f"{lo_r:.3g} rad/s (last attempt: {res.message})",
    )
