"""aero.validation and the scenarios built on it: the model against direct VLM runs.

Reduced settings: attached flow on a 3-row (12-panel) lattice, where the VLM is linear in the
motion and validated (tests/test_vlm_reference.py), so Eq. (1) should hold up to the frequency
dependence of the rate terms (O(k^2); the CN pitch damping barely moves between k = 0.1 and 0.2,
docs/tables.md) and the spline interpolation between 5 deg grid points. The last test runs the
paper's own case (separated flow, 30 panels)."""

import json

import numpy as np
import pytest

import aero
import vlm
from scenarios import breakdown, paper

WING = vlm.delta_wing(rows=3)


@pytest.fixture(scope="module")
def model():
    tables = aero.build_tables(
        WING,
        np.radians([20.0, 25.0, 30.0]),
        np.radians([0.0, 5.0, 10.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )
    return aero.TobakSchiffModel(tables)


def test_paper_cases_follow_the_paper():
    """Katz & Schiff, Figs. 9-14: sigma0 = 25 deg; psi0 = 5 deg (Figs. 9, 10, 13, 14) or 0 (11,
    12); 3 deg pitch amplitude; coning only in Figs. 11-14; rates up to 0.15 (b/2U)."""
    cases = aero.paper_cases(WING)
    assert [c.name for c in cases] == [f"fig{i:02d}" for i in range(9, 15)]
    b2u = WING.span / 2.0
    for c in cases:
        m = c.motion
        assert m.sigma0 == pytest.approx(np.radians(25.0)) and m.sigma1 == pytest.approx(np.radians(3.0))
        coning = c.name in ("fig11", "fig12", "fig13", "fig14")
        assert (m.omega3 > 0) == coning
        assert m.psi0 == pytest.approx(0.0 if c.name in ("fig11", "fig12") else np.radians(5.0))
        rates = np.array([m.omega1 * m.sigma1, m.omega2 * m.psi1, abs(m.omega3)]) * b2u
        assert rates.max() <= 0.15 + 1e-12
        assert np.degrees(m.psi0 + m.psi1) <= 10.0 + 1e-9  # inside the paper's psi grid
    assert cases[1].motion.omega1 == pytest.approx(2 * cases[0].motion.omega1)  # set B twice as fast


@pytest.mark.parametrize("name", ["fig09", "fig11", "fig13"])
def test_model_reproduces_direct_runs_of_slow_motions(model, name):
    """The model's RMS error after the transient, relative to the RMS of the direct history's
    oscillating part, stays below 8 % (CN), 12 % (Cm) and 20 % (Cl) for the slow frequency set
    (a margin over what this lattice gives); and the rate terms matter: the static term alone
    misses the coning and oscillation response by much more."""
    case = next(c for c in aero.paper_cases(WING, travel=14.0, transient=5.0) if c.name == name)
    comp = aero.compare(model, WING, case, separation=False)
    rel = breakdown.relative_errors(comp)
    assert rel["CN"] < 0.08 and rel["Cm"] < 0.12 and rel["Cl"] < 0.2, rel

    class StaticOnly:
        tables = model.tables

        def evaluate(self, sigma, psi, sigma_dot, psi_dot, phi_dot):
            z = np.zeros_like(np.asarray(sigma_dot))
            return model.evaluate(sigma, psi, z, z, z)

    static = aero.validation.comparison_from_run(
        StaticOnly(), case, vlm.simulate(WING, case.motion, travel=case.travel, separation=False)
    )
    worst = max(("CN", "Cm", "Cl"), key=lambda k: static.rms[k] / max(comp.rms[k], 1e-12))
    assert static.rms[worst] > 3.0 * comp.rms[worst]


def test_executor_gives_the_same_comparison(model):
    cases = aero.paper_cases(WING, travel=6.0, transient=2.0)[:2]
    serial = aero.compare_cases(model, WING, cases, separation=False, progress=False)
    pooled = aero.compare_cases(model, WING, cases, executor=aero.SerialExecutor(), separation=False, progress=False)
    for a, b in zip(serial, pooled):
        for k in vlm.COEFFICIENTS:
            np.testing.assert_array_equal(a.direct[k], b.direct[k])
            np.testing.assert_array_equal(a.model[k], b.model[k])


def test_tables_for_another_wing_are_refused(model):
    with pytest.raises(ValueError, match="another wing"):
        aero.compare(model, vlm.delta_wing(rows=4), aero.paper_cases(WING)[0], separation=False)


def test_paper_scenario_end_to_end(tmp_path):
    """python -m scenarios.paper on a reduced case writes every figure it lists and a summary
    whose errors are small in attached flow (here with --precision mixed, recorded in the
    summary's solver options; the report test runs the default double path)."""
    rc = paper.main(
        [
            "--attached",
            "--rows",
            "3",
            "--sigma-deg",
            "20",
            "30",
            "--psi-deg",
            "0",
            "10",
            "--travel",
            "8",
            "--transient",
            "3",
            "--no-cache",
            "--out",
            str(tmp_path),
            "--workers",
            "1",
            "--no-progress",
            "--precision",
            "mixed",
        ]
    )
    assert rc == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["solver_options"]["precision"] == "mixed"
    assert summary["unsettled"] == []  # attached runs settle
    assert [c["case"] for c in summary["cases"]] == [f"fig{i:02d}" for i in range(9, 15)]
    for name in summary["figures"]:
        assert (tmp_path / name).stat().st_size > 1000
    assert {"fig05_fourier.png", "fig06_Cl_terms.png", "fig07_CN_terms.png", "fig08_Cm_terms.png"} <= set(
        summary["figures"]
    )
    aero.Tables.load(tmp_path / "tables.npz").check_wing(WING)
    for c in summary["cases"]:
        assert c["rms"]["CN"] < 0.01


def test_paper_scenario_draws_the_sheets_of_a_separated_run(tmp_path):
    """With separation the scenario adds the leading-edge sheets of a steady run (crossflow
    cuts and the spanwise loading beside attached flow) to its figures and the report."""
    names = paper._sheet_task(tmp_path, vlm.delta_wing(rows=3), vlm.SolverOptions(), travel=2.0)
    assert names == ["sheet_crossflow.png", "spanwise_loading.png"]
    for name in names:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scenario_figures_leave_the_matplotlib_backend_alone(tmp_path, monkeypatch):
    """The scenarios draw on figures with their own Agg canvas: a notebook's or an
    application's backend stays as it was (no matplotlib.use in importable code)."""
    import matplotlib

    from scenarios import figures

    calls = []
    monkeypatch.setattr(matplotlib, "use", lambda *a, **k: calls.append(a))
    before = matplotlib.get_backend()
    t = np.linspace(0.0, 1.0, 20)
    figures.fourier_figure(tmp_path / "f.png", t, np.sin(t), np.sin(t), "a test")
    assert calls == [] and matplotlib.get_backend() == before
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"


def test_unsettled_table_points_are_listed():
    """Every point whose steady or coning run missed the steady-state test, with its grid
    position and travel (summary.json's "unsettled", the report's table)."""
    tables = aero.build_tables(
        vlm.delta_wing(rows=3),
        np.radians([20.0, 30.0]),
        np.radians([0.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )
    assert paper.unsettled_points(tables) == []
    tables.diagnostics["steady/met"][1, 0] = False
    tables.diagnostics["steady/travel"][1, 0] = 30.0
    assert paper.unsettled_points(tables) == [
        {"motion": "steady", "sigma_deg": pytest.approx(30.0), "psi_deg": 0.0, "travel_chords": 30.0}
    ]


def test_paper_scenario_bad_input_exit_code(tmp_path, capsys):
    rc = paper.main(
        ["--attached", "--rows", "3", "--sigma-deg", "30", "20", "--no-cache", "--out", str(tmp_path), "--no-progress"]
    )
    assert rc == 2
    assert "strictly increasing" in capsys.readouterr().err
    rc = paper.main(
        ["--attached", "--rows", "3", "--shed-core", "1.5", "--no-cache", "--out", str(tmp_path), "--no-progress"]
    )
    assert rc == 2
    assert "shed_core" in capsys.readouterr().err
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    for out in (blocker, blocker / "below"):  # a file, and a folder that cannot be made
        rc = paper.main(["--attached", "--rows", "3", "--out", str(out), "--no-progress"])
        assert rc == 2
        assert f"--out {out}" in capsys.readouterr().err


def test_breakdown_scenario_end_to_end(tmp_path, monkeypatch):
    """The map's figure has a panel for each coefficient its headline reports (CN, Cm, Cl)."""
    from scenarios import figures

    drawn = []
    subplots = figures.subplots

    def spy(*args, **kwargs):
        fig, axes = subplots(*args, **kwargs)
        drawn.append(fig)
        return fig, axes

    monkeypatch.setattr(figures, "subplots", spy)
    rc = breakdown.main(
        [
            "--attached",
            "--rows",
            "3",
            "--sigma-deg",
            "15",
            "25",
            "35",
            "--psi-deg",
            "0",
            "10",
            "--frequencies",
            "0.1",
            "0.4",
            "--amplitudes-deg",
            "2",
            "6",
            "--min-travel",
            "8",
            "--cycles",
            "1",
            "--transient",
            "3",
            "--no-cache",
            "--out",
            str(tmp_path),
            "--workers",
            "1",
            "--no-progress",
        ]
    )
    assert rc == 0
    summary = json.loads((tmp_path / "breakdown.json").read_text())
    assert len(summary["points"]) == 4 and (tmp_path / "breakdown.png").stat().st_size > 1000
    titles = [ax.get_title() for ax in drawn[-1].axes if ax.get_title()]
    for k in summary["first_frequency_over_threshold"]:
        assert any(t.startswith(f"{k} ") for t in titles), (k, titles)
    rel = {(p["reduced_frequency"], p["amplitude_deg"]): p["relative_rms"]["Cm"] for p in summary["points"]}
    assert rel[(0.4, 2.0)] > rel[(0.1, 2.0)]  # the quasi-steady model degrades with frequency


@pytest.mark.slow
def test_separated_model_reproduces_the_papers_complex_motions():
    """The paper's validation itself, at its own resolution (30 panels, U dt = c/5, the default
    step; leading-edge separation): after the 5-chord start-up transient the model follows the
    direct runs of the slow set of Figs. 9, 11 and 13 to an RMS CN error below 0.04 and Cm below
    0.008 (against CN of 2-3 in these motions and spreads of about 0.5 in CN and 0.04 in Cm; the
    validation's figures are in docs/results.md), as Katz & Schiff found ("reasonable agreement"
    once the initial transient is excluded)."""
    wing = vlm.delta_wing(rows=vlm.PAPER_ROWS)
    tables = aero.build_tables(
        wing, np.radians([20.0, 25.0, 30.0]), np.radians([0.0, 5.0, 10.0]), workers=2, progress=False
    )
    model = aero.TobakSchiffModel(tables)
    cases = [c for c in aero.paper_cases(wing) if c.name in ("fig09", "fig11", "fig13")]
    for comp in aero.compare_cases(model, wing, cases, progress=False):
        assert comp.rms["CN"] < 0.04 and comp.rms["Cm"] < 0.008, (comp.case.name, comp.rms)
