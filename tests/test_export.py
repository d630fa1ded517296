"""aero.export: tables to CSV and MATLAB, trajectories to MATLAB; each read back and compared.

Synthetic tables (tests/synthetic.py) and a 0.1 s free-to-roll run on them.  The
tables CSV carries the metadata as leading ``#`` comment lines: round trip, numpy skipping
them, and a CSV without them (written before) still reads.
"""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest
import scipy.io
from synthetic import random_tables

import aero
import flightsim as fs
import vlm
from aero import export


@pytest.fixture(scope="module")
def tables():
    return random_tables(seed=3)


def test_tables_csv_is_tidy_with_units_and_reads_back_exactly(tmp_path, tables):
    path = tmp_path / "sub" / "tables.csv"
    export.tables_to_csv(tables, path)
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if not r[0].startswith("#")]  # as pandas' comment="#"
    header = rows[0]
    assert header[:2] == ["sigma [rad]", "psi [rad]"]
    assert len(header) == 2 + 24
    assert "static_CN [1]" in header and "psi_dot_Cl [1/(rate b/2U)]" in header
    assert len(rows) - 1 == tables.sigma.size * tables.psi.size  # one row per grid point
    # first row is (sigma[0], psi[0]); second is (sigma[0], psi[1]): sigma slowest
    assert float(rows[1][0]) == tables.sigma[0] and float(rows[2][1]) == tables.psi[1]
    back = export.tables_from_csv(path)
    np.testing.assert_array_equal(back["sigma"], tables.sigma)
    np.testing.assert_array_equal(back["psi"], tables.psi)
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            np.testing.assert_array_equal(back[f"{t}_{k}"], tables.term(t)[k])
    assert back["units"]["sigma"] == "rad"


def test_tables_csv_metadata_comments_round_trip_and_numpy_skips_them(tmp_path):
    tables = random_tables(seed=4, wing=vlm.delta_wing(rows=3))
    tables = aero.Tables(
        tables.sigma,
        tables.psi,
        **{t: tables.term(t) for t in aero.TERMS},
        wing=tables.wing,
        moment_reference=0.55,
        settings={"separation": False, "dt": 0.05, "note": "a # and a \n"},
        version="test-1",
    )
    path = tmp_path / "tables.csv"
    export.tables_to_csv(tables, path)
    lines = path.read_text().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    assert all(ln.startswith("# ") for ln in comments) and lines[: len(comments)] == comments  # leading
    assert len(comments) == 1 + len(tables.header())
    skip = int(re.search(r"skiprows=(\d+)", comments[0]).group(1))
    assert skip == len(comments) + 1
    back = export.tables_from_csv(path)
    # identical to the header of the .npz and .mat (JSON round trip of Tables.header())
    assert back["metadata"] == json.loads(json.dumps(tables.header(), default=float))
    assert back["metadata"]["moment_reference"] == 0.55 and back["metadata"]["wing"] == tables.wing
    assert back["metadata"]["settings"]["note"] == "a # and a \n" and back["metadata"]["version"] == "test-1"
    npz = tmp_path / "tables.npz"
    tables.save(npz)
    assert back["metadata"] == json.loads(json.dumps(aero.Tables.load(npz).header(), default=float))
    # numpy reads the numbers with the stated skiprows; same grid, same values
    data = np.loadtxt(path, delimiter=",", skiprows=skip)
    assert data.shape == (tables.sigma.size * tables.psi.size, 26)
    np.testing.assert_array_equal(data[:, 0].reshape(tables.sigma.size, -1)[:, 0], tables.sigma)
    np.testing.assert_array_equal(data[:, 4].reshape(tables.sigma.size, -1), tables.static["CN"])


