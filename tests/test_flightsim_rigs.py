"""flightsim rigs and integrators: kinematics of the wind-tunnel rigs, events, coupling schemes.

Layers: the rigs' kinematics against their derivation (free-to-roll: psi = psi0 + phi_r at
fixed sigma; free-to-pitch: sigma = sigma0 + theta); integrators against each other
(solve_ivp, compiled RK4) and determinism; terminal events with messages (table range,
ground, divergence); the coupled mode's hand-off orders measured on a memoryless stepped
block whose exact answer is the ODE; the coupled VLM on the free-to-roll rig against the
table model built from the same attached VLM; CSV output.  Small attached tables (3-row
lattice, built once) and short runs.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

import aero
import flightsim as fs
import vlm
from flightsim.aero_blocks import SteppedAero
from flightsim.aircraft import default_aircraft

WING = vlm.delta_wing(rows=3)
SPEED = 15.0
SIGMA = np.radians(25.0)
SCALE = 0.5 / (2 * SPEED)  # b / 2U


@pytest.fixture(scope="module")
def tables():
    """Attached-flow tables of the 3-row lattice on the paper's grid (the issue's quick build)."""
    return aero.build_tables(
        WING,
        np.radians([20.0, 25.0, 30.0]),
        np.radians([0.0, 5.0, 10.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )


@pytest.fixture(scope="module")
def aircraft():
    return default_aircraft()


@pytest.fixture(scope="module")
def table_block(tables, aircraft):
    return fs.TableAero(tables, aircraft)


# ---------------------------------------------------------------------------- rig kinematics
def test_free_to_roll_changes_psi_at_fixed_sigma(table_block, aircraft):
    """Rolling about x_B, the last axis of the aerodynamic sequence, only changes psi:
    sigma stays the sting angle, psi = psi0 + phi_r, psi_dot = p, sigma_dot = phi_dot = 0."""
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED, psi0=np.radians(2))
    tr = fs.simulate(
        rig, table_block, rig.initial_state(np.radians(4), 0.5), 0.3, options=fs.IntegrationOptions(dt=0.01)
    )
    assert tr.success, tr.message
    np.testing.assert_allclose(tr.sigma, SIGMA, atol=1e-14)
    np.testing.assert_allclose(tr.psi, np.radians(2) + tr.state("phi_r"), atol=1e-14)
    np.testing.assert_allclose(tr.airdata["psi_dot"], tr.state("p") * SCALE, atol=1e-15)
    np.testing.assert_allclose(tr.airdata["sigma_dot"], 0.0, atol=1e-15)
    np.testing.assert_allclose(tr.airdata["phi_dot"], 0.0, atol=1e-15)
    assert rig.inertia == pytest.approx(aircraft.inertia[0, 0])  # the axis passes through the cg


def test_free_to_pitch_changes_sigma(table_block, aircraft):
    """Pitching about y_B at psi0 = 0 through the reference point changes sigma only:
    sigma = sigma0 + theta, q = sigma_dot.  About another pivot the reference point also
    plunges, w by -q d (d: how far the reference lies ahead of the pivot), and sigma is that point's."""
    rig = fs.free_to_pitch(aircraft, SIGMA, SPEED, pivot=table_block.moment_reference)
    tr = fs.simulate(
        rig, table_block, rig.initial_state(np.radians(2), 0.0), 0.03, options=fs.IntegrationOptions(dt=0.002)
    )
    assert tr.success, tr.message
    np.testing.assert_allclose(tr.sigma, SIGMA + tr.state("theta_r"), atol=1e-13)
    np.testing.assert_allclose(tr.psi, 0.0, atol=1e-15)
    np.testing.assert_allclose(tr.airdata["sigma_dot"], tr.state("q") * SCALE, atol=1e-15)
    m_d2 = aircraft.mass * ((aircraft.cg - 0.5) * aircraft.chord) ** 2
    assert rig.inertia == pytest.approx(aircraft.inertia[1, 1] + m_d2)  # parallel axes
    x_cp = fs.centre_of_pressure(table_block.model, SIGMA)
    rig = fs.free_to_pitch(aircraft, SIGMA, SPEED, pivot=x_cp)
    tr = fs.simulate(
        rig, table_block, rig.initial_state(np.radians(2), 0.2), 0.2, options=fs.IntegrationOptions(dt=0.01)
    )
    assert tr.success, tr.message
    angle, d = SIGMA + tr.state("theta_r"), (x_cp - 0.5) * aircraft.chord
    expected = np.arctan2(SPEED * np.sin(angle) - tr.state("q") * d, SPEED * np.cos(angle))
    np.testing.assert_allclose(tr.sigma, expected, atol=1e-13)


