"""The plan being edited: a ``Mission`` with its file, undo / redo, and the edits the plan
view offers (add, replace, delete, move a segment). Every edit makes a new, validated
``Mission`` (the old one stays as it was, for undo); the file's items (``Mission.source``)
travel along, so a file opened and not edited is uploaded item for item."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

from gcs.formats import load, save
from gcs.plan import DEFAULT_HOME, Mission, NavigatorSettings, Segment, Takeoff

MAX_UNDO = 200


def new_mission(name: str = "new") -> Mission:
    """An empty plan at the project's default home: a takeoff."""
    return Mission(name, DEFAULT_HOME, segments=[Takeoff()])


def with_segments(m: Mission, segments: list[Segment]) -> Mission:
    """``m`` with other segments (validated: ValueError naming the segment and field)."""
    return dataclasses.replace(m, segments=[copy.deepcopy(s) for s in segments])


class PlanDocument:
    """The mission, where it came from, and its undo / redo stacks."""

    def __init__(self, mission: Mission | None = None, path: str | Path | None = None) -> None:
        self.mission = mission if mission is not None else new_mission()
        self.path = Path(path) if path is not None else None
        self.undo_stack: list[tuple[Mission, str]] = []
        self.redo_stack: list[tuple[Mission, str]] = []
        self.dirty = False
        self.version = 0                       # bumps with every change (views redraw)

    # ------------------------------------------------------------------ files
    @property
    def shown_path(self) -> str:
        """The file's path as shown: relative to the working directory when it lies under it
        (as the user would type it), else absolute; "not saved" without a file."""
        if self.path is None:
            return "not saved"
        try:
            return str(Path(self.path).resolve().relative_to(Path.cwd().resolve()))
        except ValueError:
            return str(self.path)

    def open(self, path: str | Path) -> Mission:
        """Load a file (MissionFileError naming the file and what is wrong)."""
        m = load(path)
        self.mission, self.path = m, Path(path)
        self.undo_stack.clear()
        self.redo_stack.clear()
        self.dirty = False
        self.version += 1
        return m

    def save(self, path: str | Path | None = None) -> list[str]:
        """Write the plan (format by extension); returns what the format could not hold."""
        p = Path(path) if path is not None else self.path
        if p is None:
            raise ValueError("no file name")
        dropped = save(self.mission, p)
        self.path = p
        self.dirty = False
        return dropped

    # ------------------------------------------------------------------ edits
    def apply(self, mission: Mission, what: str) -> None:
        """Make ``mission`` the plan (undoable as ``what``)."""
        self.undo_stack.append((self.mission, what))
        del self.undo_stack[:-MAX_UNDO]
        self.redo_stack.clear()
        self.mission = mission
        self.dirty = True
        self.version += 1

    def replace_all(self, mission: Mission, what: str, path: str | Path | None = None) -> None:
        """A new plan (downloaded from the vehicle), undoable."""
        self.apply(mission, what)
        self.path = Path(path) if path is not None else None

    def set_settings(self, settings: NavigatorSettings) -> None:
        self.apply(dataclasses.replace(self.mission, settings=settings), "edit settings")

    def _segments(self) -> list[Segment]:
        return list(self.mission.segments)

    def set_segment(self, i: int, seg: Segment) -> None:
        segs = self._segments()
        segs[i] = seg
        self.apply(with_segments(self.mission, segs), f"edit segment {i}")

    def insert_segment(self, i: int, seg: Segment) -> None:
        segs = self._segments()
        segs.insert(i, seg)
        self.apply(with_segments(self.mission, segs), f"add segment {i}")

    def delete_segment(self, i: int) -> None:
        segs = self._segments()
        del segs[i]
        self.apply(with_segments(self.mission, segs), f"delete segment {i}")

    def move_segment(self, i: int, delta: int) -> int:
        """Move segment ``i`` by ``delta`` places; returns its new index (ValueError if the
        result is not a valid plan, e.g. a segment after a landing)."""
        j = i + delta
        segs = self._segments()
        if not (0 <= i < len(segs) and 0 <= j < len(segs)):
            return i
        segs[i], segs[j] = segs[j], segs[i]
        self.apply(with_segments(self.mission, segs), f"move segment {i} to {j}")
        return j

    # ------------------------------------------------------------------ history
    def undo(self) -> str | None:
        """Undo the last edit; returns what was undone (None if nothing)."""
        if not self.undo_stack:
            return None
        m, what = self.undo_stack.pop()
        self.redo_stack.append((self.mission, what))
        self.mission = m
        self.dirty = True
        self.version += 1
        return what

    def redo(self) -> str | None:
        if not self.redo_stack:
            return None
        m, what = self.redo_stack.pop()
        self.undo_stack.append((self.mission, what))
        self.mission = m
        self.dirty = True
        self.version += 1
        return what
