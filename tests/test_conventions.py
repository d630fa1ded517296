"""Executable form of docs/conventions.md: frames, angles, rates, coefficients, symmetry.

Every section of docs/conventions.md names the tests here that check it.  The tests are
written so that they fail if a convention is broken: closed forms are compared with
independent constructions (finite differences, a hand-written Biot-Savart ring, the moment
transfer law), and the VLM sign checks are derived from physics in each docstring, not read
off the solver's output.

Layers: unit (closed forms), property (hypothesis), and short VLM runs
(4-row, 20-panel delta wing, at most a few chords of travel; the whole file runs in seconds).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vlm
from vlm import kernels
from vlm.kinematics import (
    R1,
    R2,
    R3,
    C_b_from_w,
    aero_angles,
    alpha_beta,
    angle_rates,
    body_rates,
    body_velocity,
)

# --------------------------------------------------------------------------- strategies

SIGMA = st.floats(0.01, 1.5)
PSI = st.floats(-3.1, 3.1)
PHI = st.floats(-np.pi, np.pi)
RATE = st.floats(-5.0, 5.0)
SPEED = st.floats(0.1, 300.0)
PROPERTY = settings(deadline=None, max_examples=200)

LATERAL = ("CY", "Cl", "Cn")
LONGITUDINAL = ("CX", "CN", "Cm")


def _final(result):
    return result.final()


# ============================================================ 2. units and radians


def test_public_angles_are_radians_and_degrees_are_refused():
    """Inside the code angles are radians: a motion given 25 (degrees by mistake) is refused
    and the message names the parameter and hints at numpy.radians."""
    with pytest.raises(ValueError, match=r"sigma.*radians"):
        vlm.Steady(sigma=25)
    with pytest.raises(ValueError, match=r"\bpsi\b"):
        vlm.Steady(sigma=0.3, psi=10)
    vlm.Steady(sigma=np.radians(25), psi=np.radians(10))  # the right way


# ===================================================== 3. rotation matrices, frames B and W


@PROPERTY
@given(a=st.floats(-np.pi, np.pi))
def test_elementary_rotations_are_passive(a):
    """R1, R2, R3 are passive: they give the components of a *fixed* vector in a frame turned
    by +a about x, y, z.  E.g. turning the frame by +a about x, the fixed vector e_y has
    components (0, cos a, -sin a) in the new frame.  Each is orthonormal with det +1 and
    R(a) R(-a) = I."""
    c, s = np.cos(a), np.sin(a)
    np.testing.assert_allclose(R1(a) @ [0.0, 1.0, 0.0], [0.0, c, -s], atol=1e-15)
    np.testing.assert_allclose(R2(a) @ [0.0, 0.0, 1.0], [-s, 0.0, c], atol=1e-15)
    np.testing.assert_allclose(R3(a) @ [1.0, 0.0, 0.0], [c, -s, 0.0], atol=1e-15)
    for R in (R1, R2, R3):
        M = R(a)
        np.testing.assert_allclose(M @ M.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(M) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(M @ R(-a), np.eye(3), atol=1e-14)


@PROPERTY
@given(phi=PHI, sigma=SIGMA, psi=PSI)
def test_C_b_from_w_is_the_aerodynamic_euler_sequence(phi, sigma, psi):
    """C_b_from_w = R1(psi) @ R2(sigma) @ R1(phi) (phi about x_W, sigma about the new y,
    psi about x_B), and it is a proper rotation: orthonormal, det +1."""
    C = C_b_from_w(phi, sigma, psi)
    np.testing.assert_allclose(C, R1(psi) @ R2(sigma) @ R1(phi), atol=1e-15)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-13)
    # x_B seen from W makes the angle sigma with x_W (the resultant angle of attack) ...
    x_b_in_w = C.T @ [1.0, 0.0, 0.0]
    assert np.arccos(np.clip(x_b_in_w[0], -1, 1)) == pytest.approx(sigma, abs=1e-9)


def test_positive_psi_puts_the_right_wing_down():
    """At sigma = 0 the sequence is a pure roll about x_B = x_W: for psi > 0 the starboard
    axis y_B, seen in W, has a positive z_W (down) component: right wing down."""
    psi = 0.3
    y_b_in_w = C_b_from_w(0.0, 0.0, psi).T @ [0.0, 1.0, 0.0]
    np.testing.assert_allclose(y_b_in_w, [0.0, np.cos(psi), np.sin(psi)], atol=1e-15)
    assert y_b_in_w[2] > 0


# ============================================================ 4. velocity and angles


@PROPERTY
@given(speed=SPEED, phi=PHI, sigma=SIGMA, psi=PSI)
def test_body_velocity_is_the_wind_frame_velocity_in_body_axes(speed, phi, sigma, psi):
    """(u, v, w) = C_b_from_w @ (U, 0, 0) = U (cos sigma, sin sigma sin psi, sin sigma cos psi),
    independent of the coning angle phi (a rotation about the velocity)."""
    v_b = body_velocity(speed, sigma, psi)
    np.testing.assert_allclose(v_b, C_b_from_w(phi, sigma, psi) @ [speed, 0.0, 0.0], rtol=1e-12, atol=1e-12 * speed)
    expected = speed * np.array([np.cos(sigma), np.sin(sigma) * np.sin(psi), np.sin(sigma) * np.cos(psi)])
    np.testing.assert_allclose(v_b, expected, rtol=1e-13, atol=1e-13 * speed)
    assert np.linalg.norm(v_b) == pytest.approx(speed, rel=1e-13)


def test_body_velocity_signs():
    """Positive sigma: the body moves down its own z (w > 0), so the relative wind -v_b blows
    up through the wing from below.  Positive psi (right wing down) at positive sigma: v > 0,
    the body slips to starboard, the relative wind comes from the right (beta > 0)."""
    u, v, w = body_velocity(1.0, 0.3, 0.0)
    assert u > 0 and v == 0 and w > 0
    u, v, w = body_velocity(1.0, 0.3, 0.2)
    assert u > 0 and v > 0 and w > 0
    assert alpha_beta(0.3, 0.2)[1] > 0


@PROPERTY
@given(speed=SPEED, sigma=SIGMA, psi=PSI)
def test_aero_angles_round_trip(speed, sigma, psi):
    """aero_angles inverts body_velocity: sigma in [0, pi], psi in (-pi, pi]."""
    s, p = aero_angles(body_velocity(speed, sigma, psi))
    assert s == pytest.approx(sigma, abs=1e-12)
    assert p == pytest.approx(psi, abs=1e-12)


@PROPERTY
@given(speed=SPEED, sigma=SIGMA, psi=PSI)
def test_alpha_beta(speed, sigma, psi):
    """alpha = atan2(w, u) = atan(tan sigma cos psi), beta = asin(v / U) = asin(sin sigma sin psi)."""
    u, v, w = body_velocity(speed, sigma, psi)
    alpha, beta = alpha_beta(sigma, psi)
    assert alpha == pytest.approx(np.arctan2(w, u), abs=1e-12)
    assert beta == pytest.approx(np.arcsin(np.clip(v / speed, -1, 1)), abs=1e-7)
    assert alpha == pytest.approx(np.arctan(np.tan(sigma) * np.cos(psi)), abs=1e-12)  # u > 0 here
    assert beta == pytest.approx(np.arcsin(np.sin(sigma) * np.sin(psi)), abs=1e-12)


# ================================================================ 5. body rates


def _omega_from_dcm(history, t, h=1e-3):
    """Body angular velocity from a passive DCM history C(t) = C_b_from_w(phi, sigma, psi).

    Derivation.  The rows of C are the body unit vectors written in W:
    C_ij = e_i^B . e_j^W.  W is inertial (the centre of mass flies straight at constant speed),
    so d e_i^B / dt = omega x e_i^B and

        dC_ij/dt = (omega x e_i^B) . e_j^W = sum_k [(omega x e_i^B) . e_k^B] C_kj
                 = sum_k eps_ikm omega_m C_kj,

    using (omega x e_i) . e_k = omega . (e_i x e_k) = eps_ikm omega_m with omega in body
    components.  The skew matrix Omega = [omega x] has Omega_ik = -eps_ikm omega_m, hence

        dC/dt = -Omega C   and   Omega = -(dC/dt) C^T,

    omega = (Omega_32, Omega_13, Omega_21).  (Check: a pure roll C = R1(psi(t)) gives
    -(dC/dt) C^T = psi_dot [[0,0,0],[0,0,-1],[0,1,0]], so p = +psi_dot, right roll.)
    dC/dt by a fourth-order central difference.
    """
    C = lambda tt: C_b_from_w(*history(tt))  # noqa: E731
    dC = (-C(t + 2 * h) + 8 * C(t + h) - 8 * C(t - h) + C(t - 2 * h)) / (12 * h)
    Omega = -dC @ C(t).T
    np.testing.assert_allclose(Omega, -Omega.T, atol=1e-9)  # skew, as it must be
    return np.array([Omega[2, 1], Omega[0, 2], Omega[1, 0]])


@pytest.mark.parametrize("seed", range(8))
def test_body_rates_match_differentiated_dcm(seed):
    """body_rates(sigma, psi, sigma_dot, psi_dot, phi_dot) equals the angular velocity of
    C_b_from_w along a random smooth history (phi, sigma, psi)(t); this checks
    p = psi_dot + phi_dot cos sigma, q = sigma_dot cos psi + phi_dot sin sigma sin psi,
    r = -sigma_dot sin psi + phi_dot sin sigma cos psi, signs included."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, (3, 4))
    a[1, 0] = rng.uniform(0.2, 1.2)  # sigma stays in (0, pi/2)
    a[1, 1] *= 0.15

    def angles(t):
        return tuple(a[i, 0] + a[i, 1] * np.sin(a[i, 2] * 3 * t + a[i, 3]) + 0.1 * a[i, 2] * t**2 for i in range(3))

    def rates(t):
        return tuple(a[i, 1] * a[i, 2] * 3 * np.cos(a[i, 2] * 3 * t + a[i, 3]) + 0.2 * a[i, 2] * t for i in range(3))

    for t in rng.uniform(-2, 2, 5):
        phi, sigma, psi = angles(t)
        phi_dot, sigma_dot, psi_dot = rates(t)
        expected = _omega_from_dcm(angles, t)
        np.testing.assert_allclose(body_rates(sigma, psi, sigma_dot, psi_dot, phi_dot), expected, atol=1e-8)


