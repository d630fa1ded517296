"""The sources pass ruff's pyflakes and syntax checks (the selection in pyproject.toml: no
unused import or variable, no undefined name, no redefinition of an unused name) and are as
``ruff format`` writes them (run ``ruff format .`` before committing)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ["vlm", "aero", "flightsim", "scenarios", "tests", "benchmarks"]


def _ruff(*args):
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args, *SOURCES], capture_output=True, text=True, cwd=ROOT, timeout=120
    )


def test_sources_pass_ruff():
    proc = _ruff("check")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_sources_are_formatted():
    proc = _ruff("format", "--check")
    assert proc.returncode == 0, "run `ruff format .`:\n" + proc.stdout + proc.stderr
