"""The extraction maths of aero.characteristic on synthetic signals with known coefficients.

Nothing here runs the VLM: the Fourier reduction (Eqs. 4-6, 8), the coning slope, the
finite-difference slopes, the time-grid plan of the oscillations and the assembly of the
terms are checked against signals built from known coefficients, so these tests hold
whatever the state of the separated-flow solver.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vlm
from aero.characteristic import (
    MAX_AMPLITUDE,
    SEPARATED_TRANSIENT,
    CharacteristicMotions,
    RunRecord,
    plan_oscillation,
    plan_runs,
)
from aero.extraction import (
    coning_fit,
    cycle_terms,
    extract_terms,
    fourier_integrals,
    grid_derivative,
    oscillation_terms,
)
from aero.tables import PARITY, TERMS

WING = vlm.delta_wing(rows=vlm.PAPER_ROWS)  # the paper's lattice: U dt = c / 5
OPTIONS = vlm.SolverOptions()

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)


# ---------------------------------------------------------------------------- Fourier
@settings(max_examples=60, deadline=None)
@given(n=st.integers(4, 120), mean=finite, a=finite, b=finite, offset=st.floats(-50.0, 50.0), h2=finite, h3=finite)
def test_fourier_integrals_recover_mean_in_phase_and_out_of_phase_parts_exactly(n, mean, a, b, offset, h2, h3):
    """N uniform samples over exactly one period integrate harmonics up to N - 2 exactly, so
    m + a sin + b cos plus second and third harmonics (when N allows) give back m, a, b to
    roundoff, whatever the phase of the first sample."""
    theta = offset + 2.0 * np.pi * np.arange(n) / n
    signal = mean + a * np.sin(theta) + b * np.cos(theta)
    if n - 2 >= 2:
        signal = signal + h2 * np.sin(2 * theta + 0.3)
    if n - 2 >= 3:
        signal = signal + h3 * np.cos(3 * theta - 1.1)
    f = fourier_integrals(signal, theta)
    tol = 1e-12 * (1.0 + abs(offset)) * (1.0 + abs(mean) + abs(a) + abs(b) + abs(h2) + abs(h3))
    assert abs(f.mean - mean) <= tol
    assert abs(f.sine - a) <= tol
    assert abs(f.cosine - b) <= tol


def test_fourier_integrals_refuse_a_window_that_is_not_one_period():
    n = 20
    theta = np.arange(n) * (2.0 * np.pi / n)
    with pytest.raises(ValueError, match="exactly one period"):
        fourier_integrals(np.sin(theta), 0.9 * theta)  # 0.9 of a period
    bumpy = theta.copy()
    bumpy[5] += 0.01
    with pytest.raises(ValueError, match="uniform"):
        fourier_integrals(np.sin(bumpy), bumpy)
    with pytest.raises(ValueError, match="same length"):
        fourier_integrals(np.zeros(5), np.zeros(6))


def test_a_period_that_is_not_a_whole_number_of_steps_would_bias_the_integrals():
    """Why the plan snaps the frequency: over the nearest whole number of steps to a period of
    39.27 steps, the rectangle rule is off by about 1e-2 of the amplitude; on the snapped
    frequency the same sum is exact."""
    dt, k_wanted = 0.2, 0.2
    omega = 2.0 * k_wanted / WING.span  # rad/s with U = 1
    n = round(2.0 * np.pi / (omega * dt))
    t = dt * np.arange(1, n + 1)
    naive = 2.0 * np.mean(np.sin(omega * t) * np.sin(omega * t))  # should be 1
    assert abs(naive - 1.0) > 1e-3
    with pytest.raises(ValueError):
        fourier_integrals(np.sin(omega * t), omega * t)
    exact = 2.0 * np.pi / (n * dt)
    assert fourier_integrals(np.sin(exact * t), exact * t).sine == pytest.approx(1.0, abs=1e-13)


# ---------------------------------------------------------------------------- plan
@pytest.mark.parametrize("k", [0.05, 0.1, 0.2, 0.37])
def test_oscillation_plan_has_a_whole_number_of_steps_per_period(k):
    p = plan_oscillation("pitch", math.radians(1), k, 3.0, 2, WING, OPTIONS, speed=2.5)
    assert p.omega * p.steps_per_cycle * p.time_step == pytest.approx(2.0 * np.pi, rel=1e-13)
    assert p.reduced_frequency == pytest.approx(p.omega * WING.span / (2 * 2.5), rel=1e-13)
    # snapped by at most half a step in the period
    period_steps = np.pi * WING.span / (k * OPTIONS.chords_per_step(WING) * WING.root_chord)
    assert abs(period_steps - p.steps_per_cycle) <= 0.5
    assert p.transient_steps == math.ceil(3.0 / OPTIONS.chords_per_step(WING) - 1e-9)
    assert p.total_steps == p.transient_steps + 2 * p.steps_per_cycle


def test_oscillation_too_fast_for_the_time_step_is_refused():
    with pytest.raises(ValueError, match="roll_frequency = 2.0 .*steps per cycle"):
        plan_oscillation("roll", math.radians(1), 2.0, 3.0, 2, WING, OPTIONS, speed=1.0)


def test_runs_per_point_and_their_motions():
    m = CharacteristicMotions(coning_rates=(0.1, 0.05))
    runs, plans = plan_runs(WING, np.radians([20, 25]), np.radians([0, 5, 10]), m, OPTIONS, separation=True, speed=2.0)
    assert len(runs) == 6 * 5
    assert [r.kind for r in runs[:5]] == ["steady", "coning", "coning", "pitch", "roll"]
    assert [r.rate for r in runs[1:3]] == [0.05, 0.1]  # sorted
    coning = runs[2].motion
    assert coning.rate == pytest.approx(0.1 * 2 * 2.0 / WING.span)  # phi_dot b / 2U = 0.1
    pitch = runs[3].motion
    assert isinstance(pitch, vlm.PitchOscillation) and pitch.amplitude == m.pitch_amplitude
    assert pitch.omega == plans["pitch"].omega
    assert runs[3].travel == pytest.approx(plans["pitch"].total_steps * OPTIONS.chords_per_step(WING))
    assert plans["pitch"].transient_steps * 0.2 == pytest.approx(SEPARATED_TRANSIENT)  # separated default
    assert runs[0].travel is None and runs[0].steady_tolerance == m.steady_tolerance
    assert runs[-1].index == (1, 2) and runs[-1].psi0 == pytest.approx(np.radians(10))


def test_default_transient_depends_on_separation():
    m = CharacteristicMotions()
    assert m.transient_chords(True, OPTIONS) == SEPARATED_TRANSIENT == 8.0
    assert m.transient_chords(False, OPTIONS) == OPTIONS.wake_length + 1.0
    assert CharacteristicMotions(transient=3.5).transient_chords(True, OPTIONS) == 3.5


# ---------------------------------------------------------------------------- settings checks
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"pitch_amplitude": math.radians(2.0)}, "pitch_amplitude .*below the paper's 2 deg"),
        ({"roll_amplitude": 1.0}, "roll_amplitude .*degrees given"),
        ({"pitch_amplitude": 0.0}, "pitch_amplitude"),
        ({"coning_rates": (0.0,)}, "coning_rates"),
        ({"coning_rates": (-0.05,)}, "coning_rates"),
        ({"coning_rates": ()}, "coning_rates .*empty"),
        ({"coning_rates": (0.05, 0.05)}, "distinct"),
        ({"coning_rates": (0.8,)}, "coning_rates"),
        ({"pitch_frequency": 0.0}, "pitch_frequency"),
        ({"roll_frequency": -0.2}, "roll_frequency"),
        ({"transient": -1.0}, "transient"),
        ({"cycles": 1}, "cycles"),
        ({"steady_tolerance": 0.0}, "steady_tolerance"),
        ({"max_travel": float("nan")}, "max_travel"),
    ],
)
def test_bad_motion_parameters_raise_value_error_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        CharacteristicMotions(**kwargs)


def test_default_motion_parameters_are_the_documented_ones():
    m = CharacteristicMotions()
    assert m.coning_rates == (0.05,)
    assert m.pitch_amplitude == m.roll_amplitude == pytest.approx(math.radians(1.0))
    assert m.pitch_amplitude < MAX_AMPLITUDE == pytest.approx(math.radians(2.0))
    assert m.pitch_frequency == m.roll_frequency == 0.2
    assert m.cycles == 2 and m.transient is None
    assert CharacteristicMotions(coning_rates=0.1).coning_rates == (0.1,)  # a scalar is one rate


# ---------------------------------------------------------------------------- slopes
def test_oscillation_terms_are_eqs_5_and_6():
    """C = C0 + sigma1 sin(wt) S + (sigma1 k) cos(wt) D (Eq. 3) gives back C0, S, D."""
    p = plan_oscillation("pitch", math.radians(1.5), 0.2, 4.0, 2, WING, OPTIONS, speed=1.0)
    n0 = p.transient_steps
    t = p.time_step * np.arange(n0 + 1, n0 + p.steps_per_cycle + 1)
    wt = p.omega * t
    c0, slope, damping = 1.7, 2.9, -4.2
    signal = c0 + p.amplitude * np.sin(wt) * slope + p.amplitude * p.reduced_frequency * np.cos(wt) * damping
    terms = oscillation_terms(fourier_integrals(signal, wt), p.amplitude, p.reduced_frequency)
    assert terms.mean == pytest.approx(c0, abs=1e-13)
    assert terms.slope == pytest.approx(slope, abs=1e-11)
    assert terms.rate == pytest.approx(damping, abs=1e-10)


def test_coning_slope_of_a_linear_response_is_exact():
    rates = [0.02, 0.05, 0.1, 0.15]
    steady, slope = 1.3, -0.42
    one = coning_fit([0.05], [steady + 0.05 * slope], steady)
    assert one.slope == pytest.approx(slope, abs=1e-13)
    assert math.isnan(one.r_squared) and math.isnan(one.residual)  # two points: no linearity check
    many = coning_fit(rates, [steady + r * slope for r in rates], steady)
    assert many.slope == pytest.approx(slope, abs=1e-13)
    assert many.intercept == pytest.approx(steady, abs=1e-13)
    assert many.r_squared == pytest.approx(1.0, abs=1e-12) and many.residual < 1e-13


def test_coning_fit_reports_a_nonlinear_response():
    """A quadratic response: the least-squares line through (0, steady) and the runs is
    numpy.polyfit's, and R^2 < 1 with a non-zero residual tells the response is not linear."""
    rates = np.array([0.05, 0.1, 0.15])
    values = 0.2 + 0.5 * rates + 8.0 * rates**2
    fit = coning_fit(rates, values, 0.2)
    ref = np.polyfit(np.r_[0.0, rates], np.r_[0.2, values], 1)
    assert fit.slope == pytest.approx(ref[0], rel=1e-12)
    assert fit.r_squared < 0.999 and fit.residual > 1e-3
    flat = coning_fit(rates, np.zeros(3), 0.0)  # no variation at all: a perfect (flat) line
    assert flat.slope == 0.0 and flat.r_squared == 1.0