@PROPERTY
@given(sigma=SIGMA, psi=PSI, sd=RATE, pd=RATE, fd=RATE)
def test_angle_rates_inverts_body_rates(sigma, psi, sd, pd, fd):
    """angle_rates(sigma, psi, *body_rates(...)) returns (sigma_dot, psi_dot, phi_dot)."""
    p, q, r = body_rates(sigma, psi, sd, pd, fd)
    back = angle_rates(sigma, psi, p, q, r)
    np.testing.assert_allclose(back, (sd, pd, fd), atol=1e-9 / np.sin(sigma))


@PROPERTY
@given(speed=SPEED, sigma=SIGMA, psi=PSI, rate=RATE)
def test_pure_coning_rotates_about_the_velocity_vector(speed, sigma, psi, rate):
    """Pure coning (phi_dot only) has omega_b = phi_dot v_b / U: parallel to the body velocity,
    in the same sense for phi_dot > 0, so the flow is steady in body axes."""
    v_b = body_velocity(speed, sigma, psi)
    omega = body_rates(sigma, psi, 0.0, 0.0, rate)
    np.testing.assert_allclose(omega, rate * v_b / speed, atol=1e-12)
    np.testing.assert_allclose(np.cross(omega, v_b), 0.0, atol=1e-10 * speed)
    assert vlm.Coning(sigma, psi, rate).steady_in_body_axes


