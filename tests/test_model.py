"""aero.model: the Eq. (1) model, numeric and casadi, from one definition.

Layers: unit checks against hand-computed values and scipy's
RegularGridInterpolator, the node values, the moment transfer against an independent r x F
computation; property checks (hypothesis) of the mirror parities and of the linearity of
Eq. (1) in the rates; and the public boundary (out-of-range policy, bad input, options).
Synthetic tables only: no VLM runs, the whole file takes a few seconds.
"""

from __future__ import annotations

import functools
import pickle
import warnings
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
import numpy as np
import pytest
import synthetic
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import RegularGridInterpolator, make_interp_spline

import aero
import vlm
from aero.model import (
    DEFAULT_MAX_RATE,
    INPUTS,
    ModelOptions,
    OutOfRangeWarning,
    TobakSchiffModel,
    transfer_moments,
    transfer_tables,
)

C = vlm.COEFFICIENTS
LATERAL = ("CY", "Cl", "Cn")
WING = vlm.delta_wing().describe()
PAPER_SIGMA_DEG = (20.0, 25.0, 30.0)
PAPER_PSI_DEG = (0.0, 5.0, 10.0)
GRIDS = {  # name -> (sigma_deg, psi_deg)
    "paper 3x3": (PAPER_SIGMA_DEG, PAPER_PSI_DEG),
    "4x4": ((15.0, 20.0, 27.0, 35.0), (0.0, 4.0, 8.0, 15.0)),
    "2x2": ((20.0, 30.0), (0.0, 10.0)),
    "1x3": ((25.0,), PAPER_PSI_DEG),
    "3x1 psi 0": (PAPER_SIGMA_DEG, (0.0,)),
    "4x1 psi 5": ((15.0, 20.0, 27.0, 35.0), (5.0,)),
    "1x1": ((25.0,), (0.0,)),
}


def random_tables(sigma_deg, psi_deg, seed=0):
    return synthetic.random_tables(sigma_deg, psi_deg, seed)


@functools.cache
def model(grid="paper 3x3", seed=0, **options):
    return TobakSchiffModel(random_tables(*GRIDS[grid], seed=seed), **options)


def evaluate_terms(m, sigma, psi):
    """The four Eq. (1) terms recovered from the model: rates 0 and unit rates, minus static."""
    zero = m.evaluate(sigma, psi, 0.0, 0.0, 0.0)
    out = {"static": zero}
    for i, t in enumerate(aero.TERMS[1:]):
        rates = [0.0, 0.0, 0.0]
        rates[i] = 0.25  # inside the default max_rate; the term is the slope
        r = m.evaluate(sigma, psi, *rates)
        out[t] = {k: (r[k] - zero[k]) / 0.25 for k in C}
    return out


def inside(m, rng, n):
    """n random points inside the model's bounds (rates within +-0.3)."""
    b = m.bounds
    return [rng.uniform(*b["sigma"], n), rng.uniform(*b["psi"], n)] + [rng.uniform(-0.3, 0.3, n) for _ in range(3)]


# --------------------------------------------------------------------------- hand-computed


def hand_tables():
    """2 x 2 grid, sigma 20/30 deg, psi 0/10 deg; term t, coefficient k scaled by (t+1)(k+1).

    Even terms carry [[1, 2], [3, 5]], odd terms [[0, 2], [0, 5]] (zero at psi = 0).
    """
    even, odd = np.array([[1.0, 2.0], [3.0, 5.0]]), np.array([[0.0, 2.0], [0.0, 5.0]])
    terms = {
        t: {k: (i + 1) * (j + 1) * (even if aero.PARITY[t][k] > 0 else odd) for j, k in enumerate(C)}
        for i, t in enumerate(aero.TERMS)
    }
    return aero.Tables(np.radians([20.0, 30.0]), np.radians([0.0, 10.0]), **terms, wing=WING)