def test_grid_derivative_is_exact_for_linear_data_and_mirrors_psi():
    sigma = np.radians([20.0, 25.0, 30.0, 40.0])
    psi = np.radians([0.0, 5.0, 10.0])
    s, p = np.meshgrid(sigma, psi, indexing="ij")
    lin = 0.3 + 2.0 * s - 0.7 * p
    np.testing.assert_allclose(grid_derivative(lin, sigma, 0), 2.0, rtol=1e-12)
    # an odd term along psi (parity -1): mirroring gives the central difference at psi = 0
    odd = -0.7 * p
    np.testing.assert_allclose(grid_derivative(odd, psi, 1, parity=-1), -0.7, rtol=1e-12)
    # an even term (parity +1) has zero slope at psi = 0 by symmetry
    even = p**2
    assert np.all(grid_derivative(even, psi, 1, parity=+1)[:, 0] == 0.0)
    # a single point gives no derivative
    assert np.all(np.isnan(grid_derivative(lin[:1], sigma[:1], 0)))
    # a psi grid without 0 is mirrored too: (-10, -5, 5, 10) deg
    psi2 = np.radians([5.0, 10.0])
    np.testing.assert_allclose(
        grid_derivative(-0.7 * psi2[None, :] + 0 * sigma[:, None], psi2, 1, parity=-1), -0.7, rtol=1e-12
    )


