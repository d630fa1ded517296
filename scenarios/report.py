"""A self-contained HTML validation report of a ``scenarios.paper`` run.

``python -m scenarios.paper --report`` calls :func:`write_report` after ``summary.json`` is
written; ``python -m scenarios.report OUT`` (re)writes the report of an existing output
folder.  The page, ``OUT/report.html``, needs nothing else: every figure that
``summary.json`` lists is embedded as a base64 ``data:`` URI, and there are no external
style sheets, scripts or fonts.  It holds

1. the code version (``summary.json``'s, and the git commit of the working tree when it
   can be found) and when the page was written;
2. the error tables of every validation case: RMS and maximum absolute difference between
   the model and the direct VLM histories, and the spread (peak to peak) of the direct
   history, per coefficient, in the window after the start-up transient (chords travelled);
3. the settings: the grid (deg), separation, the wing, the solver options, the
   characteristic motions and the wall times;
4. the figures, in the order ``summary.json`` lists them, each captioned with its file name.

Each number of the error tables is shown with 4 significant digits; its exact value (as in
``summary.json``) is in the cell's ``data-value`` attribute.
"""

from __future__ import annotations

import argparse
import base64
import datetime
import html
import json
import os
import subprocess
import sys
from pathlib import Path

#: The coefficients of the error tables, in column order (the paper's first).
COEFFICIENT_ORDER = ("CN", "Cm", "Cl", "CX", "CY", "Cn")
METRICS = (
    ("rms", "RMS error"),
    ("max_abs", "maximum absolute error"),
    ("spread", "spread of the direct history (peak to peak)"),
)
_MIME = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}

_STYLE = """
body { font-family: sans-serif; max-width: 70em; margin: 1em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: right; }
th { background: #eee; } td.name, th.name { text-align: left; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #555; } pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; }
"""


def git_commit(folder=None) -> str | None:
    """The git commit (``git describe --always --dirty``) of the code, or None outside a checkout."""
    folder = folder or os.path.dirname(os.path.abspath(__file__))
    try:
        r = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=12"],
            check=False,
            cwd=folder,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() or None if r.returncode == 0 else None


def _e(x) -> str:
    return html.escape(str(x))


def _number_cell(v) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return f"<td>{_e(v)}</td>"
    return f'<td data-value="{f!r}">{f:.4g}</td>'


def _error_tables(cases) -> str:
    if not cases:
        return "<p>No validation cases.</p>"
    present = set().union(*(c.get("rms", {}).keys() for c in cases))
    coefficients = [k for k in COEFFICIENT_ORDER if k in present] + sorted(present - set(COEFFICIENT_ORDER))
    parts = ['<table><tr><th class="name">case</th><th class="name">motion</th><th>window [chords]</th></tr>']
    for c in cases:
        w = c.get("window_chords", ["", ""])
        parts.append(
            f'<tr><td class="name">{_e(c["case"])}</td><td class="name">{_e(c.get("title", ""))}</td>'
            f"<td>{float(w[0]):.4g} to {float(w[1]):.4g}</td></tr>"
        )
    parts.append("</table>")
    for key, title in METRICS:
        parts.append(
            f'<h3 id="{key}">{_e(title)}</h3><table><tr><th class="name">case</th>'
            + "".join(f"<th>{_e(k)}</th>" for k in coefficients)
            + "</tr>"
        )
        for c in cases:
            values = c.get(key, {})
            parts.append(
                f'<tr><td class="name">{_e(c["case"])}</td>'
                + "".join(_number_cell(values.get(k, "")) for k in coefficients)
                + "</tr>"
            )
        parts.append("</table>")
    return "\n".join(parts)


def _value_html(v) -> str:
    if isinstance(v, dict | list):
        return f"<pre>{_e(json.dumps(v, indent=1, default=str))}</pre>"
    return _e(v)


def _settings(summary) -> str:
    keys = ("grid_deg", "separation", "wing", "solver_options", "characteristic_motions", "wall_time_s", "tables_file")
    rows = [
        f'<tr><th class="name">{_e(k)}</th><td class="name">{_value_html(summary[k])}</td></tr>'
        for k in keys
        if k in summary
    ]
    rows += [
        f'<tr><th class="name">{_e(k)}</th><td class="name">{_value_html(v)}</td></tr>'
        for k, v in summary.items()
        if k not in keys + ("cases", "figures", "code_version", "unsettled")
    ]
    return "<table>" + "\n".join(rows) + "</table>"


