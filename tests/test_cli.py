"""Command line (vlm.cli, python -m vlm): small, fast cases only (rows 3, 1.5 chords)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vlm
from vlm import cli

SMALL = ["--rows", "3", "--travel", "1.5"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
ROOT = Path(__file__).resolve().parents[1]


def run_main(args, capsys):
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def run_json(args, capsys):
    code, out, err = run_main([*args, "--json"], capsys)
    assert code == 0, err
    return json.loads(out)


def test_module_json_subprocess():
    """python -m vlm --json prints JSON with the six coefficients and the run's description."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run(
        [sys.executable, "-m", "vlm", *SMALL, "--attached", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data["coefficients"]) == set(vlm.COEFFICIENTS)
    assert all(np.isfinite(v) for v in data["coefficients"].values())
    for key in ("settings", "wing", "travel", "steady", "wall_time_s"):
        assert key in data
    assert data["wing"]["planform"] == "delta" and data["wing"]["rows"] == 3
    assert data["settings"]["separation"] is False
    assert data["settings"]["sigma_deg"] == 25.0
    assert data["travel"] >= 1.5 - 1e-12
    assert data["steady"] is None  # fixed travel: no steady-state test
    assert data["coefficients"]["CN"] > 0.1  # lift at 25 deg


def test_module_usage_error_subprocess():
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run(
        [sys.executable, "-m", "vlm", "--rows", "0"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env=env,
    )
    assert proc.returncode == 2
    assert "--rows" in proc.stderr


def test_aero_build_runs_as_a_module_without_a_runpy_warning():
    """`python -m aero.build` is executed once: the package does not import it before runpy
    runs it as __main__ (which warns "found in sys.modules ... unpredictable behaviour")."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run(
        [sys.executable, "-W", "error::RuntimeWarning", "-m", "aero.build", "--help"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    assert "found in sys.modules" not in proc.stderr and "usage: python -m aero.build" in proc.stdout


def test_steady_attached_symmetric(capsys):
    data = run_json([*SMALL, "--attached", "--psi-deg", "0"], capsys)
    c = data["coefficients"]
    for key in ("CY", "Cl", "Cn"):
        assert abs(c[key]) < 1e-9, (key, c[key])
    assert c["CN"] > 0.1 and c["Cm"] < 0.0  # delta wing: centre of pressure aft of mid-chord


def test_matches_library_run(capsys):
    """The CLI converts degrees and runs exactly what a direct simulate() call runs."""
    data = run_json([*SMALL, "--attached", "--sigma-deg", "20", "--psi-deg", "10"], capsys)
    wing = vlm.delta_wing(1.0, rows=3)
    ref = vlm.simulate(wing, vlm.Steady(np.radians(20), np.radians(10)), travel=1.5, separation=False).final()
    for key, value in ref.items():
        assert data["coefficients"][key] == pytest.approx(value, rel=1e-12, abs=1e-15)


def test_separated_caveat_reported(capsys):
    """A separated run's table carries the accuracy caveat; an attached one does not."""
    code, out, err = run_main([*SMALL, "--sigma-deg", "20"], capsys)
    assert code == 0, err
    assert "above the measured ones" in out  # the accuracy caveat of separated runs
    code, out, err = run_main([*SMALL, "--attached"], capsys)
    assert code == 0, err
    assert "above the measured ones" not in out


def test_table_output(capsys):
    code, out, err = run_main([*SMALL, "--attached"], capsys)
    assert code == 0, err
    for key in vlm.COEFFICIENTS:
        assert f"\n  {key} " in out
    assert "delta wing" in out and "attached" in out
    assert "off the planform" not in out and "over-predict" not in out  # separation-only lines


@pytest.mark.parametrize(
    "motion_args, derived",
    [
        (["--motion", "coning", "--rate", "0.1"], {"phi_dot_rad_s": 0.1 * 2 / 0.5}),
        (["--motion", "pitch", "--amplitude-deg", "5", "--kb", "0.15"], {"omega_rad_s": 0.6}),
        (["--motion", "roll", "--psi-deg", "10", "--amplitude-deg", "8"], {"omega_rad_s": 0.4}),
        (
            [
                "--motion",
                "combined",
                "--sigma1-deg",
                "4",
                "--kb1",
                "0.1",
                "--psi1-deg",
                "6",
                "--kb2",
                "0.05",
                "--rate",
                "0.05",
            ],
            {"omega1_rad_s": 0.4, "omega2_rad_s": 0.2, "omega3_rad_s": 0.05 * 2 / 0.5},
        ),
    ],
)
def test_motions_and_rate_conversion(capsys, motion_args, derived):
    """Dimensionless rates on the span, as in the paper: phi_dot = rate 2U/b and omega = k 2U/b
    (b = 0.5 m for AR 1)."""
    data = run_json([*SMALL, "--attached", *motion_args], capsys)
    for key, value in derived.items():
        assert data["settings"][key] == pytest.approx(value)
    assert all(np.isfinite(v) for v in data["coefficients"].values())


def test_rectangular_paper_preset_and_overrides(capsys):
    data = run_json(
        [
            "--planform",
            "rectangular",
            "--aspect-ratio",
            "2",
            "--columns",
            "4",
            "--preset",
            "paper",
            "--travel",
            "1.5",
            "--attached",
            "--wake-length",
            "2",
            "--core",
            "0.3",
            "--shed-core",
            "0.5",
        ],
        capsys,
    )
    assert data["wing"]["planform"] == "rectangular"
    assert data["wing"]["rows"] == 5 and data["wing"]["columns"] == 4  # paper preset: 5 rows
    opts = data["settings"]["solver_options"]
    assert opts["time_step"] == pytest.approx(0.2)
    assert opts["wake_length"] == 2.0 and opts["core"] == 0.3 and opts["scheme"]["shed_core"] == 0.5
    assert abs(data["coefficients"]["Cl"]) < 1e-9


def test_steady_state_run_stops(capsys):
    data = run_json(["--rows", "3", "--attached", "--wake-length", "1.5"], capsys)
    assert data["steady"] is True
    assert data["travel"] < 30.0


def test_plot_and_wake_files(tmp_path, capsys):
    plot, wake = tmp_path / "histories.png", tmp_path / "wake.png"
    code, out, err = run_main([*SMALL, "--motion", "coning", "--plot", plot, "--wake", wake, "--progress"], capsys)
    assert code == 0, err
    for path in (plot, wake):
        data = path.read_bytes()
        assert len(data) > 10_000 and data.startswith(PNG_MAGIC)
        assert str(path) in out


@pytest.mark.parametrize(("option", "what"), [("--crossflow", "crossflow picture"), ("--loading", "spanwise loading")])
def test_separated_flow_pictures(tmp_path, capsys, option, what):
    path = tmp_path / "picture.png"
    code, out, err = run_main([*SMALL, "--sigma-deg", "20", option, path], capsys)
    assert code == 0, err
    assert path.stat().st_size > 10_000 and path.read_bytes().startswith(PNG_MAGIC)
    assert f"{what} written to {path}" in out


def test_wake_attached_rectangular(tmp_path, capsys):
    wake = tmp_path / "rect_wake.png"
    code, _, err = run_main(
        ["--planform", "rectangular", "--rows", "2", "--columns", "4", "--travel", "1.5", "--attached", "--wake", wake],
        capsys,
    )
    assert code == 0, err
    assert wake.stat().st_size > 10_000 and wake.read_bytes().startswith(PNG_MAGIC)


def test_plotting_functions_return_path(tmp_path):
    wing = vlm.delta_wing(1.0, rows=3)
    res = vlm.simulate(wing, vlm.Steady(np.radians(25)), travel=1.0, snapshots=[1.0])
    from vlm import plotting

    p = plotting.plot_histories(res, tmp_path / "h.png")
    w = plotting.plot_wake(res.snapshots[-1], wing, tmp_path / "w.png")
    assert p == tmp_path / "h.png" and p.stat().st_size > 0
    assert w == tmp_path / "w.png" and w.stat().st_size > 0


@pytest.mark.parametrize(
    "args, name",
    [
        (["--rows", "0"], "--rows"),
        (["--rows", "three"], "--rows"),
        (["--sigma-deg", "95"], "--sigma-deg"),
        (["--psi-deg", "200"], "--psi-deg"),
        (["--motion", "pitch"], "--travel"),
        (["--motion", "roll", "--travel", "-1"], "--travel"),
        (["--aspect-ratio", "0"], "--aspect-ratio"),
        (["--columns", "5"], "--columns"),
        (["--amplitude-deg", "5"], "--amplitude-deg"),
        (["--motion", "pitch", "--travel", "1", "--sigma-deg", "60", "--amplitude-deg", "40"], "--amplitude-deg"),
        (["--motion", "pitch", "--travel", "1", "--kb", "0"], "--kb"),
        (["--motion", "combined", "--travel", "1", "--sigma1-deg", "5"], "--kb1"),
        (
            ["--motion", "pitch", "--travel", "1", "--reduced-frequency", "0.2"],
            "give --kb = --reduced-frequency x b / c",
        ),
        (["--motion", "combined", "--travel", "1", "--k2", "0.2"], "--kb2 0.1"),
        (["--time-step", "0"], "--time-step"),
        (["--core", "-1"], "--core"),
        (["--shed-core", "1.5"], "--shed-core"),
        (["--shed-core", "0"], "--shed-core"),
        (["--planform", "square"], "--planform"),
        (["--plot", "/no/such/dir/h.png"], "--plot"),
    ],
)
def test_bad_input_exits_2(capsys, args, name):
    code, out, err = run_main(args, capsys)
    assert code == 2
    assert name in err
    assert out == ""


def test_help_exits_0(capsys):
    code, out, _ = run_main(["--help"], capsys)
    assert code == 0
    for option in ("--planform", "--sigma-deg", "--rate", "--kb", "--travel", "--wake", "--preset"):
        assert option in out


def test_library_value_error_exit_2(monkeypatch, capsys):
    def bad(*args, **kwargs):
        raise ValueError("travel must be a positive number of chords,\n got -1")

    monkeypatch.setattr(cli, "simulate", bad)
    code, out, err = run_main(SMALL, capsys)
    assert code == 2 and out == ""
    assert err.strip() == "hialpha-vlm: error: travel must be a positive number of chords, got -1"


def test_divergence_exit_3(monkeypatch, capsys):
    def diverge(*args, **kwargs):
        raise vlm.VLMDivergenceError(7, "wake node speed", "max |u| = 12 U > 10 U")

    monkeypatch.setattr(cli, "simulate", diverge)
    code, out, err = run_main(SMALL, capsys)
    assert code == 3 and out == ""
    assert "VLM diverged at step 7: wake node speed" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("keep_bytes", [None, 0])
def test_wake_of_steady_state_run(tmp_path, monkeypatch, capsys, keep_bytes):
    """A run to steady state pictures its last step (kept wakes, or a replay when memory is short)."""
    if keep_bytes is not None:
        monkeypatch.setattr(cli, "_WAKE_KEEP_BYTES", keep_bytes)
    calls = []
    real = cli.simulate

    def spy(*args, **kwargs):
        calls.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(cli, "simulate", spy)
    shown = []
    monkeypatch.setattr(cli.plotting, "plot_wake", lambda snap, *a, **k: shown.append(snap) or Path(a[1]))
    data = run_json(["--rows", "3", "--attached", "--wake-length", "1.5", "--wake", tmp_path / "w.png"], capsys)
    assert data["steady"] is True
    assert len(calls) == (1 if keep_bytes is None else 2)
    assert shown[0].step == data["steps"]
    assert shown[0].travel == pytest.approx(data["travel"])


@pytest.mark.parametrize(
    ("module", "factory"),
    [
        ("vlm.cli", "build_parser"),
        ("aero.build", "_parser"),
        ("flightsim.cli", "_parser"),
        ("scenarios.paper", "_parser"),
        ("scenarios.breakdown", "_parser"),
        ("scenarios.convergence", "_parser"),
        ("scenarios.stability", "_parser"),
        ("scenarios.wing_rock", "_parser"),
        ("scenarios.sweep", "_parser"),
    ],
)
def test_every_command_line_documents_every_option_and_can_run_quietly(module, factory):
    """Each option of each command line (subcommands included) has a help text, and each
    command that runs VLM work can switch its progress bars off (or has them off by default)."""
    import argparse
    import importlib

    def walk(parser, where):
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        for sub in subs:
            for name, child in sub.choices.items():
                walk(child, f"{where} {name}")
        for a in parser._actions:
            if not isinstance(a, (argparse._SubParsersAction, argparse._HelpAction)):
                assert a.help, f"{where}: {a.option_strings or a.dest} has no help"
        if not subs:
            options = {o for a in parser._actions for o in a.option_strings}
            assert options & {"--no-progress", "--progress"}, f"{where}: no --no-progress"

    walk(getattr(importlib.import_module(module), factory)(), module)


def test_moment_reference_moves_the_moments_by_the_force_transfer(capsys):
    """--moment-reference h: the wing's moments about x / c = h aft of the apex.  A steady run
    does not depend on the point, so Cm(h) - Cm(0.5) = (h - 0.5) CN exactly (docs/conventions.md,
    the moment transfer) and the forces do not move; a point far off the wing is refused (exit 2)."""
    runs = {h: run_json([*SMALL, "--attached", "--moment-reference", h], capsys) for h in (0.5, 0.25)}
    base, moved = (runs[h]["coefficients"] for h in (0.5, 0.25))
    assert runs[0.25]["wing"]["moment_reference"] == 0.25
    assert moved["CN"] == pytest.approx(base["CN"], rel=1e-12)
    assert moved["Cm"] - base["Cm"] == pytest.approx((0.25 - 0.5) * base["CN"], abs=1e-9)
    code, _, err = run_main([*SMALL, "--moment-reference", "20"], capsys)
    assert code == 2 and "moment_reference" in err