# ---------------------------------------------------------------------------- assembly
def _synthetic_records(runs, wing, model, speed=1.0):
    """Records of a fake aerodynamic response: C_k = S_k(sigma, psi) + the three rate terms.

    ``model(k)`` returns (S(sigma, psi), D, E, F): static function and the sigma_dot, psi_dot,
    phi_dot terms (constants), per unit rate b/2U.
    """
    scale = wing.span / (2.0 * speed)
    h = OPTIONS.chords_per_step(wing)
    dt = h * wing.root_chord / speed
    records = []
    for run in runs:
        n = run.plan.total_steps if run.plan is not None else 17
        t = dt * np.arange(1, n + 1)
        s = run.motion.state(t)
        coefficients = {}
        for k in vlm.COEFFICIENTS:
            static, d, e, f = model(k)
            coefficients[k] = static(s.sigma, s.psi) + scale * (s.sigma_dot * d + s.psi_dot * e + s.phi_dot * f)
        records.append(RunRecord(t, t * speed / wing.root_chord, coefficients, None if run.travel else True))
    return records


def _linear_model(seed):
    rng = np.random.default_rng(seed)
    coef = {k: rng.normal(size=6) for k in vlm.COEFFICIENTS}

    def model(k):
        a, b, c, d, e, f = coef[k]
        return (lambda s, p: a + b * s + c * p), d, e, f

    return coef, model


