"""Reference cases for the vortex-lattice solver: published theory and published UVLM runs.

Runs are reduced (coarse lattices, short travel) to keep the suite fast; each docstring says
what the reduction costs and why the tolerance is what it is.  Full convergence figures are
in the issue notes and benchmarks/.
"""

import functools

import numpy as np
import pytest

import vlm

#: Lift-curve slope of the flat AR 1 delta from lifting-surface theory, per rad.  Polhamus
#: (NASA TN D-3767, 1966, Fig. 5, lifting-surface theory) gives Kp ~ 1.3 for aspect ratio 1;
#: a converged steady vortex-lattice solution gives 1.293 (16x32 to 40x80 horseshoe grids,
#: computed independently of this code for this test).  Slender-wing theory (R. T. Jones):
#: pi A / 2 = 1.571.
KP_LIFTING_SURFACE = 1.293
SLENDER_WING = np.pi / 2
#: Centre of pressure of the attached-flow AR 1 delta, x/c from the apex: 0.6165 from the
#: converged lifting-surface (vortex-lattice) solution above; slender-wing theory: 2/3.
XCP_LIFTING_SURFACE = 0.6165


def _steady_attached(rows, alpha):
    r = vlm.simulate(vlm.delta_wing(rows=rows), vlm.Steady(alpha), travel=None, separation=False)
    f = r.final()
    cl = f["CN"] * np.cos(alpha) + f["CX"] * np.sin(alpha)  # CX along +x_B, forward
    return r, cl / alpha, 0.5 - f["Cm"] / f["CN"]


def test_delta_lift_slope_and_centre_of_pressure_against_lifting_surface_theory():
    """Attached flow, AR 1 delta, alpha = 2 deg, steady state.

    Lifting-surface theory: CL_alpha = 1.293 /rad, x_cp = 0.6165 c (see module constants);
    slender-wing theory (1.571, 2/3) is the wrong target for AR 1.  The slope approaches it
    from below at about first order (docs/results.md, "Attached flow").  The test runs 5 and
    10 rows: the 10-row
    slope must lie within 5 % of lifting-surface theory, above the 5-row value (converging
    toward it), and more than 15 % below slender-wing theory; x_cp within 0.02 c.
    """
    r5, cla5, xcp5 = _steady_attached(5, np.radians(2.0))
    r10, cla10, xcp10 = _steady_attached(10, np.radians(2.0))
    assert r5.steady and r10.steady
    assert cla5 < cla10 < KP_LIFTING_SURFACE * 1.01
    assert abs(cla10 - KP_LIFTING_SURFACE) < 0.05 * KP_LIFTING_SURFACE
    assert cla10 < 0.85 * SLENDER_WING
    assert abs(xcp10 - XCP_LIFTING_SURFACE) < 0.02
    assert xcp10 < 2.0 / 3.0 - 0.02


def test_delta_lift_is_linear_at_small_angles():
    """Attached flow is linear in sin(alpha) cos(alpha) for CN (flat plate, planar-ish wake)."""
    _, cla_1, _ = _steady_attached(5, np.radians(1.0))
    _, cla_4, _ = _steady_attached(5, np.radians(4.0))
    assert abs(cla_1 - cla_4) < 0.01 * cla_1


#: Katz & Plotkin, *Low-Speed Aerodynamics* 2nd ed. (2001), Program 16 (unsteady VLM,
#: impulsively started flat rectangular wing): AR 8 (semispan 4, chord 1), 4 x 13 panels per
#: semispan, alpha 5 deg, U dt / c = 1/16; lift coefficient from its printed log, against
#: U t / c.  (The book's Fig. 13.34 shows the same case.)
KP_PROGRAM16_AR8 = {1.0: 0.3361, 2.0: 0.3633, 3.0: 0.3785, 5.0: 0.3932}


@pytest.mark.slow
def test_impulsively_started_rectangular_wing_against_katz_plotkin_program16():
    """Impulsive start of the AR 8 rectangular wing (Katz & Plotkin Program 16).

    Same lattice (4 x 26 panels), angle, time step and lagged Kutta condition; wake never
    truncated.  Program 16's lift is the normal force's component, sum(dP dS) cos(alpha) (its
    leading-edge suction enters the drag, not the lift), so CN cos(alpha) is compared.  The
    schemes still differ in where the newest wake row is placed (Program 16: the trailing
    edge's previous position; here one third of the way to the previous row) and in the
    unsteady pressure term, so the early transient differs most.  Tolerance: 0.02 at 1
    chord, 0.008 at 2, 0.004 from 3 chords on; the approach must be monotone toward the
    steady value (Program 16: 0.4034 at 9.94 chords).
    """
    a = np.radians(5.0)
    r = vlm.simulate(
        vlm.rectangular_wing(8, rows=4, columns=26),
        vlm.Steady(a),
        travel=5.0,
        separation=False,
        options=vlm.SolverOptions(time_step=1 / 16, wake_length=12),
    )
    cl = r.coefficients["CN"] * np.cos(a)  # Program 16's lift: the normal force's component
    for t, ref in KP_PROGRAM16_AR8.items():
        i = int(np.argmin(abs(r.travel - t)))
        tol = 0.02 if t < 1.5 else 0.008 if t < 2.5 else 0.004
        assert abs(cl[i] - ref) < tol, (t, cl[i], ref)
    late = cl[r.travel >= 1.0]
    assert np.all(np.diff(late) > -1e-6)