def test_tables_csv_without_metadata_still_reads_and_free_comments_are_ignored(tmp_path, tables):
    path = tmp_path / "tables.csv"
    export.tables_to_csv(tables, path)
    lines = path.read_text().splitlines()
    old = tmp_path / "old.csv"  # as written before the metadata lines
    old.write_text("\n".join(ln for ln in lines if not ln.startswith("#")) + "\n")
    back = export.tables_from_csv(old)
    assert back["metadata"] == {}
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            np.testing.assert_array_equal(back[f"{t}_{k}"], tables.term(t)[k])
    edited = tmp_path / "edited.csv"  # a hand-added comment and a value that is not JSON
    edited.write_text("\n".join(lines[:1] + ["# checked by hand, 2026", "# note: not json {"] + lines[1:]) + "\n")
    back = export.tables_from_csv(edited)
    assert back["metadata"]["note"] == "not json {" and back["metadata"]["schema"] == aero.tables.SCHEMA
    np.testing.assert_array_equal(back["static_CN"], tables.static["CN"])


def test_tables_csv_reader_refuses_another_schema(tmp_path, tables):
    path = tmp_path / "tables.csv"
    export.tables_to_csv(tables, path)
    text = path.read_text().replace("# schema_version: 1", "# schema_version: 99")
    path.write_text(text)
    with pytest.raises(ValueError, match="version 99; this code reads"):
        export.tables_from_csv(path)


def test_tables_csv_reader_refuses_a_foreign_file(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="name \\[unit\\]"):
        export.tables_from_csv(path)


def test_tables_mat_round_trip_with_scipy_loadmat(tmp_path, tables):
    path = tmp_path / "tables.mat"
    export.tables_to_mat(tables, path)
    d = scipy.io.loadmat(path)
    np.testing.assert_array_equal(d["sigma_rad"].reshape(-1), tables.sigma)
    np.testing.assert_array_equal(d["psi_rad"].reshape(-1), tables.psi)
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            assert d[f"{t}_{k}"].shape == (tables.sigma.size, tables.psi.size)
            np.testing.assert_array_equal(d[f"{t}_{k}"], tables.term(t)[k])
    assert str(d["schema"][0]) == aero.tables.SCHEMA
    assert json.loads(str(d["units"][0]))["sigma_rad"] == "rad"
    header = json.loads(str(d["header_json"][0]))
    assert header["wing"] == tables.wing
    back = export.tables_from_mat(path)
    assert back.moment_reference == tables.moment_reference and back.wing == tables.wing
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            np.testing.assert_array_equal(back.term(t)[k], tables.term(t)[k])


def test_tables_mat_reader_refuses_a_foreign_file(tmp_path):
    path = tmp_path / "other.mat"
    scipy.io.savemat(path, {"x": np.ones(3)})
    with pytest.raises(ValueError, match="not a tables file"):
        export.tables_from_mat(path)


def test_trajectory_mat_round_trip_matches_the_csv_columns(tmp_path, tables):
    aircraft = fs.default_aircraft()
    rig = fs.free_to_roll(aircraft, np.radians(25.0), 15.0)
    tr = fs.simulate(
        rig,
        fs.TableAero(tables, aircraft),
        rig.initial_state(np.radians(3)),
        0.1,
        options=fs.IntegrationOptions(dt=0.01),
    )
    path = tmp_path / "run.mat"
    export.trajectory_to_mat(tr, path)
    d = scipy.io.loadmat(path)
    np.testing.assert_array_equal(d["phi_r"].reshape(-1), tr.state("phi_r"))
    np.testing.assert_array_equal(d["CN_wing"].reshape(-1), tr.wing_coefficients["CN"])
    assert d["units"]["psi_dot"][0, 0][0] == "rate b/2U"
    back = export.trajectory_from_mat(path)
    cols = tr.columns()
    assert back["columns"] == [h for h, _ in cols]
    for h, v in cols:
        np.testing.assert_array_equal(back["data"][h], np.asarray(v, dtype=float))
    assert back["mode"] == tr.mode and back["status"] == tr.status and back["event"] == tr.event
    assert back["chord_m"] == tr.chord and back["reference_speed_m_s"] == tr.reference_speed
    assert back["info"]["method"] == tr.info["method"]
