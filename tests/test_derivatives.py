"""Stability derivatives (flightsim.derivatives, ``python -m flightsim derivatives``).

Physics that can fail, on coarse lattices (4 to 6 rows) in attached flow, where the lattice
is validated (tests/test_vlm_reference.py), plus the exact flat-plate facts of separated flow:

* the lift slope of the AR 1 delta at zero incidence against lifting-surface theory, and its
  neutral point against the centre of pressure of a steady run (linear theory: the same);
* the roll damping against slender-wing theory (Ribner), which overestimates it for AR 1;
* symmetry at beta = 0: longitudinal perturbations give no lateral loads and lateral ones no
  longitudinal loads, to round-off; a separated flat plate has no CX, CY, Cn derivatives;
* the two routes: the tables' rate columns are the Eq. (1) terms as docs/flightsim.md,
  "15. Stability derivatives" states (to round-off at a grid node), and where both routes
  are quasi-steady (coning, i.e. stability-axis roll at beta = 0; the static columns) they
  agree with the VLM;
* the aircraft's increments enter the tables route as declared;
* the command line prints the table and valid JSON with the reference and the scalings.

About 9 s on two cores.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import aero
import flightsim as fs
import vlm
from flightsim import cli
from flightsim.derivatives import VARIABLES, flight_condition, stability_axes

DEG = np.radians
#: Lift slope of the flat AR 1 delta from lifting-surface theory, per rad: the value
#: tests/test_vlm_reference.py asserts the lattice against (Polhamus, NASA TN D-3767).
KP_LIFTING_SURFACE = 1.293
#: Ribner's slender-wing roll damping, Cl_p = -pi A / 32 per unit p b/2V (A = 1).
CLP_SLENDER = -math.pi / 32.0
LONGITUDINAL_ROWS = ("CX", "CN", "Cm")
LATERAL_ROWS = ("CY", "Cl", "Cn")
SMALL_ROWS = 4


@pytest.fixture(scope="module")
def zero_incidence():
    """Attached flow at alpha = beta = 0 on 5 and 6 rows (11 runs each)."""
    return {rows: fs.derivatives_from_vlm(vlm.delta_wing(rows=rows), 0.0, separation=False) for rows in (5, 6)}


@pytest.fixture(scope="module")
def small_tables():
    """Attached Eq. (1) tables on 4 rows, sigma 3, 6, 9 deg x psi 0, 5 deg (24 runs)."""
    return aero.build_tables(
        vlm.delta_wing(rows=SMALL_ROWS),
        DEG([3.0, 6.0, 9.0]),
        DEG([0.0, 5.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )


@pytest.fixture(scope="module")
def at_six_degrees(small_tables):
    """Both routes at sigma = 6 deg (an interior node of the tables), beta = 0, the same lattice."""
    wing = vlm.delta_wing(rows=SMALL_ROWS)
    return (
        fs.derivatives_from_vlm(wing, DEG(6.0), separation=False),
        fs.derivatives_from_model(small_tables, DEG(6.0)),
    )


# ---------------------------------------------------------------------------- the VLM route
def test_lift_slope_and_neutral_point_against_theory(zero_incidence):
    """CL_alpha at alpha = 0: the lattice approaches lifting-surface theory (1.293 /rad) from
    below, as tests/test_vlm_reference.py asserts: 5 to 12 % low on 5 rows, below theory on 6,
    and the first-order extrapolation 6 C(6) - 5 C(5) within 4 % of it (the approach is not
    exactly first order: the extrapolation overshoots).  Stability and body axes agree at
    alpha = 0, and CD_alpha vanishes there (CX is even in alpha).  Linear theory puts the
    neutral point at the centre of pressure: against a steady 2 deg run of the same lattice,
    within 0.002 c.  Measured values: docs/results.md, "Stability derivatives"."""
    d5, d6 = zero_incidence[5], zero_incidence[6]
    cla5, cla6 = d5.derivative("CL", "alpha"), d6.derivative("CL", "alpha")
    assert cla5 < cla6 < KP_LIFTING_SURFACE
    assert 0.88 < cla5 / KP_LIFTING_SURFACE < 0.95
    assert 6 * cla6 - 5 * cla5 == pytest.approx(KP_LIFTING_SURFACE, rel=0.04)
    assert cla5 == pytest.approx(d5.derivative("CN", "alpha", axes="body"), rel=1e-12)
    assert abs(d5.derivative("CD", "alpha")) < 1e-9
    f = vlm.simulate(vlm.delta_wing(rows=5), vlm.Steady(DEG(2.0)), separation=False).final()
    assert d5.neutral_point == pytest.approx(0.5 - f["Cm"] / f["CN"], abs=0.002)


def test_roll_damping_against_slender_wing_theory(zero_incidence):
    """Cl_p per p b/2V at alpha = 0 against Ribner's -pi A / 32 = -0.098.  Slender-wing theory
    overestimates an AR 1 wing (its lift slope pi A / 2 is 21 % above lifting-surface theory),
    and so does it the roll damping: the lattice's first-order extrapolation, from 5 and 6 rows
    as from 10 and 20 (docs/flightsim.md, "15. Stability derivatives"), is 0.89 of it.
    Asserted: the lattice values lie below slender theory in magnitude and grow with the rows,
    and the extrapolation lies within [0.84, 0.94] of it (0.89 +- 0.05).  At alpha = 0 the
    stability-axis and body-axis roll are the same rotation."""
    d5, d6 = zero_incidence[5], zero_incidence[6]
    clp5, clp6 = d5.derivative("Cl", "p"), d6.derivative("Cl", "p")
    assert CLP_SLENDER < clp6 < clp5 < 0.0
    assert 0.84 < (6 * clp6 - 5 * clp5) / CLP_SLENDER < 0.94
    assert clp5 == pytest.approx(d5.derivative("Cl", "p", axes="body"), rel=1e-12)
    # a flat plate at zero incidence: no side force or yaw from roll, no loads from sideslip
    for k in ("CY", "Cn"):
        assert abs(d5.derivative(k, "p")) < 1e-9
    assert np.all(np.abs(d5.matrix()[:, VARIABLES.index("beta")]) < 1e-9)


@pytest.mark.parametrize("separation", [False, True], ids=["attached", "separated"])
def test_longitudinal_and_lateral_perturbations_decouple_at_zero_sideslip(separation):
    """At sigma = 20 deg, beta = 0 (psi = 0): alpha and q give no CY, Cl, Cn, and beta, p, r
    give no CX, CN, Cm, to round-off (below 1e-10; the derivatives are O(0.01-3)).  With
    separation the flat plate carries normal loads only, so CX, CY and Cn and all their
    derivatives vanish (docs/conventions.md, "10. Separated flat plate")."""
    d = fs.derivatives_from_vlm(vlm.delta_wing(rows=SMALL_ROWS), DEG(20.0), separation=separation)
    m = d.matrix("body", "project")
    rows = {k: i for i, k in enumerate(vlm.COEFFICIENTS)}
    for k in LATERAL_ROWS:
        for v in ("alpha", "q"):
            assert abs(m[rows[k], VARIABLES.index(v)]) < 1e-10, (k, v)
    for k in LONGITUDINAL_ROWS:
        for v in ("beta", "p", "r"):
            assert abs(m[rows[k], VARIABLES.index(v)]) < 1e-10, (k, v)
    assert abs(d.derivative("Cl", "p")) > 0.01 and d.derivative("CL", "alpha") > 0.5
    if separation:
        for k in ("CX", "CY", "Cn"):
            assert np.all(np.abs(m[rows[k]]) < 1e-12), k
    assert all(r["steady"] for r in d.settings["runs"])


# ---------------------------------------------------------------------------- axes, scalings
def test_stability_axes_follow_alpha_and_rotate_the_rates():
    """The transform against its definition on a made-up linear model of the body coefficients:
    CL(alpha) = CN cos alpha + CX sin alpha differentiated numerically, and a stability-axis
    roll p' = rotation about x' = (cos alpha, 0, sin alpha)."""
    alpha = DEG(25.0)
    rng = np.random.default_rng(1)
    c0, jac = rng.normal(size=6), rng.normal(size=(6, 5))

    def body(x):
        return c0 + jac @ (np.asarray(x) - [alpha, 0, 0, 0, 0])

    def stab(x):
        cx, cy, cn, cl, cm, cn_ = body(x)
        a = x[0]
        return np.array(
            [
                cn * math.cos(a) + cx * math.sin(a),
                cn * math.sin(a) - cx * math.cos(a),
                cy,
                cl * math.cos(a) + cn_ * math.sin(a),
                cm,
                -cl * math.sin(a) + cn_ * math.cos(a),
            ]
        )

    cs, js = stability_axes(c0, jac, alpha)
    x0 = np.array([alpha, 0, 0, 0, 0])
    assert cs == pytest.approx(stab(x0), abs=1e-14)
    h = 1e-6
    assert js[:, 0] == pytest.approx((stab(x0 + [h, 0, 0, 0, 0]) - stab(x0 - [h, 0, 0, 0, 0])) / (2 * h), abs=1e-8)
    # p' = 1: body p = cos alpha, r = sin alpha (the stability axes are those of the reference alpha)
    xp = x0 + [0, 0, math.cos(alpha), 0, math.sin(alpha)]
    t_ref = stab(np.concatenate([[alpha], xp[1:]])) - stab(x0)
    assert js[:, 2] == pytest.approx(t_ref, abs=1e-12)


def test_scalings_and_flight_condition(zero_incidence):
    """AVL's q c/2V against the project's q b/2V: d/d(q c/2V) = (b/c) d/d(q b/2V); the other
    columns are the same.  sigma and beta give psi and alpha by the conventions."""
    d = zero_incidence[5]
    avl, proj = d.matrix("stability", "avl"), d.matrix("stability", "project")
    q = VARIABLES.index("q")
    assert avl[:, q] == pytest.approx(proj[:, q] * d.span / d.chord, rel=1e-14)
    assert np.delete(avl, q, axis=1) == pytest.approx(np.delete(proj, q, axis=1), rel=1e-14)
    psi, alpha = flight_condition(DEG(20.0), DEG(5.0))
    assert vlm.kinematics.alpha_beta(DEG(20.0), psi) == pytest.approx((alpha, DEG(5.0)), abs=1e-14)
    assert flight_condition(DEG(-10.0))[1] == pytest.approx(DEG(-10.0))


def test_bad_input_names_the_value():
    wing = vlm.delta_wing(rows=3)
    with pytest.raises(ValueError, match=r"sigma.*radians"):
        fs.derivatives_from_vlm(wing, 25.0)
    with pytest.raises(ValueError, match=r"beta = 10 deg needs \|sigma\| >= \|beta\|"):
        fs.derivatives_from_vlm(wing, DEG(5.0), DEG(10.0))
    with pytest.raises(ValueError, match="angle_step"):
        fs.derivatives_from_vlm(wing, DEG(5.0), angle_step=-0.01)
    with pytest.raises(ValueError, match="max_travel"):
        fs.derivatives_from_vlm(wing, DEG(5.0), max_travel=2.0)
    with pytest.raises(TypeError, match="wing must be a vlm.Wing"):
        fs.derivatives_from_vlm("delta", DEG(5.0))
    with pytest.raises(ValueError, match="scaling"):
        fs.StabilityDerivatives(
            "vlm", 0.0, 0.0, 0.0, 0.0, 0.5, 0.25, 0.5, 1.0, dict.fromkeys(vlm.COEFFICIENTS, 0.0), np.zeros((6, 5))
        ).matrix(scaling="datcom")


# ---------------------------------------------------------------------------- the tables route
def test_table_rate_columns_are_the_eq1_terms(small_tables, at_six_degrees):
    """At a grid node (sigma 6 deg, psi 0) the model returns the table values, so the rate
    columns must be the relations of docs/flightsim.md, "15. Stability derivatives" to
    round-off: body p = the
    psi_dot term, q = the sigma_dot term, r = (phi_dot - cos sigma psi_dot terms) / sin sigma;
    stability p' = the phi_dot term (coning), with the moments turned by alpha."""
    _, d = at_six_degrees
    i, s = 1, DEG(6.0)
    term = {t: {k: small_tables.term(t)[k][i, 0] for k in vlm.COEFFICIENTS} for t in aero.TERMS}
    body = d.derivatives("body", "project")
    stab = d.derivatives("stability", "project")
    for k in vlm.COEFFICIENTS:
        assert body[k]["p"] == pytest.approx(term["psi_dot"][k], abs=1e-12)
        assert body[k]["q"] == pytest.approx(term["sigma_dot"][k], abs=1e-12)
        r = (term["phi_dot"][k] - math.cos(s) * term["psi_dot"][k]) / math.sin(s)
        assert body[k]["r"] == pytest.approx(r, abs=1e-11)
    phi = term["phi_dot"]
    assert stab["CY"]["p"] == pytest.approx(phi["CY"], abs=1e-12)
    assert stab["Cl"]["p"] == pytest.approx(phi["Cl"] * math.cos(s) + phi["Cn"] * math.sin(s), abs=1e-12)
    assert stab["Cn"]["p"] == pytest.approx(-phi["Cl"] * math.sin(s) + phi["Cn"] * math.cos(s), abs=1e-12)
    for k in LATERAL_ROWS:  # the symmetry of the tables route, at psi = 0
        assert abs(body[k]["alpha"]) < 1e-12 and abs(body[k]["q"]) < 1e-12
    for k in LONGITUDINAL_ROWS:
        assert all(abs(body[k][v]) < 1e-12 for v in ("beta", "p", "r"))