def wagner_jones(s):
    """Wagner's function, R. T. Jones' approximation (NACA Rep. 681, 1940); s = 2 U t / c."""
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


def test_impulsive_start_converges_to_wagner_with_chordwise_resolution():
    """AR 80 rectangular wing (2-D limit), alpha 5 deg, U dt = c/16: CL(t)/CL(steady) -> Phi(s).

    Wagner's function (Jones' approximation) at s = 2 U t / c = 1, 2: 0.594, 0.666.  The early
    lift deficiency is a chordwise-resolution effect (the lattice's trailing edge sits a quarter
    row chord aft of the real one), converging at first order in the row chord.  Test: the 8-row
    error is smaller than the 4-row error at both s, and the extrapolation lies within 0.03 of
    Wagner's function.  With ``kutta="implicit"`` the extrapolation misses Wagner's function:
    that is why lagged is the default."""
    a = np.radians(5.0)
    ratios = {}
    for rows in (4, 8):
        w = vlm.rectangular_wing(80, rows=rows, columns=6)
        steady = vlm.simulate(
            w, vlm.Steady(a), travel=30, separation=False, options=vlm.SolverOptions(time_step=0.5, wake_length=30)
        )
        r = vlm.simulate(
            w, vlm.Steady(a), travel=1.0, separation=False, options=vlm.SolverOptions(time_step=1 / 16, wake_length=100)
        )
        ratios[rows] = np.array([r.coefficients["CN"][int(np.argmin(abs(r.travel - t)))] for t in (0.5, 1.0)])
        ratios[rows] /= steady.final()["CN"]
    phi = wagner_jones(np.array([1.0, 2.0]))
    assert np.all(abs(ratios[8] - phi) < abs(ratios[4] - phi))
    assert np.all(abs(2 * ratios[8] - ratios[4] - phi) < 0.03)


def test_lagged_and_implicit_kutta_reach_the_same_steady_state():
    """Both Kutta conditions describe the same steady flow: steady attached CN agrees to 1e-3."""
    a = np.radians(8.0)
    w = vlm.delta_wing(rows=5)
    cn = [
        vlm.simulate(
            w,
            vlm.Steady(a),
            travel=None,
            separation=False,
            options=vlm.SolverOptions(scheme=vlm.NumericalScheme(kutta=k)),
        ).final()["CN"]
        for k in ("lagged", "implicit")
    ]
    assert abs(cn[0] - cn[1]) < 1e-3 * cn[0]


#: Polhamus suction analogy for the AR 1 delta, CN = Kp sin a cos a + Kv sin^2 a with Kp = 1.293
#: and Kv = (Kp - Kp^2 / (pi A)) / cos(75.96 deg) = 3.137 (NASA TN D-3767, 1966):
#: 0.783 / 1.056 / 1.344 at 20 / 25 / 30 deg.  Experiment (Polhamus' Fig. 12, CL 0.708 at
#: 20.1 deg and 0.916 at 25.1 deg, i.e. CN ~ 0.75 and 1.01) lies a few per cent below.
def polhamus_cn(alpha, kp=1.293, kv=3.137):
    return kp * np.sin(alpha) * np.cos(alpha) + kv * np.sin(alpha) ** 2


def test_separated_normal_force_exceeds_attached_flow():
    """With separated edges the vortex lift adds to the potential lift (Polhamus 1966).

    AR 1 delta, 30 panels, sigma 20 and 30 deg after 8 chords: CN with separation exceeds the
    attached-flow CN by at least half the suction analogy's vortex term Kv sin^2 sigma.
    """
    w = vlm.delta_wing(rows=5)
    for deg in (20.0, 30.0):
        a = np.radians(deg)
        sep = vlm.simulate(w, vlm.Steady(a), travel=8.0).final()["CN"]
        att = vlm.simulate(w, vlm.Steady(a), travel=8.0, separation=False).final()["CN"]
        assert sep - att > 0.5 * 3.137 * np.sin(a) ** 2, (deg, sep, att)


#: Experiment for the AR 1 sharp delta (Polhamus, NASA TN D-3767, 1966, Fig. 12, as digitised in
#: the AeroSandbox repository): CL 0.708 at 20.1 deg, i.e. CN = CL / cos(alpha) = 0.754.
EXPERIMENT_CN_20 = 0.708 / np.cos(np.radians(20.1))


@functools.cache
def _separated_cn_20(rows):
    r = vlm.simulate(vlm.delta_wing(rows=rows), vlm.Steady(np.radians(20.0)), max_travel=10.0)
    return r