def test_hand_computed_value_linear():
    """Bilinear at the cell centre (25, 5 deg): even terms 2.75 (t+1)(k+1), odd 1.75 (t+1)(k+1).

    CN (k+1 = 3; static, sigma_dot even; psi_dot, phi_dot odd), rates (0.1, -0.05, 0.02):
        8.25 + 0.1 * 16.5 - 0.05 * 15.75 + 0.02 * 21 = 9.5325
    Cl (k+1 = 4; static, sigma_dot odd; psi_dot, phi_dot even):
        7 + 0.1 * 14 - 0.05 * 33 + 0.02 * 44 = 7.63
    Mirror, psi = -5 deg with psi_dot, phi_dot negated: Cl = -7 - 1.4 - 1.65 + 0.88 = -9.17
    (the mirrored Cl is -7.63 plus the rate terms, whose sign the mirrored rates absorb).
    """
    m = TobakSchiffModel(hand_tables(), interpolation="linear")
    r = m.evaluate(np.radians(25.0), np.radians(5.0), 0.1, -0.05, 0.02)
    assert r["CN"] == pytest.approx(9.5325, abs=1e-13)
    assert r["Cl"] == pytest.approx(7.63, abs=1e-13)
    # CX (k+1 = 1): 2.75 + 0.1 * 5.5 - 0.05 * 5.25 + 0.02 * 7 = 3.1775
    assert r["CX"] == pytest.approx(3.1775, abs=1e-13)
    r = m.evaluate(np.radians(25.0), np.radians(-5.0), 0.1, -0.05, 0.02)
    assert r["Cl"] == pytest.approx(-7.0 - 1.4 - 1.65 + 0.88, abs=1e-13)
    # CN at -5 deg, same rates: 8.25 + 1.65 + 0.05 * 15.75 - 0.02 * 21 = 10.2675
    assert r["CN"] == pytest.approx(10.2675, abs=1e-13)


def test_hand_computed_value_spline():
    """Spline: 2 sigma points (linear), 3 mirrored psi points -10/0/10 (one parabola).

    At sigma 25 deg (halfway, linear in sigma) the static CN column is 3 * (2, 3.5) = (6, 10.5)
    at psi 0/10 deg; the even parabola through (-10, 10.5), (0, 6), (10, 10.5) gives
    6 + (10.5 - 6) (5/10)^2 = 7.125 at 5 deg.  The odd static Cl column 4 * (0, 3.5) = (0, 14)
    gives the line through (-10, -14), (0, 0), (10, 14): 7 at 5 deg.
    """
    m = TobakSchiffModel(hand_tables())
    assert m.degrees == {"sigma": 1, "psi": 2}
    r = m.evaluate(np.radians(25.0), np.radians(5.0), 0.0, 0.0, 0.0)
    assert r["CN"] == pytest.approx(7.125, abs=1e-13)
    assert r["Cl"] == pytest.approx(7.0, abs=1e-13)


# --------------------------------------------------------------------------- interpolation


@pytest.mark.parametrize("interpolation", ["spline", "linear"])
@pytest.mark.parametrize("grid", list(GRIDS))
def test_table_values_are_interpolated_exactly_at_the_nodes(grid, interpolation):
    m = model(grid, interpolation=interpolation)
    t = m.tables  # mirrored: the nodes the model interpolates
    s, p = np.meshgrid(t.sigma, t.psi, indexing="ij")
    got = evaluate_terms(m, s, p)
    for term in aero.TERMS:
        for k in C:
            np.testing.assert_allclose(
                got[term][k], t.term(term)[k], rtol=0, atol=1e-12, err_msg=f"{grid} {interpolation} {term} {k}"
            )


@pytest.mark.parametrize("grid", ["paper 3x3", "4x4", "2x2", "1x3", "4x1 psi 5"])
def test_linear_interpolation_matches_scipy(grid):
    m = model(grid, interpolation="linear")
    t = m.tables
    rng = np.random.default_rng(3)
    s = rng.uniform(*m.bounds["sigma"], 300)
    p = rng.uniform(*m.bounds["psi"], 300)
    got = evaluate_terms(m, s, p)
    axes = [(a, g) for a, g in ((s, t.sigma), (p, t.psi)) if g.size > 1]
    for term in aero.TERMS:
        for k in C:
            v = t.term(term)[k].reshape([g.size for g in (t.sigma, t.psi) if g.size > 1])
            ref = RegularGridInterpolator(tuple(g for _, g in axes), v, method="linear")
            np.testing.assert_allclose(
                got[term][k],
                ref(np.column_stack([a for a, _ in axes])),
                rtol=0,
                atol=1e-12,
                err_msg=f"{grid} {term} {k}",
            )


def scipy_tensor_spline(grids, degrees, values, points):
    """Tensor-product interpolating spline, one axis after the other (scipy, not-a-knot)."""
    out = np.empty(len(points[0]))
    for j, point in enumerate(zip(*points)):
        v = values
        for g, d, x in zip(grids, degrees, point):
            v = make_interp_spline(g, v, k=d, axis=0)(x)
        out[j] = v
    return out


