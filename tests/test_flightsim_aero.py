"""flightsim.airdata and the aero blocks under prescribed motion.

The checks that matter (issue 4): the rate mapping round-trips against the vlm motions'
own angles and rates; the table block driven by a prescribed motion reproduces
aero.TobakSchiffModel.evaluate along it (to round-off), with the loads moved to the centre
of mass by r x F; the coupled block driven by a prescribed motion reproduces vlm.simulate
of that motion (bitwise when the centre of mass is at the VLM's reference point, to
round-off otherwise).  Synthetic tables and a 3-row attached lattice: a few seconds.
"""

from __future__ import annotations

import numpy as np
import pytest
import synthetic
from hypothesis import given, settings
from hypothesis import strategies as st

import aero
import flightsim as fs
import vlm
from flightsim.aircraft import default_aircraft
from vlm.kinematics import body_rates, body_velocity

C = vlm.COEFFICIENTS
WING = vlm.delta_wing(rows=3)
SPEED = 15.0
SPAN = 0.5


def random_tables(seed=0, sigma_deg=(20.0, 25.0, 30.0), psi_deg=(0.0, 5.0, 10.0)):
    return synthetic.random_tables(sigma_deg, psi_deg, seed, wing=WING)


@pytest.fixture(scope="module")
def model():
    return aero.TobakSchiffModel(random_tables())


def bare(cg=0.6, density=1.225):
    """The default model's mass and geometry without increments or controls."""
    return fs.Aircraft(mass=0.25, inertia=default_aircraft().inertia, cg=cg, density=density)


#: A motion inside the paper's grid and rates: pitch and roll oscillations on slow coning.
MOTION = vlm.CombinedMotion(
    sigma0=np.radians(25),
    sigma1=np.radians(3),
    omega1=4.0,
    psi0=np.radians(2),
    psi1=np.radians(5),
    omega2=6.0,
    omega3=1.5,
)


# ---------------------------------------------------------------------------- rate mapping
@settings(deadline=None, max_examples=150)
@given(
    st.floats(0.05, 1.5),
    st.floats(-3.1, 3.1),
    st.floats(-20, 20),
    st.floats(-20, 20),
    st.floats(-20, 20),
    st.floats(1.0, 100.0),
)
def test_rate_mapping_round_trips(sigma, psi, sigma_dot, psi_dot, phi_dot, speed):
    """Body rates built with vlm.kinematics.body_rates from (sigma, psi, rates) come back
    through flightsim.airdata (the one definition) as the same angles and rates b/2U."""
    v_b = body_velocity(speed, sigma, psi)
    w_b = body_rates(sigma, psi, sigma_dot, psi_dot, phi_dot)
    got = fs.airdata(v_b, w_b, SPAN)
    scale = SPAN / (2 * speed)
    assert got["sigma"] == pytest.approx(sigma, abs=1e-12)
    assert got["psi"] == pytest.approx(psi, abs=1e-12)
    assert got["airspeed"] == pytest.approx(speed, rel=1e-14)
    tol = 1e-11 * (1 + abs(phi_dot) + abs(sigma_dot) + abs(psi_dot)) * scale / np.sin(sigma)
    assert got["sigma_dot"] == pytest.approx(sigma_dot * scale, abs=tol)
    assert got["phi_dot"] == pytest.approx(phi_dot * scale, abs=tol)
    assert got["psi_dot"] == pytest.approx(psi_dot * scale, abs=tol)


@pytest.mark.parametrize(
    "motion",
    [
        MOTION,
        vlm.Coning(np.radians(30), np.radians(-8), rate=3.0),
        vlm.PitchOscillation(np.radians(20), np.radians(10), np.radians(2), omega=8.0),
        vlm.RollOscillation(np.radians(25), 0.0, np.radians(20), omega=5.0),
    ],
)
def test_rate_mapping_round_trips_along_vlm_motions(motion):
    """Along whole vlm motions (the prescribed motions the VLM and the tables use)."""
    t = np.linspace(0.0, 3.0, 61)
    st_ = motion.state(t)
    v_b = body_velocity(SPEED, st_.sigma, st_.psi)
    w_b = body_rates(st_.sigma, st_.psi, st_.sigma_dot, st_.psi_dot, st_.phi_dot)
    got = fs.airdata(v_b, w_b, SPAN)
    scale = SPAN / (2 * SPEED)
    for name in ("sigma", "psi"):
        np.testing.assert_allclose(got[name], getattr(st_, name), atol=1e-13)
    for name in ("sigma_dot", "psi_dot", "phi_dot"):
        np.testing.assert_allclose(got[name], getattr(st_, name) * scale, atol=1e-13)