def test_separated_normal_force_settles_with_the_centre_of_pressure_aft():
    """Leading-edge separation, 20 deg, lattice and step refined together (U dt = one row):
    the loads pass the steady-state test within 10 chords on 5 and 10 rows, CN lies above the
    attached value, and on 10 rows the centre of pressure lies at 0.57-0.67 c from the apex, about
    conical flow's two thirds (the separated load of a slender delta grows with the local span)."""
    for rows in (5, 10):
        r = _separated_cn_20(rows)
        assert r.steady
        attached = vlm.simulate(vlm.delta_wing(rows=rows), vlm.Steady(np.radians(20.0)), separation=False).final()["CN"]
        assert attached < r.final()["CN"], rows
    f = _separated_cn_20(10).final()
    assert 0.57 < 0.5 - f["Cm"] / f["CN"] < 0.67, f


@pytest.mark.parametrize(
    "wing",
    [vlm.delta_wing(rows=5), vlm.delta_wing(rows=10), vlm.cropped_delta_wing(taper=0.4, rows=5)],
    ids=["delta5", "delta10", "cropped"],
)
def test_only_the_wing_carries_load(wing):
    """With separation every load-carrying bound segment lies on the physical planform and the
    separation line is the physical edge: no part of the lattice is a lifting extension of the
    wing.  Checked on the segment midpoints (the Kutta-Joukowski load points) and on every
    leading-edge node of the separation line (on the edge, to round-off)."""
    s = vlm.UnsteadyVLM(wing, separation=True)
    c, lat = wing.root_chord, s.lattice
    to_apex = np.array([-0.5 * c, 0.0, 0.0])  # body axes -> apex frame
    outline = wing.outline

    def distance_outside(p):
        x = p[:, 0]
        inside = wing.contains(x, p[:, 1])
        d = np.full(len(p), np.inf)
        for i in range(len(outline)):  # distance to each outline edge
            a, b = outline[i], outline[(i + 1) % len(outline)]
            t = np.clip(((x - a[0]) * (b[0] - a[0]) + (p[:, 1] - a[1]) * (b[1] - a[1])) / np.sum((b - a) ** 2), 0, 1)
            d = np.minimum(d, np.hypot(x - a[0] - t * (b[0] - a[0]), p[:, 1] - a[1] - t * (b[1] - a[1])))
        return np.where(inside, 0.0, d)

    mid = s._ops.mid + to_apex
    assert np.all(distance_outside(mid) < 1e-12)
    le = lat.sep_kind == vlm.geometry.LEADING
    nodes = lat.nodes[lat.sep_nodes[np.concatenate([lat.sep_a[le], lat.sep_b[le]])]] + to_apex
    slope = (
        0.5 * wing.span / c
        if wing.parameters["planform"] == "delta"
        else np.tan(np.pi / 2 - wing.parameters["leading_edge_sweep"])
    )
    assert nodes.size and np.allclose(np.abs(nodes[:, 1]), -nodes[:, 0] * slope, atol=1e-12)


def test_leading_edge_collocation_points_sit_inboard_of_the_edge():
    """A leading-edge triangle's collocation point lies three quarters of the way from its edge
    midpoint to its inner vertex: on the AR 1 delta (edge slope dy/dx = 1/4 per row) that is
    0.75 dx dy / sqrt(dx^2 + dy^2) = 0.182 row chords from the edge, twice the panel rule's 0.091;
    attached flow keeps the panel rule."""
    w = vlm.delta_wing(rows=5)
    dx = w.row_chord
    for separation, expected in (
        (True, 0.75 * 0.25 / np.hypot(1.0, 0.25)),
        (False, 0.375 * 0.25 / np.hypot(1.0, 0.25)),
    ):
        col = vlm.UnsteadyVLM(w, separation=separation).lattice.collocation - [0.5 * w.root_chord, 0.0, 0.0]
        tri = [i for i, p in enumerate(w.panels) if p[1] == p[2] or p[0] == p[3]]
        # distance from the edge line |y| = -x b / 2c
        x, y = col[tri, 0], np.abs(col[tri, 1])
        slope = 0.5 * w.span / w.root_chord
        gap = (-x * slope - y) / np.hypot(1.0, slope)
        assert gap == pytest.approx(np.full(len(tri), expected * dx), rel=1e-9), separation


@pytest.mark.xfail(
    strict=True,
    reason=(
        "the separated CN over-predicts experiment and the suction analogy with the default core "
        "(docs/method.md, 'Status of the separated solution')"
    ),
)
def test_separated_normal_force_near_experiment():
    """On 10 rows the separated CN at 20 deg lies within 10 % of experiment (CL 0.708 at
    20.1 deg, CN 0.754; Polhamus, NASA TN D-3767, 1966, Fig. 12) and of the suction analogy
    (0.78; Kp 1.293 from lifting-surface theory, Kv 3.137)."""
    cn = _separated_cn_20(10).final()["CN"]
    a = np.radians(20.0)
    assert abs(cn - EXPERIMENT_CN_20) < 0.10 * EXPERIMENT_CN_20
    assert abs(cn - polhamus_cn(a)) < 0.10 * polhamus_cn(a)