@pytest.mark.parametrize("grid", ["paper 3x3", "4x4", "2x2", "1x3", "4x1 psi 5"])
def test_spline_matches_scipy_tensor_product_not_a_knot_spline(grid):
    """casadi's bspline interpolant is the not-a-knot interpolating spline of scipy's
    make_interp_spline, axis by axis, at the degrees of model.degrees."""
    m = model(grid)
    t = m.tables
    rng = np.random.default_rng(11)
    s = rng.uniform(*m.bounds["sigma"], 40)
    p = rng.uniform(*m.bounds["psi"], 40)
    got = evaluate_terms(m, s, p)
    axes = [(x, g, m.degrees[name]) for name, x, g in (("sigma", s, t.sigma), ("psi", p, t.psi)) if g.size > 1]
    for term in aero.TERMS:
        for k in C:
            v = t.term(term)[k].reshape([g.size for g in (t.sigma, t.psi) if g.size > 1])
            ref = scipy_tensor_spline([g for _, g, _ in axes], [d for _, _, d in axes], v, [x for x, _, _ in axes])
            np.testing.assert_allclose(got[term][k], ref, rtol=0, atol=1e-11, err_msg=f"{grid} {term} {k}")


@pytest.mark.parametrize(
    ("grid", "interpolation", "degrees"),
    [
        ("paper 3x3", "spline", {"sigma": 2, "psi": 3}),  # psi mirrored to 5 points
        ("4x4", "spline", {"sigma": 3, "psi": 3}),
        ("2x2", "spline", {"sigma": 1, "psi": 2}),
        ("1x3", "spline", {"sigma": 0, "psi": 3}),
        ("3x1 psi 0", "spline", {"sigma": 2, "psi": 0}),
        ("4x1 psi 5", "spline", {"sigma": 3, "psi": 1}),  # psi -5, 5
        ("paper 3x3", "linear", {"sigma": 1, "psi": 1}),
    ],
)
def test_interpolation_degree_per_axis(grid, interpolation, degrees):
    assert model(grid, interpolation=interpolation).degrees == degrees


def test_casadi_function_gives_nan_for_nan_and_the_documented_clamp_for_inf():
    """NaN in any of the five inputs gives NaN in every output (fmax(NaN, lo) = lo would
    otherwise turn a NaN angle into the grid's edge); an infinite sigma or psi is clamped to
    the grid as any out-of-range angle (docs/model.md, section 3); finite inputs are untouched."""
    m = model("paper 3x3")
    f = m.casadi_function()
    t = m.tables
    point = [0.5 * (t.sigma[0] + t.sigma[-1]), 0.5 * (t.psi[0] + t.psi[-1]), 0.01, -0.02, 0.03]
    for i in range(5):
        bad = list(point)
        bad[i] = float("nan")
        assert all(np.isnan(float(v)) for v in f(*bad)), i
    edge = list(point)
    edge[1] = float(t.psi[-1])
    beyond = list(point)
    beyond[1] = float("inf")
    assert [float(v) for v in f(*beyond)] == [float(v) for v in f(*edge)]
    direct = m.evaluate(*point)
    assert [float(v) for v in f(*point)] == pytest.approx([direct[k] for k in direct], rel=1e-12)


@pytest.mark.parametrize("grid", ["paper 3x3", "4x4"])
def test_spline_has_continuous_first_derivatives_across_the_nodes(grid):
    """The casadi Jacobian left and right of each interior node: its jump shrinks with the
    distance eps from the node (C1), while at a kink it stays finite."""

    def jumps(m, eps):
        f = m.casadi_function()
        x = ca.SX.sym("x", 5)
        out = ca.vertcat(*f(*ca.vertsplit(x)))
        jac = ca.Function("jacobian_c", [x], [ca.jacobian(out, x)])
        t, worst = m.tables, 0.0
        mid = [0.5 * (t.sigma[0] + t.sigma[-1]), 0.5 * (t.psi[0] + t.psi[-1])]
        for axis, grid_ in ((0, t.sigma), (1, t.psi)):
            for node in grid_[1:-1]:
                lo, hi = list(mid) + [0.1, 0.1, 0.1], list(mid) + [0.1, 0.1, 0.1]
                lo[axis], hi[axis] = node - eps, node + eps
                worst = max(worst, float(np.abs(np.array(jac(hi)) - np.array(jac(lo))).max()))
        return worst

    smooth = model(grid)
    assert jumps(smooth, 1e-8) < 1e-3
    assert jumps(smooth, 1e-8) < jumps(smooth, 1e-6) / 30
    assert jumps(model(grid, interpolation="linear"), 1e-8) > 0.1  # the check sees a kink


