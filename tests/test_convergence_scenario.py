"""scenarios.convergence on a reduced case: the file and figure it writes, and its references."""

import json

import numpy as np
import pytest

import vlm
from scenarios import convergence


def test_suction_analogy_reference():
    """Polhamus (NASA TN D-3767): CN = Kp sin a cos a + Kv sin^2 a; Kp 1.293 (lifting-surface
    lift slope of the AR 1 delta), Kv 3.137: 0.783 at 20 deg."""
    assert convergence.suction_analogy_cn(np.radians(20.0)) == pytest.approx(0.783, abs=1e-3)


def test_convergence_scenario_reduced(tmp_path):
    rc = convergence.main(
        [
            "--rows",
            "2",
            "3",
            "--sigma-deg",
            "20",
            "--travel",
            "5",
            "--window",
            "1",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert rc == 0
    summary = json.loads((tmp_path / "convergence.json").read_text())
    assert [p["rows"] for p in summary["runs"]] == [2, 3]
    assert (tmp_path / "convergence.png").stat().st_size > 1000
    cn2, cn3 = (p["CN"] for p in summary["runs"])
    ex = summary["extrapolation"]["20"]
    assert ex["first_order_CN"] == pytest.approx(cn3 + (cn3 - cn2) / 0.5)
    q = np.sqrt(1.5)
    assert ex["half_order_CN"] == pytest.approx((q * cn3 - cn2) / (q - 1.0))
    assert all(p["CN_attached"] < p["CN"] for p in summary["runs"])
    assert convergence.main(["--rows", "3", "2", "--out", str(tmp_path), "--no-progress"]) == 2
    assert convergence.main(["--small-incidence-deg", "-1", "--out", str(tmp_path), "--no-progress"]) == 2


def test_convergence_scenario_first_order_excess(tmp_path):
    """The small-incidence runs: (CN_sep - CN_att) / sin a at 0.5 deg, recomputed here from two
    direct runs (docs/method.md, "At small incidence the excess is first order in the
    incidence"); asserted: the scenario's number equals the direct one and is positive (it
    should vanish with the lattice: tests/test_vlm_reference.py)."""
    rc = convergence.main(
        ["--rows", "5", "--sigma-deg", "20", "--travel", "8", "--window", "2", "--out", str(tmp_path), "--no-progress"]
    )
    assert rc == 0
    (run,) = json.loads((tmp_path / "convergence.json").read_text())["runs"]
    w, motion = vlm.delta_wing(rows=5), vlm.Steady(np.radians(0.5))
    sep, att = (vlm.simulate(w, motion, separation=s, max_travel=8).final()["CN"] for s in (True, False))
    assert run["first_order_excess"] == pytest.approx((sep - att) / np.sin(np.radians(0.5)))
    assert run["first_order_excess"] > 0.0


def test_convergence_scenario_with_a_fixed_core(tmp_path):
    """--core-radius holds the core radius fixed on every lattice, with the step the smaller of
    the row chord and twice the radius; --shed-core sets the core of newly shed vorticity and
    --bound-core the core with which the wing acts on free nodes."""
    rc = convergence.main(
        [
            "--rows",
            "2",
            "5",
            "--sigma-deg",
            "20",
            "--travel",
            "3",
            "--window",
            "1",
            "--core-radius",
            "0.075",
            "--shed-core",
            "0.5",
            "--bound-core",
            "0.25",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert rc == 0
    runs = json.loads((tmp_path / "convergence.json").read_text())["runs"]
    assert [p["time_step"] for p in runs] == pytest.approx([0.15, 0.15])
    assert [p["core_radius"] for p in runs] == pytest.approx([0.075, 0.075])
    assert [p["shed_core_radius"] for p in runs] == pytest.approx([0.0375, 0.0375])
    assert [p["bound_core_radius"] for p in runs] == pytest.approx([0.01875, 0.01875])
    assert convergence.main(["--core-radius", "1.5", "--out", str(tmp_path), "--no-progress"]) == 2
    assert convergence.main(["--shed-core", "0", "--out", str(tmp_path), "--no-progress"]) == 2
    assert convergence.main(["--bound-core", "1.5", "--out", str(tmp_path), "--no-progress"]) == 2


def test_richardson_recovers_the_order_and_limit_of_a_power_law():
    """f(h) = f0 + C h^p sampled on 5 / 10 / 20 rows: the observed order is p and the
    extrapolation with it is f0; order 1/2 is exact for p = 1/2."""
    for p_true in (0.5, 1.0, 2.0):
        pts = [{"rows": n, "CN": 0.8 + 1.3 * (1.0 / n) ** p_true} for n in (5, 10, 20)]
        ex = convergence.richardson(pts)
        assert ex["observed_order"] == pytest.approx(p_true)
        assert ex["observed_order_CN"] == pytest.approx(0.8)
        if p_true == 0.5:
            assert ex["half_order_CN"] == pytest.approx(0.8)
    assert convergence.richardson(pts[:1]) == {}


def test_the_figure_draws_only_extrapolations_the_data_support():
    """A sequence that falls by nearly the same step on each refinement (5 / 10 / 20 rows:
    1.00, 0.80, 0.61) has an observed order near 0 whose extrapolation lies far below the
    data: it stays in the summary but is not drawn; a power-law sequence's is drawn."""
    wild = convergence.richardson([{"rows": n, "CN": c} for n, c in ((5, 1.0), (10, 0.8), (20, 0.61))])
    assert wild["observed_order"] < 0.5 and wild["observed_order_CN"] < -1.0
    assert set(convergence.plotted_extrapolations(wild)) == {"first_order_CN"}
    tame = convergence.richardson([{"rows": n, "CN": 0.8 + 1.3 / n} for n in (5, 10, 20)])
    assert convergence.plotted_extrapolations(tame)["observed_order_CN"] == pytest.approx(0.8)
