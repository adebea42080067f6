"""Flight report: the plots a user would otherwise make by hand (``plots``), and
``summary.md`` (``summary_md``), written by ``write_report(log, summary, out_dir, plan)``.

Time axes are vehicle-clock seconds since the first arming (since the log's first sample if
it never armed).  A missing stream leaves its panel with a "no data" note instead of failing.
"""

from __future__ import annotations

from pathlib import Path

from .flightlog import FlightLog
from .metrics import MODES, Evaluation, PlannedPath, evaluate
from .plots import REPORT_PNGS, write_plots
from .summary_md import summary_markdown

__all__ = ["REPORT_PNGS", "write_report", "summary_markdown"]


def write_report(
    log: FlightLog,
    summary: dict,
    out_dir: str | Path,
    plan: PlannedPath | None = None,
    evaluation: Evaluation | None = None,
) -> list[Path]:
    """Write ``REPORT_PNGS`` and ``summary.md`` into ``out_dir`` (created if needed) and
    return their paths.  ``summary`` is ``gcs.analysis.metrics.summarize``'s dict (its ``mode``
    decides how samples map to ``plan``'s segments); ``evaluation`` may be passed to avoid
    recomputing it."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mode = summary.get("mode", "mission")
    mode = mode if mode in MODES else "mission"
    ev = evaluation if evaluation is not None else evaluate(log, plan, mode)
    name = Path(log.path).name if log.path is not None else "(no log file)"
    paths = write_plots(log, ev, plan, out, f"{name}, {mode}")
    md = out / "summary.md"
    md.write_text(summary_markdown(summary), encoding="utf-8")
    paths.append(md)
    return paths