def test_a_grid_with_negative_psi_is_used_as_given():
    t = random_tables(PAPER_SIGMA_DEG, (-10.0, -3.0, 4.0, 10.0))
    m = TobakSchiffModel(t)
    np.testing.assert_array_equal(m.tables.psi, t.psi)
    assert m.bounds["psi"] == (t.psi[0], t.psi[-1])


# --------------------------------------------------------------------------- Eq. (1) properties

ANGLE01 = st.floats(0.0, 1.0)
RATE = st.floats(-0.3, 0.3)


@settings(max_examples=60, deadline=None)
@given(
    grid=st.sampled_from(["paper 3x3", "4x4", "2x2", "3x1 psi 0", "4x1 psi 5"]),
    interpolation=st.sampled_from(["spline", "linear"]),
    u=ANGLE01,
    v=ANGLE01,
    sd=RATE,
    pd=RATE,
    ph=RATE,
)
def test_mirror_symmetry(grid, interpolation, u, v, sd, pd, ph):
    """(sigma, -psi, sigma_dot, -psi_dot, -phi_dot) flips CY, Cl, Cn and keeps CX, CN, Cm."""
    m = model(grid, interpolation=interpolation)
    (s0, s1), (_, p1) = m.bounds["sigma"], m.bounds["psi"]
    s, p = s0 + u * (s1 - s0), v * p1
    a = m.evaluate(s, p, sd, pd, ph)
    b = m.evaluate(s, -p, sd, -pd, -ph)
    for k in C:
        sign = -1.0 if k in LATERAL else 1.0
        assert b[k] == pytest.approx(sign * a[k], abs=1e-12), k


@settings(max_examples=60, deadline=None)
@given(u=ANGLE01, v=ANGLE01, r1=st.tuples(RATE, RATE, RATE), r2=st.tuples(RATE, RATE, RATE), alpha=st.floats(-0.5, 0.5))
def test_eq1_is_affine_in_the_rates(u, v, r1, r2, alpha):
    """C(r1 + alpha r2) = C(0) + (C(r1) - C(0)) + alpha (C(r2) - C(0))."""
    m = model("4x4", max_rate=None)
    (s0, s1), (p0, p1) = m.bounds["sigma"], m.bounds["psi"]
    s, p = s0 + u * (s1 - s0), p0 + v * (p1 - p0)
    c0 = m.evaluate(s, p, 0.0, 0.0, 0.0)
    c1 = m.evaluate(s, p, *r1)
    c2 = m.evaluate(s, p, *r2)
    c12 = m.evaluate(s, p, *(a + alpha * b for a, b in zip(r1, r2)))
    for k in C:
        assert c12[k] == pytest.approx(c1[k] + alpha * (c2[k] - c0[k]), abs=1e-12), k


@settings(max_examples=40, deadline=None)
@given(grid=st.sampled_from(list(GRIDS)), u=ANGLE01, v=ANGLE01, sd=RATE, pd=RATE, ph=RATE)
def test_inside_the_bounds_evaluation_is_finite_and_never_raises(grid, u, v, sd, pd, ph):
    m = model(grid)
    (s0, s1), (p0, p1) = m.bounds["sigma"], m.bounds["psi"]
    r = m.evaluate(s0 + u * (s1 - s0), p0 + v * (p1 - p0), sd, pd, ph)
    assert all(np.isfinite(r[k]) for k in C)


def test_each_rate_term_multiplies_its_own_rate():
    m = model("4x4")
    rng = np.random.default_rng(5)
    s, p = rng.uniform(*m.bounds["sigma"], 50), rng.uniform(*m.bounds["psi"], 50)
    terms = evaluate_terms(m, s, p)
    sd, pd, ph = rng.uniform(-0.3, 0.3, (3, 50))
    r = m.evaluate(s, p, sd, pd, ph)
    for k in C:
        expected = terms["static"][k] + sd * terms["sigma_dot"][k] + pd * terms["psi_dot"][k] + ph * terms["phi_dot"][k]
        np.testing.assert_allclose(r[k], expected, rtol=0, atol=1e-12)


# --------------------------------------------------------------------------- one definition


