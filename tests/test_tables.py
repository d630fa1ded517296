"""aero.Tables: validation, the file format, wing checks and the mirror parities."""

import json

import numpy as np
import pytest

import aero
import vlm
from aero.tables import SCHEMA

SIGMA = np.radians([20.0, 25.0, 30.0])
PSI = np.radians([0.0, 5.0, 10.0])


def _tables(seed=0, psi=PSI, **kw):
    rng = np.random.default_rng(seed)
    terms = {t: {k: rng.normal(size=(SIGMA.size, psi.size)) for k in vlm.COEFFICIENTS} for t in aero.TERMS}
    return aero.Tables(SIGMA, psi, **terms, wing=vlm.delta_wing().describe(), **kw)


def test_save_load_round_trip_is_exact(tmp_path):
    t = _tables(diagnostics={"steady": np.ones((3, 3), dtype=bool)}, settings={"rows": 5})
    t.save(tmp_path / "t.npz")
    u = aero.Tables.load(tmp_path / "t.npz")
    for term in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            np.testing.assert_array_equal(u.term(term)[k], t.term(term)[k])
    np.testing.assert_array_equal(u.sigma, t.sigma)
    assert u.settings == {"rows": 5} and u.diagnostics["steady"].all()
    assert u.wing == t.wing and u.version == t.version


def test_foreign_or_other_schema_files_are_rejected(tmp_path):
    np.savez(tmp_path / "foreign.npz", sigma=SIGMA)
    with pytest.raises(ValueError, match="not a tables file"):
        aero.Tables.load(tmp_path / "foreign.npz")
    (tmp_path / "text.npz").write_text("not a zip")
    with pytest.raises(ValueError, match="not a tables file"):
        aero.Tables.load(tmp_path / "text.npz")
    t = _tables()
    t.save(tmp_path / "t.npz")
    (tmp_path / "cut.npz").write_bytes((tmp_path / "t.npz").read_bytes()[:2000])  # an interrupted copy
    with pytest.raises(ValueError, match="cut.npz is not a tables file"):
        aero.Tables.load(tmp_path / "cut.npz")
    with pytest.raises(ValueError, match="no such tables file"):
        aero.Tables.load(tmp_path / "missing.npz")
    np.savez(tmp_path / "bad_header.npz", header=np.array("{not json"), sigma=SIGMA)
    with pytest.raises(ValueError, match="bad_header.npz: its header is not valid JSON"):
        aero.Tables.load(tmp_path / "bad_header.npz")
    with np.load(tmp_path / "t.npz") as z:
        arrays = {n: z[n] for n in z.files}
    header = json.loads(str(arrays["header"]))
    header["schema_version"] = 99
    arrays["header"] = np.array(json.dumps(header))
    np.savez(tmp_path / "v99.npz", **arrays)
    with pytest.raises(ValueError, match="schema version 99"):
        aero.Tables.load(tmp_path / "v99.npz")
    header["schema"] = "something.else"
    arrays["header"] = np.array(json.dumps(header))
    np.savez(tmp_path / "other.npz", **arrays)
    with pytest.raises(ValueError, match=f"is not '{SCHEMA}'"):
        aero.Tables.load(tmp_path / "other.npz")


def test_tables_for_another_wing_are_an_error():
    t = _tables()
    t.check_wing(vlm.delta_wing())
    with pytest.raises(ValueError, match=f"another wing.*rows: tables {vlm.DEFAULT_ROWS}, given 20"):
        t.check_wing(vlm.delta_wing(rows=20))


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"sigma": np.radians([25.0, 20.0, 30.0])}, "strictly increasing"),
        ({"sigma": [20.0, 25.0, 30.0]}, "degrees given"),
    ],
)
def test_bad_grids_are_named(bad, match):
    terms = {t: {k: np.zeros((3, 3)) for k in vlm.COEFFICIENTS} for t in aero.TERMS}
    args = dict(sigma=SIGMA, psi=PSI, **terms, wing=vlm.delta_wing().describe()) | bad
    with pytest.raises(ValueError, match=match):
        aero.Tables(**args)


def test_bad_arrays_are_named():
    terms = {t: {k: np.zeros((3, 3)) for k in vlm.COEFFICIENTS} for t in aero.TERMS}
    terms["psi_dot"]["Cl"] = np.zeros((3, 2))
    with pytest.raises(ValueError, match=r"psi_dot\['Cl'\] must have shape .* \(3, 3\), got \(3, 2\)"):
        aero.Tables(SIGMA, PSI, **terms, wing=vlm.delta_wing().describe())
    terms["psi_dot"]["Cl"] = np.zeros((3, 3))
    terms["static"]["CN"] = np.full((3, 3), np.nan)
    with pytest.raises(ValueError, match=r"static\['CN'\] is not finite at sigma = 20 deg, psi = 0 deg"):
        aero.Tables(SIGMA, PSI, **terms, wing=vlm.delta_wing().describe())


def test_mirror_parities_follow_the_conventions():
    """docs/conventions.md: static and sigma_dot terms of CX, CN, Cm even in psi, CY, Cl, Cn odd;
    psi_dot and phi_dot terms the reverse (so roll damping Cl,psidot is even)."""
    assert aero.PARITY["static"] == {"CX": 1, "CY": -1, "CN": 1, "Cl": -1, "Cm": 1, "Cn": -1}
    assert aero.PARITY["sigma_dot"] == aero.PARITY["static"]
    assert aero.PARITY["psi_dot"] == {k: -v for k, v in aero.PARITY["static"].items()}
    assert aero.PARITY["phi_dot"] == aero.PARITY["psi_dot"]
    t = _tables()
    m = t.mirrored()
    np.testing.assert_allclose(np.degrees(m.psi), [-10, -5, 0, 5, 10])
    for term in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            full = m.term(term)[k]
            np.testing.assert_array_equal(full[:, 2:], t.term(term)[k])
            np.testing.assert_array_equal(full[:, :2], aero.PARITY[term][k] * t.term(term)[k][:, :0:-1])
    # a grid without psi = 0 mirrors without dropping a column
    m2 = _tables(psi=np.radians([5.0, 10.0])).mirrored()
    np.testing.assert_allclose(np.degrees(m2.psi), [-10, -5, 5, 10])