def test_routes_agree_where_both_are_quasi_steady(small_tables, at_six_degrees):
    """Same lattice (4 rows, attached), sigma 6 deg, beta 0.  Coning is steady in body axes, so the
    tables' coning term and the VLM's stability-axis roll derivative are the same quantity: they
    differ only by the rate steps (the tables' 0.05 one-sided, exact by parity at psi = 0,
    against 0.005 central), asserted within 2e-3.  The static columns differ by the
    interpolation against the central difference: CL_alpha within 1 %, Cl_beta within 2 %. At
    small sigma the roll oscillation's term approaches the quasi-steady roll damping (they
    differ by sin(sigma) Cl_beta_dot and the oscillation's frequency): within 4 % at 6 deg. The
    pitch term is not quasi-steady (C_q + C_alpha_dot): angle_rate_derivatives returns the
    difference, which must not vanish.  Each tolerance leaves a margin of a few times the
    difference this case gives (docs/flightsim.md, "15. Stability derivatives")."""
    dv, dt = at_six_degrees
    for k in ("CY", "Cl", "Cn"):
        assert dt.derivative(k, "p") == pytest.approx(dv.derivative(k, "p"), rel=2e-3), k
    assert dt.derivative("CL", "alpha") == pytest.approx(dv.derivative("CL", "alpha"), rel=0.01)
    assert dt.derivative("Cl", "beta") == pytest.approx(dv.derivative("Cl", "beta"), rel=0.02)
    assert dt.derivative("Cl", "p", axes="body") == pytest.approx(dv.derivative("Cl", "p", axes="body"), rel=0.04)
    rates = fs.angle_rate_derivatives(dv, dt)
    assert rates["alpha_dot"]["Cm"] == pytest.approx(dt.derivative("Cm", "q") - dv.derivative("Cm", "q"), rel=1e-14)
    assert rates["beta_dot"]["Cl"] == pytest.approx(dv.derivative("Cl", "r") - dt.derivative("Cl", "r"), rel=1e-14)
    assert abs(rates["alpha_dot"]["Cm"]) > 0.3 * abs(dv.derivative("Cm", "q"))
    with pytest.raises(ValueError, match="differ in sigma"):
        fs.angle_rate_derivatives(dv, fs.derivatives_from_model(small_tables, DEG(7.0)))
    with pytest.raises(ValueError, match="derivatives_from_vlm"):
        fs.angle_rate_derivatives(dt, dt)