# ================================================================ 6. geometry


def test_paper_delta_wing_reference_geometry():
    """delta_wing(rows=PAPER_ROWS): AR 1, 30 panels, b = c/2, S = c^2/4, leading-edge sweep
    atan 4 = 75.96 deg, apex frame (apex at x = 0, wing at -c <= x <= 0, z = 0), positive
    panel areas summing to S; the default lattice has DEFAULT_ROWS (rows + 1) panels."""
    assert vlm.delta_wing().n_panels == vlm.DEFAULT_ROWS * (vlm.DEFAULT_ROWS + 1)
    w = vlm.delta_wing(rows=vlm.PAPER_ROWS)
    c = w.root_chord
    assert c == 1.0
    assert w.n_panels == 30
    assert w.span == pytest.approx(c / 2)
    assert w.area == pytest.approx(c**2 / 4)
    assert w.aspect_ratio == pytest.approx(1.0)
    areas = w.panel_areas()
    assert np.all(areas > 0)  # loops counter-clockwise in (x, y): normals +z
    assert areas.sum() == pytest.approx(w.area, rel=1e-12)
    x, y, z = w.nodes.T
    assert x.max() == pytest.approx(0.0, abs=1e-15) and x.min() == pytest.approx(-c)
    assert np.all(np.abs(y) <= w.span / 2 + 1e-15) and np.all(z == 0)
    apex, tip = w.outline[0], w.outline[2]
    np.testing.assert_allclose(apex, [0.0, 0.0], atol=1e-15)
    sweep = np.arctan2(-tip[0], abs(tip[1]))  # angle of the leading edge from the y axis
    assert np.degrees(sweep) == pytest.approx(75.96, abs=0.005)
    assert sweep == pytest.approx(np.arctan(4.0), rel=1e-12)