def _unsettled(points) -> str:
    if points is None:
        return "<p>Not recorded in this summary.</p>"
    if not points:
        return "<p>None: every steady and coning run of the tables passed the steady-state test.</p>"
    rows = "".join(
        f"<tr><td>{_e(p['motion'])}</td><td>{p['sigma_deg']:g}</td><td>{p['psi_deg']:g}</td>"
        f"<td>{p['travel_chords']:g}</td></tr>"
        for p in points
    )
    return (
        "<p>These runs stopped at their longest travel without passing the steady-state test; their "
        "terms use the mean of the last chords.</p><table><tr><th>motion</th><th>sigma, deg</th>"
        f"<th>psi, deg</th><th>travel, chords</th></tr>{rows}</table>"
    )


def _figure(folder: Path, name: str) -> str:
    path = folder / name
    mime = _MIME.get(path.suffix.lower())
    if mime is None:
        raise ValueError(f"figure {name!r}: cannot embed a {path.suffix!r} file (known: {sorted(_MIME)})")
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return (
        f'<figure id="{_e(name)}"><img alt="{_e(name)}" src="data:{mime};base64,{data}">'
        f"<figcaption>{_e(name)}</figcaption></figure>"
    )


def render(summary: dict, folder) -> str:
    """The report's HTML for ``summary`` (as in ``summary.json``) with figures read from ``folder``.

    Raises FileNotFoundError naming every figure ``summary`` lists that ``folder`` lacks.
    """
    folder = Path(folder)
    figures = list(summary.get("figures", []))
    missing = [f for f in figures if not (folder / f).is_file()]
    if missing:
        raise FileNotFoundError(f"{folder}: figures listed in summary.json are missing: {missing}")
    commit = git_commit()
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    version = f"hialpha {summary.get('code_version', 'unknown')}" + (f", git {commit}" if commit else "")
    grid = summary.get("grid_deg", {})
    body = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>hialpha: validation of the Tobak-Schiff model against the VLM</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>Validation of the Tobak&ndash;Schiff model (Eq. 1) against the unsteady VLM</h1>",
        (
            f'<p>Code version: <b id="code-version">{_e(version)}</b>. Written {_e(stamp)}. '
            f"Grid: sigma {_e(grid.get('sigma', '?'))} deg x psi {_e(grid.get('psi', '?'))} deg, "
            f"{'separated' if summary.get('separation') else 'attached'} flow.</p>"
        ),
        (
            "<p>Errors are model minus direct VLM history, over the window after the start-up transient; "
            "coefficients as in docs/conventions.md section 5 (moments about the moment reference point). "
            "Exact values are in each cell's <code>data-value</code> and in summary.json.</p>"
        ),
        (
            '<p>Contents: <a href="#errors">errors</a>, <a href="#unsettled">unsettled points</a>, '
            '<a href="#settings">settings</a>, '
            '<a href="#figures">figures</a>.</p>'
        ),
        '<h2 id="errors">Errors per case and coefficient</h2>',
        _error_tables(summary.get("cases", [])),
        '<h2 id="unsettled">Table points that did not settle</h2>',
        _unsettled(summary.get("unsettled")),
        '<h2 id="settings">Settings</h2>',
        _settings(summary),
        '<h2 id="figures">Figures</h2>',
        *(_figure(folder, f) for f in figures),
        "</body></html>",
    ]
    return "\n".join(body) + "\n"


def write_report(out, summary: dict | None = None) -> Path:
    """Write ``out/report.html`` from ``out/summary.json`` (or ``summary``) and the figures in ``out``.

    Returns the path of the page.
    """
    out = Path(out)
    if summary is None:
        with open(out / "summary.json") as fh:
            summary = json.load(fh)
    path = out / "report.html"
    text = render(summary, out)
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m scenarios.report", description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=Path, help="output folder of python -m scenarios.paper (with summary.json)")
    args = p.parse_args(argv)
    try:
        path = write_report(args.out)
    except (OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"report written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