def test_free_sheets_keep_off_the_wing():
    """No convected node ends a step inside the clearance layer over the planform.

    Row 1 is launched from the edge (z = 0), and its trailing-edge part lies on the line from
    the edge to row 2, inside the layer by construction; rows 2 and older are checked.
    """
    w = vlm.delta_wing(rows=5)
    solver = vlm.UnsteadyVLM(w, separation=True)
    v_b = vlm.kinematics.body_velocity(1.0, np.radians(25.0), 0.0)
    for _ in range(25):
        solver.step(v_b, np.zeros(3))
    nodes = solver.wake_nodes[2:].reshape(-1, 3)
    apex_x = nodes[:, 0] - 0.5 * w.root_chord
    over = w.contains(apex_x, nodes[:, 1])
    assert over.any()
    assert np.all(np.abs(nodes[over, 2]) >= solver.options.scheme.clearance * solver.core_radius - 1e-12)


def test_blow_up_is_reported_with_step_and_quantity():
    """A run whose wake speeds exceed the admissible limit stops with VLMDivergenceError."""
    w = vlm.delta_wing(rows=3)
    opts = vlm.SolverOptions(scheme=vlm.NumericalScheme(max_wake_speed=0.5))  # free nodes move at about U: must trip
    with pytest.raises(vlm.VLMDivergenceError) as err:
        vlm.simulate(w, vlm.Steady(np.radians(20.0)), travel=2.0, options=opts)
    assert err.value.step == 2 and "wake node speed" in str(err.value)


def test_pure_coning_is_steady_in_body_axes():
    """Coning about the velocity vector is a steady flow for an observer on the wing.

    Attached flow, AR 1 delta, sigma 20 deg, psi 5 deg, coning rate phi_dot b / 2U = 0.1:
    after the start-up transient (8 chords) every coefficient varies by less than 1e-4 over
    the last chord, and the run stops on its own steady-state test.
    """
    w = vlm.delta_wing(rows=4)
    rate = 0.1 * 2.0 / w.span
    r = vlm.simulate(
        w, vlm.Coning(np.radians(20.0), np.radians(5.0), rate), travel=None, separation=False, steady_tolerance=1e-4
    )
    assert r.steady
    per_chord = int(round(1.0 / (w.row_chord / w.root_chord)))
    for v in r.coefficients.values():
        assert np.ptp(v[-per_chord:]) < 1e-4
    assert abs(r.final()["Cl"]) > 1e-3  # coning produces a rolling moment at psi = 0 +- 5 deg


def test_time_step_convergence_attached():
    """Steady attached CN converges as the time step shrinks at a fixed lattice.

    AR 1 delta, 5 rows, 10 deg; U dt / c = 0.2 (the row chord), 0.1, 0.05.  The successive
    differences must shrink, and the last be below 1 %."""
    a = np.radians(10.0)
    w = vlm.delta_wing(rows=5)
    cn = [
        vlm.simulate(w, vlm.Steady(a), travel=None, separation=False, options=vlm.SolverOptions(time_step=dt)).final()[
            "CN"
        ]
        for dt in (0.2, 0.1, 0.05)
    ]
    d1, d2 = abs(cn[0] - cn[1]), abs(cn[1] - cn[2])
    assert d2 < d1
    assert d2 < 0.01 * cn[2]


def _loads_and_impulse_cn(separation, sigma_deg, steps, wake_length=50.0):
    """CN from the pressure loads and from -rho dI/dt, step by step (AR 1 delta, 5 rows).

    I includes the rings dropped from the far wake (``vortex_impulse()``'s default)."""
    w = vlm.delta_wing(rows=5)
    solver = vlm.UnsteadyVLM(w, separation=separation, options=vlm.SolverOptions(wake_length=wake_length))
    v_b = vlm.kinematics.body_velocity(1.0, np.radians(sigma_deg), 0.0)
    cn, impulse = [], []
    for _ in range(steps):
        cn.append(solver.step(v_b, np.zeros(3)).coefficients["CN"])
        impulse.append(solver.vortex_impulse())
    cn_impulse = np.gradient(np.array(impulse)[:, 2], solver.dt_nominal) / (0.5 * w.area)
    return np.array(cn), cn_impulse


@pytest.mark.parametrize("wake_length", [50.0, 2.0])
def test_attached_loads_agree_with_the_rate_of_change_of_vortex_impulse(wake_length):
    """Momentum check: force = -rho dI/dt for a body in pure translation (Saffman, Vortex Dynamics,
    1992, sec. 3.2), I the impulse of all bound and free rings.  Independent of the
    Kutta-Joukowski + dGamma/dt pressure loads.  AR 1 delta, 5 rows, 10 deg, attached, over
    steps 10-28, with the wake kept (50 chords) or dropped after 2 chords from step 10 on (the
    dropped rings' impulse is kept; without it the impulse rate falls to 0).  Tolerance 3 %."""
    cn, cn_impulse = _loads_and_impulse_cn(False, 10.0, 30, wake_length)
    assert np.all(abs(cn_impulse[10:-1] - cn[10:-1]) < 0.03 * cn[-1])


