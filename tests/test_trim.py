"""Trim and linearisation (flightsim.trim, flightsim.linearize).

Checks that can fail: the symbolic right-hand side (the casadi expression the trim and the
Jacobians differentiate) against the numeric one at random states; the AD Jacobians against
central finite differences of the numeric rhs; trims with residual below 1e-8 that satisfy
the equations they claim (glide: the flight-path angle from the earth-axes velocity); failed
trims (sigma beyond the table, a speed with no equilibrium inside it) with messages naming
the bound; the linear model's response against the nonlinear simulation on the free-to-roll
rig; the modes' names.  Attached-flow tables of the 3-row lattice on sigma 15..35 deg
(built once).
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import control
import numpy as np
import pytest

import aero
import flightsim as fs
from flightsim.linearize import (
    Linearization,
    free_flight_modes,
    jacobians,
    linearize,
    mode_shape,
)
from flightsim.trim import TrimResult, rig_equilibria, trim_glide, trim_rig

SPEED = 15.0


@pytest.fixture(scope="module")
def tables(attached_flight_tables):
    return attached_flight_tables


@pytest.fixture(scope="module")
def aircraft():
    return fs.default_aircraft()


@pytest.fixture(scope="module")
def flight(tables, aircraft):
    return fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft))


def roll_system(tables, aircraft, sigma_deg):
    return fs.FlightSystem(fs.free_to_roll(aircraft, np.radians(sigma_deg), SPEED), fs.TableAero(tables, aircraft))


def random_free_states(rng, n):
    """States inside the tables' box: sigma 18..32 deg, psi +-8 deg, small rates."""
    xs = []
    for _ in range(n):
        x = fs.FreeFlight.initial_state(
            rng.uniform(5, 15),
            np.radians(rng.uniform(18, 32)),
            np.radians(rng.uniform(-8, 8)),
            euler=tuple(rng.uniform(-0.5, 0.5, 3)),
            omega_b=tuple(rng.uniform(-0.3, 0.3, 3)),
        )
        xs.append(x)
    return xs


# ---------------------------------------------------------------------------- one set of equations
def test_symbolic_rhs_equals_numeric(flight):
    """The SX expression built from rhs_function (what AD differentiates) equals system.rhs."""
    f = flight.rhs_function()
    x, u = ca.SX.sym("x", 13), ca.SX.sym("u", 2)
    expr = f(x, u)
    assert isinstance(expr, ca.SX) and expr.shape == (13, 1)
    evaluate = ca.Function("expr", [x, u], [expr])
    rng = np.random.default_rng(1)
    for x0 in random_free_states(rng, 20):
        u0 = rng.uniform(-0.2, 0.2, 2)
        sym = np.asarray(evaluate(x0, u0)).reshape(-1)
        num = flight.rhs(0.0, x0, u0)
        assert np.allclose(sym, num, rtol=1e-13, atol=1e-12 * np.max(np.abs(num)))


def _fd_jacobians(system, x, u, h=1e-6):
    n, m = x.size, u.size
    a, b = np.zeros((n, n)), np.zeros((n, m))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h * max(1.0, abs(x[j]))
        a[:, j] = (system.rhs(0, x + e, u) - system.rhs(0, x - e, u)) / (2 * e[j])
    for j in range(m):
        e = np.zeros(m)
        e[j] = h
        b[:, j] = (system.rhs(0, x, u + e) - system.rhs(0, x, u - e)) / (2 * h)
    return a, b


def test_ad_jacobians_equal_finite_differences(flight, tables, aircraft):
    """Free flight at random states (spline tables: smooth inside the box) and the rig."""
    rng = np.random.default_rng(2)
    for x0 in random_free_states(rng, 4):
        u0 = rng.uniform(-0.2, 0.2, 2)
        a, b = jacobians(flight, x0, u0)
        fa, fb = _fd_jacobians(flight, x0, u0)
        assert np.max(np.abs(a - fa)) <= 1e-6 * np.max(np.abs(a))
        assert np.max(np.abs(b - fb)) <= 1e-6 * np.max(np.abs(b))
    rig = roll_system(tables, aircraft, 25.0)
    x0, u0 = np.array([np.radians(3.0), 0.4]), np.zeros(2)
    a, _ = jacobians(rig, x0, u0)
    fa, _ = _fd_jacobians(rig, x0, u0)
    assert np.max(np.abs(a - fa)) <= 1e-6 * np.max(np.abs(a))


