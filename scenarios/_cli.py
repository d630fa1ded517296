"""What every scenario's command line shares: run, and map failures to exit codes."""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import vlm

#: Exit status of a scenario: 0 done, 2 bad input, 3 a VLM run diverged.
BAD_INPUT, DIVERGED = 2, 3


def run_or_exit_code(run, args):
    """``(run(args), 0)``, or ``(None, code)`` with the error on stderr."""
    try:
        return run(args), 0
    except vlm.VLMDivergenceError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return None, DIVERGED
    except (TypeError, ValueError) as exc:  # bad input
        print(f"error: {exc}", file=sys.stderr)
        return None, BAD_INPUT


def write_summary(path, summary: dict, **json_options) -> dict:
    """Write a scenario's summary as indented JSON at ``path``; returns the summary."""
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2, **json_options)
    return summary


def output_folder_problem(path) -> str | None:
    """Why ``path`` cannot take a scenario's output (created if missing), or None."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        return f"--out {path} is a file, not a folder"
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        return f"--out {path} cannot be written: {exc.strerror or exc}"
    return None


def scenario_main(parser, run, report, argv=None) -> int:
    """A scenario's command line: parse ``argv`` with ``parser()``, check that ``--out`` can be
    written (before any work), ``run(args)``, then ``report(summary, args)``; the exit status
    is 0, or that of :func:`run_or_exit_code`."""
    args = parser().parse_args(argv)
    problem = output_folder_problem(args.out) if getattr(args, "out", None) is not None else None
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return BAD_INPUT
    summary, code = run_or_exit_code(run, args)
    if code:
        return code
    report(summary, args)
    return 0