def test_extract_terms_recovers_a_known_linear_model_exactly():
    """Every term, slope and cross-check of a response that is exactly Eq. (1) with a linear
    static part: the Fourier sums and the finite differences are then exact, so terms agree
    to roundoff and the mean / slope errors and cycle changes vanish."""
    sigma, psi = np.radians([20.0, 25.0, 30.0]), np.radians([-5.0, 0.0, 5.0])
    coef, model = _linear_model(1)
    m = CharacteristicMotions(coning_rates=(0.03, 0.1), transient=1.0)
    runs, _ = plan_runs(WING, sigma, psi, m, OPTIONS, separation=True, speed=1.0)
    out = extract_terms(sigma, psi, runs, _synthetic_records(runs, WING, model), enforce_parity=False)
    s, p = np.meshgrid(sigma, psi, indexing="ij")
    for k in vlm.COEFFICIENTS:
        a, b, c, d, e, f = coef[k]
        np.testing.assert_allclose(out.terms["static"][k], a + b * s + c * p, atol=1e-12)
        np.testing.assert_allclose(out.terms["sigma_dot"][k], d, atol=1e-9)
        np.testing.assert_allclose(out.terms["psi_dot"][k], e, atol=1e-9)
        np.testing.assert_allclose(out.terms["phi_dot"][k], f, atol=1e-10)
        dg = out.diagnostics
        assert np.max(np.abs(dg[f"pitch/mean_error/{k}"])) < 1e-12
        np.testing.assert_allclose(dg[f"pitch/slope/{k}"], b, atol=1e-10)
        np.testing.assert_allclose(dg[f"roll/slope/{k}"], c, atol=1e-10)
        assert np.max(np.abs(dg[f"pitch/slope_error/{k}"])) < 1e-9
        assert np.max(np.abs(dg[f"roll/slope_error/{k}"])) < 1e-9
        assert np.max(dg[f"pitch/cycle_change/{k}"]) < 1e-9 and np.max(dg[f"roll/cycle_drift/{k}"]) < 1e-12
        np.testing.assert_allclose(dg[f"coning/r_squared/{k}"], 1.0, atol=1e-9)
    assert out.diagnostics["steady/met"].all() and out.diagnostics["coning/met"].all()


