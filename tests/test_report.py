"""scenarios.report: ``python -m scenarios.paper --report`` writes one self-contained HTML page.

A reduced paper run (attached flow, 3-row lattice, 2 x 2 grid, 8 chords) renders the report;
the test checks that every figure summary.json lists is embedded as a base64 PNG data URI
(and decodes to the file's bytes), that every error value of summary.json is in the page,
and that nothing outside the page is referenced.  About 10-15 s on two cores.
"""

from __future__ import annotations

import base64
import json
import re

import pytest

from scenarios import paper, report


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    code = paper.main(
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
            "--workers",
            "1",
            "--no-progress",
            "--report",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    return out


def test_report_embeds_every_figure_and_every_error_value(run_dir):
    page = (run_dir / "report.html").read_text(encoding="utf-8")
    with open(run_dir / "summary.json") as fh:
        summary = json.load(fh)
    assert summary["figures"]
    for name in summary["figures"]:
        m = re.search(
            rf'<figure id="{re.escape(name)}"><img alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page
        )
        assert m, f"figure {name} not embedded"
        assert base64.b64decode(m.group(1)) == (run_dir / name).read_bytes()
    for case in summary["cases"]:
        assert case["case"] in page
        for key, _ in report.METRICS:
            for k, v in case[key].items():
                assert f'data-value="{float(v)!r}">{float(v):.4g}</td>' in page, (case["case"], key, k)
    assert summary["code_version"] in page
    # self-contained: no external resources (links are in-page anchors only)
    assert not re.search(r'(src|href)="(?!data:|#)', page)


def test_report_shows_settings_and_refuses_missing_figures(run_dir, tmp_path):
    page = (run_dir / "report.html").read_text(encoding="utf-8")
    for key in ("grid_deg", "solver_options", "characteristic_motions", "wall_time_s", "wing"):
        assert f">{key}</th>" in page
    assert "attached" in page
    assert 'id="unsettled"' in page and "every steady and coning run of the tables passed" in page
    summary = json.loads((run_dir / "summary.json").read_text())
    points = [{"motion": "steady", "sigma_deg": 25.0, "psi_deg": 0.0, "travel_chords": 30.0}]
    page = report.render({**summary, "unsettled": points}, run_dir)
    assert "<td>steady</td><td>25</td><td>0</td><td>30</td>" in page
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(FileNotFoundError, match=re.escape(summary["figures"][0])):
        report.write_report(tmp_path)
    assert report.main([str(tmp_path)]) == 2
