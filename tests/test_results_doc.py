"""The generated results table (``python -m scenarios.results``, docs/results.md)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import vlm
from scenarios import results

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.filterwarnings("ignore:.*steady runs stopped at max_travel:RuntimeWarning")  # 3 rows: a limit cycle
def test_results_table_reports_each_lattice_and_judges_the_targets(tmp_path):
    """A reduced table (3, 4 and the default rows, one incidence, 4 chords, two sensitivity
    settings): one row per lattice in the attached and separated sections, the attached slope
    rising toward lifting-surface theory with the lattice (it approaches from below), and a
    verdict for every target that the JSON's own numbers support."""
    out = tmp_path / "results.md"
    argv = [
        "--out",
        str(out),
        "--rows",
        "3",
        "4",
        str(vlm.DEFAULT_ROWS),
        "--sigma-deg",
        "20",
        "--sensitivity-sigma-deg",
        "20",
        "--travel",
        "4",
        "--window",
        "1",
        "--paper-summary",
        "none",
        "--breakdown-summary",
        "none",
        "--stability-summary",
        "none",
        "--wing-rock-folder",
        "none",
        "--rate-rows",
        "3",
        "--derivative-rows",
        "3",
        "5",
        "--cache-dir",
        str(tmp_path / "runs"),
        "--no-progress",
        "--workers",
        "1",
    ]
    reduced = {
        "SENSITIVITY": results.SENSITIVITY[:2],  # the core at 0.5 and 1.5 times its default
        "DERIVATIVE_SEPARATED": {
            "sigma_deg": 20.0,
            "rows": 3,
            "table_sigma_deg": (15.0, 20.0, 25.0),
            "table_psi_deg": (0.0, 5.0),
        },
        "DERIVATIVE_STEP_CASES": ((3, False, 20.0),),
        "DERIVATIVE_STEPS": ((0.5, 0.005), (1.0, 0.01)),
        "SPIN_SIGMA_DEG": (20.0,),
        "MOTION_LATTICES": ((False, 3),),
        "MOTION_VARIANTS": (("coning rate 0.1", {"coning_rates": (0.1,)}, {}),),
    }
    original = {k: getattr(results, k) for k in reduced}
    for k, v in reduced.items():
        setattr(results, k, v)
    try:
        assert results.main(argv) == 0
    finally:
        for k, v in original.items():
            setattr(results, k, v)
    text, data = out.read_text(), json.loads((tmp_path / "results.json").read_text())
    assert text.startswith("# Measured results")
    assert "`python -m scenarios.results --rows 3 4 10 --sigma-deg 20" in text and "--paper-summary none" in text
    slopes = [p["CL_alpha"] for p in data["attached"]]
    assert slopes == sorted(slopes) and slopes[-1] < results.CL_ALPHA_THEORY
    assert [p["rows"] for p in data["separated"]] == [3, 4, vlm.DEFAULT_ROWS]
    for p in data["separated"]:
        assert f"| 20 | {p['rows']} | {p['CN']:.3f} |" in text
    default = data["separated"][-1]
    gap = default["CN"] / data["references"]["suction_analogy_CN"]["20"] - 1
    verdict = "met" if abs(gap) <= results.TARGETS["CN within analogy"] else "**not met**"
    assert re.search(rf"CN within 12% of the analogy \(the goal\): {re.escape(verdict)}", text)
    changes = [p["CN"] / default["CN"] - 1 for p in data["sensitivity"]]
    assert changes[0] < 0 < changes[1]  # the separated loads rise with the core (docs/method.md)
    assert ("**not met**" in text.split("## Sensitivity")[1].split("## Momentum")[0]) == (
        max(map(abs, changes)) >= 0.05
    )
    (rates,) = data["rate_terms"]
    assert f"| 3 | {rates['Cl_psi_dot']:+.3f} | {rates['Cm_sigma_dot']:+.3f} |" in text
    for p in data["momentum"]:  # -rho dI/dt, the whole wake free: the same sign and size as the loads
        assert 0.7 < p["CN_impulse"] / p["CN"] < 1.5
    att = data["derivatives"]["attached"]  # both rise toward their theories from below with the lattice
    assert att[0]["CL_alpha"] < att[1]["CL_alpha"] < results.CL_ALPHA_THEORY
    assert results.CL_P_SLENDER < att[1]["Cl_p"] < att[0]["Cl_p"] < 0
    routes = data["derivatives"]["separated"]  # the static columns of the two routes agree
    assert routes["tables"]["CL_alpha"] == pytest.approx(routes["VLM"]["CL_alpha"], rel=0.05)
    assert routes["tables"]["x_np"] == pytest.approx(routes["VLM"]["x_np"], abs=0.02)
    assert "## Stability derivatives" in text and f"| {att[1]['CL_alpha']:.4f} |" in text
    steps = data["derivatives"]["steps"]  # attached: the step's error is second order, far below the values
    assert [p["angle_step_deg"] for p in steps] == [0.5, 1.0]
    assert steps[1]["CL_alpha"] == pytest.approx(steps[0]["CL_alpha"], rel=2e-3)
    assert f"| 3 rows, attached, 20 deg | 0.5, 0.005 | {steps[0]['CL_alpha']:.5g} |" in text
    (x_np,) = [p["x_np"] for p in data["derivatives"]["neutral_points"] if p["sigma_deg"] == 20.0]
    assert x_np == pytest.approx(routes["tables"]["x_np"], abs=1e-12)  # the same tables, the same point
    # a coning rate leaves the oscillation runs (the same cache entries) and their terms as
    # they are, and moves the coning slope by its curvature: a little, not nothing
    base, coning = data["motion_parameters"]
    assert base["variant"] == "default" and coning["variant"] == "coning rate 0.1"
    for key in ("CN_sigma_dot", "Cm_sigma_dot", "Cl_psi_dot", "Cn_psi_dot"):
        assert coning[key] == base[key], key
    for key in ("CN_phi_dot", "Cl_phi_dot"):
        assert 0.0 < abs(coning[key] / base[key] - 1) < 0.1, key
    assert "## Characteristic-motion parameters" in text and "| coning rate 0.1 | +0 % | +0 % |" in text
    # the 3-row tables' centre of pressure lies ahead of the default aircraft's centre of mass:
    # no trim, and the document quotes why
    (spin,) = data["spins"]["points"]
    spins = text.split("## Flight: steady spins and turns")[1].split("## ")[0]
    for kind in ("spin", "turn"):
        assert not spin[kind]["success"] and f"| 20 | {kind} | none |" in spins
        assert spin[kind]["message"].removeprefix("spin trim failed: ") in spins