# ---------------------------------------------------------------------------- trim
@pytest.mark.parametrize("sigma_deg", [20.0, 25.0, 30.0])
def test_glide_trim_at_sigma(flight, sigma_deg):
    res = trim_glide(flight, sigma=np.radians(sigma_deg))
    assert isinstance(res, TrimResult) and res.success, res.message
    assert res.residual < 1e-8
    # the equilibrium rows really vanish (recomputed here), and the sigma asked for is the air data's
    xdot = flight.rhs(0.0, res.state, res.inputs)
    assert np.max(np.abs(xdot[3:])) < 1e-8
    assert res.airdata[0] == pytest.approx(np.radians(sigma_deg), abs=1e-12)
    assert res.airdata[1] == pytest.approx(0.0, abs=1e-12)
    # flight-path angle: from the earth-axes velocity (down is +z_e)
    v_e = xdot[:3]
    gamma = math.atan2(-v_e[2], math.hypot(v_e[0], v_e[1]))
    assert res.variables["gamma"] == pytest.approx(gamma, abs=1e-10)
    assert res.variables["gamma"] < 0  # a glide descends
    assert -0.5 < res.variables["delta_e"] < 0  # nose-down wing at cg 0.57 c: trailing edges up
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.success = False  # type: ignore[misc]


def test_glide_trim_at_speed_inverts_sigma_trim(flight):
    by_sigma = trim_glide(flight, sigma=np.radians(25.0))
    by_speed = trim_glide(flight, speed=by_sigma.variables["speed"])
    assert by_speed.success, by_speed.message
    assert by_speed.variables["sigma"] == pytest.approx(np.radians(25.0), abs=1e-8)
    assert by_speed.variables["delta_e"] == pytest.approx(by_sigma.variables["delta_e"], abs=1e-8)


def test_glide_trim_elevon_matches_moment_balance(flight, tables, aircraft):
    """delta_e = -Cm_cg / Cm_delta_e to first order (docs/flightsim.md section 3), Cm_cg =
    Cm(h) + CN (x_cg - h) / c from the tables: at 25 deg the normal-force increment of the
    elevons shifts it slightly; check within 5 %."""
    model = aero.TobakSchiffModel(tables)
    c = model.evaluate(np.radians(25.0), 0.0, 0.0, 0.0, 0.0)
    cm_cg = c["Cm"] + c["CN"] * (aircraft.cg - model.moment_reference)
    res = trim_glide(flight, sigma=np.radians(25.0))
    assert res.variables["delta_e"] == pytest.approx(-cm_cg / aircraft.controls["delta_e"]["Cm"], rel=0.05)


def test_glide_with_the_centre_of_mass_far_aft_says_why(tables, aircraft):
    """A centre of mass 0.2 c aft of the centre of pressure needs far more elevon than the
    +-30 deg bounds give: the message names both positions and the elevon the static balance
    would need, delta_e = CN (x_cg - x_cp) / -Cm_delta_e, and what to change.  A feasible
    glide carries no such note."""
    x_cp = fs.centre_of_pressure(aero.TobakSchiffModel(tables), np.radians(25.0))
    aft = aircraft.replace(cg=x_cp + 0.2)
    res = trim_glide(fs.FlightSystem(fs.FreeFlight(aft), fs.TableAero(tables, aft)), sigma=np.radians(25.0))
    assert not res.success
    cn = aero.TobakSchiffModel(tables).evaluate(np.radians(25.0), 0.0, 0.0, 0.0, 0.0)["CN"]
    need = np.degrees(cn * 0.2 / -aircraft.controls["delta_e"]["Cm"])
    assert (
        f"centre of mass ({x_cp + 0.2:.3f} c) lies aft of the tables' centre of pressure ({x_cp:.3f} c)" in res.message
    )
    assert f"about {need:+.0f} deg" in res.message and "move the centre of mass forward" in res.message
    assert (
        "centre of pressure"
        not in trim_glide(
            fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft)), sigma=np.radians(25.0)
        ).message
    )


def test_glide_outside_table_fails_naming_the_bound(flight):
    res = trim_glide(flight, sigma=np.radians(40.0))
    assert not res.success and not res
    assert "sigma" in res.message and "outside the tables' range" in res.message and "35" in res.message