def test_evaluate_is_the_casadi_function():
    """evaluate() runs the Function casadi_function() returns: same numbers, bit for bit."""
    m = model("4x4")
    f = m.casadi_function()
    assert f is m.casadi_function()
    assert f.name_in() == list(INPUTS) and f.name_out() == list(C)
    x = inside(m, np.random.default_rng(7), 200)
    got = m.evaluate(*x)
    ref = f.map(200)(*[v[None, :] for v in x])
    for i, k in enumerate(C):
        np.testing.assert_array_equal(got[k], np.array(ref[i]).ravel())
    one = m.evaluate(*(float(v[3]) for v in x))
    by_name = f(**{n: v[3] for n, v in zip(INPUTS, x)})
    for i, k in enumerate(C):
        assert one[k] == float(by_name[k]) == got[k][3]


@pytest.mark.parametrize("n", [1, 2, 63, 64, 65, 129])
def test_batches_across_block_boundaries_match_pointwise_evaluation(n):
    m = model("paper 3x3")
    x = inside(m, np.random.default_rng(n), n)
    got = m.evaluate(*x)
    for j in range(n):
        one = m.evaluate(*(float(v[j]) for v in x))
        for k in C:
            assert got[k][j] == one[k]


def test_broadcasting_and_output_shapes():
    m = model("paper 3x3")
    s = np.radians([20.0, 24.0, 30.0])[:, None]
    p = np.radians([-10.0, 0.0, 3.0, 10.0])[None, :]
    r = m.evaluate(s, p, 0.1, [0.0, 0.05, -0.05, 0.1], 0)  # list and int inputs are fine
    assert set(r) == set(C)
    for k in C:
        assert r[k].shape == (3, 4) and r[k].dtype == np.float64
    assert r["CN"][1, 2] == m.evaluate(float(s[1, 0]), float(p[0, 2]), 0.1, -0.05, 0.0)["CN"]
    scalar = m.evaluate(np.radians(25.0), 0.0, 0.0, 0.0, 0.0)
    assert all(isinstance(scalar[k], np.float64) and scalar[k].shape == () for k in C)
    zero_d = m.evaluate(np.array(np.radians(25.0)), np.array(0.0), 0, 0, 0)
    assert all(zero_d[k] == scalar[k] for k in C)
    assert m.evaluate(np.zeros(0) + 0.4, 0.0, 0.0, 0.0, 0.0)["CN"].shape == (0,)
    f32 = m.evaluate(np.float32(0.4), np.float32(0.1), 0.0, 0.0, 0.0)
    assert f32["CN"] == pytest.approx(m.evaluate(float(np.float32(0.4)), float(np.float32(0.1)), 0.0, 0.0, 0.0)["CN"])


def test_casadi_function_differentiates_and_accepts_symbols():
    m = model("paper 3x3")
    f = m.casadi_function()
    for sym in (ca.SX, ca.MX):
        x = [sym.sym(n) for n in INPUTS]
        out = f(*x)
        jac = ca.Function("j", x, [ca.jacobian(out[2], ca.vertcat(*x))])
        j = np.array(jac(0.4, 0.05, 0.0, 0.0, 0.0)).ravel()
        assert np.all(np.isfinite(j))
        h = 1e-6
        fd = (m.evaluate(0.4 + h, 0.05, 0, 0, 0)["CN"] - m.evaluate(0.4 - h, 0.05, 0, 0, 0)["CN"]) / (2 * h)
        assert j[0] == pytest.approx(fd, rel=1e-6, abs=1e-8)
        # the rate derivatives are the table terms
        assert j[2] == pytest.approx(evaluate_terms(m, 0.4, 0.05)["sigma_dot"]["CN"], abs=1e-12)


def test_casadi_function_clamps_outside_the_grid_and_bounds_give_the_box():
    """casadi's bspline alone returns 0 outside its grid; ipopt evaluates slightly outside its
    bounds (bound_relax_factor), so the Function clamps the angles instead."""
    m = model("paper 3x3")
    f = m.casadi_function()
    b = m.bounds
    assert set(b) == set(INPUTS)
    assert b["sigma"] == pytest.approx(tuple(np.radians([20.0, 30.0])), abs=1e-15)
    assert b["psi"] == pytest.approx(tuple(np.radians([-10.0, 10.0])), abs=1e-15)
    for r in ("sigma_dot", "psi_dot", "phi_dot"):
        assert b[r] == (-DEFAULT_MAX_RATE, DEFAULT_MAX_RATE)
    assert model("paper 3x3", max_rate=None).bounds["phi_dot"] == (-np.inf, np.inf)
    s1, p1 = b["sigma"][1], b["psi"][1]
    edge = np.array(f(s1, p1, 0.1, 0.1, 0.1), dtype=float).ravel()
    for ds, dp in ((1e-12, 0.0), (1e-8 * s1, 1e-8), (0.2, 0.3)):
        out = np.array(f(s1 + ds, p1 + dp, 0.1, 0.1, 0.1), dtype=float).ravel()
        np.testing.assert_array_equal(out, edge)
    assert np.any(edge != 0.0)
    # rates: linear beyond the bounds, no clamping in the Function
    lin = [float(v) for v in f(s1, p1, 0.0, 0.0, 2.0)]
    zero = [float(v) for v in f(s1, p1, 0.0, 0.0, 0.0)]
    one = [float(v) for v in f(s1, p1, 0.0, 0.0, 1.0)]
    np.testing.assert_allclose(lin, np.array(zero) + 2 * (np.array(one) - zero), atol=1e-12)


