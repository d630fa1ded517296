"""The stability scenario (scenarios.stability) and the trim command line (flightsim.cli).

Checks that can fail: the scenario writes its CSV, JSON and figures, reports a failed trim
(sigma outside the tables) with its message and no modes, and the modes it lists at one sigma
are those of flightsim.linearize there (same eigenvalues); ``python -m flightsim trim`` prints
the equilibrium and the modes, its ``--json`` parses and agrees with linearize; bad input exits
2 with a message; an impossible trim (the free-to-pitch rig of the default aircraft has no
equilibrium; sigma outside the tables) exits 1 with the trim's message. The wing-rock onset on
the free-to-roll rig (issue 5): where the linear roll oscillation crosses into instability as
sigma varies agrees with where the nonlinear simulation starts to grow (on tables edited to have
a crossing: the attached ones have none); the sting's roll psi0 only offsets the rig angle.
Attached-flow tables of the 3-row lattice on sigma 15..35 deg (built once)."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import aero
import flightsim as fs
from flightsim import cli
from scenarios import stability

ROOT = Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def tables_file(tmp_path_factory, attached_flight_tables):
    tables = attached_flight_tables
    path = tmp_path_factory.mktemp("tables") / "tables.npz"
    tables.save(path)
    return path


@pytest.fixture(scope="module")
def scenario(tables_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("stability")
    code = stability.main(
        ["--tables", str(tables_file), "--out", str(out), "--no-progress", "--sigma-deg", "12", "20", "25", "30"]
    )
    return code, out


def _sorted(values):
    return sorted((complex(v) for v in values), key=lambda z: (z.real, z.imag))


def _eigs(modes):
    return _sorted(complex(m["eigenvalue_real_1_s"], m["eigenvalue_imag_1_s"]) for m in modes)


def _linearize(tables_file, rig, sigma_deg):
    tables = aero.Tables.load(tables_file)
    _, trim, lin = cli.trim_and_linearize(fs.default_aircraft(), tables, rig, sigma_deg)
    assert trim.success, trim.message
    return lin


def test_scenario_writes_files(scenario):
    code, out = scenario
    assert code == 0
    for name in (
        "stability.csv",
        "stability.json",
        "stability_eigenvalues.png",
        "stability_modes.png",
        "stability_onset.png",
    ):
        assert (out / name).is_file(), name
    for name in ("stability_eigenvalues.png", "stability_modes.png", "stability_onset.png"):
        assert (out / name).read_bytes()[:8] == PNG_MAGIC
    with open(out / "stability.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert "sigma [deg]" in rows[0] and "natural frequency [rad/s]" in rows[0]
    assert {r["config"] for r in rows} == {"glide", "rig"}
    assert {float(r["sigma [deg]"]) for r in rows} == {20.0, 25.0, 30.0}  # the failed 12 deg has no row
    assert not any(r["mode"].startswith(("neutral", "quaternion")) for r in rows)
    for r in rows:
        assert all(math.isfinite(float(r[k])) for k in ("eigenvalue real [1/s]", "natural frequency [rad/s]"))


def test_scenario_reports_failures(scenario):
    _, out = scenario
    summary = json.loads((out / "stability.json").read_text())
    fails = summary["failures"]
    assert {(f["config"], f["sigma_deg"]) for f in fails} == {("glide", 12.0), ("rig", 12.0)}
    assert all("outside the tables' range" in f["message"] for f in fails)
    for p in summary["points"]:
        assert ("modes" in p) == p["success"]


@pytest.mark.parametrize("config, rig", [("glide", "free-flight"), ("rig", "free-to-roll")])
def test_scenario_modes_match_linearize(scenario, tables_file, config, rig):
    _, out = scenario
    summary = json.loads((out / "stability.json").read_text())
    (point,) = [p for p in summary["points"] if p["config"] == config and p["sigma_deg"] == 25.0]
    lin = _linearize(tables_file, rig, 25.0)
    expected = _sorted(m.eigenvalue for m in lin.modes if cli.is_flight_mode(m))
    got = _eigs(point["modes"])
    assert len(got) == len(expected)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    with open(out / "stability.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["config"] == config and float(r["sigma [deg]"]) == 25.0]
    csv_eigs = _sorted(complex(float(r["eigenvalue real [1/s]"]), float(r["eigenvalue imag [1/s]"])) for r in rows)
    np.testing.assert_allclose(csv_eigs, expected, rtol=1e-8, atol=1e-8)


def test_scenario_checks_each_rig_oscillation_nonlinearly(scenario):
    """The attached tables damp the rig's roll at every sigma (Re lambda -4.3 .. -4.1 1/s over
    15..35 deg): no onset, and each nonlinear release from 0.5 deg decays at the linear rate
    (tolerance 1e-3 1/s, for the cubic terms of Cl(psi) at 0.5 deg and the envelope fit over 8
    periods)."""
    _, out = scenario
    summary = json.loads((out / "stability.json").read_text())
    level = summary["wings_level_rig"]
    assert level["sigma_deg"] == [20.0, 25.0, 30.0]
    np.testing.assert_allclose(level["nonlinear_growth_rate_1_s"], level["linear_growth_rate_1_s"], atol=1e-3)
    assert all(g < -3.0 for g in level["linear_growth_rate_1_s"])
    assert level["linear_onset_sigma_deg"] == [] and level["nonlinear_onset_sigma_deg"] == []
    with open(out / "stability.csv") as fh:
        rows = [r for r in csv.DictReader(fh) if r["mode"] == "roll oscillation"]
    assert rows and all(float(r["nonlinear growth rate [1/s]"]) < 0 for r in rows)


def _edited_roll_damping(tables):
    """The tables with d(Cl)/d(psi_dot b/2U) raised linearly in sigma by 0.15 over 15..35 deg:
    the roll damping of the free-to-roll rig then changes sign near 23 deg."""
    import dataclasses

    psi_dot = {k: v.copy() for k, v in tables.psi_dot.items()}
    psi_dot["Cl"] = psi_dot["Cl"] + 0.15 * (tables.sigma[:, None] - math.radians(15.0)) / math.radians(20.0)
    return dataclasses.replace(tables, psi_dot=psi_dot)


def test_wing_rock_onset_linear_agrees_with_nonlinear(tables_file):
    """Where the linear roll oscillation of the free-to-roll rig (wings level, 15 m/s) crosses into
    instability as sigma varies, the nonlinear simulation released 0.5 deg off the equilibrium
    starts to grow (issue 5).  Tables edited to have a crossing (:func:`_edited_roll_damping`).
    Both onsets by Brent's method to 1e-6 deg; tolerance 0.01 deg, what an envelope growth rate
    error of ~2e-3 1/s costs at the slope d(Re lambda)/d sigma = 0.53 1/s per deg.  The
    scenario's own estimate, interpolated on a 1 deg grid, lies within 0.01 deg of both (Re
    lambda is nearly linear in sigma here)."""
    from scipy.optimize import brentq

    tables = _edited_roll_damping(aero.Tables.load(tables_file))
    aircraft = fs.default_aircraft()
    block = fs.TableAero(tables, aircraft)

    def rig_at(sigma_deg):
        system = fs.FlightSystem(fs.free_to_roll(aircraft, math.radians(sigma_deg), 15.0), block)
        trim = fs.trim_rig(system, 0.0)
        assert trim.success, trim.message
        return system, trim, fs.linearize(system, trim).mode("roll oscillation")

    def linear(sigma_deg):
        return rig_at(sigma_deg)[2].eigenvalue.real

    def nonlinear(sigma_deg):
        return stability.nonlinear_growth_rate(*rig_at(sigma_deg))["growth_rate_1_s"]

    assert linear(16.0) < 0 < linear(34.0) and nonlinear(16.0) < 0 < nonlinear(34.0)
    s_lin = brentq(linear, 16.0, 34.0, xtol=1e-6)
    s_non = brentq(nonlinear, 16.0, 34.0, xtol=1e-6)
    assert s_non == pytest.approx(s_lin, abs=0.01)
    points = stability.trim_points(aircraft, tables, [float(s) for s in range(20, 27)])
    level = stability.wings_level_onset(points)
    assert len(level["linear_onset_sigma_deg"]) == 1 and len(level["nonlinear_onset_sigma_deg"]) == 1
    assert level["linear_onset_sigma_deg"][0] == pytest.approx(s_lin, abs=0.01)
    assert level["nonlinear_onset_sigma_deg"][0] == pytest.approx(s_non, abs=0.01)


def test_sting_roll_only_offsets_the_rig_angle(tables_file):
    """On the free-to-roll rig psi = psi0 + phi_r: a sting rolled 5 deg has the same modes,
    with the equilibrium at phi_r = -5 deg."""
    tables = aero.Tables.load(tables_file)
    aircraft = fs.default_aircraft()
    points = {
        psi0: [
            p
            for p in stability.trim_points(aircraft, tables, [25.0], psi0_deg=psi0, onset=None)
            if p["config"] == "rig"
        ]
        for psi0 in (0.0, 5.0)
    }
    (p0,), (p5,) = points[0.0], points[5.0]
    assert p5["variables"]["phi_r_deg"] == pytest.approx(p0["variables"]["phi_r_deg"] - 5.0, abs=1e-6)
    assert p5["psi_deg"] == pytest.approx(p0["psi_deg"], abs=1e-6)
    np.testing.assert_allclose(_eigs(p5["modes"]), _eigs(p0["modes"]), rtol=1e-8)


def test_onset_sigma_interpolates_sign_changes():
    assert stability.onset_sigma_deg([20.0, 21.0, 22.0], [-1.0, 1.0, 3.0]) == [20.5]
    assert stability.onset_sigma_deg([20.0, 21.0, 22.0], [-1.0, None, 3.0]) == []
    assert stability.onset_sigma_deg([20.0, 21.0], [-2.0, -1.0]) == []


def test_scenario_bad_input(tables_file, tmp_path, capsys):
    assert stability.main(["--tables", str(tables_file), "--out", str(tmp_path), "--speed", "-1"]) == 2
    assert "--speed" in capsys.readouterr().err
    assert stability.main(["--tables", str(tables_file), "--out", str(tmp_path), "--cg", "1.5"]) == 2
    assert "--cg" in capsys.readouterr().err
    assert stability.main(["--tables", str(tmp_path / "missing.npz"), "--out", str(tmp_path)]) == 2
    assert "does not exist" in capsys.readouterr().err


def run_cli(args, capsys):
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_prints_modes(tables_file, capsys):
    code, out, err = run_cli(
        [
            "trim",
            "--tables",
            tables_file,
            "--sigma-deg",
            25,
            "--aircraft",
            ROOT / "examples/aircraft/paper_delta_model.toml",
        ],
        capsys,
    )
    assert code == 0, err
    for text in (
        "success: True",
        "residual",
        "speed",
        "m/s",
        "delta_e",
        "deg",
        "short period",
        "phugoid",
        "Dutch roll",
        "omega_n [rad/s]",
        "t_half [s]",
    ):
        assert text in out, text


def test_cli_trims_at_25_deg_without_arguments(tables_file, capsys):
    """`python -m flightsim trim` needs no argument: sigma defaults to 25 deg, the middle of the
    paper's range, and the default aircraft trims there (here on the test's own tables)."""
    code, out, err = run_cli(["trim", "--tables", tables_file, "--json"], capsys)
    assert code == 0, err
    rep = json.loads(out)
    assert rep["success"] and rep["residual"] < 1e-9
    assert rep == json.loads(run_cli(["trim", "--tables", tables_file, "--json", "--sigma-deg", 25], capsys)[1])


def test_cli_json(tables_file, capsys):
    for rig, name in (("free-flight", "phugoid"), ("free-to-roll", "roll oscillation")):
        code, out, err = run_cli(["trim", "--tables", tables_file, "--sigma-deg", 25, "--rig", rig, "--json"], capsys)
        assert code == 0, err
        rep = json.loads(out)
        assert rep["success"] and rep["residual"] < 1e-9
        assert name in [m["name"] for m in rep["modes"]]
        lin = _linearize(tables_file, rig, 25.0)
        np.testing.assert_allclose(_eigs(rep["modes"]), _sorted(m.eigenvalue for m in lin.modes), rtol=1e-9, atol=1e-9)
    assert rep["variables"]["phi_r_deg"] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize(
    "args, text",
    [
        (["trim", "--sigma-deg", "nan"], "--sigma-deg"),
        (["trim", "--sigma-deg", 25, "--aircraft", "/nonexistent/aircraft.toml"], "cannot read aircraft file"),
        (["trim", "--sigma-deg", 25, "--rig", "sideways"], "invalid choice"),
        (["trim", "--sigma-deg", 25, "--rig", "free-to-roll", "--speed", 0], "--speed"),
        (["trim", "--sigma-deg", 25, "--cg", 2], "--cg"),
    ],
)
def test_cli_bad_input(tables_file, capsys, args, text):
    code, _, err = run_cli([*args, "--tables", tables_file], capsys)
    assert code == 2
    assert text in err


def test_cli_cg_moves_the_trim(tables_file, capsys):
    """--cg 0.62 (aft of the default 0.57 c, still ahead of the attached tables' centre of
    pressure near 0.64 c) needs less nose-down elevon: delta_e rises toward 0."""
    deltas = {}
    for extra in ([], ["--cg", 0.62]):
        code, out, err = run_cli(["trim", "--tables", tables_file, "--sigma-deg", 25, "--json", *extra], capsys)
        assert code == 0, err
        deltas[bool(extra)] = json.loads(out)["variables"]["delta_e_deg"]
    assert deltas[False] < deltas[True] < 0


def test_cli_bad_tables_file(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_text("not a tables file")
    code, _, err = run_cli(["trim", "--sigma-deg", 25, "--tables", bad], capsys)
    assert code == 2 and "not a tables file" in err


@pytest.mark.parametrize(
    "args, text",
    [
        (["--rig", "free-to-pitch", "--sigma-deg", 25], "rig trim failed: no equilibrium found"),
        (["--sigma-deg", 40], "outside the tables' range"),
    ],
)
def test_cli_impossible_trim(tables_file, capsys, args, text):
    code, out, err = run_cli(["trim", "--tables", tables_file, *args], capsys)
    assert code == 1
    assert text in out and text in err
    code, out, _ = run_cli(["trim", "--tables", tables_file, *args, "--json"], capsys)
    assert code == 1
    rep = json.loads(out)
    assert rep["success"] is False and text in rep["message"] and "modes" not in rep


def test_python_m_flightsim(tables_file):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "flightsim",
            "trim",
            "--tables",
            str(tables_file),
            "--sigma-deg",
            "20",
            "--rig",
            "free-to-roll",
            "--json",
        ],
        check=False,
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["modes"][0]["name"] == "roll oscillation"