@pytest.mark.parametrize(("speed", "side"), [(20.0, "lower"), (3.0, "upper")])
def test_glide_speed_without_equilibrium_fails(flight, speed, side):
    """Too fast needs sigma below 15 deg, too slow above 35 deg: the box's bound is active."""
    res = trim_glide(flight, speed=speed)
    assert not res.success
    assert f"sigma at the tables' {side} bound" in res.message
    assert "equations not met" in res.message and "dw/dt" in res.message
    box = flight.aero.bounds["sigma"]
    assert box[0] - 1e-12 <= res.airdata[0] <= box[1] + 1e-12  # never a point outside the tables


@pytest.mark.parametrize("sigma_deg", [20.0, 25.0, 30.0])
def test_free_to_roll_equilibrium(tables, aircraft, sigma_deg):
    system = roll_system(tables, aircraft, sigma_deg)
    res = trim_rig(system, guess=np.radians(4.0))
    assert res.success, res.message
    assert res.residual < 1e-8
    assert res.state[0] == pytest.approx(0.0, abs=1e-8)  # attached flow: wings level only
    lin = linearize(system, res)
    (mode,) = lin.modes
    assert mode.name == "roll oscillation" and mode.stable and lin.stable
    assert 0 < mode.damping_ratio < 0.3


def test_rig_outside_table_fails(tables, aircraft):
    system = fs.FlightSystem(fs.free_to_roll(aircraft, np.radians(40.0), SPEED), fs.TableAero(tables, aircraft))
    res = trim_rig(system)
    assert not res.success and "sigma" in res.message and "outside the tables' range" in res.message
    with pytest.raises(ValueError, match="failed trim"):
        linearize(system, res)


# ---------------------------------------------------------------------------- linearisation
def test_linear_response_matches_nonlinear_roll(tables, aircraft):
    """Free-to-roll at 25 deg, released from phi_r = 0.5 deg: roll-angle histories over 5 periods.

    Cl is odd in psi, so the first term the linear model drops is cubic and the error grows as
    the square of the release angle (quadrupling the release angle multiplies the relative error
    by about 16).  The tolerance, 1e-3 of the release angle, leaves a factor 25 for the
    integrator (rtol 1e-9) and table changes, and is 60 times below the amplitude left after
    four periods, so a wrong damping or frequency fails it."""
    system = roll_system(tables, aircraft, 25.0)
    lin = linearize(system, trim_rig(system))
    mode = lin.mode("roll oscillation")
    duration = 5 * mode.period
    phi0 = np.radians(0.5)
    run = fs.simulate(system, x0=[phi0, 0.0], duration=duration, options=fs.IntegrationOptions(dt=mode.period / 50))
    assert run.status == 0, run.message
    t = run.time
    resp = control.initial_response(lin.system, T=t, X0=[phi0, 0.0])
    phi_lin = np.asarray(resp.outputs)[0]
    phi_nl = run.states[:, 0]
    err = np.max(np.abs(phi_lin - phi_nl))
    assert err < 1e-3 * phi0, err / phi0
    # and it is a real test: the motion decays by a known factor over the run
    assert 0.02 * phi0 < np.max(np.abs(phi_nl[t > 4 * mode.period])) < 0.1 * phi0


def test_linearization_of_glide_names_the_modes(flight):
    res = trim_glide(flight, sigma=np.radians(20.0))
    lin = linearize(flight, res)
    assert isinstance(lin, Linearization)
    assert lin.A.shape == (13, 13) and lin.B.shape == (13, 2)
    assert list(lin.system.state_labels) == list(fs.STATE_NAMES)
    assert list(lin.system.input_labels) == ["delta_e", "delta_a"]
    names = [m.name for m in lin.modes]
    for name in ("short period", "phugoid", "Dutch roll", "roll subsidence", "spiral", "quaternion norm"):
        assert name in names, names
    # every eigenvalue is accounted for once (pairs count twice)
    assert sum(2 if m.oscillatory else 1 for m in lin.modes) == 13
    qn = lin.mode("quaternion norm")
    assert qn.eigenvalue.real == pytest.approx(-2.0 * fs.rigid_body.QUATERNION_GAIN, rel=1e-9)
    sp, ph = lin.mode("short period"), lin.mode("phugoid")
    assert sp.natural_frequency > ph.natural_frequency
    for m in lin.modes:
        if m.eigenvalue.real < 0:
            assert m.time_to_half == pytest.approx(math.log(2) / -m.eigenvalue.real)
        assert np.linalg.norm(lin.A @ m.eigenvector - m.eigenvalue * m.eigenvector) < 1e-8 * np.linalg.norm(lin.A)


