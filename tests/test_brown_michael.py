"""The Brown & Michael reference (tests/brown_michael.py) against slender-wing theory and its
own conditions, and the separated VLM's leading-edge vortex strength against it."""

import functools

import brown_michael as bm
import numpy as np
import pytest

import vlm
from vlm.kinematics import body_velocity


def _potential(sigma, v):
    """Complex potential of the solution at crossflow point ``sigma`` (exterior branch)."""
    zeta = (sigma + np.sqrt(sigma - 1) * np.sqrt(sigma + 1)) / 2
    z1 = v.zeta
    z2, i1, i2 = bm._singularities(z1)
    logs = np.log(zeta - z1) - np.log(zeta - i1) - np.log(zeta - z2) + np.log(zeta - i2)
    return -1j * (zeta - bm.R**2 / zeta) - 1j * v.gamma_hat / (2 * np.pi) * logs


def test_brown_michael_tends_to_slender_wing_theory_and_meets_its_conditions():
    """As lambda -> 0 the vortex runs into the edge and CN tends to slender-wing theory's
    pi A / 2 alpha (Jones 1946; A = 4 tan eps); at the paper's 20 deg (lambda 1.456) the velocity
    stays finite at the edge (Kutta) and the solution is a root of the force-free condition.
    With the vortex |dW/dsigma| stays bounded toward the edge: at 1e-7 from it, less than 1.5
    times its value at 1e-3, where the attached flow's edge singularity would grow as the
    inverse square root of the distance (a factor 100)."""
    tan_eps = 0.25
    alpha = np.arctan(1e-3 * tan_eps)
    assert bm.normal_force(alpha, tan_eps) / (np.pi * 2 * tan_eps * np.tan(alpha)) == pytest.approx(1.0, abs=0.02)
    small = bm.solve(1e-3)
    assert 1 - small.y < 0.01 and small.z < 0.001
    v = bm.solve(np.tan(np.radians(20)) / tan_eps)
    h = 1e-9
    speeds = [abs(_potential(1 + e * 1j + h, v) - _potential(1 + e * 1j - h, v)) / (2 * h) for e in (1e-3, 1e-7)]
    assert speeds[1] < 1.5 * speeds[0], speeds
    assert np.allclose(bm._residual([v.zeta.real, v.zeta.imag], v.lam), 0.0, atol=1e-9)
    with pytest.raises(ValueError, match="lam"):
        bm.solve(-1.0)


@functools.cache
def _steady_sheet(shed_core=1.0):
    """UnsteadyVLM of the AR 1 delta, 10 rows, leading-edge separation, after 8 chords at 20 deg."""
    w = vlm.delta_wing(rows=10)
    s = vlm.UnsteadyVLM(w, separation=True, options=vlm.SolverOptions(scheme=vlm.NumericalScheme(shed_core=shed_core)))
    v_b = body_velocity(1.0, np.radians(20.0), 0.0)
    for _ in range(round(8 / s.options.chords_per_step(w))):
        s.step(v_b, np.zeros(3))
    return s


@pytest.mark.xfail(
    strict=True,
    reason=(
        "the sheet carries more circulation than Brown & Michael's vortex, as the separated CN exceeds "
        "the suction analogy (docs/method.md, 'Status of the separated solution')"
    ),
)
def test_leading_edge_vortex_strength_at_the_trailing_edge_near_brown_michael():
    """Leading-edge separation, AR 1 delta, 10 rows, steady at 20 deg: the free sheet's
    circulation crossing x = 0.95 c (UnsteadyVLM.free_vorticity_centroid) against Brown &
    Michael's conical vortex there (1.45 alpha U c x / c, lambda = tan alpha / tan eps = 1.456),
    within 15 % (Brown & Michael over-predict the normal force, so the inviscid sheet should
    carry no more than their vortex)."""
    s = _steady_sheet()
    w, a = s.wing, np.radians(20.0)
    gamma = abs(s.free_vorticity_centroid(0.95 * w.root_chord)["starboard"][2])
    reference = bm.circulation(a, w.span / (2 * w.root_chord), 0.95 * w.root_chord)
    assert gamma == pytest.approx(reference, rel=0.15), (gamma / a, reference / a)


def test_young_core_brings_the_sheet_circulation_near_conical_along_the_chord():
    """Brown & Michael's vortex grows conically, 1.45 alpha U x at 20 deg (lambda 1.456).  The
    discrete sheet's circulation crossing x / c = 0.35 / 0.5 / 0.65 / 0.8 (10 rows, steady)
    exceeds it with the default core, the young core being several times the vortex's distance
    from the edge near the apex, and ``shed_core`` 0.25 (the core growing from a quarter of the
    default over one chord) brings it closer (docs/method.md, "The bound-on-free core").  Asserted: at every station the default exceeds 1.2 times the conical value and
    the young core lies below the default, within 50 % of the conical value."""
    w, a = _steady_sheet().wing, np.radians(20.0)
    for x in (0.35, 0.5, 0.65, 0.8):
        reference = bm.circulation(a, w.span / (2 * w.root_chord), x * w.root_chord)
        default, young = (
            abs(_steady_sheet(f).free_vorticity_centroid(x * w.root_chord)["starboard"][2]) / reference
            for f in (1.0, 0.25)
        )
        assert default > 1.2 and 0.75 < young < min(default, 1.5), (x, default, young)