def test_parity_residuals_and_their_enforcement():
    """The model above breaks mirror symmetry on purpose; the residual (C(psi) - P C(-psi))/2
    is then known in closed form, and enforcement leaves the parity-symmetric part."""
    sigma, psi = np.radians([20.0, 25.0]), np.radians([-5.0, 0.0, 5.0])
    coef, model = _linear_model(2)
    m = CharacteristicMotions(transient=1.0)
    runs, _ = plan_runs(WING, sigma, psi, m, OPTIONS, separation=True, speed=1.0)
    records = _synthetic_records(runs, WING, model)
    raw = extract_terms(sigma, psi, runs, records, enforce_parity=False)
    fixed = extract_terms(sigma, psi, runs, records, enforce_parity=True)
    s, p = np.meshgrid(sigma, psi, indexing="ij")
    for k in vlm.COEFFICIENTS:
        a, b, c, _, _, _ = coef[k]
        odd = PARITY["static"][k] == -1
        res = raw.diagnostics[f"parity/static/{k}"]
        np.testing.assert_allclose(res, (a + b * s) if odd else c * p, atol=1e-12)
        np.testing.assert_allclose(fixed.terms["static"][k], c * p if odd else a + b * s, atol=1e-12)
        for t in TERMS:
            parity = PARITY[t][k]
            got = fixed.terms[t][k]
            np.testing.assert_allclose(got[:, 0], parity * got[:, 2], atol=1e-12)
            if parity == -1:
                assert np.all(got[:, 1] == 0.0)
    # the residual of a term that is odd at psi = 0 is its raw value there
    np.testing.assert_allclose(raw.diagnostics["parity/psi_dot/CN"][:, 1], raw.terms["psi_dot"]["CN"][:, 1], atol=0)


def test_oscillation_mean_of_a_curved_static_response_is_off_by_amplitude_squared():
    """Eq. (4) drops O(sigma1^2): for C = c sigma^2 the mean is c (sigma0^2 + sigma1^2 / 2),
    so mean_error = c sigma1^2 / 2 exactly (1.5e-4 c at 1 deg)."""
    sigma, psi = np.radians([25.0]), np.radians([0.0])
    curv = 1.3

    def model(k):
        return (lambda s, p: curv * s**2), 0.0, 0.0, 0.0

    m = CharacteristicMotions(transient=0.0)
    runs, _ = plan_runs(WING, sigma, psi, m, OPTIONS, separation=True, speed=1.0)
    out = extract_terms(sigma, psi, runs, _synthetic_records(runs, WING, model), enforce_parity=False)
    assert out.diagnostics["pitch/mean_error/CN"][0, 0] == pytest.approx(curv * m.pitch_amplitude**2 / 2, rel=1e-9)
    assert "pitch/slope_error/CN" not in out.diagnostics  # one sigma: no finite difference


def test_cycle_terms_checks_the_record_length():
    p = plan_oscillation("pitch", math.radians(1), 0.2, 1.0, 2, WING, OPTIONS, speed=1.0)
    t = p.time_step * np.arange(1, p.total_steps)  # one short
    rec = RunRecord(t, t, {k: np.zeros_like(t) for k in vlm.COEFFICIENTS})
    with pytest.raises(ValueError, match="samples"):
        cycle_terms(rec, p, "CN")


def test_unsettled_runs_give_the_mean_of_their_last_chords():
    """A steady run that stops on max_travel in a self-sustained oscillation (the separated
    30-panel delta at 25 deg, psi 5 deg cycles every 1.2 chords) gives the mean of its last
    UNSETTLED_WINDOW chords, not one phase of the cycle; a settled run its last sample."""
    from aero.characteristic import UNSETTLED_WINDOW

    travel = np.arange(1, 1501) * 0.02  # 30 chords
    cn = 2.0 + 0.027 * np.sin(2 * np.pi * travel / 1.2 + 0.4)
    coefficients = {k: np.zeros_like(travel) for k in vlm.COEFFICIENTS} | {"CN": cn}
    unsettled = RunRecord(travel, travel, coefficients, steady=False)
    assert unsettled.settled("CN") == pytest.approx(2.0, abs=0.027 * 1.2 / (np.pi * UNSETTLED_WINDOW))
    assert abs(unsettled.final("CN") - 2.0) > 0.01  # the last sample is off by most of the amplitude
    assert RunRecord(travel, travel, coefficients, steady=True).settled("CN") == cn[-1]
    assert RunRecord(travel, travel, coefficients, steady=None).settled("CN") == cn[-1]