@pytest.mark.parametrize("rows, panels", [(1, 2), (4, 20), (5, 30), (10, 110), (20, 420)])
def test_delta_wing_panel_count(rows, panels):
    """Row k holds k panels per side: rows (rows + 1) panels; the area does not depend on rows."""
    w = vlm.delta_wing(rows=rows)
    assert w.n_panels == panels
    assert w.panel_areas().sum() == pytest.approx(0.25, rel=1e-12)


def test_delta_wing_scales_with_root_chord():
    w = vlm.delta_wing(aspect_ratio=1.0, root_chord=2.0)
    assert (w.span, w.area) == (pytest.approx(1.0), pytest.approx(1.0))
    w = vlm.delta_wing(aspect_ratio=2.0)
    assert w.span == pytest.approx(1.0) and w.area == pytest.approx(0.5) and w.aspect_ratio == pytest.approx(2.0)


def test_rectangular_wing_reference_geometry():
    """rectangular_wing: b = AR chord, S = b chord, leading edge at x = 0, trailing at -chord."""
    w = vlm.rectangular_wing(aspect_ratio=4.0, rows=3, columns=7, chord=0.5)
    assert w.span == pytest.approx(2.0)
    assert w.area == pytest.approx(1.0)
    assert w.root_chord == pytest.approx(0.5)
    assert w.n_panels == 21
    areas = w.panel_areas()
    assert np.all(areas > 0) and areas.sum() == pytest.approx(w.area, rel=1e-12)
    assert w.nodes[:, 0].max() == pytest.approx(0.0) and w.nodes[:, 0].min() == pytest.approx(-0.5)


# ===================================================== 7. lattice: ring orientation, frame


def _ring_velocity(loop, point, gamma=1.0):
    """Singular Biot-Savart velocity of a closed polygonal vortex loop (independent of vlm.kernels)."""
    u = np.zeros(3)
    for a, b in zip(loop, np.roll(loop, -1, axis=0)):
        r1, r2 = point - a, point - b
        cr = np.cross(r1, r2)
        n1, n2 = np.linalg.norm(r1), np.linalg.norm(r2)
        u += gamma / (4 * np.pi) * cr * (n1 + n2) / (n1 * n2 * (n1 * n2 + r1 @ r2))
    return u


def test_positive_ring_circulation_induces_downwash_inside():
    """Panel loops run front-left, front-right, rear-right, rear-left: normal +z (down).  A
    ring of positive circulation around that loop induces +z (downwash, z down) inside it."""
    w = vlm.delta_wing()
    for panel in w.panels:
        loop = w.nodes[list(dict.fromkeys(panel.tolist()))]  # drop a triangle's repeated node
        u = _ring_velocity(loop, loop.mean(axis=0))
        assert u[2] > 0
        assert np.hypot(u[0], u[1]) < 1e-9 * u[2]  # a planar loop induces only normal velocity in its plane


@pytest.mark.parametrize("separation", [False, True])
def test_lattice_rings_are_oriented_plus_z_in_body_axes(separation):
    """In the solver's lattice every ring normal is +z, its vector area points +z, and a complete
    ring (not on the separation line) of unit positive circulation induces +z at its own
    collocation point (vlm.kernels agrees with the hand-written ring above).  The lattice lives
    in body axes: origin at the moment reference point, 0.5 c aft of the apex by default."""
    w = vlm.delta_wing(rows=4)
    solver = vlm.UnsteadyVLM(w, separation=separation)
    lat = solver.lattice
    np.testing.assert_array_equal(lat.normals, np.tile([0.0, 0.0, 1.0], (lat.n_rings, 1)))
    assert np.all(lat.ring_area[:, 2] > 0)
    sa = np.ascontiguousarray(lat.nodes[lat.seg_nodes[:, 0]])
    sb = np.ascontiguousarray(lat.nodes[lat.seg_nodes[:, 1]])
    unit = kernels.unit_velocities(np.ascontiguousarray(lat.collocation), sa, sb, 0.0)
    self_w = np.einsum("rm,mr->r", unit[:, :, 2], lat.seg_incidence)
    complete = np.setdiff1d(np.arange(lat.n_rings), lat.sep_parent)
    assert complete.size > 0
    assert np.all(self_w[complete] > 0)
    # Body axes: the collocation points of a wing spanning -c <= x_apex <= 0 lie in
    # -0.5 c < x_b < 0.5 c with the default moment reference 0.5 c.
    assert w.moment_reference == 0.5
    x = lat.collocation[:, 0]
    assert x.min() > -0.5 and x.max() < 0.5
    about_apex = dataclasses.replace(w, moment_reference=0.0)
    apex_x = vlm.UnsteadyVLM(about_apex, separation=separation).lattice.collocation[:, 0]
    np.testing.assert_allclose(apex_x, x - 0.5, atol=1e-15)


