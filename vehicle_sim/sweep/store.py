"""A sweep's output folder: its spec, every finished run as it finishes, and the table.

    OUT/spec.json        the spec's digest and document: a folder holds one sweep
    OUT/runs.jsonl       one line per finished run, flushed and fsynced as they come in,
                         so an interrupted sweep loses no finished result; a rerun skips them
    OUT/results.parquet  the table, one row per run in run order (pyarrow)
    OUT/results.csv      the same table as CSV
    OUT/summary.json     how the sweep ran (workers, wall time, runs per second): not part of
                         the table, which depends on the spec only
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from vehicle_sim.sweep.spec import SpecError, SweepSpec

__all__ = ["SweepStore", "columns"]


def columns(spec: SweepSpec, figures: tuple[str, ...]) -> list[str]:
    """The table's columns: run, the varied parameters, the others, the figures, error."""
    varied = spec.varied
    rest = [k for k in spec.base if k not in varied]
    return ["run", *varied, *rest, *figures, "error"]


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class SweepStore:
    """The output folder of one sweep (see the module docstring)."""

    def __init__(self, out_dir: str | Path, spec: SweepSpec, restart: bool = False) -> None:
        self.dir = Path(out_dir)
        self.spec = spec
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SpecError(f"--out: cannot create {self.dir}: {exc.strerror}") from exc
        self.spec_path = self.dir / "spec.json"
        self.runs_path = self.dir / "runs.jsonl"
        if restart:
            for p in (self.runs_path, self.spec_path):
                p.unlink(missing_ok=True)
        if self.spec_path.exists():
            try:
                held = json.loads(self.spec_path.read_text()).get("digest")
            except (OSError, ValueError, AttributeError):
                held = None
            if held != spec.digest():
                raise SpecError(f"--out: {self.dir} holds the results of another sweep "
                                "(its spec differs); use another --out, or --restart to "
                                "discard them")
        else:
            doc = {"digest": spec.digest(), "name": spec.name, "spec": spec.source}
            _atomic_write(self.spec_path, json.dumps(doc, indent=2, default=str).encode())

    def finished(self) -> dict[int, dict[str, Any]]:
        """The runs already done, by index. A line cut short by a kill is ignored (that run
        runs again)."""
        done: dict[int, dict[str, Any]] = {}
        if not self.runs_path.exists():
            return done
        with open(self.runs_path, "rb") as f:
            for line in f:
                try:
                    row = json.loads(line)
                except ValueError:
                    continue
                if isinstance(row, dict) and isinstance(row.get("run"), int) \
                        and 0 <= row["run"] < self.spec.n_runs:
                    done[row["run"]] = row
        return done

    def append(self, rows: list[dict[str, Any]]) -> None:
        """Record finished runs durably (a whole line each, then fsync)."""
        if not rows:
            return
        data = b"".join(json.dumps(r).encode() + b"\n" for r in rows)
        # a previous kill may have left half a line: start on a fresh line
        if self.runs_path.exists() and self.runs_path.stat().st_size:
            with open(self.runs_path, "rb") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    data = b"\n" + data
        with open(self.runs_path, "ab") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())

    def write_table(self, rows: list[dict[str, Any]], cols: list[str]) -> list[Path]:
        """results.parquet and results.csv of ``rows`` (every run, any order)."""
        import pyarrow as pa
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        rows = sorted(rows, key=lambda r: r["run"])
        data: dict[str, list] = {c: [r.get(c) for r in rows] for c in cols}
        for c, values in data.items():      # JSON keeps NaN; pyarrow wants floats as floats
            if any(isinstance(v, float) for v in values):
                data[c] = [math.nan if v is None else float(v) for v in values]
        table = pa.table(data)
        parquet = self.dir / "results.parquet"
        csv = self.dir / "results.csv"
        tmp = parquet.with_name(parquet.name + ".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, parquet)
        tmp = csv.with_name(csv.name + ".tmp")
        pacsv.write_csv(table, tmp)
        os.replace(tmp, csv)
        return [parquet, csv]

    def write_summary(self, summary: dict[str, Any]) -> Path:
        path = self.dir / "summary.json"
        _atomic_write(path, json.dumps(summary, indent=2).encode())
        return path
