"""Files in the vehicle's state directory, written so that nothing is lost: a temp file in the
same directory, fsync, the current file kept as ``<name>.prev``, rename over it, fsync of the
directory. A kill -9 or power cut at any moment leaves either the old or the new file, whole.

Reading falls back to ``<name>.prev`` when the file is unreadable or its content does not
parse (a disk that lost it, a hand edit, a writer other than this one); the bad file is moved to
``<name>.corrupt`` so the next write cannot destroy the good copy, and the caller is told.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

__all__ = ["fsync_dir", "read_with_fallback", "write_atomic"]

T = TypeVar("T")


def fsync_dir(directory: Path) -> None:
    """Best-effort fsync of a directory so a rename survives a power cut (POSIX only)."""
    flags = getattr(os, "O_DIRECTORY", None)
    if flags is None:  # pragma: no cover - Windows
        return
    try:
        fd = os.open(directory, os.O_RDONLY | flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def prev_path(path: Path) -> Path:
    """Where the previous good version of ``path`` is kept."""
    return path.with_name(path.name + ".prev")


def write_atomic(path: str | Path, data: bytes, mode: int = 0o644) -> Path:
    """Replace ``path`` by ``data`` atomically (temp, fsync, keep ``.prev``, rename, fsync dir).
    Raises OSError; a failed write leaves the old file as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        if path.exists():
            _keep_previous(path)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_dir(path.parent)
    return path


def _keep_previous(path: Path) -> None:
    """Hard-link the current file as ``.prev`` (through a temp name: atomic too)."""
    tmp_prev = path.with_name(f".{path.name}.prev.tmp")
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp_prev)
    try:
        try:
            os.link(path, tmp_prev)
        except OSError:          # a file system without hard links: copy
            tmp_prev.write_bytes(path.read_bytes())
        os.replace(tmp_prev, prev_path(path))
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp_prev)
        raise


def read_with_fallback(path: str | Path, parse: Callable[[bytes], T]
                       ) -> tuple[T | None, list[str]]:
    """``parse`` of the file's bytes, else of ``.prev``'s; (None, warnings) if neither exists
    or parses. ``parse`` raises ValueError (or TypeError, KeyError) on bad content. A bad file
    is moved to ``<name>.corrupt``; leftover temp files of an interrupted write are removed."""
    path = Path(path)
    warnings: list[str] = []
    for stale in path.parent.glob(f".{path.name}.*.tmp"):
        with contextlib.suppress(OSError):
            stale.unlink()
    for candidate in (path, prev_path(path)):
        try:
            data = candidate.read_bytes()
        except FileNotFoundError:
            continue
        except OSError as exc:
            warnings.append(f"{candidate}: unreadable ({exc})")
            continue
        try:
            value = parse(data)
        except (ValueError, TypeError, KeyError, RecursionError) as exc:
            warnings.append(f"{candidate}: corrupt ({exc}); {_set_aside(candidate)}")
            continue
        if candidate != path:
            warnings.append(f"{path}: using the previous good copy {candidate.name}")
        return value, warnings
    return None, warnings


def _set_aside(path: Path) -> str:
    backup = path.with_name(path.name + ".corrupt")
    try:
        os.replace(path, backup)
    except OSError:
        return "left in place"
    return f"moved to {backup.name}"