def test_separated_loads_agree_with_the_rate_of_change_of_vortex_impulse():
    """The same momentum check with leading-edge separation, 30 panels, 25 deg, far wake frozen
    after 2 chords (the default) and kept, within 10 % from step 15 on: -rho dI/dt equals the
    wing's force only if every free element is force-free, and the frozen rows (moving with
    the air, not with the local flow) and the cored, discretised sheet are not exactly so
    (docs/method.md, "Momentum check"; the whole-wake-free check on refined lattices is in
    docs/results.md)."""
    cn, cn_impulse = _loads_and_impulse_cn(True, 25.0, 40)
    assert np.all(abs(cn_impulse[15:-1] - cn[15:-1]) < 0.10 * cn[15:-1])


def test_crossflow_cut_leaves_the_edge_and_rolls_up_over_the_wing():
    """WakeSnapshot.crossflow at x = 0.5 / 0.8 / 1.0 c, AR 1 delta, 10 rows, 20 deg, 6 chords:
    each leading-edge sheet's cut starts at its edge (the column shed at the plane: y = s, z
    = 0), rises above the wing and turns back inboard past its core (a spiral: the cut's
    y falls below the core's after its highest point); the two sides mirror each other, and
    the cores are those of UnsteadyVLM.free_vorticity_centroid (the same crossing segments)."""
    w = vlm.delta_wing(rows=10)
    solver = vlm.UnsteadyVLM(w)
    v = vlm.kinematics.body_velocity(1.0, np.radians(20.0), 0.0)
    for _ in range(60):
        solver.step(v, np.zeros(3))
    snap = vlm.WakeSnapshot(
        solver.step_count,
        6.0,
        solver.wake_nodes,
        solver.wake_gamma,
        solver.lattice.sep_a,
        solver.lattice.sep_b,
        solver.lattice.sep_kind,
    )
    for x in (0.5, 0.8, 1.0):
        semispan = x * w.span / 2
        cut = snap.crossflow((0.5 - x) * w.root_chord)
        star, port = cut["starboard"], cut["port"]
        trace, (yc, zc, gamma) = star["trace"] / semispan, star["core"]
        assert trace[0] == pytest.approx([1.0, 0.0], abs=0.15 / x)  # the newest column, a panel from the plane
        top = int(np.argmin(trace[:, 1]))
        assert trace[top, 1] < -0.4 and np.min(trace[top:, 0]) < yc / semispan < np.max(trace[:, 0])
        assert 0.4 < yc / semispan < 0.9 and 0.2 < -zc / semispan < 0.6 and gamma < 0
        np.testing.assert_allclose(port["trace"], star["trace"] * [-1.0, 1.0], atol=1e-12)
        assert solver.free_vorticity_centroid(x * w.root_chord)["starboard"] == pytest.approx(star["core"], rel=1e-12)


def test_spanwise_loading_sums_to_cn_and_is_elliptic_in_attached_flow():
    """UnsteadyVLM.spanwise_loading, AR 1 delta, 10 rows, 6 chords.  Its mean over the span is CN
    (to round-off) and it is mirror symmetric in symmetric flight.  Attached at 5 deg it follows
    slender-wing theory's elliptic loading (R. T. Jones, NACA Report 835, 1946: c_n c
    proportional to sqrt(1 - eta^2), averaged over each strip) within 7 % on the inner eight
    strips (the tip strips hold the edge triangles).  Separated at 20 deg (the vortex lift) it
    lies above the attached loading at that incidence over the inner 60 % of the span."""
    w = vlm.delta_wing(rows=10)
    loads = {}
    for sep, deg in ((False, 5.0), (False, 20.0), (True, 20.0)):
        solver = vlm.UnsteadyVLM(w, separation=sep)
        v = vlm.kinematics.body_velocity(1.0, np.radians(deg), 0.0)
        for _ in range(60):
            cn = solver.step(v, np.zeros(3)).coefficients["CN"]
        eta, load = solver.spanwise_loading()
        assert eta.size == 10 and load.mean() == pytest.approx(cn, rel=1e-12)
        np.testing.assert_allclose(load, load[::-1], rtol=1e-9)
        loads[sep, deg] = load
    edges = np.linspace(-1.0, 1.0, 11)
    primitive = (edges * np.sqrt(1.0 - edges**2) + np.arcsin(edges)) / 2.0
    elliptic = loads[False, 5.0].mean() * 4.0 / np.pi * np.diff(primitive) / np.diff(edges)
    assert np.all(np.abs(loads[False, 5.0][1:-1] / elliptic[1:-1] - 1.0) < 0.07)
    assert np.all(loads[True, 20.0][2:-2] > loads[False, 20.0][2:-2])
    with pytest.raises(ValueError, match="bins"):
        solver.spanwise_loading(0)


