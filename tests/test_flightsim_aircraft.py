"""flightsim.aircraft: the aircraft definition, its TOML file, validation and increments.

Unit checks of the default model's numbers against their derivation (docs/flightsim.md
section 3), the TOML round trip and the example file, the refusal of non-physical or unknown
data with messages that name the key, and the signs of the coefficient increments derived
from physics.  Synthetic tables only.
"""

from __future__ import annotations

import pathlib

import casadi as ca
import numpy as np
import pytest

import aero
import flightsim as fs
import vlm
from flightsim.aircraft import default_aircraft

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "aircraft" / "paper_delta_model.toml"
WING = vlm.delta_wing().describe()


def constant_tables(static=None, moment_reference=0.5):
    """Tables on a 3 x 3 grid with constant static coefficients and zero rate terms."""
    sigma, psi = np.radians([20.0, 25.0, 30.0]), np.radians([0.0, 5.0, 10.0])
    static = static or {}
    terms = {t: {k: np.zeros((3, 3)) for k in vlm.COEFFICIENTS} for t in aero.TERMS}
    for k, v in static.items():
        terms["static"][k] = np.full((3, 3), float(v))
    return aero.Tables(sigma, psi, **terms, wing=WING, moment_reference=moment_reference)


def test_default_aircraft_numbers_follow_their_derivation():
    """0.20 kg plate (centroid 2/3 c) + 0.0817 kg at c/3 puts the centre of mass at 0.57 c; the
    thin-plate inertia is m b^2/24 in roll and meets Ixx + Iyy = Izz; the elevons' pitching
    moment is their normal force at 0.94 c about it."""
    ac = default_aircraft()
    ballast = 0.2 * (2 / 3 - 0.57) / (0.57 - 1 / 3)
    assert ballast == pytest.approx(0.0817, abs=1e-4)
    assert ac.mass == pytest.approx(0.2 + ballast)
    assert ac.cg == pytest.approx(0.57, abs=1e-12)
    assert (ac.area, ac.span, ac.chord) == (0.25, 0.5, 1.0)
    assert ac.inertia[0, 0] == pytest.approx(0.2 * 0.25 / 24)
    assert ac.inertia[1, 1] == pytest.approx(0.2 / 18 + 0.2 * (2 / 3 - 0.57) ** 2 + ballast * (0.57 - 1 / 3) ** 2)
    assert ac.controls["delta_e"]["Cm"] == pytest.approx(-0.30 * (0.94 - 0.57))
    assert ac.inertia[2, 2] == pytest.approx(ac.inertia[0, 0] + ac.inertia[1, 1])
    assert ac.control_names == ("delta_e", "delta_a")
    assert set(ac.increments) <= set(fs.INCREMENT_NAMES)


def test_default_aircraft_ballasted_for_another_centre_of_mass():
    """default_aircraft(cg=0.60): 0.05 kg of ballast at c/3 (0.25 kg in all), the inertia of
    the same formulas; a centre of mass outside (1/3, 2/3) c, where no ballast at c/3 puts it,
    is an error naming the value."""
    ac = default_aircraft(cg=0.60)
    assert ac.mass == pytest.approx(0.25) and ac.cg == pytest.approx(0.60, abs=1e-12)
    assert ac.inertia[1, 1] == pytest.approx(0.2 / 18 + 0.2 * (2 / 3 - 0.6) ** 2 + 0.05 * (0.6 - 1 / 3) ** 2)
    assert ac.controls["delta_e"]["Cm"] == pytest.approx(-0.30 * (0.94 - 0.60))
    for bad in (0.3, 2 / 3, "0.6", True):
        with pytest.raises(ValueError if isinstance(bad, float) else TypeError, match="cg must be"):
            default_aircraft(cg=bad)


