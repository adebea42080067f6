"""The benchmarks' figures file, ``benchmarks/RESULTS.md`` (committed).

Each benchmark writes its own section, between the markers ``<!-- results:NAME begin -->`` and
``<!-- results:NAME end -->``, and leaves the other sections alone; ``update_readme.py`` copies
the sections into the docs pages (``docs/benchmarks.md``) between the same markers, so that no
measured figure in the docs is typed by hand.
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

RESULTS_MD = Path(__file__).resolve().parent / "RESULTS.md"
SECTIONS = ("paper", "vehicle", "gcs", "tui", "reliability-links", "reliability-commands",
            "reliability-fuzz", "reliability-parsers", "reliability-signing",
            "reliability-failsafes", "sweep", "tune", "fleet", "mutation")
# (the order of the sections in the file)
HEADER = ("# Benchmark results\n\nWritten by the benchmarks (`make bench`); do not edit by "
          "hand. `benchmarks/update_readme.py` copies each section into the docs.\n")


def begin_marker(name: str) -> str:
    return f"<!-- results:{name} begin -->"


def end_marker(name: str) -> str:
    return f"<!-- results:{name} end -->"


def _section_re(name: str) -> re.Pattern:
    return re.compile(re.escape(begin_marker(name)) + r"\n(.*?)" + re.escape(end_marker(name)),
                      re.S)


def read_sections(text: str) -> dict[str, str]:
    """The body of every marked section in ``text`` (name -> markdown, ending in a newline)."""
    out = {}
    for name in re.findall(r"<!-- results:([\w-]+) begin -->", text):
        m = _section_re(name).search(text)
        if m is None:
            raise ValueError(f"section {name!r}: no end marker {end_marker(name)!r}")
        out[name] = m.group(1)
    return out


def replace_section(text: str, name: str, body: str) -> str:
    """``text`` with the section ``name`` set to ``body``; ValueError if it has no markers."""
    if not body.endswith("\n"):
        body += "\n"
    pattern = _section_re(name)
    if pattern.search(text) is None:
        raise ValueError(f"section {name!r}: markers {begin_marker(name)!r} / "
                         f"{end_marker(name)!r} not found")
    return pattern.sub(lambda _: f"{begin_marker(name)}\n{body}{end_marker(name)}", text,
                       count=1)


def write_section(name: str, body: str, path: Path = RESULTS_MD) -> Path:
    """Set section ``name`` of RESULTS.md to ``body`` (markdown), creating the file or the
    section as needed, with a line saying when and where it was measured."""
    if name not in SECTIONS:
        raise ValueError(f"section {name!r}: expected one of {', '.join(SECTIONS)}")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    stamp = (f"\n_Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} on "
             f"{os.cpu_count()} CPU(s), load average {load:.1f} when written._\n")
    body = body.rstrip("\n") + "\n" + stamp
    text = path.read_text() if path.exists() else HEADER
    for s in SECTIONS:                      # every section present, in order
        if begin_marker(s) not in text:
            text = text.rstrip("\n") + f"\n\n{begin_marker(s)}\n_(not measured yet)_\n" \
                                       f"{end_marker(s)}\n"
    text = replace_section(text, name, body)
    path.write_text(text)
    return path


def markdown_table(header: tuple[str, ...], rows: list[tuple]) -> str:
    """A GitHub markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def fmt(value) -> str:
    """A measured value for a table: numbers to 3 significant places, lists joined."""
    if isinstance(value, list | tuple):
        return ", ".join(fmt(v) for v in value)
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, int | float):
        if abs(value) < 1:
            return f"{value:.3g}"
        return f"{value:.2f}" if abs(value) < 100 else f"{value:.0f}"
    return str(value)