def test_tables_route_refuses_the_edge_and_outside(small_tables):
    """The model is clamped at the grid's edge (one-sided derivatives there) and undefined
    beyond: both are refused with the range in the message."""
    with pytest.raises(ValueError, match=r"sigma = 3 deg lies on the edge of the tables' range 3\.\.9 deg"):
        fs.derivatives_from_model(small_tables, DEG(3.0))
    with pytest.raises(ValueError, match="sigma = 12 deg is outside the table range"):
        fs.derivatives_from_model(small_tables, DEG(12.0))
    with pytest.raises(ValueError, match="model_or_tables"):
        fs.derivatives_from_model("tables.npz", DEG(6.0))


def test_aircraft_increments_enter_as_declared(small_tables):
    """The default aircraft's fin and friction increments (docs/flightsim.md, "3. The aircraft") are
    linear in beta and r b/2V about the centre of mass: its derivatives minus the wing's about
    the same point are the increments (CY_beta -0.084, Cn_beta 0.045, CY_r 0.091, Cn_r -0.049),
    except that the friction drag CD0 turns with the velocity (drag along -v), which adds
    -CD0 to CY_beta in body axes and CD0 to CD; the reference is the centre of mass."""
    aircraft = fs.default_aircraft()
    whole = fs.derivatives_from_model(small_tables, DEG(6.0), aircraft=aircraft)
    wing = fs.derivatives_from_model(small_tables, DEG(6.0), moment_reference=aircraft.cg)
    assert whole.moment_reference == wing.moment_reference == aircraft.cg
    inc = aircraft.increments
    a, w = whole.derivatives("body", "project"), wing.derivatives("body", "project")
    for k, v in (("CY", "beta"), ("Cn", "beta"), ("CY", "r"), ("Cn", "r")):
        drag = -inc["CD0"] if (k, v) == ("CY", "beta") else 0.0
        assert a[k][v] - w[k][v] == pytest.approx(inc[f"{k}_{v}"] + drag, abs=1e-12), (k, v)
    assert whole.coefficients()["CD"] - wing.coefficients()["CD"] == pytest.approx(inc["CD0"], abs=1e-12)
    with pytest.raises(ValueError, match="moment_reference is for the wing alone"):
        fs.derivatives_from_model(small_tables, DEG(6.0), aircraft=aircraft, moment_reference=0.5)


