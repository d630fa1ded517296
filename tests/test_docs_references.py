"""The documents' cross-references resolve: every ``docs/<name>.md, "<section>"`` cited in the
code, the tests and the documents names an existing section, and every relative markdown link
(with its ``#anchor``) points at an existing file and heading."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [
    p
    for d in ("vlm", "aero", "flightsim", "scenarios", "tests", "benchmarks", "docs")
    for p in (ROOT / d).rglob("*")
    if p.suffix in (".py", ".md")
] + [ROOT / "README.md"]
CITATION = re.compile(r"docs/(\w+)\.md[\"']?,\s*[\"']([^\"']+)[\"']")
LINK = re.compile(r"\]\(((?!https?:)[^)#\s]*)(?:#([^)\s]+))?\)")


def headings(path: Path) -> list[str]:
    return [line.lstrip("#").strip() for line in path.read_text().splitlines() if line.startswith("#")]


def anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.lower()).replace(" ", "-")


def test_every_cited_section_exists():
    missing = []
    for source in SOURCES:
        lines = source.read_text().splitlines()
        if source.suffix == ".py":  # citations may wrap across comment lines
            lines = [re.sub(r"^\s*#:?", "", line) for line in lines]
        text = " ".join(" ".join(lines).split())
        for name, section in CITATION.findall(text):
            doc = ROOT / "docs" / f"{name}.md"
            if not doc.exists() or not any(h.startswith(section) for h in headings(doc)):
                missing.append(f"{source.relative_to(ROOT)}: docs/{name}.md, {section!r}")
    assert not missing, "\n".join(missing)


def test_every_relative_markdown_link_resolves():
    broken = []
    for source in [p for p in SOURCES if p.suffix == ".md"]:
        for target, fragment in LINK.findall(source.read_text()):
            path = (source.parent / target).resolve() if target else source
            if not path.exists():
                broken.append(f"{source.relative_to(ROOT)}: {target}")
            elif fragment and path.suffix == ".md" and fragment not in {anchor(h) for h in headings(path)}:
                broken.append(f"{source.relative_to(ROOT)}: {target}#{fragment}")
    assert not broken, "\n".join(broken)
