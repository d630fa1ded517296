"""The stepping interface (what flightsim's coupled mode drives) and the batch run agree."""

import numpy as np
import pytest

import vlm
from vlm.kinematics import body_rates, body_velocity


@pytest.mark.parametrize("separation", [False, True])
def test_stepping_reproduces_simulate_bitwise(separation):
    """Driving UnsteadyVLM.step with the motion's body velocity and rates gives simulate's
    histories exactly (same arithmetic, same order): the coupled mode can rely on it."""
    wing = vlm.delta_wing(rows=4)
    motion = vlm.CombinedMotion(np.radians(22), np.radians(2), 1.2, np.radians(4), np.radians(3), 0.8, 0.3)
    run = vlm.simulate(wing, motion, travel=3.0, separation=separation)
    solver = vlm.UnsteadyVLM(wing, separation=separation)
    dt = solver.dt_nominal
    cn, cl = [], []
    for n in range(1, run.time.size + 1):
        st = motion.state(n * dt)
        loads = solver.step(
            body_velocity(1.0, st.sigma, st.psi), body_rates(st.sigma, st.psi, st.sigma_dot, st.psi_dot, st.phi_dot), dt
        )
        cn.append(loads.coefficients["CN"])
        cl.append(loads.coefficients["Cl"])
    assert np.array_equal(np.array(cn), run.coefficients["CN"])
    assert np.array_equal(np.array(cl), run.coefficients["Cl"])


def test_reset_returns_to_rest():
    wing = vlm.delta_wing(rows=3)
    solver = vlm.UnsteadyVLM(wing, separation=False)
    v_b = body_velocity(1.0, np.radians(10), 0.0)
    first = solver.step(v_b, np.zeros(3)).coefficients["CN"]
    solver.step(v_b, np.zeros(3))
    solver.reset()
    assert solver.n_rows == 0 and solver.step_count == 0
    assert solver.step(v_b, np.zeros(3)).coefficients["CN"] == first


def test_loads_scale_with_density_and_speed_squared():
    """Dimensional loads scale as rho U^2 at fixed geometry and U dt; coefficients do not change."""
    wing = vlm.delta_wing(rows=3)
    out = []
    for rho, speed in ((1.0, 1.0), (1.225, 15.0)):
        solver = vlm.UnsteadyVLM(wing, separation=False, reference_speed=speed, density=rho)
        v_b = body_velocity(speed, np.radians(12), 0.0)
        for _ in range(6):
            loads = solver.step(v_b, np.zeros(3))
        out.append((loads.force_b / (rho * speed**2), loads.coefficients["CN"]))
    np.testing.assert_allclose(out[0][0], out[1][0], rtol=1e-10, atol=1e-14)
    assert abs(out[0][1] - out[1][1]) < 1e-10


@pytest.mark.parametrize("rows, sigma_deg", [(5, 25.0), (8, 30.0)])
def test_mixed_precision_moves_the_loads_by_round_off(rows, sigma_deg):
    """precision="mixed" (the sheets convected with float32 sums) against "double" on a
    separated impulsive start: every step's CN and Cm within 1e-3 of the history's peak and
    the settled loads (last fifth of 4 chords) within 1e-5 of the peak (Cm about the mid-chord
    nearly vanishes on 5 rows).  Finer lattices' transients are the more sensitive, so the
    bound on the history is the looser one."""
    w = vlm.delta_wing(rows=rows)
    motion = vlm.Steady(np.radians(sigma_deg))
    runs = [vlm.simulate(w, motion, travel=4.0, options=vlm.SolverOptions(precision=p)) for p in ("double", "mixed")]
    for k in ("CN", "Cm"):
        d, m = runs[0].coefficients[k], runs[1].coefficients[k]
        assert np.max(np.abs(m - d)) < 1e-3 * np.max(np.abs(d)), k
        n = len(d) // 5
        assert abs(m[-n:].mean() - d[-n:].mean()) < 1e-5 * np.max(np.abs(d)), k
        assert not np.array_equal(m, d)  # the mixed path really ran
    with pytest.raises(ValueError, match="precision"):
        vlm.SolverOptions(precision="single")


