"""The README's Python example, saved as a plain script (no ``if __name__ == "__main__":``
guard) and run with ``python script.py``, as a new user would."""

from __future__ import annotations

import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

from aero import build

ROOT = Path(__file__).resolve().parents[1]


def test_readme_example_runs_as_an_unguarded_script(tmp_path):
    """A spawn process pool would re-run an unguarded script in every worker (the workers then
    fail with BrokenProcessPool); the tables are built in-process instead, with a warning that
    says why and how to build in parallel.  About 15 s."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    assert blocks, "the README has a Python example"
    script = tmp_path / "example.py"
    script.write_text(blocks[0])
    done = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "has no 'if __name__ == \"__main__\":' block" in done.stderr
    assert "BrokenProcessPool" not in done.stderr


@pytest.mark.parametrize(
    ("source", "unguarded"),
    [
        ("import aero\naero.build_tables(...)\n", True),
        ("import aero\n\nif __name__ == '__main__':\n    aero.build_tables(...)\n", False),
        ('def main():\n    pass\n\n\nif "__main__" == __name__:\n    main()\n', False),
    ],
)
def test_unguarded_scripts_are_recognised(tmp_path, monkeypatch, source, unguarded):
    path = tmp_path / "script.py"
    path.write_text(source)
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace(__file__=str(path)))
    assert build.unguarded_main_script() == (str(path) if unguarded else None)
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace())  # interactive, notebook, python -c
    assert build.unguarded_main_script() is None


@pytest.mark.parametrize("package", ["vlm", "flightsim"])
def test_package_command_lines_build_tables_in_parallel(monkeypatch, package):
    """``python -m vlm`` / ``python -m flightsim`` run their ``__main__`` module, which a spawn
    pool's workers import again: it guards its command, so the tables build in parallel."""
    path = ROOT / package / "__main__.py"
    monkeypatch.setitem(sys.modules, "__main__", types.SimpleNamespace(__file__=str(path)))
    assert build.unguarded_main_script() is None