# ---------------------------------------------------------------------------- integrators
def test_free_to_roll_is_deterministic_and_the_integrators_agree(tables, aircraft):
    """Two runs give identical arrays; compiled RK4, RK4 on the virtual machine and solve_ivp
    agree (the compiled code may contract multiply-adds: round-off only)."""
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    system = fs.FlightSystem(rig, fs.TableAero(tables, aircraft))
    x0 = rig.initial_state(np.radians(5), 0.0)
    opts = fs.IntegrationOptions(dt=0.002)
    a, b = (
        fs.simulate(system, x0=x0, duration=0.6, options=opts),
        fs.simulate(system, x0=x0, duration=0.6, options=opts),
    )
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.coefficients["Cl"], b.coefficients["Cl"])
    vm = fs.simulate(system, x0=x0, duration=0.6, options=fs.IntegrationOptions(method="rk4", dt=0.002, compiled=False))
    jit = fs.simulate(system, x0=x0, duration=0.6, options=fs.IntegrationOptions(method="rk4", dt=0.002, compiled=True))
    assert vm.success and jit.success
    np.testing.assert_allclose(vm.time, a.time, atol=1e-12)
    assert np.all(np.max(np.abs(vm.states - a.states), axis=0) < 1e-5 * np.max(np.abs(a.states), axis=0))
    np.testing.assert_allclose(jit.states, vm.states, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(jit.coefficients["Cl"], vm.coefficients["Cl"], rtol=1e-9, atol=1e-13)


def test_control_inputs_reach_the_rig(tables, aircraft):
    """A step of differential elevon (delta_a > 0: right trailing edge down, Cl < 0) rolls the
    free-to-roll model left, to a new balance of Cl."""
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    tr = fs.simulate(rig, fs.TableAero(tables, aircraft), rig.initial_state(), 0.5, u=lambda t: [0.0, 0.05])
    assert tr.success and tr.state("phi_r")[-1] < 0
    np.testing.assert_array_equal(tr.inputs[:, 1], 0.05)


# ---------------------------------------------------------------------------- events
def test_leaving_the_table_range_is_a_terminal_event(table_block, aircraft):
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    x0 = rig.initial_state(np.radians(8), 8.0)
    for opts in (fs.IntegrationOptions(), fs.IntegrationOptions(method="rk4", dt=0.002, compiled=False)):
        tr = fs.simulate(rig, table_block, x0, 1.0, options=opts)
        assert tr.status == 1 and tr.event == "table range", tr.message
        assert "psi" in tr.message and "10 deg" in tr.message
        # the event fires where the margin (with its round-off tolerance) crosses zero
        assert np.all(np.abs(tr.psi) <= np.radians(10) + fs.aero_blocks.RANGE_TOLERANCE + 1e-9)
        assert tr.time[-1] < 0.2
    with pytest.raises(ValueError, match="initial state outside"):
        fs.simulate(rig, table_block, rig.initial_state(np.radians(12)), 1.0)


def test_an_event_fires_where_its_value_crosses_zero_in_its_direction():
    """One rule for every integrator (solve_ivp's events, the compiled RK4's samples, the
    coupled steps): the ground event (altitude, falling) fires from above to at or below
    zero, never the other way."""
    ac = fs.Aircraft(mass=1.0, inertia=np.diag([1.0, 1.0, 1.5]))
    system = fs.FlightSystem(fs.FreeFlight(ac, ground=0.0), fs.NoAero(ac))
    assert system.event_names == ("ground",)
    before = np.array([[1.0], [1.0], [0.0], [-1.0], [1.0]])
    after = np.array([[-1.0], [0.0], [-1.0], [1.0], [0.5]])
    np.testing.assert_array_equal(system.events_crossed(before, after)[:, 0], [True, True, False, False, False])
    none = fs.FlightSystem(fs.FreeFlight(ac, ground=None), fs.NoAero(ac))
    assert none.events_crossed(np.zeros(0), np.zeros(0)).shape == (1, 0)


def test_ground_contact_and_divergence_are_terminal_events():
    ac = fs.Aircraft(mass=1.0, inertia=np.diag([1.0, 1.0, 1.5]))
    rig, blk = fs.FreeFlight(ac, ground=0.0), fs.NoAero(ac)
    x0 = fs.FreeFlight.initial_state(5.0, position_e=(0.0, 0.0, -10.0))
    tr = fs.simulate(rig, blk, x0, 5.0)
    assert tr.event == "ground" and "ground contact" in tr.message
    assert tr.time[-1] == pytest.approx(np.sqrt(2 * 10.0 / 9.80665), rel=1e-8)
    assert tr.states[-1, 2] == pytest.approx(0.0, abs=1e-8)
    tr = fs.simulate(rig, blk, x0, 5.0, limits=fs.Limits(speed_range=(0.5, 1.5)))
    assert tr.event == "divergence" and "airspeed" in tr.message
    assert np.linalg.norm(tr.v_cg_b[-1]) == pytest.approx(7.5, rel=1e-6)
    tr = fs.simulate(
        rig,
        blk,
        x0,
        5.0,
        limits=fs.Limits(speed_range=(0.5, 1.5)),
        options=fs.IntegrationOptions(method="rk4", dt=0.01, compiled=False),
    )
    assert tr.event == "divergence" and tr.status == 1


# ---------------------------------------------------------------------------- coupled mode
class MemorylessStepped(SteppedAero):
    """A stepped block without history: each step returns the table's wing loads at the new
    motion.  The coupled integrator must then converge to the ODE solution at the order of
    its hand-off (explicit: 2 with extrapolation, 1 without; iterated: 2)."""

    def __init__(self, table: fs.TableAero, dt: float):
        self.aircraft, self.table, self.dt = table.aircraft, table, dt
        self.moment_reference = table.moment_reference
        self._state = [0.0]
        self._setup()

    def _state_time(self, state):
        return state[0]

    def _take_step(self, state, dt, v_ref_b, omega_b, airdata):
        state[0] += dt
        c = self.table.model.evaluate(*(float(a) for a in airdata[:5]))
        ac, speed = self.aircraft, float(airdata[5])
        qs = 0.5 * ac.density * speed**2 * ac.area
        force = qs * np.array([c["CX"], c["CY"], -c["CN"]])
        moment = qs * np.array([ac.span * c["Cl"], ac.chord * c["Cm"], ac.span * c["Cn"]])
        return force, moment, c


def test_coupling_schemes_converge_at_their_order(table_block, aircraft):
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)  # omega ~ 33 rad/s: a stiff test of the hand-off
    x0 = rig.initial_state(np.radians(5), 0.0)
    exact = fs.simulate(rig, table_block, x0, 0.2, options=fs.IntegrationOptions(rtol=1e-12, atol=1e-13))
    orders = {}
    for name, coupling in (
        ("explicit 1", fs.CouplingOptions()),
        ("explicit 0", fs.CouplingOptions(extrapolation=0)),
        ("iterated", fs.CouplingOptions(scheme="iterated", tolerance=1e-12)),
    ):
        errors = []
        for h in (2e-3, 1e-3):
            tr = fs.simulate(rig, MemorylessStepped(table_block, h), x0, 0.2, coupling=coupling)
            assert tr.success, tr.message
            errors.append(abs(tr.states[-1, 0] - exact.states[-1, 0]))
        orders[name] = np.log2(errors[0] / errors[1])
    assert orders["explicit 1"] == pytest.approx(2.0, abs=0.3)
    assert orders["explicit 0"] == pytest.approx(1.0, abs=0.3)
    assert orders["iterated"] == pytest.approx(2.0, abs=0.3)