def test_mirror_halves_the_sums_of_symmetric_flight_and_nothing_else():
    """``SolverOptions.mirror`` (default): in symmetric flight the port half of the free nodes,
    collocation points and load points takes the mirror image of the starboard half's
    wake-induced velocity.  Against every node
    summed (mirror=False): the separated 20 deg history agrees to 1e-11 of its peak
    (round-off), and the lateral coefficients vanish to 1e-14.  A motion with sideslip never
    engages it (bitwise the same), and one asymmetric step disengages it for good: symmetric
    steps after a sideslip step agree with the full sums to round-off, which they would not
    if the asymmetric wake were mirrored."""
    w = vlm.delta_wing(rows=5)
    runs = {
        m: vlm.simulate(w, vlm.Steady(np.radians(20.0)), travel=4.0, options=vlm.SolverOptions(mirror=m))
        for m in (True, False)
    }
    cn = runs[False].coefficients["CN"]
    assert np.max(np.abs(runs[True].coefficients["CN"] - cn)) < 1e-11 * np.max(np.abs(cn))
    assert np.max(np.abs(runs[True].coefficients["Cl"])) < 1e-14
    yawed = [
        vlm.simulate(
            w, vlm.Steady(np.radians(20.0), np.radians(5.0)), travel=2.0, options=vlm.SolverOptions(mirror=m)
        ).coefficients["Cl"]
        for m in (True, False)
    ]
    assert np.array_equal(*yawed)
    histories = []
    for m in (True, False):
        solver = vlm.UnsteadyVLM(w, options=vlm.SolverOptions(mirror=m))
        v, side = body_velocity(1.0, np.radians(20.0), 0.0), body_velocity(1.0, np.radians(20.0), np.radians(10.0))
        histories.append([solver.step(side if k == 4 else v, np.zeros(3)).coefficients["Cl"] for k in range(15)])
    assert abs(histories[0][-1]) > 1e-7  # the sideslip step left an asymmetric wake (round-off: 1e-14)
    np.testing.assert_allclose(histories[0], histories[1], rtol=1e-9, atol=1e-13)
    with pytest.raises(TypeError, match="mirror"):
        vlm.SolverOptions(mirror=1)


def test_wake_snapshots_are_taken_where_asked():
    wing = vlm.delta_wing(rows=3)
    run = vlm.simulate(wing, vlm.Steady(np.radians(20)), travel=2.0, snapshots=(0.5, 1.5))
    assert [round(s.travel, 6) for s in run.snapshots] == [round(2 / 3, 6), round(5 / 3, 6)]
    snap = run.snapshots[-1]
    assert snap.nodes.shape[0] == snap.gamma.shape[0] + 1
    assert snap.nodes.shape[1] == wing_sep_nodes(wing)


def wing_sep_nodes(wing):
    return vlm.UnsteadyVLM(wing, separation=True).lattice.sep_nodes.size


def test_bad_step_input_is_refused():
    solver = vlm.UnsteadyVLM(vlm.delta_wing(rows=3))
    with pytest.raises(ValueError, match="v_b"):
        solver.step([np.nan, 0.0, 0.0], np.zeros(3))
    with pytest.raises(ValueError, match="dt"):
        solver.step([1.0, 0.0, 0.2], np.zeros(3), dt=-1.0)
    with pytest.raises(ValueError, match="speed"):
        solver.step([0.0, 0.0, 0.0], np.zeros(3))


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"max_travel": -5.0}, ValueError, "max_travel"),
        ({"max_travel": float("nan")}, ValueError, "max_travel"),
        ({"travel": float("inf")}, ValueError, "travel"),
        ({"steady_tolerance": float("nan")}, ValueError, "steady_tolerance"),
        ({"snapshots": [float("nan")]}, ValueError, "snapshots"),
        ({"snapshots": ["late"]}, ValueError, "snapshots"),
        ({"separation": "no"}, TypeError, "separation must be True or False, got 'no'"),
        ({"progress": 1}, TypeError, "progress"),
    ],
)
def test_simulate_refuses_bad_arguments(kwargs, error, match):
    """Every argument of simulate is checked before the run: a negative or NaN length, a NaN
    tolerance or snapshot (ValueError), and a truthy string for a boolean, which would have
    run with separation (TypeError), are refused, naming the argument and the value."""
    with pytest.raises(error, match=match):
        vlm.simulate(vlm.delta_wing(rows=3), vlm.Steady(0.3), **kwargs)


