"""Copy the benchmark figures of ``benchmarks/RESULTS.md`` into README.md.

README.md marks where each section goes with ``<!-- results:NAME begin -->`` /
``<!-- results:NAME end -->`` (see ``results_md.py``); everything between the markers is replaced
by the section RESULTS.md holds. The section ``tui-keys`` is not measured but generated: the
terminal ground station's key table, from its bindings (``gcs.tui.keys``). ``--check`` changes
nothing and exits 1 if the README is out of date (for CI).

    .venv/bin/python benchmarks/update_readme.py [--check]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from results_md import RESULTS_MD, read_sections, replace_section

README_MD = Path(__file__).resolve().parent.parent / "README.md"


def generated_sections() -> dict[str, str]:
    """Sections made from the code rather than measured: the TUI's key table."""
    from gcs.tui.keys import key_table_markdown
    return {"tui-keys": key_table_markdown()}


def updated_readme(readme: str, results: str) -> str:
    """``readme`` with every marked section replaced by RESULTS.md's; ValueError if a section
    the README marks is missing from RESULTS.md."""
    have = {**read_sections(results), **generated_sections()}
    for name in read_sections(readme):
        if name not in have:
            raise ValueError(f"section {name!r}: README.md marks it but {RESULTS_MD.name} has "
                             "no such section (run its benchmark)")
        readme = replace_section(readme, name, have[name])
    return readme


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if README.md is out of date")
    args = ap.parse_args(argv)
    try:
        readme = README_MD.read_text()
        new = updated_readme(readme, RESULTS_MD.read_text())
    except (OSError, ValueError) as exc:
        print(f"update_readme: error: {exc}", file=sys.stderr)
        return 2
    if args.check:
        if new != readme:
            print("README.md benchmark sections differ from benchmarks/RESULTS.md; run "
                  "benchmarks/update_readme.py", file=sys.stderr)
            return 1
        return 0
    if new != readme:
        README_MD.write_text(new)
        print("README.md: benchmark sections updated from benchmarks/RESULTS.md")
    else:
        print("README.md: benchmark sections already up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
