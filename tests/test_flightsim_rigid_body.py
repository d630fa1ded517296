"""flightsim.rigid_body: the 6-DOF equations against closed forms.

Layers: unit checks of the attitude algebra against vlm.kinematics'
rotation matrices and a finite-difference DCM; reference solutions of the torque-free rigid
body (Euler's equations: conserved energy and angular momentum, the analytic precession of a
symmetric body, Landau & Lifshitz, *Mechanics*, sec. 33) and of flight in vacuum (a
parabola); the python-control interface.  No aerodynamics (NoAero).
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import flightsim as fs
from flightsim import rigid_body as rb
from vlm.kinematics import R1, R2, R3

ANGLE = st.floats(-3.0, 3.0)
PITCH = st.floats(-1.5, 1.5)
TIGHT = fs.IntegrationOptions(rtol=1e-11, atol=1e-12)


def vacuum(inertia, mass=1.0, gravity=0.0):
    """A FreeFlight rig in vacuum (NoAero) with the given inertia tensor."""
    ac = fs.Aircraft(mass=mass, inertia=inertia)
    return fs.FreeFlight(ac, gravity=gravity, ground=None), fs.NoAero(ac)


def state(v_b=(10.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0), omega_b=(0.0, 0.0, 0.0), position_e=(0.0, 0.0, -100.0)):
    x = np.zeros(13)
    x[rb.POSITION], x[rb.VELOCITY] = position_e, v_b
    x[rb.QUATERNION] = fs.quaternion_from_euler(*euler)
    x[rb.RATES] = omega_b
    return x


# ---------------------------------------------------------------------------- attitude algebra
def test_state_names_and_units_are_declared_once():
    assert fs.STATE_NAMES == ("x_e", "y_e", "z_e", "u", "v", "w", "q0", "q1", "q2", "q3", "p", "q", "r")
    assert fs.STATE_UNITS[rb.VELOCITY.start] == "m/s" and fs.STATE_UNITS[rb.RATES.start] == "rad/s"
    assert fs.FreeFlight(fs.default_aircraft()).state_names == fs.STATE_NAMES


@settings(deadline=None, max_examples=50)
@given(ANGLE, PITCH, ANGLE)
def test_quaternion_dcm_is_the_321_euler_sequence(roll, pitch, yaw):
    """C_b_from_e(quaternion_from_euler(...)) = R1(roll) R2(pitch) R3(yaw) with vlm's passive
    rotations; euler_from_quaternion and quaternion_from_dcm invert it."""
    q = fs.quaternion_from_euler(roll, pitch, yaw)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-14)
    C = rb.C_b_from_e(q)
    np.testing.assert_allclose(C, R1(roll) @ R2(pitch) @ R3(yaw), atol=1e-14)
    np.testing.assert_allclose(fs.euler_from_quaternion(q), (roll, pitch, yaw), atol=1e-9)
    q2 = rb.quaternion_from_dcm(C)
    np.testing.assert_allclose(q2 * np.sign(q2 @ q), q, atol=1e-13)


def test_quaternion_rate_matches_the_differentiated_dcm():
    """For a passive DCM, dC/dt = -[omega x] C (docs/conventions.md section 4): the quaternion
    equation, integrated over a short step, must produce it."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        w = rng.normal(size=3)
        h = 1e-6
        dq = rb.quaternion_rate(q, w)
        dC = (rb.C_b_from_e(q + h * dq) - rb.C_b_from_e(q - h * dq)) / (2 * h)
        skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        np.testing.assert_allclose(dC, -skew @ rb.C_b_from_e(q), atol=1e-8)


def test_gravity_and_kinematics_of_one_state():
    """d r_e/dt = C^T v_b, d v_b/dt = C g_e - omega x v_b for a pitched, yawed body in vacuum."""
    rig, blk = vacuum(np.diag([1.0, 2.0, 2.5]), gravity=9.81)
    system = fs.FlightSystem(rig, blk)
    x = state(v_b=(20.0, 1.0, 2.0), euler=(0.1, 0.3, 1.0), omega_b=(0.1, -0.2, 0.3))
    xdot = system.rhs(0.0, x, None)
    C = rb.C_b_from_e(x[rb.QUATERNION])
    v, w = x[rb.VELOCITY], x[rb.RATES]
    np.testing.assert_allclose(xdot[rb.POSITION], C.T @ v, rtol=1e-14)
    np.testing.assert_allclose(xdot[rb.VELOCITY], C @ [0, 0, 9.81] - np.cross(w, v), rtol=1e-13)
    np.testing.assert_allclose(xdot[rb.QUATERNION], rb.quaternion_rate(x[rb.QUATERNION], w), atol=1e-15)


# ---------------------------------------------------------------------------- torque-free body
def test_torque_free_body_conserves_energy_and_angular_momentum():
    """An asymmetric body with products of inertia, tumbling: T = omega.I omega / 2 and the
    inertial angular momentum C^T I omega are integrals of Euler's equations; the quaternion
    stays unit."""
    inertia = fs.inertia_tensor(1.0, 2.0, 2.6, Ixy=0.1, Ixz=0.3, Iyz=-0.05)
    rig, blk = vacuum(inertia)
    x0 = state(omega_b=(1.0, 3.0, -2.0), euler=(0.2, -0.4, 0.7))
    tr = fs.simulate(rig, blk, x0, 10.0, options=TIGHT)
    assert tr.success, tr.message
    w = tr.states[:, rb.RATES]
    energy = 0.5 * np.einsum("ni,ij,nj->n", w, inertia, w)
    C = rb.C_b_from_e(tr.states[:, rb.QUATERNION])
    h_e = np.einsum("nji,nj->ni", C, w @ inertia)
    assert np.ptp(energy) / energy[0] < 1e-9
    assert np.max(np.abs(h_e - h_e[0])) / np.linalg.norm(h_e[0]) < 1e-9
    assert np.max(np.abs(np.linalg.norm(tr.states[:, rb.QUATERNION], axis=1) - 1.0)) < 1e-10