def test_sigma_zero_gives_finite_rates_and_keeps_p():
    """At sigma = 0 phi_dot is undefined: the divisor is held at sin(sigma_floor), so the rates
    stay finite and psi_dot + phi_dot cos sigma still gives p."""
    for w_b in ([0.3, 0.0, 0.0], [0.3, 0.5, -0.2], [0.0, 0.0, 1.0]):
        got = fs.airdata([SPEED, 0.0, 0.0], w_b, SPAN)
        assert all(np.isfinite(v) for v in got.values())
        assert got["sigma"] == 0.0
        p_hat = (got["psi_dot"] + got["phi_dot"] * np.cos(got["sigma"])) * 2 * SPEED / SPAN
        assert p_hat == pytest.approx(w_b[0], abs=1e-12)
    tiny = fs.airdata(body_velocity(SPEED, 1e-9, 0.3), [0.0, 0.5, -0.2], SPAN)
    assert np.isfinite(tiny["phi_dot"])


def test_signed_sigma_for_tables_below_zero():
    """(sigma, psi) and (-sigma, psi - pi) are the same orientation: with a signed sigma a
    nose-down wing (w < 0) reads sigma < 0 at psi near 0, and the rates still round-trip."""
    sigma, psi = -np.radians(5), np.radians(3)
    v_b = body_velocity(SPEED, sigma, psi)
    w_b = body_rates(sigma, psi, 0.4, -0.3, 0.2)
    got = fs.airdata(v_b, w_b, SPAN, signed=True)
    scale = SPAN / (2 * SPEED)
    np.testing.assert_allclose([got["sigma"], got["psi"]], [sigma, psi], atol=1e-13)
    np.testing.assert_allclose(
        [got["sigma_dot"], got["psi_dot"], got["phi_dot"]], np.array([0.4, -0.3, 0.2]) * scale, atol=1e-12
    )
    unsigned = fs.airdata(v_b, w_b, SPAN)
    assert unsigned["sigma"] == pytest.approx(-sigma) and abs(unsigned["psi"]) > np.pi / 2
    tables = random_tables(sigma_deg=(-10.0, 0.0, 10.0))
    assert fs.TableAero(tables, bare()).signed


# ---------------------------------------------------------------------------- table block
def test_table_block_under_prescribed_motion_is_the_model(model):
    """Driven by a prescribed motion (forced rig), TableAero's wing coefficients equal
    TobakSchiffModel.evaluate at the motion's angles and rates b/2U to round-off, and its
    loads about the centre of mass are the model's loads moved by r x F."""
    ac = bare(cg=0.6)
    rig = fs.Forced(ac, MOTION, SPEED)
    tr = fs.simulate(rig, fs.TableAero(model, ac), duration=2.0)
    assert tr.success, tr.message
    st_ = MOTION.state(tr.time)
    scale = SPAN / (2 * SPEED)
    expected = model.evaluate(st_.sigma, st_.psi, st_.sigma_dot * scale, st_.psi_dot * scale, st_.phi_dot * scale)
    for k in C:
        np.testing.assert_allclose(tr.wing_coefficients[k], expected[k], rtol=1e-12, atol=1e-13)
    qs = 0.5 * ac.density * SPEED**2 * ac.area
    force = qs * np.stack([expected["CX"], expected["CY"], -expected["CN"]], axis=1)
    moment_ref = qs * np.stack([SPAN * expected["Cl"], ac.chord * expected["Cm"], SPAN * expected["Cn"]], axis=1)
    r_cg_to_ref = np.array([(0.6 - 0.5) * ac.chord, 0.0, 0.0])
    np.testing.assert_allclose(tr.force_b, force, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tr.moment_b, moment_ref + np.cross(r_cg_to_ref, force), rtol=1e-11, atol=1e-12)
    # the centre of mass moves: its velocity is the reference point's minus omega x r
    v_ref = body_velocity(SPEED, st_.sigma, st_.psi)
    w_b = body_rates(st_.sigma, st_.psi, st_.sigma_dot, st_.psi_dot, st_.phi_dot)
    np.testing.assert_allclose(tr.v_cg_b, v_ref - np.cross(w_b, r_cg_to_ref), atol=1e-12)