def test_flat_plate_has_no_directional_stiffness(flight, tables, aircraft):
    """Without the fin increments the yawing-moment response to sideslip, d(dr/dt)/dv, is the
    attached flat plate's, at the level of the discretisation (Cn at psi = 10 deg, sigma 25
    deg: -5.5e-4 / +0.4e-4 on 3 rows at U dt = c/3 / c/6, -1e-6 / +7e-4 on 5 rows at c/5 /
    c/10; a separated plate has none); the default fin makes it positive and many times larger
    (Cn_beta = 0.045: weathercock stable).  The lateral pair of the bare plate remains: it is
    the wing's roll oscillation (Cl_psi), not a directional mode."""
    bare = aircraft.replace(increments={"CD0": 0.01})
    system = fs.FlightSystem(fs.FreeFlight(bare), fs.TableAero(tables, bare))
    lin_bare = linearize(system, trim_glide(system, sigma=np.radians(25.0)))
    lin_fin = linearize(flight, trim_glide(flight, sigma=np.radians(25.0)))
    r, v = fs.STATE_NAMES.index("r"), fs.STATE_NAMES.index("v")
    assert lin_fin.A[r, v] > 0
    assert abs(lin_bare.A[r, v]) < 0.2 * lin_fin.A[r, v]
    dutch = lin_bare.mode("Dutch roll").eigenvector
    p = fs.STATE_NAMES.index("p")
    assert abs(dutch[p]) > 5 * abs(dutch[r])  # roll-dominated


def test_free_to_pitch_equilibrium_at_the_centre_of_pressure(tables, aircraft):
    """With the pivot (centre of mass) at the centre of pressure of 25 deg, the rig at a sting
    angle of 20 deg pitches to 25 deg; with the default centre of mass (ahead of the centre of
    pressure at every sigma of the grid) there is no equilibrium, and the message says the
    table's lower sigma bound stops it."""
    model = fs.TableAero(tables, aircraft).model
    at_cp = aircraft.replace(cg=fs.centre_of_pressure(model, np.radians(25.0)))
    system = fs.FlightSystem(fs.free_to_pitch(at_cp, np.radians(20.0), SPEED), fs.TableAero(tables, at_cp))
    res = trim_rig(system)
    assert res.success, res.message
    assert res.airdata[0] == pytest.approx(np.radians(25.0), abs=1e-7)
    lin = linearize(system, res)
    assert lin.stable and all(m.name.startswith("pitch") for m in lin.modes)
    nose_down = fs.FlightSystem(fs.free_to_pitch(aircraft, np.radians(25.0), SPEED), fs.TableAero(tables, aircraft))
    bad = trim_rig(nose_down)
    assert not bad.success
    assert "dq/dt" in bad.message and "sigma at the tables' lower bound" in bad.message


def test_glide_without_pitch_input_trims_at_the_centre_of_pressure(tables, aircraft):
    model = fs.TableAero(tables, aircraft).model
    at_cp = aircraft.replace(cg=fs.centre_of_pressure(model, np.radians(25.0)))
    system = fs.FlightSystem(fs.FreeFlight(at_cp), fs.TableAero(tables, at_cp))
    res = trim_glide(system, pitch_input=None)
    assert res.success, res.message
    assert res.variables["sigma"] == pytest.approx(np.radians(25.0), abs=1e-7)
    assert np.all(res.inputs == 0)
    with pytest.raises(ValueError, match="give neither"):
        trim_glide(system, pitch_input=None, speed=6.0)


