"""Running a sweep: the runs not yet done, in chunks, on local worker processes or on a Dask
cluster, each result recorded as it arrives, with a progress bar.

Local workers are forked from this process after it has flown the first run itself, so they
start with the flight stack imported and its numba functions compiled: a worker costs a fork,
not an interpreter start. Results are the same whatever ran them: a run's parameters and its
flight depend on the spec and its index only.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from flightplan.extras import missing_extra
from vehicle_sim.sweep.flight import FIGURES, run_one
from vehicle_sim.sweep.spec import SpecError, SweepSpec
from vehicle_sim.sweep.store import SweepStore, columns

__all__ = ["SweepOutcome", "run_chunk", "run_sweep", "default_workers"]


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:      # not Linux
        return max(1, os.cpu_count() or 1)


def run_chunk(spec: SweepSpec, indices: list[int]) -> list[dict[str, Any]]:
    """Fly the runs ``indices`` of ``spec``: one table row each (picklable, for any pool)."""
    rows = []
    for i in indices:
        params = spec.run_params(i)
        rows.append({"run": i, **params, **run_one(params)})
    return rows


@dataclass
class SweepOutcome:
    """What a call of ``run_sweep`` did."""

    n_runs: int
    done_before: int
    ran: int
    workers: int
    backend: str
    wall_s: float
    interrupted: bool = False
    errors: int = 0
    files: list[Path] = field(default_factory=list)

    @property
    def runs_per_s(self) -> float:
        return self.ran / self.wall_s if self.wall_s > 0 else 0.0

    def summary(self) -> dict[str, Any]:
        return {"runs": self.n_runs, "done_before": self.done_before, "ran": self.ran,
                "workers": self.workers, "backend": self.backend,
                "wall_s": round(self.wall_s, 3), "runs_per_s": round(self.runs_per_s, 2),
                "interrupted": self.interrupted, "errors": self.errors,
                "files": [str(p) for p in self.files]}


class Progress:
    """Runs done, runs per second and ETA: a rich bar on a terminal, else a line every 10 %."""

    def __init__(self, total: int, done: int, enabled: bool) -> None:
        self.total, self.done, self.start_done = total, done, done
        self.t0 = time.monotonic()
        self.enabled = enabled
        self._bar = None
        self._next_pct = 10
        if enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                                 TextColumn("ETA"), TimeRemainingColumn(),
                                 console=Console(stderr=True))
            self._task = self._bar.add_task("sweep", total=total, completed=done, rate="")
            self._bar.start()

    def rate(self) -> float:
        dt = time.monotonic() - self.t0
        return (self.done - self.start_done) / dt if dt > 0 else 0.0

    def advance(self, n: int) -> None:
        self.done += n
        rate = self.rate()
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done, rate=f"{rate:.1f} runs/s")
        elif self.enabled and self.total:
            pct = 100 * self.done // self.total
            if pct >= self._next_pct or self.done == self.total:
                left = (self.total - self.done) / rate if rate > 0 else float("nan")
                print(f"sweep: {self.done}/{self.total} runs, {rate:.1f} runs/s, ETA "
                      f"{left:.0f} s", file=sys.stderr, flush=True)
                self._next_pct = (pct // 10 + 1) * 10

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


def _chunks(indices: list[int], size: int) -> list[list[int]]:
    return [indices[k:k + size] for k in range(0, len(indices), size)]


def _chunk_size(pending: int, workers: int) -> int:
    """Small enough to balance the workers and show progress, big enough that sending a
    chunk costs little against flying it (a run is ~0.05 s)."""
    return max(1, min(20, pending // (workers * 8) or 1))


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the parent, which stops handing out runs and keeps what
    finishes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local(spec: SweepSpec, pending: list[int], workers: int,
           record: Callable[[list[dict]], None]) -> None:
    if not pending:
        return
    record(run_chunk(spec, pending[:1]))         # warms the flight stack before the fork
    rest = pending[1:]
    if workers <= 1 or not rest:
        for chunk in _chunks(rest, _chunk_size(len(rest), 1)):
            record(run_chunk(spec, chunk))
        return
    ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                             initializer=_ignore_sigint) as pool:
        todo = iter(_chunks(rest, _chunk_size(len(rest), workers)))
        running = set()
        try:
            for chunk in todo:                   # keep two chunks per worker in flight
                running.add(pool.submit(run_chunk, spec, chunk))
                if len(running) >= 2 * workers:
                    break
            while running:
                done, running = wait(running, return_when=FIRST_COMPLETED)
                for fut in done:
                    record(fut.result())
                for chunk in todo:
                    running.add(pool.submit(run_chunk, spec, chunk))
                    if len(running) >= 2 * workers:
                        break
        except KeyboardInterrupt:
            for fut in running:
                fut.cancel()
            for fut in wait(running).done:       # the chunks already flying: keep them
                if not fut.cancelled() and fut.exception() is None:
                    record(fut.result())
            raise


def _dask(spec: SweepSpec, pending: list[int], address: str,
          record: Callable[[list[dict]], None]) -> int:
    try:
        from distributed import Client, as_completed
    except ImportError as exc:
        raise SpecError(f"--dask: {missing_extra('sweep', ['distributed']) or exc}") from exc
    try:
        client = Client(address, timeout="5s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SpecError(f"--dask: cannot reach the scheduler at {address!r} ({exc})") from exc
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        chunks = _chunks(pending, _chunk_size(len(pending), workers))
        futures = client.map(run_chunk, [spec] * len(chunks), chunks, pure=False)
        for fut in as_completed(futures):
            record(fut.result())
        return workers
    finally:
        client.close()


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None,
              dask_address: str | None = None, restart: bool = False,
              progress: bool = True, plots: bool = True,
              indices: Iterable[int] | None = None) -> SweepOutcome:
    """Run every run of ``spec`` that ``out_dir`` does not hold yet, then write the table
    (and plots). Ctrl-C stops it: what finished is kept and a rerun resumes.
    ``indices`` limits this call to those runs (the table is written once all are done)."""
    store = SweepStore(out_dir, spec, restart=restart)
    done = store.finished()
    wanted = range(spec.n_runs) if indices is None else sorted(set(indices))
    pending = [i for i in wanted if i not in done]
    n_workers = default_workers() if workers is None else workers
    if n_workers < 1:
        raise SpecError(f"--workers: must be >= 1 (got {n_workers})")
    bar = Progress(spec.n_runs, len(done), progress)
    errors = sum(1 for r in done.values() if r.get("error"))

    def record(rows: list[dict]) -> None:
        nonlocal errors
        store.append(rows)
        for r in rows:
            done[r["run"]] = r
            errors += bool(r.get("error"))
        bar.advance(len(rows))

    t0 = time.monotonic()
    before = spec.n_runs - len(pending) if indices is None else len(wanted) - len(pending)
    outcome = SweepOutcome(spec.n_runs, before, 0, n_workers,
                           "dask" if dask_address else "local", 0.0)
    n_before = len(done)
    try:
        if dask_address:
            outcome.workers = _dask(spec, pending, dask_address, record)
        else:
            _local(spec, pending, n_workers, record)
    except KeyboardInterrupt:
        outcome.interrupted = True
    finally:
        bar.close()
        outcome.wall_s = time.monotonic() - t0
        outcome.ran = len(done) - n_before
        outcome.errors = errors
    if not outcome.interrupted and len(done) == spec.n_runs:
        rows = list(done.values())
        outcome.files = store.write_table(rows, columns(spec, FIGURES))
        if plots:
            from vehicle_sim.sweep.plots import write_sweep_plots

            outcome.files += write_sweep_plots(spec, rows, store.dir / "plots")
    store.write_summary(outcome.summary())
    return outcome