def test_coupled_vlm_free_to_roll_follows_the_table_model(tables, aircraft):
    """The free-to-roll rig with the attached VLM stepped alongside (explicit and
    sub-iterated hand-off) against Eq. (1) from tables of that same VLM, for a tunnel model
    heavy enough to roll slowly (reduced frequency ~0.25, inside the model's range): the
    roll histories agree to a few per cent of the amplitude; the coupled run is deterministic."""
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED, inertia=0.05)
    x0 = rig.initial_state(np.radians(5), 0.0)
    table = fs.simulate(rig, fs.TableAero(tables, aircraft), x0, travel=15, options=fs.IntegrationOptions(dt=0.005))
    runs = {}
    for scheme in ("explicit", "iterated"):
        blk = fs.CoupledVLMAero(WING, aircraft, separation=False, speed=SPEED)
        runs[scheme] = fs.simulate(rig, blk, x0, travel=15, coupling=fs.CouplingOptions(scheme=scheme))
        assert runs[scheme].success, runs[scheme].message
        phi_table = np.interp(runs[scheme].time, table.time, table.state("phi_r"))
        assert np.max(np.abs(runs[scheme].state("phi_r") - phi_table)) < 0.1 * np.radians(5)
    assert np.max(runs["iterated"].info["iterations"]) < 10
    again = fs.simulate(rig, fs.CoupledVLMAero(WING, aircraft, separation=False, speed=SPEED), x0, travel=15)
    np.testing.assert_array_equal(again.states, runs["explicit"].states)