def test_spin_section_reports_a_steady_turn(attached_flight_tables):
    """The spin section's row of a real steady turn (the default aircraft ballasted for 0.60 c on
    attached 3-row tables, where it trims): the turn's own numbers, which obey the helix,
    Omega R = V cos gamma."""
    import flightsim as fs
    from flightsim.records import mode_record, trim_variables_record
    from scenarios.results_markdown import _spin_section

    tables = attached_flight_tables
    aircraft = fs.default_aircraft(cg=0.60)
    system = fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft))
    turn = fs.trim_spin(system, sigma=np.radians(25.0), coning_rate=0.5)
    assert turn.success, turn.message
    v = trim_variables_record(turn)
    assert v["spin_rate_rad_s"] == pytest.approx(0.5) and v["phi_deg"] == pytest.approx(
        np.degrees(turn.variables["phi"])
    )
    assert v["radius_m"] * v["spin_rate_rad_s"] == pytest.approx(
        v["speed_m_s"] * np.cos(np.radians(v["gamma_deg"])), rel=1e-6
    )
    modes = [mode_record(m) for m in fs.linearize(system, turn).modes]
    record = {"success": True, "message": turn.message, "residual": turn.residual, "variables": v, "modes": modes}
    summary = {
        "aircraft": aircraft.name,
        "cg_x_over_c": aircraft.cg,
        "rows": 3,
        "turn_rate_rad_s": 0.5,
        "points": [{"sigma_deg": 25.0, "spin": record, "turn": record}],
    }
    text = "\n".join(_spin_section(summary))
    worst = max(modes, key=lambda m: m["eigenvalue_real_1_s"])
    assert (
        f"| 25 | turn | {v['speed_m_s']:.2f} | 0.500 | {v['radius_m']:.1f} | {v['descent_rate_m_s']:.2f} "
        f"| {v['phi_deg']:+.1f} |"
    ) in text
    assert f"{worst['name']}, {worst['eigenvalue_real_1_s']:+.2f}" in text
    assert "no equilibrium" not in text


def test_bad_arguments_exit_2_before_any_run(tmp_path, capsys):
    out = str(tmp_path / "r.md")
    assert results.main(["--out", out, "--rows", "10", "5"]) == 2
    assert "--rows must be increasing" in capsys.readouterr().err
    assert results.main(["--out", out, "--rows", "5", "20"]) == 2
    assert "default lattice" in capsys.readouterr().err
    assert results.main(["--out", out, "--paper-summary", str(tmp_path / "missing.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert results.main(["--out", out, "--wing-rock-folder", str(tmp_path)]) == 2
    assert "no wing_rock.json for ar1-76deg" in capsys.readouterr().err


def test_command_line_reproduces_the_options_off_their_defaults():
    """The command a document names: a flag without a value, a list by its items, an empty
    list by the option alone; the output, workers and cache are not part of it."""
    args = results._parser().parse_args(
        ["--no-motion-study", "--rows", "5", "10", "--sensitivity-sigma-deg", "--workers", "1", "--out", "x.md"]
    )
    assert results._command(args) == (
        "python -m scenarios.results --rows 5 10 --sensitivity-sigma-deg --no-motion-study"
    )


def test_committed_results_table_is_the_generated_one_with_the_default_command():
    """docs/results.md is written by the generator with its default settings (its header
    names the command), and every section the documents link to is there."""
    text = (ROOT / "docs" / "results.md").read_text()
    first = text.splitlines()[2]
    assert first.startswith("Generated by `python -m scenarios.results` (code version")
    for section in (
        "## Attached flow",
        "## Separated steady loads",
        "## Sensitivity to the numerical lengths",
        "## Rate terms against the lattice",
        "## Momentum check",
        "## The paper's validation",
        "## Where the model breaks down",
        "## Flight: trim and modes of the default aircraft",
        "## Flight: steady spins and turns",
        "## Wing rock",
        "## Stability derivatives",
        "## Characteristic-motion parameters",
    ):
        assert section in text
    assert f"| 20 | {vlm.DEFAULT_ROWS} |" in text
