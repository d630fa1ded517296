"""Steady spins (flightsim.trim.trim_spin) and their linearisation in axes turning with them.

Checks that can fail: the spin's equations (body rows of the system's own rhs) vanish and
the angular velocity is along the earth vertical; radius, descent rate and the Eq. (1)
rates are those of the state; a simulation from the trimmed state stays on it and follows
the helix; the linearisation (A - Omega G) predicts the nonlinear growth of perturbations
along each mode, where the plain Jacobian does not; zero coning rate gives the glide;
requests outside the tables or without a solution fail with a message.  The default aircraft
ballasted for a centre of mass at 0.60 c (about as far ahead of the attached tables' centre of
pressure as the default's 0.57 c is of the separated one), attached-flow tables of the 3-row
lattice on sigma 15..35 deg, built once.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import flightsim as fs
from flightsim.linearize import linearize, yaw_generator
from flightsim.rigid_body import C_b_from_e, euler_from_quaternion
from flightsim.trim import trim_glide, trim_spin

BODY = [3, 4, 5, 10, 11, 12]  # u, v, w, p, q, r


@pytest.fixture(scope="module")
def flight(attached_flight_tables):
    tables = attached_flight_tables
    aircraft = fs.default_aircraft(cg=0.60)
    return fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft))


@pytest.fixture(scope="module")
def spins(flight):
    return {s: trim_spin(flight, sigma=np.radians(s)) for s in (20.0, 25.0, 30.0)}


def _check_spin(flight, res, sigma):
    assert res.success, res.message
    assert res.kind == "spin" and res.residual < 1e-9
    xdot = flight.rhs(0.0, res.state, res.inputs)
    assert np.max(np.abs(xdot[BODY])) < 1e-9
    v_b, omega_b = res.state[3:6], res.state[10:13]
    g_b = C_b_from_e(res.state[6:10]) @ np.array([0.0, 0.0, 1.0])
    assert np.linalg.norm(np.cross(omega_b, g_b)) < 1e-12  # omega along the vertical
    omega = res.variables["spin_rate"]
    assert omega_b @ g_b == pytest.approx(omega, abs=1e-12)
    speed = np.linalg.norm(v_b)
    assert math.atan2(math.hypot(v_b[1], v_b[2]), v_b[0]) == pytest.approx(sigma, abs=1e-12)
    assert res.variables["speed"] == pytest.approx(speed, rel=1e-12)
    # the attitude turns about the vertical at Omega: d quat/dt = Omega G quat
    assert np.max(np.abs(xdot[6:10] - omega * (yaw_generator() @ res.state)[6:10])) < 1e-12
    # helix: the earth-axes velocity (position rows) gives the radius and the descent rate
    horizontal = math.hypot(xdot[0], xdot[1])
    assert res.variables["radius"] == pytest.approx(horizontal / abs(omega), rel=1e-12)
    assert res.variables["descent_rate"] == pytest.approx(xdot[2], rel=1e-12) and xdot[2] > 0
    # the Eq. (1) inputs at the moment reference point: inside the box, all three rates present
    air = flight.outputs(res.state, res.inputs)["airdata"]
    assert not flight.aero.range_violation(air)
    np.testing.assert_allclose(
        [res.variables[k] for k in ("sigma_ref", "psi_ref", "sigma_dot_hat", "psi_dot_hat", "phi_dot_hat")],
        air[:5],
        rtol=1e-12,
        atol=1e-15,
    )
    assert min(abs(air[2]), abs(air[3]), abs(air[4])) > 1e-3


@pytest.mark.parametrize("sigma_deg", [20.0, 25.0, 30.0])
def test_free_spin_with_the_ailerons_neutral(flight, spins, sigma_deg):
    """At a given sigma, with delta_a = 0: unknowns V, psi, Omega, theta, phi, delta_e.  The
    aircraft has a steep spiral-like spin (bank ~50 deg, R ~3.5-6 m) at every sigma of
    20-30 deg; its left-hand mirror image is found with direction -1."""
    res = spins[sigma_deg]
    _check_spin(flight, res, np.radians(sigma_deg))
    v = res.variables
    assert res.inputs[1] == 0.0 and abs(v["delta_e"]) < np.radians(30.0)
    assert 1.0 < v["spin_rate"] < 2.5 and 3.0 < v["radius"] < 6.0
    assert np.radians(45.0) < v["phi"] < np.radians(60.0)
    left = trim_spin(flight, sigma=np.radians(sigma_deg), direction=-1)
    _check_spin(flight, left, np.radians(sigma_deg))
    for k, sign in (("speed", 1), ("spin_rate", -1), ("phi", -1), ("psi", -1), ("theta", 1), ("delta_e", 1)):
        assert left.variables[k] == pytest.approx(sign * v[k], rel=1e-7, abs=1e-9), k


def test_spin_is_an_equilibrium_when_simulated(flight, spins):
    """1 s from the trimmed state.  The spin is unstable (a fast oscillation grows at about one
    e-fold a second), so the state drifts by the trim residual (below 1e-9) and the integrator's
    error (rtol 1e-9) amplified by that growth, far below the tolerance.  The bound 1e-7 leaves
    room for other integrators and is far below the drift of a wrong equilibrium: the same
    state with the angular velocity along the velocity (Tobak-Schiff coning) instead of the
    vertical drifts by order one (m/s, rad/s) within the second and leaves the tables."""
    res = spins[20.0]
    run = fs.simulate(flight, x0=res.state, duration=1.0, u=res.inputs, options=fs.IntegrationOptions(dt=0.05))
    assert run.status == 0, run.message
    assert np.max(np.abs(run.states[:, BODY] - res.state[BODY])) < 1e-7
    # the helix: heading turns at Omega, altitude drops at the descent rate, distance to the axis R
    omega, descent, radius = (res.variables[k] for k in ("spin_rate", "descent_rate", "radius"))
    _, _, yaw = euler_from_quaternion(run.states[:, 6:10])
    np.testing.assert_allclose(np.unwrap(yaw) - yaw[0], omega * run.time, atol=1e-8)
    np.testing.assert_allclose(run.states[:, 2] - run.states[0, 2], descent * run.time, atol=1e-8)
    xy = run.states[:, :2]
    heading0 = np.arctan2(*(flight.rhs(0.0, res.state, res.inputs)[[1, 0]]))
    centre = xy[0] + radius * np.array([-math.sin(heading0), math.cos(heading0)]) * np.sign(omega)
    np.testing.assert_allclose(np.linalg.norm(xy - centre, axis=1), radius, rtol=1e-8)


def test_spin_linearisation_predicts_the_nonlinear_perturbations(flight, spins):
    """Released from the spin plus 1e-5 times each mode's (real) eigenvector, the body rows follow
    expm((A - Omega G) t) over 1 s to well within 1e-4 of the perturbation (the tolerance leaves
    room for the integrator, rtol 1e-12); the plain Jacobian A, which ignores that the attitude
    turns, misses the slow modes by more than 10 %."""
    res = spins[20.0]
    lin = linearize(flight, res)
    omega = res.variables["spin_rate"]
    names = [m.name for m in lin.modes]
    assert names.count("quaternion norm") == 1 and lin.mode("quaternion norm").eigenvalue == pytest.approx(-2.0)
    assert "neutral (position, heading)" in names and not lin.stable
    plain = lin.A + omega * yaw_generator()
    opts = fs.IntegrationOptions(rtol=1e-12, atol=1e-13, dt=0.05)
    eps = 1e-5
    misses = []
    for m in lin.modes:
        if m.name.startswith(("neutral", "quaternion")):
            continue
        eta0 = eps * np.real(m.eigenvector) / np.max(np.abs(np.real(m.eigenvector)[BODY]))
        run = fs.simulate(flight, x0=res.state + eta0, duration=1.0, u=res.inputs, options=opts)
        nonlinear = run.states[:, BODY] - res.state[BODY]
        turning = np.array([(scipy.linalg.expm(lin.A * t) @ eta0)[BODY] for t in run.time])
        unturned = np.array([(scipy.linalg.expm(plain * t) @ eta0)[BODY] for t in run.time])
        assert np.max(np.abs(nonlinear - turning)) < 1e-4 * eps, m.name
        misses.append(np.max(np.abs(nonlinear - unturned)) / eps)
    assert max(misses) > 0.1


def test_zero_coning_rate_is_the_glide(flight):
    glide = trim_glide(flight, sigma=np.radians(25.0))
    spin = trim_spin(flight, sigma=np.radians(25.0), coning_rate=0.0)
    assert spin.success, spin.message
    for k in ("speed", "theta", "delta_e"):
        assert spin.variables[k] == pytest.approx(glide.variables[k], abs=1e-9), k
    for k in ("phi", "psi", "delta_a", "spin_rate", "phi_dot_hat"):
        assert spin.variables[k] == pytest.approx(0.0, abs=1e-9), k
    assert spin.variables["radius"] == math.inf
    assert spin.variables["gamma"] == pytest.approx(glide.variables["gamma"], abs=1e-9)
    np.testing.assert_allclose(spin.state, glide.state, atol=1e-9)
    names = sorted(m.name for m in linearize(flight, spin).modes)
    assert names == sorted(m.name for m in linearize(flight, glide).modes)


def test_given_coning_rate_trims_a_turn_with_the_roll_input(flight):
    """Omega = 0.5 rad/s at 25 deg: the roll input is an unknown (the aircraft is spirally
    unstable, so a slow turn needs aileron against it); the left turn mirrors it."""
    right = trim_spin(flight, sigma=np.radians(25.0), coning_rate=0.5)
    _check_spin(flight, right, np.radians(25.0))
    assert right.variables["spin_rate"] == 0.5 and right.inputs[1] > np.radians(5.0)
    assert right.variables["radius"] == pytest.approx(
        right.variables["speed"] * math.cos(right.variables["gamma"]) / 0.5, rel=1e-12
    )
    left = trim_spin(flight, sigma=np.radians(25.0), coning_rate=-0.5)
    assert left.success and left.inputs[1] == pytest.approx(-right.inputs[1], rel=1e-7)


def test_spin_requests_without_an_equilibrium_fail_with_a_message(flight):
    outside = trim_spin(flight, sigma=np.radians(40.0))
    assert not outside.success and "outside the tables' range" in outside.message and "35" in outside.message
    # at 34.8 deg the spin would need more than 30 deg of up elevon: none with delta_a = 0
    steep = trim_spin(flight, sigma=np.radians(34.8))
    assert not steep.success and "no steady spin with delta_a = 0 deg" in steep.message
    wider = trim_spin(flight, sigma=np.radians(34.8), input_bounds=(-np.radians(40.0), np.radians(40.0)))
    assert wider.success and wider.variables["delta_e"] < -np.radians(30.0)  # -30.4 deg
    # a fast turn at 25 deg sideslips the reference point beyond the tables' psi box
    fast = trim_spin(flight, sigma=np.radians(25.0), coning_rate=2.0)
    assert not fast.success and "psi" in fast.message and "outside the table" in fast.message
    # at 30 deg a 1 rad/s turn needs more than 30 deg of aileron
    weak = trim_spin(flight, sigma=np.radians(30.0), coning_rate=1.0)
    assert not weak.success and "delta_a at its upper bound" in weak.message


def test_spin_bad_arguments(flight):
    with pytest.raises(ValueError, match="direction"):
        trim_spin(flight, sigma=np.radians(25.0), direction=0)
    with pytest.raises(ValueError, match="rate_bounds"):
        trim_spin(flight, sigma=np.radians(25.0), rate_bounds=(0.0, 1.0))
    with pytest.raises(ValueError, match="unknown"):
        trim_spin(flight, sigma=np.radians(25.0), inputs={"delta_e": 0.1})
    with pytest.raises(ValueError, match="unknown"):
        trim_spin(flight, sigma=np.radians(25.0), coning_rate=0.5, inputs={"delta_a": 0.1})
    with pytest.raises(ValueError, match="roll_input"):
        trim_spin(flight, sigma=np.radians(25.0), roll_input="rudder")