def test_leading_edge_vortices_sit_above_and_outboard_with_the_right_sense():
    """free_vorticity_centroid at x = 0.75 c, AR 1 delta, 10 rows, 20 deg, 8 chords: the two
    sheets mirror each other (y, z and -gamma, to round-off); the starboard vortex turns
    about -x_B (upwash round the edge, inflow above: the sense of a leading-edge vortex) and
    sits above the wing, outboard of mid-semispan (Brown & Michael's conical core lies at
    y / s 0.85, 0.34 local semispans above)."""
    w = vlm.delta_wing(rows=10)
    s = vlm.UnsteadyVLM(w, separation=True)
    v = np.array([np.cos(np.radians(20.0)), 0.0, np.sin(np.radians(20.0))])
    for _ in range(int(round(8.0 / s.dt_nominal))):
        s.step(v, np.zeros(3))
    c = s.free_vorticity_centroid(0.75 * w.root_chord)
    (ys, zs, gs), (yp, zp, gp) = c["starboard"], c["port"]
    assert (yp, zp, gp) == pytest.approx((-ys, zs, -gs), rel=1e-9)
    semispan = 0.75 * w.span / 2
    assert gs < 0 and zs < 0
    assert 0.5 < ys / semispan < 1.1 and 0.2 < -zs / semispan < 0.6
    with pytest.raises(ValueError, match="x_from_apex"):
        s.free_vorticity_centroid(float("nan"))


def test_apex_segments_stay_bound():
    """Where the separation line turns back on itself (the delta's apex, 151.9 deg on the AR 1
    wing) the two apex segments are not shed: a closed line would leave the level of the bound
    circulation undetermined (adding a constant to every ring changes no vortex segment), and
    it would drift.  Asserted: no separation segment touches the apex, two fewer segments are
    shed than the leading edges hold, and the mean circulation is steady after 8 chords."""
    w = vlm.delta_wing(rows=5)
    s = vlm.UnsteadyVLM(w, separation=True)
    lat = s.lattice
    apex = np.array([0.5 * w.root_chord, 0.0, 0.0])  # the apex in body axes
    ends = lat.nodes[lat.sep_nodes[np.concatenate([lat.sep_a, lat.sep_b])]]
    assert np.min(np.linalg.norm(ends - apex, axis=1)) > 0.5 * w.row_chord
    n_le_edges = sum(int(k == vlm.geometry.LEADING) for kinds in w.edge_kind for k in kinds)
    assert int(np.sum(lat.sep_kind == vlm.geometry.LEADING)) == n_le_edges - 2
    v = np.array([np.cos(np.radians(20.0)), 0.0, np.sin(np.radians(20.0))])
    for _ in range(40):
        s.step(v, np.zeros(3))
    g0 = s.gamma.copy()
    s.step(v, np.zeros(3))
    assert abs(np.mean(s.gamma - g0)) < 1e-3


def helmbold_lift_slope(aspect_ratio, tan_half_chord_sweep=0.0):
    """Helmbold's low-aspect-ratio lift slope (Helmbold 1942; USAF DATCOM 4.1.3.2 with beta =
    kappa = 1): 2 pi A / (2 + sqrt(A^2 (1 + tan^2 L_c/2) + 4)), per rad."""
    a = aspect_ratio
    return 2 * np.pi * a / (2 + np.sqrt(a * a * (1 + tan_half_chord_sweep**2) + 4))