# --------------------------------------------------------------------------- out of range


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        ((np.radians(35.0), 0.0, 0, 0, 0), r"sigma = 35 deg is outside the table range 20\.\.30 deg"),
        ((np.radians([25.0, 19.0, 18.0]), 0.0, 0, 0, 0), r"sigma = 18 deg .*\(2 of 3 values\)"),
        ((np.radians(25.0), np.radians(-12.5), 0, 0, 0), r"psi = -12\.5 deg is outside the table range -10\.\.10 deg"),
        ((np.radians(25.0), 0.0, 0, 0.5, 0), r"psi_dot = 0\.5 \(rate b/2U\) is beyond max_rate = 0\.3"),
        ((np.radians(25.0), 0.0, -0.31, 0, 0), r"sigma_dot = -0\.31 .*max_rate = 0\.3"),
    ],
)
def test_out_of_range_raises_naming_the_variable_value_and_range(args, pattern):
    with pytest.raises(ValueError, match=pattern):
        model("paper 3x3").evaluate(*args)


def test_rates_are_unbounded_with_max_rate_none_and_bounded_by_a_custom_max_rate():
    free = model("paper 3x3", max_rate=None)
    r = free.evaluate(0.4, 0.0, 0.0, 0.0, 5.0)
    assert np.isfinite(r["Cl"])
    with pytest.raises(ValueError, match="phi_dot = 0.12 .*max_rate = 0.1"):
        model("paper 3x3", max_rate=0.1).evaluate(0.4, 0.0, 0.0, 0.0, 0.12)
    with pytest.raises(ValueError, match="phi_dot must be finite"):
        free.evaluate(0.4, 0.0, 0.0, 0.0, np.inf)


def test_clamp_policy_clamps_and_warns_once_naming_what_was_clamped():
    m = model("paper 3x3", out_of_range="clamp")
    s = np.radians([25.0, 33.0, 40.0])
    with pytest.warns(OutOfRangeWarning) as record:
        r = m.evaluate(s, np.radians(12.0), 0.0, 0.4, 0.0)
    assert len(record) == 1
    msg = str(record[0].message)
    assert "sigma = 40 deg" in msg and "(2 of 3 values)" in msg and "psi = 12 deg" in msg and "psi_dot = 0.4" in msg
    assert "phi_dot" not in msg and "sigma_dot" not in msg
    assert record[0].filename == __file__  # points at the caller
    ref = m.evaluate(np.clip(s, *m.bounds["sigma"]), m.bounds["psi"][1], 0.0, DEFAULT_MAX_RATE, 0.0)
    for k in C:
        np.testing.assert_array_equal(r[k], ref[k])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m.evaluate(0.4, 0.1, 0.0, 0.0, 0.0)  # in range: silent
        m.evaluate(np.array([0.4]), 0.1, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="sigma must be finite"):
        m.evaluate(np.nan, 0.0, 0, 0, 0)  # clamping does not hide NaN


