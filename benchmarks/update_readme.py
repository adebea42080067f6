"""Copy the benchmark figures of ``benchmarks/RESULTS.md`` into README.md and the docs pages,
and write the pages' generated parts.

A page (README.md, ``docs/**/*.md``) marks where each section goes with
``<!-- results:NAME begin -->`` / ``<!-- results:NAME end -->`` (see ``results_md.py``);
everything between the markers is replaced by the section RESULTS.md holds. Some sections are
not measured but generated from the code: ``tui-keys`` (the terminal ground station's key
table, from its bindings: ``gcs.tui.keys``) and ``cli-reference`` (every command and flag of
``gcs`` and ``vehicle-sim``, from their argparse parsers: ``cli_reference.py``); and one file,
``docs/layout.svg`` (the architecture diagram, from the source tree: ``layout_diagram.py``).
``--check`` changes nothing and exits 1 if a page or file is out of date (for CI).

    .venv/bin/python benchmarks/update_readme.py [--check]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from results_md import RESULTS_MD, read_sections, replace_section

ROOT = Path(__file__).resolve().parent.parent
README_MD = ROOT / "README.md"
DOCS = ROOT / "docs"
LAYOUT_SVG = DOCS / "layout.svg"


def generated_sections() -> dict[str, str]:
    """Sections made from the code rather than measured: the TUI's key table, the CLI
    reference."""
    from cli_reference import cli_reference_markdown

    from gcs.tui.keys import key_table_markdown
    return {"tui-keys": key_table_markdown(), "cli-reference": cli_reference_markdown()}


def generated_files() -> dict[Path, str]:
    """Whole files made from the code: the architecture diagram."""
    from layout_diagram import layout_svg
    return {LAYOUT_SVG: layout_svg()}


def pages() -> list[Path]:
    """Every markdown page that may hold marked sections."""
    return [README_MD, *sorted(DOCS.rglob("*.md"))]


def updated_page(text: str, have: dict[str, str], name: str = "README.md") -> str:
    """``text`` with every marked section replaced by ``have``'s; ValueError if a section the
    page marks is in neither RESULTS.md nor the generated ones."""
    for section in read_sections(text):
        if section not in have:
            raise ValueError(f"section {section!r}: {name} marks it but {RESULTS_MD.name} has "
                             "no such section (run its benchmark)")
        text = replace_section(text, section, have[section])
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if a page or generated file is out of date")
    args = ap.parse_args(argv)
    try:
        have = {**read_sections(RESULTS_MD.read_text()), **generated_sections()}
        wanted = {}
        for page in pages():
            old = page.read_text()
            wanted[page] = (old, updated_page(old, have, str(page.relative_to(ROOT))))
        for path, new in generated_files().items():
            wanted[path] = (path.read_text() if path.exists() else None, new)
    except (OSError, ValueError) as exc:
        print(f"update_readme: error: {exc}", file=sys.stderr)
        return 2
    stale = [path for path, (old, new) in wanted.items() if old != new]
    names = ", ".join(str(p.relative_to(ROOT)) for p in stale)
    if args.check:
        if stale:
            print(f"{names}: generated or benchmark sections differ from the code or "
                  "benchmarks/RESULTS.md; run benchmarks/update_readme.py", file=sys.stderr)
            return 1
        return 0
    for path in stale:
        path.write_text(wanted[path][1])
    print(f"updated: {names}" if stale else "README.md and docs/: already up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