def test_default_aircraft_of_another_aspect_ratio_scales_as_documented():
    """The 80 deg delta (A = 4 / tan 80 deg = 0.705): span A c / 2, area b c / 2, masses in
    proportion to the area with the centre of mass still at 0.57 c, the roll inertia m_p b^2 / 24
    (m_p = 0.8 kg/m^2 x S), the fin's yaw derivatives scaled by the inverse span (Cn_r by its
    square); its planform matches vlm.delta_wing's, so TableAero accepts its tables."""
    a = 4.0 / np.tan(np.radians(80.0))
    ac = default_aircraft(a)
    b = a / 2
    assert (ac.span, ac.area) == (pytest.approx(b), pytest.approx(b / 2))
    assert ac.mass == pytest.approx(default_aircraft().mass * (b / 2) / 0.25) and ac.cg == pytest.approx(
        0.57, abs=1e-12
    )
    assert ac.inertia[0, 0] == pytest.approx(0.8 * (b / 2) * b * b / 24)
    base = default_aircraft()
    assert ac.increments["Cn_beta"] == pytest.approx(base.increments["Cn_beta"] * 0.5 / b)
    assert ac.increments["Cn_r"] == pytest.approx(base.increments["Cn_r"] * (0.5 / b) ** 2)
    wing = vlm.delta_wing(a)
    assert ac.span / ac.chord == pytest.approx(wing.span / wing.root_chord)
    assert ac.area / ac.chord**2 == pytest.approx(wing.area / wing.root_chord**2)
    assert default_aircraft(1.0).same_as(base)
    for bad in (0.0, -1.0, float("nan"), 10.0, True):
        with pytest.raises(TypeError if bad is True else ValueError, match="aspect_ratio"):
            default_aircraft(bad)


def test_example_file_is_the_default_aircraft_and_toml_round_trips(tmp_path):
    assert fs.Aircraft.from_toml(EXAMPLE).same_as(default_aircraft())
    ac = default_aircraft().replace(cg=0.62, cg_z=0.01, inertia=fs.inertia_tensor(0.01, 0.02, 0.028, Ixz=0.001))
    path = tmp_path / "a.toml"
    path.write_text(ac.to_toml())
    back = fs.Aircraft.from_toml(path)
    assert back.same_as(ac)
    np.testing.assert_array_equal(back.inertia, ac.inertia)


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"mass": -0.25}, r"mass must be a finite number in \(0, inf\) \(kg\)"),
        ({"mass": float("nan")}, "mass must be a finite number"),
        ({"inertia": np.diag([1.0, 1.0, -1.0])}, "not positive definite"),
        ({"inertia": np.diag([1.0, 1.0, 3.0])}, "triangle inequality"),
        ({"inertia": [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.5]]}, "symmetric"),
        ({"inertia": np.eye(2)}, "3 x 3"),
        ({"span": 0.0}, r"span must be a finite number in \(0, inf\) \(m\)"),
        ({"density": -1.0}, "density"),
        ({"increments": {"Cn_betta": 0.1}}, r"unknown increment 'Cn_betta' \(did you mean 'Cn_beta'\?\)"),
        ({"increments": {"CD0": -0.01}}, "CD0"),
        ({"controls": {"delta_e": {"Cmq": -0.1}}}, "unknown coefficient of control 'delta_e' 'Cmq'"),
        ({"controls": {"delta e": {"Cm": -0.1}}}, "identifiers"),
    ],
)
def test_non_physical_or_unknown_data_is_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        default_aircraft().replace(**changes)


@pytest.mark.parametrize(
    "edit, error, match",
    [
        (lambda d: d.update(mas_kg=1.0), ValueError, r"unknown key 'mas_kg' \(did you mean 'mass_kg'\?\)"),
        (lambda d: d.pop("mass_kg"), ValueError, r"missing required key\(s\) \['mass_kg'\]"),
        (lambda d: d.update(mass_kg="heavy"), TypeError, "mass must be a finite number"),
        (lambda d: d["inertia_kg_m2"].update(Ixz_kg=0.0), ValueError, "unknown inertia component 'Ixz_kg'"),
        (lambda d: d["inertia_kg_m2"].pop("Iyy"), ValueError, r"inertia_kg_m2 needs \['Iyy'\]"),
        (lambda d: d["inertia_kg_m2"].update(Izz=1.0), ValueError, "triangle inequality"),
        (lambda d: d.update(increments=3), TypeError, r"\[increments\] must be a table"),
    ],
)
def test_toml_errors_name_the_key_and_the_file(tmp_path, edit, error, match):
    import tomllib

    data = tomllib.loads(default_aircraft().to_toml())
    edit(data)
    with pytest.raises(error, match=match):
        fs.Aircraft.from_dict(data, source="model.toml")
    with pytest.raises(error, match="model.toml"):
        fs.Aircraft.from_dict(data, source="model.toml")