def test_cropped_delta_planform():
    """taper 0 gives the delta wing's lattice exactly; otherwise the panels tile the planform
    (area s c (1 + taper)) and side edges close it; bad input is named."""
    d, ref = vlm.cropped_delta_wing(taper=0.0, rows=5), vlm.delta_wing(rows=5)
    np.testing.assert_allclose(d.nodes, ref.nodes, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(d.panels, ref.panels)
    np.testing.assert_array_equal(d.edge_kind, ref.edge_kind)
    w = vlm.cropped_delta_wing(taper=0.4, rows=5)
    s = w.span / 2
    assert s == pytest.approx(3 * 0.2 / 4.0)  # three leading-edge rows of the AR 1 sweep
    assert w.panel_areas().sum() == pytest.approx(s * 1.0 * 1.4) == pytest.approx(w.area)
    assert np.count_nonzero(w.edge_kind == vlm.geometry.SIDE) == 2 * 2  # two cut rows per side
    with pytest.raises(ValueError, match="whole number"):
        vlm.cropped_delta_wing(taper=0.3, rows=5)
    with pytest.raises(ValueError, match="degrees given"):
        vlm.cropped_delta_wing(leading_edge_sweep=75.0)


@pytest.mark.parametrize(
    "make, coarse, fine",
    [
        (lambda r: vlm.cropped_delta_wing(taper=0.4, rows=r), 10, 20),
        (lambda r: vlm.rectangular_wing(1.0, rows=r, columns=r), 8, 16),
    ],
)
def test_low_aspect_ratio_lift_slope_converges_to_helmbold(make, coarse, fine):
    """Attached flow, 2 deg: the lattice's lift slope converges at first order (the side
    edges' singularity) from above; extrapolated from two lattices it lies within 6 % of
    Helmbold's formula, an approximation (for the AR 1 delta it gives 1.257 against the
    lifting-surface 1.293, 3 % low).  The cropped delta has AR 0.43, taper 0.4 and
    tan(sweep of the half-chord line) 2."""
    a = np.radians(2.0)
    cla = {}
    for r in (coarse, fine):
        w = make(r)
        cla[r] = vlm.simulate(w, vlm.Steady(a), separation=False).final()["CN"] / np.sin(a)
    assert cla[fine] < cla[coarse]
    extrapolated = cla[fine] + (cla[fine] - cla[coarse]) * coarse / (fine - coarse)
    s, c = w.span / 2, w.root_chord
    taper = w.parameters.get("taper", 1.0)
    x_tip = (1 - taper) * c if w.parameters["planform"] == "cropped delta" else 0.0
    tan_half_chord = (x_tip + taper * c / 2 - c / 2) / s
    assert extrapolated == pytest.approx(helmbold_lift_slope(w.aspect_ratio, tan_half_chord), rel=0.06)


def test_cropped_delta_separates_from_leading_and_side_edges():
    """With separation the cropped delta sheds from its leading and side edges, settles, and
    carries more normal force than attached flow (20 deg, taper 0.4, 5 rows)."""
    w = vlm.cropped_delta_wing(taper=0.4, rows=5)
    a = np.radians(20.0)
    sep = vlm.simulate(w, vlm.Steady(a))
    att = vlm.simulate(w, vlm.Steady(a), separation=False)
    kinds = set(vlm.UnsteadyVLM(w).lattice.sep_kind.tolist())
    assert {vlm.geometry.LEADING, vlm.geometry.SIDE, vlm.geometry.TRAILING} <= kinds
    assert sep.steady and sep.final()["CN"] > 1.3 * att.final()["CN"]


def test_separated_small_incidence_tends_to_attached_flow():
    """As sigma -> 0 the vortex lift vanishes faster than the potential lift (suction
    analogy, Polhamus NASA TN D-3767: Kv sin^2 a = 0.004 against Kp sin a cos a = 0.045 at
    2 deg), so the separated CN must tend to the attached CN.  The discrete leading-edge sheet
    sheds the whole circulation of the edge rings and stays a panel or a core off the edge, so
    at 2 deg the separated CN exceeds the attached one by a part that vanishes with the
    lattice.  Asserted: an excess that is positive and falls by at least a factor 1.3 from 5 to
    10 rows."""
    a = np.radians(2.0)
    excess = {}
    for rows in (5, 10):
        w = vlm.delta_wing(rows=rows)
        sep, att = (vlm.simulate(w, vlm.Steady(a), travel=None, separation=s).final()["CN"] for s in (True, False))
        excess[rows] = sep / att - 1.0
    assert 0.0 < excess[10] < excess[5] / 1.3, excess


@pytest.mark.xfail(
    strict=True,
    reason=(
        "the separated excess over attached flow is first order in alpha: the small-incidence vortex is held a core "
        "or a panel off the edge, where Brown & Michael's lies much closer (docs/method.md, 'At small incidence the "
        "excess is first order in the incidence')"
    ),
)
def test_separated_excess_is_second_order_in_incidence():
    """Vortex lift grows faster than the incidence: as its square in the suction analogy
    (Polhamus NASA TN D-3767: Kv sin^2 a cos a) and as a^(5/3) in Brown & Michael's conical
    model (J. Aero. Sci. 21, 1954: the vortex runs into the edge as a -> 0), so halving a small
    incidence must divide the separated excess over attached flow, CN_sep - CN_att, by 4 or
    2^(5/3) = 3.17.  Asserted on 10 rows at 0.5 and 1 deg: a ratio of at least 3 (2 if the
    excess is first order)."""
    w = vlm.delta_wing(rows=10)
    excess = {}
    for deg in (0.5, 1.0):
        a = np.radians(deg)
        sep, att = (vlm.simulate(w, vlm.Steady(a), travel=None, separation=s).final()["CN"] for s in (True, False))
        excess[deg] = sep - att
    assert excess[1.0] / excess[0.5] >= 3.0, excess


def test_separated_loads_hardly_depend_on_the_vortex_core():
    """At a fixed lattice and step, with the sheet-equivalent bound-on-free core (a fraction of
    the core, so it halves with it), the vortex core no longer sets the separated loads: on
    10 rows at 20 deg with U dt = c/20, halving the core from 0.05 c to 0.025 c moves CN by
    less than 2 % (docs/results.md, "Sensitivity to the numerical lengths": at the default
    step the core moves CN by 10 % or more)."""
    a = np.radians(20.0)
    cn = {}
    for core in (0.05, 0.025):
        r = vlm.simulate(
            vlm.delta_wing(rows=10),
            vlm.Steady(a),
            travel=None,
            max_travel=8.0,
            options=vlm.SolverOptions(time_step=0.05, core=core / 0.05),
        )
        assert r.steady, core
        cn[core] = r.final()["CN"]
    assert abs(cn[0.025] / cn[0.05] - 1.0) < 0.02, cn


def test_young_vorticity_core_hardly_moves_the_loads():
    """The free vorticity's own core, young or old, hardly moves the separated loads once the
    wing acts on the sheet with the sheet-equivalent core.  With ``shed_core`` 0.25 the core
    grows, as a diffusing Lamb-Oseen vortex's, from a quarter of the default at shedding to
    the default after one chord (Brown & Michael put the vortex 0.37 local semispans from the
    edge at 20 deg, J. Aero. Sci. 21, 1954, where the default core is 0.05 c on 10 rows).
    Asserted: steady, 10 rows within 5 % of the default core (the issue's bound on a
    numerical length's effect), 10 and 20 rows within 8 % of each other; and ``shed_core`` 1
    is the default, bitwise, whatever ``core_growth``."""
    a = np.radians(20.0)
    young = vlm.SolverOptions(scheme=vlm.NumericalScheme(shed_core=0.25))
    cn = {}
    for rows in (10, 20):
        r = vlm.simulate(vlm.delta_wing(rows=rows), vlm.Steady(a), max_travel=10.0, options=young)
        assert r.steady, rows
        cn[rows] = r.final()["CN"]
    assert abs(cn[10] - cn[20]) < 0.08 * cn[20], cn
    assert abs(cn[10] / _separated_cn_20(10).final()["CN"] - 1.0) < 0.05, cn
    w = vlm.delta_wing(rows=5)
    runs = [
        vlm.simulate(w, vlm.Steady(a), travel=2.0, options=o).coefficients["CN"]
        for o in (vlm.SolverOptions(), vlm.SolverOptions(scheme=vlm.NumericalScheme(shed_core=1.0, core_growth=3.0)))
    ]
    assert np.array_equal(*runs)


@pytest.mark.xfail(
    strict=True,
    reason=(
        "the leading-edge launch length (one step's travel) is a numerical length of its own: at a fixed core "
        "on 5 rows halving the step raises CN by more than the 2 % asked (docs/method.md, 'Time step and vortex core')"
    ),
)
def test_separated_loads_are_converged_in_the_step_at_a_fixed_core():
    """Time-step convergence with leading-edge separation: on the paper's lattice at 20 deg,
    halving the step with the core radius held at 0.1 c (the default's, 0.5 U dt at U dt =
    c/5) changes CN by under 2 % and x_cp by under 0.015 c."""
    w = vlm.delta_wing(rows=5)
    a = np.radians(20.0)
    out = []
    for dt in (0.2, 0.1):
        r = vlm.simulate(w, vlm.Steady(a), travel=None, options=vlm.SolverOptions(time_step=dt, core=0.1 / dt))
        assert r.steady
        f = r.final()
        out.append((f["CN"], 0.5 - f["Cm"] / f["CN"]))
    (cn1, x1), (cn2, x2) = out
    assert abs(cn2 - cn1) < 0.02 * cn1 and abs(x2 - x1) < 0.015


def test_the_bound_on_free_core_is_a_numerical_length_that_goes_with_the_lattice():
    """The core with which the wing's bound segments act on the free sheet (``bound_core``,
    a fraction of a core that shrinks with the row spacing) smears the bound lattice's flow
    round the edge for the young sheet.  Refining the lattice from 10 to 20 rows at 20 deg,
    the free core (1) falls and the singular law (0) rises: they bracket the converged CN and
    their gap shrinks at about first order in the row spacing (docs/method.md, "Status of the
    separated solution").  The default, the sheet-equivalent core, lies between them and
    moves by less than 8 % (the floor's default-against-twice-refined bound is 5 %: the 8 %
    leaves room for the mixed precision and the 8-chord runs).  Every centre of pressure lies
    near conical flow's two thirds.  Mixed precision (loads to 1e-5) keeps the three 20-row
    runs short."""
    cn = {}
    for rows in (10, 20):
        for law, bound_core in (("free", 1.0), ("singular", 0.0), ("default", vlm.NumericalScheme().bound_core)):
            options = vlm.SolverOptions(precision="mixed").replace(bound_core=bound_core)
            r = vlm.simulate(vlm.delta_wing(rows=rows), vlm.Steady(np.radians(20.0)), travel=8.0, options=options)
            n = len(r.travel) // 5
            c_n, c_m = r.coefficients["CN"][-n:].mean(), r.coefficients["Cm"][-n:].mean()
            cn[law, rows] = c_n
            assert 0.57 < 0.5 - c_m / c_n < 0.63, (law, rows, c_n, c_m)
    assert cn["free", 20] < cn["free", 10] and cn["singular", 20] > cn["singular", 10], cn
    gap = {rows: cn["free", rows] - cn["singular", rows] for rows in (10, 20)}
    assert gap[20] < 0.65 * gap[10], gap
    for rows in (10, 20):
        assert cn["singular", rows] < cn["default", rows] < cn["free", rows], cn
    assert abs(cn["default", 20] / cn["default", 10] - 1.0) < 0.08, cn