@pytest.mark.parametrize("separation", [False, True])
def test_positive_sigma_gives_positive_circulation_and_normal_force(separation):
    """At sigma > 0 the relative wind -v_b has a -z component (up through the wing); the rings
    cancel it with +z induced velocity, i.e. positive circulation, and the Kutta-Joukowski
    force on a front segment (dl along +y, velocity ~ -U x) is rho Gamma (V x dl) ~ -z: up,
    CN > 0.  The first step (impulsive start) already shows it."""
    w = vlm.delta_wing(rows=4)
    solver = vlm.UnsteadyVLM(w, separation=separation)
    loads = solver.step(body_velocity(1.0, 0.3, 0.0), np.zeros(3))
    assert np.all(solver.gamma > 0)
    assert loads.coefficients["CN"] > 0 and loads.force_b[2] < 0


# ================================================================ 8. coefficients


def test_coefficient_definitions():
    """CX = F_x/(qS), CY = F_y/(qS), CN = -F_z/(qS), Cl = M_x/(qSb), Cm = M_y/(qSc),
    Cn = M_z/(qSb), q = rho U^2 / 2, S planform area, b span, c root chord."""
    w = vlm.delta_wing(rows=4, root_chord=2.0)  # b = 1, S = 1, c = 2
    rho, U = 1.225, 3.0
    solver = vlm.UnsteadyVLM(w, separation=False, density=rho, reference_speed=U)
    qS = 0.5 * rho * U**2 * w.area
    F, M = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    c = solver.coefficients(F, M, U)
    expected = {
        "CX": 1 / qS,
        "CY": 2 / qS,
        "CN": -3 / qS,
        "Cl": 4 / (qS * w.span),
        "Cm": 5 / (qS * w.root_chord),
        "Cn": 6 / (qS * w.span),
    }
    assert set(c) == set(vlm.COEFFICIENTS) == set(expected)
    for k, v in expected.items():
        assert c[k] == pytest.approx(v, rel=1e-14), k


def test_attached_delta_normal_force_and_nose_down_moment():
    """Attached flow, sigma = 15 deg: CN > 0 and Cm < 0 about 0.5 c.  The attached centre of
    pressure of an AR 1 delta lies near 0.6 c from the apex (slender-wing theory: 2/3 c), aft
    of the reference, so the wing is nose-down (Cm < 0 means nose down)."""
    r = vlm.simulate(vlm.delta_wing(rows=4), vlm.Steady(np.radians(15)), travel=2.0, separation=False)
    f = _final(r)
    assert f["CN"] > 0
    assert f["Cm"] < 0
    x_cp = 0.5 - f["Cm"] / f["CN"]  # x / c aft of the apex where Cm vanishes
    assert 0.55 < x_cp < 0.70


@pytest.mark.parametrize("separation", [False, True])
def test_moment_reference_transfer_and_cm_sign(separation):
    """Moments are about the reference point x_ref = -h c (h = moment_reference, aft of the apex).

    M(P) = sum (r - P) x F, so M(P1) - M(P2) = (P2 - P1) x F with P = (-h c, 0, 0):
    dM_y = -(h1 - h2) c F_z and dM_z = (h1 - h2) c F_y, i.e.
    Cm(h1) - Cm(h2) = (h1 - h2) CN and Cn(h1) - Cn(h2) = (h1 - h2) (c / b) CY, exactly, since
    the flow does not depend on the reference (no rotation); forces and Cl do not change.
    Sign: about the apex (h = 0) the lift lies aft, the wing pitches nose-down: Cm < 0;
    about the trailing edge (h = 1) nose-up: Cm > 0."""
    w = vlm.delta_wing(rows=4)
    m = vlm.Steady(0.3, 0.1)
    runs = {
        h: _final(vlm.simulate(vlm.delta_wing(rows=4, moment_reference=h), m, travel=1.5, separation=separation))
        for h in (0.0, 0.5, 1.0)
    }
    for h in (0.0, 1.0):
        for k in ("CX", "CY", "CN", "Cl"):
            assert runs[h][k] == pytest.approx(runs[0.5][k], rel=1e-9, abs=1e-12), k
        assert runs[h]["Cm"] - runs[0.5]["Cm"] == pytest.approx((h - 0.5) * runs[0.5]["CN"], abs=1e-9)
        c_over_b = w.root_chord / w.span
        assert runs[h]["Cn"] - runs[0.5]["Cn"] == pytest.approx((h - 0.5) * c_over_b * runs[0.5]["CY"], abs=1e-9)
    assert runs[0.0]["Cm"] < 0 < runs[1.0]["Cm"]