def test_a_file_that_is_not_toml_is_refused(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("mass_kg = = 1\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        fs.Aircraft.from_toml(path)
    path.write_bytes(b'name = "\xff\xfe"\n')  # not UTF-8
    with pytest.raises(ValueError, match="bad.toml: not valid TOML"):
        fs.Aircraft.from_toml(path)


def increments_only(aircraft, v_b, omega_b=(0.0, 0.0, 0.0), u=None):
    """Force, moment and coefficients of the aircraft's increments alone (casadi, numbers)."""
    v, w = ca.SX.sym("v", 3), ca.SX.sym("w", 3)
    uu = ca.SX.sym("u", len(aircraft.control_names))
    f, m, dc = aircraft.increment_loads_sym(v, w, uu)
    fun = ca.Function("inc", [v, w, uu], [f, m, ca.vertcat(*dc)])
    u = np.zeros(len(aircraft.control_names)) if u is None else u
    force, moment, coef = (np.asarray(a).ravel() for a in fun(v_b, omega_b, u))
    speed = np.linalg.norm(v_b)
    qs = 0.5 * aircraft.density * speed**2 * aircraft.area
    total = {
        "CX": force[0] / qs,
        "CY": force[1] / qs,
        "CN": -force[2] / qs,
        "Cl": moment[0] / (qs * aircraft.span),
        "Cm": moment[1] / (qs * aircraft.chord),
        "Cn": moment[2] / (qs * aircraft.span),
    }
    return force, moment, total, dict(zip(vlm.COEFFICIENTS, coef))


def test_increment_signs_follow_from_physics():
    """Fin: sideslip from the right (v > 0, beta > 0) pushes the fin left (CY < 0) and turns the
    nose into the wind (Cn > 0); a yaw rate is damped (Cn_r < 0).  Friction drag opposes the
    velocity.  Elevons down give lift and a nose-down moment; right elevon down rolls left."""
    ac = default_aircraft()
    speed = 10.0
    qs = 0.5 * ac.density * speed**2 * ac.area
    beta = 0.1
    v_b = speed * np.array([np.cos(beta), np.sin(beta), 0.0])
    force, _, c, _ = increments_only(ac, v_b)
    assert c["CY"] == pytest.approx(-0.084 * beta - 0.01 * np.sin(beta), rel=1e-12)
    assert c["Cn"] == pytest.approx(0.045 * beta, rel=1e-12)
    np.testing.assert_allclose(force[[0, 2]], [-qs * 0.01 * np.cos(beta), 0.0], atol=1e-12)
    r = 2.0
    _, _, c, _ = increments_only(ac, (speed, 0.0, 0.0), (0.0, 0.0, r))
    assert c["Cn"] == pytest.approx(-0.049 * r * ac.span / (2 * speed), rel=1e-12)
    assert c["CY"] == pytest.approx(0.091 * r * ac.span / (2 * speed), rel=1e-12)
    _, _, c, _ = increments_only(ac, (speed, 0.0, 0.0), u=[0.1, 0.0])
    assert c["CN"] == pytest.approx(0.03) and c["Cm"] == pytest.approx(-0.0111)
    _, moment, c, _ = increments_only(ac, (speed, 0.0, 0.0), u=[0.0, 0.1])
    assert c["Cl"] == pytest.approx(-0.0084)
    assert moment[0] == pytest.approx(-0.0084 * qs * ac.span)


def test_centre_of_mass_at_the_centre_of_pressure_trims():
    """x_cp = h - Cm/CN (docs/conventions.md section 5): with the centre of mass there the
    static pitching moment about it vanishes; forward of it the wing is nose-down."""
    tables = constant_tables({"CN": 0.4, "Cm": -0.05, "CX": 0.1})
    model = aero.TobakSchiffModel(tables)
    x_cp = fs.centre_of_pressure(model, np.radians(25))
    assert x_cp == pytest.approx(0.625)
    bare = fs.Aircraft(mass=0.25, inertia=default_aircraft().inertia, cg=x_cp)
    v_b = vlm.kinematics.body_velocity(15.0, np.radians(25), 0.0)
    assert fs.TableAero(model, bare).loads(0.0, v_b, np.zeros(3)).coefficients["Cm"] == pytest.approx(0.0, abs=1e-14)
    forward = bare.replace(cg=0.6)
    assert fs.TableAero(model, forward).loads(0.0, v_b, np.zeros(3)).coefficients["Cm"] < 0


def test_aircraft_pickles_for_executors():
    """Sweeps send aircraft to worker processes (spawned process pools)."""
    import pickle

    ac = default_aircraft()
    assert pickle.loads(pickle.dumps(ac)).same_as(ac)