@pytest.mark.parametrize("grid", ["1x3", "3x1 psi 0"])
def test_a_one_point_axis_is_constant_and_its_range_is_that_point(grid):
    t = random_tables(*GRIDS[grid])
    m = TobakSchiffModel(t)
    single = "sigma" if t.sigma.size == 1 else "psi"
    lo, hi = m.bounds[single]
    assert lo == hi
    other = m.bounds["psi" if single == "sigma" else "sigma"]
    free = 0.5 * (other[0] + other[1])
    args = {single: lo, "psi" if single == "sigma" else "sigma": free}
    at = m.evaluate(args["sigma"], args["psi"], 0.1, 0.1, 0.1)
    args[single] = lo + 0.05
    with pytest.raises(ValueError, match=f"{single} = .* is outside the table range"):
        m.evaluate(args["sigma"], args["psi"], 0.1, 0.1, 0.1)
    clamped = TobakSchiffModel(t, out_of_range="clamp")
    with pytest.warns(OutOfRangeWarning, match=single):
        off = clamped.evaluate(args["sigma"], args["psi"], 0.1, 0.1, 0.1)
    f = m.casadi_function()
    for k in C:
        assert off[k] == at[k] == float(f(args["sigma"], args["psi"], 0.1, 0.1, 0.1)[C.index(k)])


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("args", "error", "pattern"),
    [
        (("0.4", 0.0, 0, 0, 0), TypeError, "sigma must be a real number"),
        ((0.4, None, 0, 0, 0), TypeError, "psi must be a real number"),
        ((0.4, 0.0, 0.1j, 0, 0), TypeError, "sigma_dot must be a real number"),
        ((0.4, 0.0, 0, True, 0), TypeError, "psi_dot must be a real number"),
        ((0.4, 0.0, 0, 0, ca.SX.sym("r")), TypeError, "use casadi_function"),
        ((0.4, 0.0, 0, 0, [0.0, [0.1, 0.2]]), ValueError, "phi_dot is not a regular array"),
        ((0.4, 0.0, np.nan, 0, 0), ValueError, "sigma_dot must be finite, got nan"),
        ((np.full(3, 0.4), np.zeros(4), 0, 0, 0), ValueError, r"do not broadcast together: sigma \(3,\), psi \(4,\)"),
    ],
)
def test_bad_input_gives_clear_errors(args, error, pattern):
    with pytest.raises(error, match=pattern):
        model("paper 3x3").evaluate(*args)


def test_bad_options_are_refused():
    t = random_tables(*GRIDS["paper 3x3"])
    with pytest.raises(ValueError, match="out_of_range must be one of"):
        TobakSchiffModel(t, out_of_range="ignore")
    with pytest.raises(ValueError, match="interpolation must be one of"):
        TobakSchiffModel(t, interpolation="cubic")
    with pytest.raises(ValueError, match="max_rate must be a positive"):
        TobakSchiffModel(t, max_rate=-0.1)
    with pytest.raises(TypeError, match="max_rate"):
        TobakSchiffModel(t, max_rate="0.3")
    with pytest.raises(ValueError, match="moment_reference must be finite"):
        TobakSchiffModel(t, moment_reference=float("nan"))
    with pytest.raises(TypeError, match="aero.Tables"):
        TobakSchiffModel({"static": {}})
    with pytest.raises(TypeError):
        TobakSchiffModel(t, "clamp")  # options are keyword-only
    assert ModelOptions() == TobakSchiffModel(t).options


# --------------------------------------------------------------------------- moment transfer


def random_coefficients(rng, n):
    return {k: rng.normal(size=n) for k in C}


def r_cross_f(coefficients, h_a, h_b, span, chord, q_s=1.7):
    """Independent transfer: dimensional F and M about A (apex frame), M_B = M_A + (r_A - r_B) x F."""
    f = q_s * np.stack([coefficients["CX"], coefficients["CY"], -coefficients["CN"]], axis=-1)
    m_a = q_s * np.stack([span * coefficients["Cl"], chord * coefficients["Cm"], span * coefficients["Cn"]], axis=-1)
    r_a = np.array([-h_a * chord, 0.0, 0.0])  # reference points on the root chord, apex at the origin
    r_b = np.array([-h_b * chord, 0.0, 0.0])
    m_b = m_a + np.cross(r_a - r_b, f)
    return {
        "CX": f[:, 0] / q_s,
        "CY": f[:, 1] / q_s,
        "CN": -f[:, 2] / q_s,
        "Cl": m_b[:, 0] / (q_s * span),
        "Cm": m_b[:, 1] / (q_s * chord),
        "Cn": m_b[:, 2] / (q_s * span),
    }


@settings(max_examples=40, deadline=None)
@given(
    h_a=st.floats(-0.5, 1.5),
    h_b=st.floats(-0.5, 1.5),
    seed=st.integers(0, 2**31),
    span=st.floats(0.1, 10.0),
    chord=st.floats(0.1, 10.0),
)
def test_static_moment_transfer_is_r_cross_f_and_round_trips(h_a, h_b, seed, span, chord):
    c_a = random_coefficients(np.random.default_rng(seed), 20)
    c_b = transfer_moments(c_a, h_a, h_b, span=span, root_chord=chord)
    ref = r_cross_f(c_a, h_a, h_b, span, chord)
    for k in C:
        np.testing.assert_allclose(c_b[k], ref[k], rtol=1e-12, atol=1e-12 * (1 + chord / span), err_msg=k)
    back = transfer_moments(c_b, h_b, h_a, span=span, root_chord=chord)
    for k in C:
        np.testing.assert_allclose(back[k], c_a[k], rtol=1e-12, atol=1e-12 * (1 + chord / span), err_msg=k)
    for k in ("CX", "CY", "CN", "Cl"):
        assert c_b[k] is c_a[k]