def test_time_is_chords_travelled_and_coefficients_do_not_depend_on_speed():
    """result.travel = U t / c; with U = 1 m/s and c = 1 m it equals t.  Coefficients are
    independent of U (the step is chosen in chords)."""
    w = vlm.delta_wing(rows=4)
    r1 = vlm.simulate(w, vlm.Steady(0.3, 0.1), travel=1.0, separation=False)
    np.testing.assert_allclose(r1.travel, r1.time, rtol=1e-15)
    w2 = vlm.delta_wing(rows=4, root_chord=2.0)
    r3 = vlm.simulate(w2, vlm.Steady(0.3, 0.1), travel=1.0, separation=False, speed=3.0)
    np.testing.assert_allclose(r3.travel, 3.0 * r3.time / 2.0, rtol=1e-14)
    assert r3.travel[-1] == pytest.approx(1.0)
    for k in vlm.COEFFICIENTS:
        np.testing.assert_allclose(r3.coefficients[k], r1.coefficients[k], rtol=1e-9, atol=1e-12, err_msg=k)


def _run_to_steady(separation, v_b, omega_b, steps=24):
    solver = vlm.UnsteadyVLM(vlm.delta_wing(rows=4), separation=separation)
    for _ in range(steps):
        loads = solver.step(v_b, omega_b)
    return loads.coefficients


def test_moment_signs_from_damping():
    """Sign conventions of Cl and Cm checked by damping, in attached flow (psi = 0, sigma 0.3):

    * roll rate p > 0 (right wing going down): the right wing meets the air at a larger
      incidence and carries more upward load (-z at y > 0), M_x = y F_z < 0: Cl < 0
      (roll damping; Cl > 0 would mean right wing down);
    * pitch rate q > 0 (nose up): points aft of the reference move down (omega x r has +z for
      x < 0), the aft part gains incidence and lift: nose-down moment, Cm < 0 (pitch damping).

    The velocity is held fixed in body axes and the rate is steady (rotary balance), so the
    run settles; the rate-free run gives the baseline.
    """
    v_b = body_velocity(1.0, 0.3, 0.0)
    base = _run_to_steady(False, v_b, np.zeros(3))
    roll = _run_to_steady(False, v_b, np.array([0.2, 0.0, 0.0]))
    pitch = _run_to_steady(False, v_b, np.array([0.0, 0.2, 0.0]))
    assert abs(base["Cl"]) < 1e-10
    assert roll["Cl"] < -1e-3
    assert pitch["Cm"] < base["Cm"] - 1e-3


# ================================================================ 9. mirror symmetry


def _assert_mirror(a, b, atol=1e-9):
    for k in LONGITUDINAL:
        np.testing.assert_allclose(a.coefficients[k], b.coefficients[k], rtol=1e-8, atol=atol, err_msg=k)
    for k in LATERAL:
        np.testing.assert_allclose(a.coefficients[k], -b.coefficients[k], rtol=1e-8, atol=atol, err_msg=k)


@pytest.mark.parametrize("separation", [False, True])
@pytest.mark.parametrize("sigma_deg, psi_deg", [(20.0, 5.0), (25.0, 10.0), (30.0, -7.0)])
def test_steady_mirror_symmetry(separation, sigma_deg, psi_deg):
    """Static terms: Steady(sigma, psi) and Steady(sigma, -psi) give equal CN, CX, Cm and
    opposite CY, Cl, Cn over the whole history (the mirror y -> -y)."""
    w = vlm.delta_wing(rows=4)
    s, p = np.radians(sigma_deg), np.radians(psi_deg)
    a = vlm.simulate(w, vlm.Steady(s, p), travel=1.5, separation=separation)
    b = vlm.simulate(w, vlm.Steady(s, -p), travel=1.5, separation=separation)
    _assert_mirror(a, b)
    assert abs(_final(a)["Cl"]) > 1e-4  # the lateral terms are really there


@pytest.mark.parametrize("separation", [False, True])
def test_lateral_coefficients_vanish_at_zero_roll(separation):
    """A steady run at psi = 0 is its own mirror image: CY, Cl, Cn vanish (to roundoff)."""
    r = vlm.simulate(vlm.delta_wing(rows=4), vlm.Steady(np.radians(20)), travel=1.5, separation=separation)
    for k in LATERAL:
        assert np.max(np.abs(r.coefficients[k])) < 1e-10, k