def test_table_block_refuses_states_outside_its_range(model):
    blk = fs.TableAero(model, bare())
    with pytest.raises(ValueError, match=r"psi = 12 deg is outside the table range -10\.\.10 deg"):
        blk.loads(0.0, body_velocity(SPEED, np.radians(25), np.radians(12)), np.zeros(3))
    with pytest.raises(ValueError, match="sigma = 15 deg"):
        blk.loads(0.0, body_velocity(SPEED, np.radians(15), 0.0), np.zeros(3))
    with pytest.raises(ValueError, match="max_rate"):
        blk.loads(0.0, body_velocity(SPEED, np.radians(25), 0.0), [30.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="v_cg_b"):
        blk.loads(0.0, [np.nan, 0.0, 1.0], np.zeros(3))
    with pytest.raises(ValueError, match="span / chord"):
        fs.TableAero(model, bare().replace(span=0.6))
    rig = fs.Forced(bare(), vlm.Steady(np.radians(35)), SPEED)
    tr = fs.simulate(rig, blk, duration=0.1)
    assert tr.status == 1 and tr.event == "table range" and "sigma = 35 deg" in tr.message


# ---------------------------------------------------------------------------- coupled block
@pytest.mark.parametrize("separation, travel", [(False, 3.0), (True, 1.5)])
def test_coupled_block_under_prescribed_motion_is_vlm_simulate(separation, travel):
    """With the centre of mass at the VLM's reference point (and rho = 1 as vlm.simulate),
    the coupled block driven by a prescribed motion makes exactly vlm.simulate's steps:
    the coefficient histories are bitwise equal."""
    ac = bare(cg=0.5, density=1.0)
    blk = fs.CoupledVLMAero(WING, ac, separation=separation, speed=SPEED)
    tr = fs.simulate(fs.Forced(ac, MOTION, SPEED), blk, travel=travel)
    ref = vlm.simulate(WING, MOTION, travel=travel, separation=separation, speed=SPEED)
    assert tr.success and len(tr) == ref.time.size
    np.testing.assert_array_equal(tr.time, ref.time)
    for k in C:
        np.testing.assert_array_equal(tr.wing_coefficients[k], ref.coefficients[k])


def test_coupled_block_with_an_offset_centre_of_mass_agrees_to_round_off():
    ac = bare(cg=0.62)
    blk = fs.CoupledVLMAero(WING, ac, separation=False, speed=SPEED)
    tr = fs.simulate(fs.Forced(ac, MOTION, SPEED), blk, travel=3.0)
    ref = vlm.simulate(WING, MOTION, travel=3.0, separation=False, speed=SPEED)
    for k in C:
        np.testing.assert_allclose(tr.wing_coefficients[k], ref.coefficients[k], rtol=1e-9, atol=1e-12)
    # about the centre of mass Cm moves by (h_cg - h_ref) CN (docs/conventions.md section 5);
    # the totals are on the centre of mass's airspeed, which differs by omega x r
    ratio = (tr.airdata["airspeed"] / np.linalg.norm(tr.v_cg_b, axis=1)) ** 2
    np.testing.assert_allclose(
        tr.coefficients["Cm"], ratio * (ref.coefficients["Cm"] + 0.12 * ref.coefficients["CN"]), rtol=1e-8, atol=1e-11
    )


def test_coupled_block_never_reruns_a_step():
    """Its wake is history: asking again for the same time returns the same loads, another
    motion at that time is refused, and so is going back."""
    ac = bare()
    blk = fs.CoupledVLMAero(WING, ac, separation=False, speed=SPEED)
    v, w = body_velocity(SPEED, np.radians(25), 0.0), np.zeros(3)
    first = blk.loads(blk.dt, v, w)
    again = blk.loads(blk.dt, v, w)
    np.testing.assert_array_equal(first.force_b, again.force_b)
    with pytest.raises(ValueError, match="cannot be re-run"):
        blk.loads(blk.dt, v, [0.1, 0.0, 0.0])
    with pytest.raises(ValueError, match="later time"):
        blk.loads(0.5 * blk.dt, v, w)
    trial = blk.trial(2 * blk.dt, v, w)
    assert blk.time == pytest.approx(blk.dt)  # a trial leaves the block where it was
    blk.commit(trial)
    assert blk.time == pytest.approx(2 * blk.dt)
    with pytest.raises(ValueError, match="wing's"):
        fs.CoupledVLMAero(vlm.delta_wing(rows=3, root_chord=2.0), ac)


def test_table_block_pickles_for_executors(model):
    """A table block sent to a worker (a spawned process) gives the same loads."""
    import pickle

    blk = fs.TableAero(model, default_aircraft())
    v, w = body_velocity(SPEED, np.radians(24), np.radians(3)), [0.2, -0.1, 0.05]
    again = pickle.loads(pickle.dumps(blk))
    np.testing.assert_array_equal(
        again.loads(0.0, v, w, [0.1, 0.0]).moment_b, blk.loads(0.0, v, w, [0.1, 0.0]).moment_b
    )
