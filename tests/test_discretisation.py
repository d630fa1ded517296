"""vlm.Discretisation: what SolverOptions come to on a wing, shared by the solver, vlm.simulate
and the table build's planner."""

import numpy as np
import pytest

import aero
import vlm


def test_the_default_options_resolve_to_one_row_chord_per_step_and_half_of_it_for_the_core():
    wing = vlm.delta_wing(rows=10)
    grid = vlm.Discretisation.resolve(wing, vlm.SolverOptions())
    assert grid.chords_per_step == pytest.approx(0.1, rel=1e-15)
    assert grid.step_length == pytest.approx(wing.row_chord, rel=1e-15)
    assert grid.core_radius == pytest.approx(0.5 * wing.row_chord, rel=1e-15)
    assert grid.bound_core_radius == pytest.approx(wing.row_chord / np.sqrt(12.0), rel=1e-12)  # strip rms half-width
    # 4 and 2 chords at 0.1 chord a step: a whole number of steps to round-off counts exactly
    assert (grid.kept_rows, grid.rollup_rows, grid.steps(1.0), grid.steps(1.05)) == (40, 20, 10, 11)
    assert grid.dt(2.0) == pytest.approx(0.05 * wing.root_chord, rel=1e-15)


def test_a_shed_core_grows_as_a_diffusing_vortex_to_the_full_core():
    """r^2 grows linearly with age (Lamb-Oseen) from shed_core x core to core over core_growth
    chords, then stays."""
    grid = vlm.Discretisation.resolve(
        vlm.delta_wing(rows=10), vlm.SolverOptions(scheme=vlm.NumericalScheme(shed_core=0.25, core_growth=1.0))
    )
    r = grid.core_at_age(np.arange(15))
    r0, r1 = 0.25 * grid.core_radius, grid.core_radius
    np.testing.assert_allclose(r[:11] ** 2, r0**2 + (r1**2 - r0**2) * np.arange(11) / 10, rtol=1e-13)
    np.testing.assert_allclose(r[10:], r1, rtol=1e-15)


def test_the_solver_simulate_and_the_planner_count_alike():
    wing = vlm.delta_wing(rows=6)
    options = vlm.SolverOptions(time_step=0.15, wake_length=3.0)
    grid = vlm.Discretisation.resolve(wing, options)
    solver = vlm.UnsteadyVLM(wing, options=options, reference_speed=2.0)
    assert solver.discretisation == grid
    assert (solver.max_rows, solver.rollup_rows, solver.core_radius) == (
        grid.kept_rows,
        grid.rollup_rows,
        grid.core_radius,
    )
    assert solver.dt_nominal == grid.dt(2.0)
    run = vlm.simulate(wing, vlm.Steady(np.radians(10.0)), travel=1.5, options=options)
    assert run.travel.size == grid.steps(1.5) == 10
    planned = aero.characteristic.CharacteristicRun(
        kind="steady",
        index=(0, 0),
        sigma0=0.0,
        psi0=0.0,
        motion=vlm.Steady(0.0),
        travel=1.5,
        steady_tolerance=1e-4,
        max_travel=30.0,
    )
    assert planned.expected_steps(wing, options) == grid.steps(1.5)
