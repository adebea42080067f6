"""``summary.md``: the flight summary (``gcs.analysis.metrics.summarize``) as Markdown tables,
overall and per segment; missing figures are "n/a"."""

from __future__ import annotations

import math

__all__ = ["summary_markdown"]


def _f(x, digits: int = 3) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float) and not math.isfinite(x):
        return "n/a"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def _g(d: dict | None, key: str, digits: int = 3) -> str:
    return _f(None if d is None else d.get(key), digits)


def _truncated(s: dict) -> str:
    """"no", or "yes" with how: cut mid-record, and/or ended before the vehicle disarmed."""
    why = [w for w, on in (("cut mid-record", s.get("truncated")),
                           ("ended before the vehicle disarmed", s.get("ended_armed"))) if on]
    return f"yes: {'; '.join(why)}" if why else "no"


def summary_markdown(summary: dict) -> str:
    """The summary (``gcs.analysis.metrics.summarize``) as Markdown: facts, overall figures and one
    row per planned segment.  Missing figures are "n/a"."""
    s = summary
    lines = ["# Flight summary", ""]
    lines += ["| item | value |", "|---|---|"]
    lines += [f"| tlog | `{s.get('tlog')}` |" if s.get("tlog") else "| tlog | n/a |"]
    lines += [
        f"| mode | {_f(s.get('mode'))} |",
        f"| completed | {_f(s.get('completed'))} |",
        (f"| duration (s, first arming to the log's end: it ended before the vehicle "
         f"disarmed) | {_f(s.get('duration_s'), 1)} |" if s.get("ended_armed") else
         f"| duration (s, first arming to disarm) | {_f(s.get('duration_s'), 1)} |"),
        f"| position source | {_f(s.get('truth'))} |",
        f"| samples evaluated (armed, airborne) | {_f(s.get('samples'))} |",
        f"| log truncated | {_truncated(s)} |",
        f"| autopilot restarts in the log (times go on across them) | "
        f"{_f(s.get('clock_restarts', 0))} |",
        "",
        "## Overall",
        "",
        "| figure | mean | rms | max |",
        "|---|---:|---:|---:|",
    ]
    te, pd = s.get("tracking_error_m"), s.get("path_deviation_m")
    he, ee = s.get("heading_error_deg"), s.get("estimation_error_m")
    lines += [
        f"| tracking error (m) | {_g(te, 'mean')} | {_g(te, 'rms')} | {_g(te, 'max')} |",
        f"| path deviation (m) | {_g(pd, 'mean')} | {_g(pd, 'rms')} | {_g(pd, 'max')} |",
        f"| heading error (deg) | {_g(he, 'mean', 2)} | n/a | {_g(he, 'max', 2)} |",
        f"| estimation error (m) | n/a | {_g(ee, 'rms')} | n/a |",
        "",
        "## Per segment",
        "",
    ]
    segs = s.get("segments")
    if not segs:
        lines += ["No plan given: no per-segment figures.", ""]
    else:
        lines += [
            "| # | type | samples | duration (s) | tracking mean (m) | tracking rms (m) "
            "| tracking max (m) | path dev. mean (m) | path dev. max (m) "
            "| heading mean (deg) | heading max (deg) | estimation rms (m) |",
            "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for g in segs:
            te, pd = g.get("tracking_error_m"), g.get("path_deviation_m")
            he, ee = g.get("heading_error_deg"), g.get("estimation_error_m")
            lines.append(
                f"| {g.get('index')} | {g.get('type')} | {_f(g.get('samples'))} "
                f"| {_f(g.get('duration_s'), 1)} | {_g(te, 'mean')} | {_g(te, 'rms')} "
                f"| {_g(te, 'max')} | {_g(pd, 'mean')} | {_g(pd, 'max')} "
                f"| {_g(he, 'mean', 2)} | {_g(he, 'max', 2)} | {_g(ee, 'rms')} |")
        lines.append("")
    lines += ["Tracking error: true position against the S_d the vehicle reported "
              "(POSITION_TARGET_LOCAL_NED); path deviation: 3D distance to the planned path; "
              "heading error: yaw against the bearing to the segment's target (geocentric "
              "segments only); estimation error: estimate against ground truth.", ""]
    return "\n".join(lines)


