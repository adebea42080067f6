"""The architecture page's diagram (``docs/layout.svg``), drawn from the source tree: the three
packages side by side, each with its subpackages and modules, the one-way import arrows
(vehicle_sim -> flightplan <- gcs) and what each needs installed. ``update_readme.py`` writes
it and ``--check`` fails when the tree has moved on.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import escape

ROOT = Path(__file__).resolve().parent.parent

PACKAGES = (
    ("vehicle_sim", "the simulated vehicle", "[sim] extra: numba, filterpy, scipy",
     "[sweep] extra: dask, pyarrow"),
    ("flightplan", "the flight-plan library", "numpy, pymap3d, geographiclib,",
     "pymavlink constants; no sockets"),
    ("gcs", "the ground station", "pymavlink, textual, matplotlib,",
     "pyulog; [web] extra: textual-serve"),
)
BOX_W, GAP, LINE_H, TOP, PAD = 300, 80, 17, 70, 12
FONT = "font-family:monospace;font-size:13px"


def entries(package: str) -> list[str]:
    """A package's subpackages (``name/``) then its modules, each sorted by name."""
    here = ROOT / package
    subs = sorted(p.name + "/" for p in here.iterdir()
                  if p.is_dir() and (p / "__init__.py").is_file())
    mods = sorted(p.name for p in here.glob("*.py") if p.name != "__init__.py")
    return subs + mods


def layout_svg() -> str:
    """The diagram as an SVG document (deterministic: same tree, same bytes)."""
    columns = [entries(name) for name, *_ in PACKAGES]
    rows = max(len(c) for c in columns) + 3
    box_h = rows * LINE_H + 2 * PAD
    width = 3 * BOX_W + 2 * GAP + 20
    height = TOP + box_h + 20
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" role="img" aria-label="package layout">',
           f'<rect width="{width}" height="{height}" fill="#ffffff"/>',
           '<defs><marker id="arrow" markerWidth="10" markerHeight="8" refX="9" refY="4" '
           'orient="auto"><path d="M0,0 L10,4 L0,8 z" fill="#444"/></marker></defs>']
    for i, ((name, role, dep1, dep2), items) in enumerate(zip(PACKAGES, columns, strict=True)):
        x = 10 + i * (BOX_W + GAP)
        out.append(f'<text x="{x + BOX_W / 2}" y="30" text-anchor="middle" '
                   f'style="{FONT};font-weight:bold">{escape(name)}/</text>')
        out.append(f'<text x="{x + BOX_W / 2}" y="50" text-anchor="middle" '
                   f'style="{FONT}" fill="#555">{escape(role)}</text>')
        out.append(f'<rect x="{x}" y="{TOP}" width="{BOX_W}" height="{box_h}" rx="6" '
                   'fill="#f4f6fa" stroke="#445"/>')
        for j, item in enumerate(items):
            weight = ";font-weight:bold" if item.endswith("/") else ""
            out.append(f'<text x="{x + PAD}" y="{TOP + PAD + (j + 1) * LINE_H}" '
                       f'style="{FONT}{weight}">{escape(item)}</text>')
        for k, dep in enumerate((dep1, dep2)):
            y = TOP + box_h - PAD - (1 - k) * LINE_H
            out.append(f'<text x="{x + PAD}" y="{y}" style="{FONT}" fill="#a33">'
                       f'{escape(dep)}</text>')
    mid = TOP + 40
    left_end, right_start = 10 + BOX_W, 10 + 2 * (BOX_W + GAP)
    for x1, x2 in ((left_end + 4, left_end + GAP - 4), (right_start - 4, right_start - GAP + 4)):
        out.append(f'<line x1="{x1}" y1="{mid}" x2="{x2}" y2="{mid}" stroke="#444" '
                   'stroke-width="2" marker-end="url(#arrow)"/>')
        out.append(f'<text x="{(x1 + x2) / 2}" y="{mid - 8}" text-anchor="middle" '
                   f'style="{FONT}">imports</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"