def test_symmetric_body_precesses_analytically():
    """A symmetric top (I1 = I2 = 2, I3 = 3) with omega = (a, 0, n): in body axes omega_3 stays
    n and (omega_1, omega_2) turn at lambda = (I3 - I1) n / I1, omega_1 = a cos(lambda t),
    omega_2 = a sin(lambda t); in space the symmetry axis cones about H at |H| / I1."""
    i1, i3, a, n = 2.0, 3.0, 0.4, 2.0
    rig, blk = vacuum(np.diag([i1, i1, i3]))
    tr = fs.simulate(
        rig, blk, state(omega_b=(a, 0.0, n)), 6.0, options=fs.IntegrationOptions(rtol=1e-11, atol=1e-12, dt=0.05)
    )
    t, w = tr.time, tr.states[:, rb.RATES]
    lam = (i3 - i1) * n / i1
    np.testing.assert_allclose(w[:, 0], a * np.cos(lam * t), atol=1e-8)
    np.testing.assert_allclose(w[:, 1], a * np.sin(lam * t), atol=1e-8)
    np.testing.assert_allclose(w[:, 2], n, atol=1e-10)
    # space-frame precession of the symmetry axis z_B about the fixed H
    C = rb.C_b_from_e(tr.states[:, rb.QUATERNION])
    z_b_in_e = C[:, 2, :]  # row 3 of C_b_from_e: z_B in earth axes
    h_e = C[0].T @ (np.diag([i1, i1, i3]) @ w[0])
    k = h_e / np.linalg.norm(h_e)
    perp = z_b_in_e - np.outer(z_b_in_e @ k, k)
    e1 = perp[0] / np.linalg.norm(perp[0])
    e2 = np.cross(k, e1)
    angle = np.unwrap(np.arctan2(perp @ e2, perp @ e1))
    rate = np.polyfit(t, angle, 1)[0]
    assert rate == pytest.approx(np.linalg.norm(h_e) / i1, rel=1e-7)
    np.testing.assert_allclose(z_b_in_e @ k, z_b_in_e[0] @ k, atol=1e-9)  # constant nutation angle


def test_flight_in_vacuum_is_a_parabola():
    """Gravity only, on a spinning body: the centre of mass follows r0 + v0 t + g t^2 / 2 in
    earth axes whatever the rotation."""
    rig, blk = vacuum(np.diag([0.5, 1.0, 1.2]), gravity=9.80665)
    x0 = state(v_b=(20.0, 2.0, -3.0), euler=(0.3, 0.5, -0.2), omega_b=(2.0, -1.0, 0.5))
    tr = fs.simulate(rig, blk, x0, 3.0, options=fs.IntegrationOptions(rtol=1e-11, atol=1e-12, dt=0.1))
    v0_e = rb.C_b_from_e(x0[rb.QUATERNION]).T @ x0[rb.VELOCITY]
    expected = x0[rb.POSITION] + np.outer(tr.time, v0_e) + 0.5 * np.outer(tr.time**2, [0, 0, 9.80665])
    np.testing.assert_allclose(tr.states[:, rb.POSITION], expected, atol=1e-8)


def test_quaternion_stays_unit_with_fixed_steps():
    """The norm stabilisation keeps |q| = 1 under compiled RK4 too (long run, coarse step)."""
    rig, blk = vacuum(fs.inertia_tensor(1.0, 2.0, 2.5, Ixz=0.2))
    tr = fs.simulate(
        rig,
        blk,
        state(omega_b=(3.0, 1.0, -2.0)),
        20.0,
        options=fs.IntegrationOptions(method="rk4", dt=0.01, compiled=False),
    )
    assert tr.success
    assert np.max(np.abs(np.linalg.norm(tr.states[:, rb.QUATERNION], axis=1) - 1.0)) < 1e-9


# ---------------------------------------------------------------------------- python-control
def test_rhs_drops_into_control_nlsys():
    """FlightSystem.rhs has python-control's updfcn(t, x, u, params) signature: an nlsys built
    from it evaluates the same dynamics and simulates like flightsim.simulate."""
    rig, blk = vacuum(np.diag([0.5, 1.0, 1.2]), gravity=9.80665)
    system = fs.FlightSystem(rig, blk)
    sys = system.nlsys()
    assert isinstance(sys, control.NonlinearIOSystem)
    assert sys.nstates == 13 and sys.state_labels == list(fs.STATE_NAMES)
    x0 = state(v_b=(20.0, 0.0, 1.0), omega_b=(0.5, 0.1, 0.0))
    np.testing.assert_array_equal(sys.dynamics(0.0, x0, []), system.rhs(0.0, x0, None))
    t = np.linspace(0.0, 1.0, 11)
    resp = control.input_output_response(sys, t, 0.0, x0, solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    tr = fs.simulate(system, x0=x0, duration=1.0, options=fs.IntegrationOptions(dt=0.1, rtol=1e-10, atol=1e-12))
    np.testing.assert_allclose(resp.states.T, tr.states, atol=1e-7)


def test_bad_states_are_refused():
    rig, blk = vacuum(np.eye(3))
    with pytest.raises(ValueError, match="13 finite"):
        fs.simulate(rig, blk, np.zeros(12), 1.0)
    bad = state()
    bad[rb.QUATERNION] = [1.0, 1.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="quaternion"):
        fs.simulate(rig, blk, bad, 1.0)
    with pytest.raises(ValueError, match="exactly one of duration"):
        fs.simulate(rig, blk, state(), 1.0, travel=3.0)