def test_coupled_free_flight_runs(aircraft):
    """Full free flight with the VLM stepped alongside, a few steps: the quaternion stays unit
    and the first samples come from the first VLM step on."""
    blk = fs.CoupledVLMAero(WING, aircraft, separation=False, speed=SPEED)
    x0 = fs.FreeFlight.initial_state(SPEED, SIGMA, 0.0, euler=(0.0, np.radians(5), 0.0))
    tr = fs.simulate(fs.FreeFlight(aircraft), blk, x0, travel=1.0, u=[-0.1, 0.0])
    assert tr.success, tr.message
    assert tr.time[0] == pytest.approx(blk.dt) and len(tr) == round(1.0 * WING.root_chord / SPEED / blk.dt)
    np.testing.assert_allclose(np.linalg.norm(tr.states[:, 6:10], axis=1), 1.0, atol=1e-9)
    with pytest.raises(ValueError, match="fresh one"):
        fs.simulate(fs.FreeFlight(aircraft), blk, x0, travel=1.0)


# ---------------------------------------------------------------------------- results
def test_trajectory_csv_names_units_and_reads_back(tmp_path, table_block, aircraft):
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    tr = fs.simulate(rig, table_block, rig.initial_state(np.radians(3)), 0.1, options=fs.IntegrationOptions(dt=0.01))
    path = tmp_path / "run.csv"
    tr.to_csv(path)
    with open(path) as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    for name in (
        "t [s]",
        "phi_r [rad]",
        "p [rad/s]",
        "delta_e [rad]",
        "sigma [rad]",
        "psi_dot [rate b/2U]",
        "airspeed [m/s]",
        "alpha [rad]",
        "beta [rad]",
        "moment_x_b [N m]",
        "Cl [1]",
        "Cm_wing [1]",
    ):
        assert name in header
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (len(tr), len(header))
    np.testing.assert_array_equal(data[:, header.index("phi_r [rad]")], tr.state("phi_r"))
    np.testing.assert_array_equal(data[:, header.index("Cl [1]")], tr.coefficients["Cl"])


def test_bad_arguments_are_refused(table_block, aircraft):
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    with pytest.raises(ValueError, match="scheme"):
        fs.CouplingOptions(scheme="implicit")
    with pytest.raises(ValueError, match="method"):
        fs.IntegrationOptions(method="euler")
    with pytest.raises(ValueError, match="radians"):
        fs.free_to_roll(aircraft, 25.0, SPEED)
    with pytest.raises(ValueError, match="u must be 2 finite inputs"):
        fs.simulate(rig, table_block, rig.initial_state(), 0.1, u=[0.1])
    with pytest.raises(ValueError, match="no state"):
        fs.simulate(fs.Forced(aircraft, vlm.Steady(SIGMA), SPEED), table_block, [0.0, 0.0], 0.1)
    with pytest.raises(ValueError, match="different aircraft"):
        fs.simulate(fs.free_to_roll(aircraft.replace(mass=1.0), SIGMA, SPEED), table_block, [0.0, 0.0], 0.1)


def test_trajectory_offers_the_scipy_and_python_control_layouts(tables, aircraft):
    """``t`` / ``y`` are solve_ivp's (time, (state, time)) arrays; ``to_time_response`` gives a
    control.TimeResponseData with the states as (labelled) states and outputs and the inputs,
    the same numbers as the trajectory's own (time, state) layout."""
    rig = fs.free_to_roll(aircraft, SIGMA, SPEED)
    tr = fs.simulate(
        fs.FlightSystem(rig, fs.TableAero(tables, aircraft)),
        x0=rig.initial_state(np.radians(5), 0.0),
        duration=0.1,
        options=fs.IntegrationOptions(dt=0.01),
    )
    assert tr.y.shape == (len(tr.state_names), len(tr)) and np.array_equal(tr.t, tr.time)
    np.testing.assert_array_equal(tr.y[:, 3], tr.states[3])
    resp = tr.to_time_response()
    np.testing.assert_array_equal(resp.time, tr.time)
    np.testing.assert_array_equal(resp.states, tr.states.T)
    np.testing.assert_array_equal(resp.outputs, tr.states.T)
    assert resp.state_labels == list(tr.state_names) and resp.success == tr.success
    np.testing.assert_array_equal(resp.states[0], tr.state(tr.state_names[0]))