def test_a_motion_leaving_the_solvers_angles_stops_the_run_naming_the_step():
    """A prescribed motion is checked at t = 0 on construction; simulate checks every step's
    state: sigma reaching pi/2 mid-run, or a NaN rate, stops the run with a ValueError naming
    the step, the time and the value (not a result computed on angles the solver does not
    take)."""
    wing = vlm.delta_wing(rows=3)

    def climbing(t):  # 20 deg at t = 0, through 90 deg after 0.94 s; steps of 1/3 s on 3 rows
        return (np.radians(20.0) + 1.3 * t, 0.0, 0.0, 1.3, 0.0, 0.0)

    with pytest.raises(ValueError, match=r"sigma at step 3 \(t = 1 s\) is 1\.649\d* rad \(94\.48 deg\), outside"):
        vlm.simulate(wing, vlm.PrescribedMotion(climbing), travel=3.0)

    def nan_rate(t):
        return (0.3, 0.0, 0.0, np.nan if t > 0.5 else 0.0, 0.0, 0.0)

    with pytest.raises(ValueError, match=r"state at step \d+ \(t = 0\.\d+ s\) is not finite.*sigma_dot"):
        vlm.simulate(wing, vlm.PrescribedMotion(nan_rate), travel=3.0)


def test_runs_and_builds_beyond_the_validated_incidences_warn_once():
    """Leaving the validated range (|sigma| above vlm.simulate.VALIDATED_SIGMA_DEG, where
    vortex breakdown, which the method does not model, has reached the wing) gives one
    OutsideValidatedRangeWarning per run or table build, naming the incidence reached; a run
    inside the range gives none, and the loads are unchanged by the check."""
    import warnings

    import aero
    from vlm.simulate import VALIDATED_SIGMA_DEG

    wing = vlm.delta_wing(rows=3)
    inside = np.radians(VALIDATED_SIGMA_DEG - 5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", vlm.OutsideValidatedRangeWarning)
        vlm.simulate(wing, vlm.Steady(inside), travel=1.0)
    with pytest.warns(vlm.OutsideValidatedRangeWarning, match=r"Steady run reaches \|sigma\| = 60 deg") as record:
        beyond = vlm.simulate(wing, vlm.Steady(np.radians(60.0)), travel=1.0)
    assert len([w for w in record if issubclass(w.category, vlm.OutsideValidatedRangeWarning)]) == 1
    assert np.all(np.isfinite(beyond.coefficients["CN"]))
    with pytest.warns(vlm.OutsideValidatedRangeWarning, match=r"table build .* reaches \|sigma\| = 46 deg") as record:
        aero.build_tables(
            wing,
            np.radians([45.0]),
            np.radians([0.0]),
            cache_dir=False,
            progress=False,
            motions=aero.CharacteristicMotions(transient=2.0, cycles=2, max_travel=4.0),
        )
    assert len([w for w in record if issubclass(w.category, vlm.OutsideValidatedRangeWarning)]) == 1


def test_runs_that_cannot_fit_are_refused_before_allocating(monkeypatch):
    """A step far below the lattice's resolution is refused naming the bound
    (vlm.resources.MIN_STEP_PER_ROW_CHORD); a lattice whose operators cannot fit in the
    available memory raises VLMMemoryError with the estimate and what is available, before
    the lattice is built.  The estimate is an upper bound of the solver's own arrays."""
    from vlm import resources

    with pytest.raises(ValueError, match=r"time_step 1e-07 chords .* below 1/64 of the lattice's row chord"):
        vlm.simulate(vlm.delta_wing(rows=5), vlm.Steady(0.3), travel=1.0, options=vlm.SolverOptions(time_step=1e-7))
    monkeypatch.setattr(resources, "available_memory", lambda: 2**30)
    with pytest.raises(vlm.VLMMemoryError, match=r"needs about .* GiB \(1640 panels, .* but the machine has 1 GiB"):
        vlm.UnsteadyVLM(vlm.delta_wing(rows=40))
    monkeypatch.undo()
    solver = vlm.UnsteadyVLM(vlm.delta_wing(rows=12))
    arrays = [v for v in vars(solver).values() if isinstance(v, np.ndarray)]
    arrays += [v for v in vars(solver._buf).values() if isinstance(v, np.ndarray)]
    arrays += [v for v in vars(solver.lattice).values() if isinstance(v, np.ndarray)]
    assert resources.memory_estimate(solver.wing.n_panels, solver.max_rows) > sum(a.nbytes for a in arrays)