def test_centre_of_pressure_does_not_move_with_the_reference():
    """x_cp / c = h - Cm(h) / CN (docs/conventions.md section 5) is the same from A and B."""
    c_a = random_coefficients(np.random.default_rng(2), 50)
    c_b = transfer_moments(c_a, 0.5, 0.25, span=0.5, root_chord=1.0)
    np.testing.assert_allclose(0.25 - c_b["Cm"] / c_b["CN"], 0.5 - c_a["Cm"] / c_a["CN"], rtol=1e-10)


def test_transfer_moments_works_on_casadi_expressions():
    x = {k: ca.SX.sym(k) for k in C}
    out = transfer_moments(x, 0.5, 0.3, span=0.5, root_chord=1.0)
    g = ca.Function("g", [x[k] for k in C], [out[k] for k in C])
    vals = np.random.default_rng(4).normal(size=6)
    ref = transfer_moments(dict(zip(C, vals)), 0.5, 0.3, span=0.5, root_chord=1.0)
    np.testing.assert_allclose([float(v) for v in g(*vals)], [ref[k] for k in C], atol=1e-15)


def test_model_about_another_reference_transfers_every_term():
    """Static term exact; the rate terms get the same transfer (the documented approximation)."""
    t = random_tables(*GRIDS["4x4"])
    a = TobakSchiffModel(t)
    b = TobakSchiffModel(t, moment_reference=0.3)
    assert a.moment_reference == 0.5 and b.moment_reference == 0.3
    assert b.source_tables is t
    assert b.tables.settings["moment_transfer"]["from"] == 0.5
    x = inside(a, np.random.default_rng(6), 100)
    ref = transfer_moments(a.evaluate(*x), 0.5, 0.3, span=t.span, root_chord=t.root_chord)
    got = b.evaluate(*x)
    for k in C:
        np.testing.assert_allclose(got[k], ref[k], rtol=0, atol=1e-12, err_msg=k)
    there = transfer_tables(t, 0.3)
    back = transfer_tables(there, 0.5)
    assert "moment_transfer" not in back.settings and back.moment_reference == 0.5
    for term in aero.TERMS:
        for k in C:
            np.testing.assert_allclose(back.term(term)[k], t.term(term)[k], rtol=0, atol=1e-14)
    assert transfer_tables(t, 0.5) is t
    with pytest.raises(ValueError, match="from_reference must be a finite number"):
        transfer_moments(random_coefficients(np.random.default_rng(0), 2), float("nan"), 0.3, span=1.0, root_chord=1.0)
    with pytest.raises(ValueError, match="missing"):
        transfer_moments({"CN": 1.0}, 0.5, 0.3, span=1.0, root_chord=1.0)


# --------------------------------------------------------------------------- objects


def test_pickle_round_trip_rebuilds_the_same_model():
    m = model("4x4", out_of_range="clamp", max_rate=0.2)
    u = pickle.loads(pickle.dumps(m))
    assert u.options == m.options
    x = inside(m, np.random.default_rng(8), 10)
    x[2:] = [np.clip(v, -0.2, 0.2) for v in x[2:]]
    a, b = m.evaluate(*x), u.evaluate(*x)
    for k in C:
        np.testing.assert_array_equal(a[k], b[k])
    assert "TobakSchiffModel(sigma 15..35 deg x 4, psi -15..15 deg x 7" in repr(m)


def test_evaluate_is_thread_safe():
    m = model("paper 3x3")
    x = inside(m, np.random.default_rng(9), 400)
    points = [tuple(float(v[j]) for v in x) for j in range(400)]
    serial = [m.evaluate(*p)["Cm"] for p in points]
    with ThreadPoolExecutor(4) as pool:
        parallel = list(pool.map(lambda p: m.evaluate(*p)["Cm"], points))
        batches = list(pool.map(lambda _: m.evaluate(*x)["Cm"], range(8)))
    assert parallel == serial
    for b in batches:
        np.testing.assert_array_equal(b, serial)