def test_rig_equilibria_finds_the_pair_beside_an_unstable_wings_level(tables, aircraft):
    """Tables edited so that Cl(psi) rises to +0.005 at 5 deg and falls to -0.02 at 10 deg
    (the spline through an odd function: Cl = a psi - b psi^3, zero at sqrt(a/b) = 7.07 deg):
    wings level diverges, the pair at +-7.07 deg oscillates stably.  The attached tables
    have only wings level."""
    static = {k: v.copy() for k, v in tables.static.items()}
    static["Cl"][:, 1], static["Cl"][:, 2] = 0.005, -0.02
    edited = dataclasses.replace(tables, static=static)
    system = fs.FlightSystem(fs.free_to_roll(aircraft, np.radians(25.0), SPEED), fs.TableAero(edited, aircraft))
    found = rig_equilibria(system)
    angles = np.degrees([r.state[0] for r in found])
    assert angles == pytest.approx([-7.0710678, 0.0, 7.0710678], abs=1e-6)
    kinds = [sorted(m.name for m in linearize(system, r).modes) for r in found]
    assert kinds == [["roll oscillation"], ["roll divergence", "roll subsidence"], ["roll oscillation"]]
    assert not linearize(system, found[1]).stable and linearize(system, found[0]).stable
    assert len(rig_equilibria(roll_system(tables, aircraft, 25.0))) == 1


def test_a_statically_unstable_glide_shows_a_pitch_divergence(tables, aircraft):
    """Tables edited so that Cm rises with sigma (dCm/dsigma = +0.5 per rad about the
    reference, statically unstable for the cg at 0.57 c): the glide still trims with the
    elevon, and one longitudinal root is real and positive, named a divergence."""
    static = {k: v.copy() for k, v in tables.static.items()}
    static["Cm"] = static["Cm"][2:3, :] + 0.5 * (tables.sigma[:, None] - tables.sigma[2])
    edited = dataclasses.replace(tables, static=static)
    system = fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(edited, aircraft))
    result = trim_glide(system, sigma=np.radians(25.0))
    assert result.success, result.message
    modes = linearize(system, result).modes
    diverging = [m for m in modes if "divergence" in m.name]
    assert diverging and all(m.eigenvalue.real > 0 and m.eigenvalue.imag == 0 for m in diverging)


# ---------------------------------------------------------------------------- mode names from eigenvectors
def _names(modes):
    return sorted(m.name for m in modes if not m.name.startswith(("neutral", "quaternion")))


@pytest.mark.parametrize("sigma_deg", [20.0, 25.0, 30.0])
def test_standard_modes_keep_their_names(flight, sigma_deg):
    """The default glide (attached tables): the eigenvector criteria give the classical names,
    and the shapes are far from the thresholds (short period rho < 0.1, phugoid rho >= 1,
    Dutch roll sideslip >= 0.3 rad per rad of bank, spiral heading-dominated)."""
    res = trim_glide(flight, sigma=np.radians(sigma_deg))
    lin = linearize(flight, res)
    assert _names(lin.modes) == ["Dutch roll", "phugoid", "roll subsidence", "short period", "spiral"]
    for m in lin.modes:
        s = mode_shape(res.state, m.eigenvector)
        rho = abs(s["speed"]) / abs(s["sigma"]) if abs(s["sigma"]) > 0 else math.inf
        if m.name.startswith("short period"):
            assert rho < 0.1
        elif m.name == "phugoid":
            assert rho >= 1.0
        elif m.name == "Dutch roll":
            assert abs(s["beta"]) > 0.3 * abs(s["bank"]) > abs(s["heading"])
        elif m.name == "spiral":
            assert abs(s["heading"]) > 3 * abs(s["bank"]) and abs(s["beta"]) < 0.05 * abs(s["heading"])
        elif m.name == "roll subsidence":
            assert abs(s["bank"]) > 1.5 * abs(s["heading"])


def _embed_longitudinal(a4, speed):
    """A (u, w, q, theta) model (level flight, stability axes, theta0 = 0) in flightsim's 13
    states: x = speed along x_B, quaternion (1, 0, 0, 0), so d theta = 2 d q2 and
    dq2/dt = q / 2; dq0/dt = -2 k dq0 is the norm stabilisation; the lateral rows stay zero."""
    n = fs.STATE_NAMES.index
    rows = [n("u"), n("w"), n("q"), n("q2")]
    a = np.zeros((13, 13))
    for i, ri in enumerate(rows):
        for j, cj in enumerate(rows):
            a[ri, cj] = a4[i][j] * (2.0 if j == 3 else 1.0) * (0.5 if i == 3 else 1.0)
    a[n("q0"), n("q0")] = -2.0 * fs.rigid_body.QUATERNION_GAIN
    x = np.zeros(13)
    x[n("u")], x[n("q0")] = speed, 1.0
    return x, a