@pytest.mark.parametrize("separation", [False, True])
def test_rate_term_parities_coning(separation):
    """phi_dot terms have the reverse parities: Coning(sigma, psi, rate) mirrors into
    Coning(sigma, -psi, -rate); at psi = 0 coning gives non-zero lateral loads (C_l,phidot is
    even in psi, non-zero at psi = 0), while its CN, CX, Cm are even in the rate."""
    w = vlm.delta_wing(rows=4)
    s = np.radians(20)
    a = vlm.simulate(w, vlm.Coning(s, 0.1, 0.2), travel=1.5, separation=separation)
    b = vlm.simulate(w, vlm.Coning(s, -0.1, -0.2), travel=1.5, separation=separation)
    _assert_mirror(a, b)
    c = vlm.simulate(w, vlm.Coning(s, 0.0, 0.2), travel=1.5, separation=separation)
    d = vlm.simulate(w, vlm.Coning(s, 0.0, -0.2), travel=1.5, separation=separation)
    _assert_mirror(c, d)
    assert abs(_final(c)["Cl"]) > 1e-4


@pytest.mark.parametrize("separation", [False, True])
def test_general_motion_mirror_symmetry(separation):
    """The mirror maps (sigma, psi, phi, sigma_dot, psi_dot, phi_dot) to
    (sigma, -psi, -phi, sigma_dot, -psi_dot, -phi_dot) and flips CY, Cl, Cn, for any motion:
    here the paper's Eq. (9) (pitch and roll oscillations on coning) against its mirror."""
    w = vlm.delta_wing(rows=4)
    m = vlm.CombinedMotion(np.radians(20), np.radians(2), 2.0, np.radians(5), np.radians(3), 3.0, 0.3)

    def mirrored(t):
        s = m.state(t)
        return (s.sigma, -s.psi, -s.phi, s.sigma_dot, -s.psi_dot, -s.phi_dot)

    a = vlm.simulate(w, m, travel=1.5, separation=separation)
    b = vlm.simulate(w, vlm.PrescribedMotion(mirrored), travel=1.5, separation=separation)
    np.testing.assert_allclose(b.psi, -a.psi, atol=1e-15)
    _assert_mirror(a, b)


@pytest.mark.parametrize("separation", [False, True])
def test_negative_sigma_is_the_up_down_mirror(separation):
    """z -> -z maps sigma to -sigma at psi = 0: CN and Cm flip, CX is unchanged."""
    w = vlm.delta_wing(rows=4)
    a = _final(vlm.simulate(w, vlm.Steady(0.3), travel=1.5, separation=separation))
    b = _final(vlm.simulate(w, vlm.Steady(-0.3), travel=1.5, separation=separation))
    assert b["CN"] == pytest.approx(-a["CN"], rel=1e-9)
    assert b["Cm"] == pytest.approx(-a["Cm"], rel=1e-9)
    assert b["CX"] == pytest.approx(a["CX"], rel=1e-9, abs=1e-12)


# ============================================================ 10. sign of Cl at psi > 0


def test_attached_flow_is_roll_stable_for_positive_psi():
    """psi > 0 at sigma > 0 (right wing down) gives v > 0: the body slips to starboard and the
    relative wind comes from the right (beta = asin(sin sigma sin psi) > 0).  For the swept
    leading edges the windward (right) edge is then less swept relative to the wind, the
    leeward (left) edge more swept: the right wing carries more normal force.  Upward load on
    y > 0 gives M_x = y F_z < 0: Cl < 0, a moment that lifts the lowered right wing (the
    swept-wing dihedral effect, Cl_beta < 0)."""
    r = vlm.simulate(vlm.delta_wing(rows=4), vlm.Steady(np.radians(20), 0.1), travel=2.0, separation=False)
    assert _final(r)["Cl"] < -1e-3


# ======================================================= 11. separated flat plate loads


@pytest.mark.parametrize(
    "motion",
    [
        vlm.Steady(np.radians(20), np.radians(10)),
        vlm.Coning(np.radians(25), np.radians(5), 0.3),
        vlm.CombinedMotion(np.radians(25), np.radians(3), 2.0, np.radians(5), np.radians(3), 3.0, 0.3),
    ],
    ids=["steady", "coning", "combined"],
)
def test_separated_flat_plate_has_only_normal_loads(motion):
    """With separated edges a flat plate carries only pressure loads normal to it (no
    leading-edge suction): CX = CY = Cn = 0 (every load is along z_B, acting in z = 0, so it
    has no yawing moment), while CN, Cl, Cm are not zero."""
    r = vlm.simulate(vlm.delta_wing(rows=4), motion, travel=1.5, separation=True)
    for k in ("CX", "CY", "Cn"):
        assert np.max(np.abs(r.coefficients[k])) < 1e-12, k
    f = _final(r)
    assert f["CN"] > 0 and abs(f["Cl"]) > 1e-5 and f["Cm"] != 0