# ---------------------------------------------------------------------------- command line
def _run(args, capsys):
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_command_prints_the_table_with_its_reference_and_scalings(capsys):
    code, out, err = _run(
        ["derivatives", "--sigma-deg", "20", "--rows", SMALL_ROWS, "--attached", "--no-progress"], capsys
    )
    assert code == 0, err
    for text in (
        "sigma = 20 deg, beta = 0 deg",
        "x/c = 0.5 aft of the apex",
        "b = 0.5 m",
        "c = 1 m",
        "p per p b/2V, q per q c/2V, r per r b/2V",
        "coefficients (stability axes)",
        "coefficients (body axes)",
        "attached flow",
        "neutral point",
    ):
        assert text in out, text
    for row in ("CL", "CD", "Cl'", "Cn'", "CX", "CN"):
        assert f"\n{row} " in out, row
    code, out, err = _run(
        [
            "derivatives",
            "--sigma-deg",
            "20",
            "--rows",
            SMALL_ROWS,
            "--attached",
            "--no-progress",
            "--scaling",
            "project",
        ],
        capsys,
    )
    assert code == 0 and "q per q b/2V" in out


def test_command_json_matches_the_api(small_tables, tmp_path, capsys):
    """--json is strict JSON with the reference, both scalings and both axes, and holds the
    numbers of the Python API; --source tables reads a tables file."""
    args = ["derivatives", "--sigma-deg", "20", "--beta-deg", "2", "--rows", SMALL_ROWS, "--attached", "--json"]
    code, out, err = _run(args, capsys)
    assert code == 0, err
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert data["source"] == "vlm" and data["reference"]["moment_reference_x_c"] == 0.5
    assert data["reference"]["scaling"]["avl"]["q"] == "per q c/2V"
    assert data["reference"]["scaling"]["project"]["q"] == "per q b/2V"
    assert data["condition"]["beta_deg"] == pytest.approx(2.0)
    api = fs.derivatives_from_vlm(vlm.delta_wing(rows=SMALL_ROWS), DEG(20.0), DEG(2.0), separation=False)
    for axes in ("stability", "body"):
        for scaling in ("avl", "project"):
            assert data["derivatives"][axes][scaling] == api.derivatives(axes, scaling)
    path = tmp_path / "tables.npz"
    small_tables.save(path)
    code, out, err = _run(["derivatives", "--sigma-deg", "6", "--source", "tables", "--tables", path, "--json"], capsys)
    assert code == 0, err
    data = json.loads(out)
    assert data["source"] == "tables" and data["settings"]["tables"]["sigma_deg"] == pytest.approx([3.0, 6.0, 9.0])
    assert data["derivatives"]["stability"]["avl"] == fs.derivatives_from_model(small_tables, DEG(6.0)).derivatives()
    code, out, err = _run(
        ["derivatives", "--sigma-deg", "6", "--source", "tables", "--tables", path, "--aircraft", "--no-progress"],
        capsys,
    )
    assert code == 0, err
    assert "increments included" in out and f"x/c = {fs.default_aircraft().cg:g} aft of the apex" in out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--sigma-deg", "5", "--beta-deg", "10"], "needs |sigma| >= |beta|"),
        (["--sigma-deg", "95"], "--sigma-deg must be a finite angle in (-90, 90) deg"),
        (["--sigma-deg", "5", "--tables", "x.npz"], "belong to --source tables"),
        (["--sigma-deg", "5", "--source", "tables", "--cg", "0.5"], "--cg needs --aircraft"),
        (["--sigma-deg", "5", "--rows", "0"], "--rows must be >= 1"),
    ],
)
def test_command_bad_input_exits_2(args, message, capsys):
    code, out, err = _run(["derivatives", *args, "--no-progress"], capsys)
    assert code == cli.BAD_INPUT and message in err, err