def test_textbook_longitudinal_modes_are_named_and_match_the_published_roots():
    """Reference: the Boeing 747 cruising at 40,000 ft, M = 0.8, in Etkin & Reid, *Dynamics of
    Flight: Stability and Control*, 3rd ed. (Wiley, 1996), chapter 6: A in (u, w, q, theta),
    ft and s, u0 = 773.98 ft/s; published roots short period -0.3719 +- 0.8875i, phugoid
    -0.003289 +- 0.06723i (the fast pair is also the w-dominated one: both criteria agree)."""
    a4 = [
        [-0.006868, 0.01395, 0.0, -32.2],
        [-0.09055, -0.3151, 773.98, 0.0],
        [0.0001187, -0.001026, -0.4285, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
    x, a = _embed_longitudinal(a4, 773.98)
    modes = {m.name: m for m in free_flight_modes(x, a)}
    # to half a unit of the last published digit, real and imaginary parts
    sp, ph = modes["short period"].eigenvalue, modes["phugoid"].eigenvalue
    assert (sp.real, sp.imag) == pytest.approx((-0.3719, 0.8875), abs=5e-5)
    assert (ph.real, ph.imag) == (pytest.approx(-0.003289, abs=5e-7), pytest.approx(0.06723, abs=5e-6))
    assert modes["quaternion norm"].eigenvalue == pytest.approx(-2.0)
    assert set(modes) == {"short period", "phugoid", "quaternion norm", "neutral (position, heading)"}


def _longitudinal_from_modes(speed, pairs):
    """A real (u, w, q, theta) matrix with the given conjugate pairs (eigenvalue, (du/V, dw/V,
    theta), complex amplitudes): q = lambda theta, so the kinematic row d theta/dt = q holds."""
    cols, lams = [], []
    for lam, (du, dw, th) in pairs:
        v = np.array([du * speed, dw * speed, lam * th, th], dtype=complex)
        cols += [v, v.conj()]
        lams += [lam, np.conj(lam)]
    vec = np.array(cols).T
    a4 = (vec @ np.diag(lams) @ np.linalg.inv(vec)).real
    assert np.allclose(a4[3], [0, 0, 1, 0], atol=1e-10)
    return a4


def test_a_fast_unstable_phugoid_like_pair_is_the_phugoid():
    """Synthetic: an unstable pair dominated by speed and pitch attitude (du/V = 1, dw/V = 0.05,
    theta = 0.5) that is *faster* than a stable pair dominated by the angle of attack
    (du/V = 0.02, dw/V = 1, theta = 0.8): the ordering by speed would swap the names; the
    eigenvectors do not.  A third shape, speed and sigma equal (rho = 1 is phugoid-like, rho =
    0.5 neither), is given a descriptive name."""
    speed = 10.0
    a4 = _longitudinal_from_modes(
        speed, [(2.0 + 3.0j, (1.0, 0.05j, 0.5 * np.exp(1j))), (-1.0 + 1.0j, (0.02j, 1.0, 0.8 * np.exp(-0.5j)))]
    )
    x, a = _embed_longitudinal(a4, speed)
    modes = {m.name: m for m in free_flight_modes(x, a)}
    assert modes["phugoid"].eigenvalue == pytest.approx(2.0 + 3.0j)
    assert modes["short period"].eigenvalue == pytest.approx(-1.0 + 1.0j)
    assert modes["phugoid"].natural_frequency > modes["short period"].natural_frequency
    # neither pattern: speed change half the angle-of-attack change
    a4 = _longitudinal_from_modes(speed, [(-0.5 + 2.0j, (0.5j, 1.0, 0.3)), (-0.1 + 0.3j, (1.0, 0.02j, 1.0j))])
    x, a = _embed_longitudinal(a4, speed)
    names = {m.name: m for m in free_flight_modes(x, a)}
    assert names["longitudinal oscillation"].eigenvalue == pytest.approx(-0.5 + 2.0j)
    assert names["phugoid"].eigenvalue == pytest.approx(-0.1 + 0.3j)
    assert "short period" not in names