def test_attached_flow_has_leading_edge_suction():
    """Contrast: attached flow keeps leading-edge suction, which points forward: CX > 0."""
    f = _final(vlm.simulate(vlm.delta_wing(rows=4), vlm.Steady(np.radians(15)), travel=2.0, separation=False))
    assert f["CX"] > 0


# ============================================================ 12. input validation


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: vlm.delta_wing(rows=0), "rows"),
        (lambda: vlm.delta_wing(aspect_ratio=-1), "aspect_ratio"),
        (lambda: vlm.delta_wing(root_chord=0.0), "root_chord"),
        (lambda: vlm.rectangular_wing(aspect_ratio=float("nan")), "aspect_ratio"),
        (lambda: vlm.delta_wing(moment_reference=float("inf")), "moment_reference"),
        (lambda: vlm.cropped_delta_wing(moment_reference=12.0), "moment_reference"),
        (lambda: vlm.Steady(sigma=25), "sigma"),
        (lambda: vlm.Steady(sigma=0.3, psi=7.0), "psi"),
        (lambda: vlm.Coning(0.3, 0.0, float("inf")), "rate"),
        (lambda: vlm.PitchOscillation(sigma0=0.3, psi0=0.0, amplitude=0.03, omega=0), "omega"),
        (lambda: vlm.PitchOscillation(sigma0=0.3, psi0=0.0, amplitude=-0.03, omega=1.0), "amplitude"),
        (lambda: vlm.RollOscillation(sigma0=0.3, psi0=0.0, amplitude=0.03, omega=-1.0), "omega"),
        (lambda: vlm.SolverOptions(core=-1), "core"),
        (lambda: vlm.NumericalScheme(shed_core=0.0), "shed_core"),
        (lambda: vlm.NumericalScheme(shed_core=1.5), "shed_core"),
        (lambda: vlm.NumericalScheme(core_growth=0.0), "core_growth"),
        (lambda: vlm.SolverOptions(time_step=0.0), "time_step"),
        (lambda: vlm.NumericalScheme(convection="rk4"), "convection"),
    ],
)
def test_invalid_inputs_raise_value_error_naming_the_parameter(make, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        make()


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: vlm.delta_wing(rows=2.5), "rows"),
        (lambda: vlm.delta_wing(rows="10"), "rows"),
        (lambda: vlm.delta_wing(root_chord="1"), "root_chord"),
        (lambda: vlm.rectangular_wing(2.0, moment_reference="0.25"), "moment_reference"),
        (lambda: vlm.Steady(sigma="0.3"), "sigma"),
        (lambda: vlm.SolverOptions(core=True), "core"),
        (lambda: vlm.SolverOptions(mirror=1), "mirror"),
        (lambda: vlm.SolverOptions(precision=None), "precision"),
        (lambda: vlm.UnsteadyVLM(vlm.delta_wing(rows=2), options={"core": 0.5}), "options"),
        (lambda: vlm.simulate(vlm.delta_wing(rows=2), vlm.Steady(0.2), travel="2"), "travel"),
        (lambda: vlm.simulate(vlm.delta_wing(rows=2), vlm.Steady(0.2), travel=1.0, separation=1), "separation"),
    ],
)
def test_inputs_of_the_wrong_type_raise_type_error_naming_the_parameter(make, name):
    """The one rule of every layer: a wrong type is a TypeError, a wrong value a ValueError;
    both name the parameter."""
    with pytest.raises(TypeError, match=rf"\b{name}\b"):
        make()


def test_solver_options_replace_routes_each_setting_to_its_object():
    """``SolverOptions.replace`` takes the user's settings and the scheme's alike, by name, and
    refuses a name neither has (with the closest name), as a dataclass constructor would."""
    base = vlm.SolverOptions()
    changed = base.replace(core=0.4, bound_core=0.0, kutta="implicit")
    assert changed.core == 0.4 and changed.time_step is None
    assert changed.scheme == vlm.NumericalScheme(bound_core=0.0, kutta="implicit")
    assert base.scheme == vlm.NumericalScheme()  # frozen: the original is untouched
    assert base.replace() == base
    assert base.replace(scheme=vlm.NumericalScheme(clearance=0.0), kutta="implicit").scheme == vlm.NumericalScheme(
        clearance=0.0, kutta="implicit"
    )
    with pytest.raises(TypeError, match="'bound_cores'.*'bound_core'"):
        base.replace(bound_cores=0.0)
    with pytest.raises(ValueError, match="clearance"):
        base.replace(clearance=-1.0)
    with pytest.raises(TypeError, match="scheme"):
        vlm.SolverOptions(scheme={"bound_core": 0.0})
