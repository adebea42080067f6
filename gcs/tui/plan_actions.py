"""The app's plan actions: open and save every format, edit, undo / redo, upload and
download with progress and cancel."""

from __future__ import annotations

import asyncio

from textual import work

from gcs.fly.prepare import prepare_upload
from gcs.fly.transfer import download_plan, upload_plan
from gcs.formats import MissionFileError
from gcs.link import Cancelled, CancelToken, VehicleLink
from gcs.plan import Mission
from gcs.plan.feasibility import check as check_feasibility

from .screens.dialogs import PathScreen
from .screens.segment_form import SegmentForm
from .screens.settings_form import SettingsForm
from .vehicle_actions import FAILURES, failure_text


def _upload(link: VehicleLink, mission: Mission, progress, cancel: CancelToken):
    """The plan checked and placed at the vehicle (``prepare_upload``, as ``gcs upload``),
    then uploaded: (placement, uploaded)."""
    placement = prepare_upload(link, mission)
    return placement, upload_plan(link, placement, progress, cancel)


class PlanActions:
    """Mixed into the app (uses ``doc``, ``session``, ``say``)."""

    transfer: tuple[str, int, int] | None = None
    transfer_token: CancelToken | None = None

    def verdict_text(self) -> str:
        m = self.doc.mission
        if not m.segments:
            return "empty plan: a to add a segment"
        rep = check_feasibility(m)
        t = rep.totals
        if not rep.ok:
            return "[red]INFEASIBLE[/]: " + "; ".join(rep.errors)
        text = (f"[green]feasible[/]: {t.get('length_m', 0):.0f} m, "
                f"{t.get('duration_s', 0):.0f} s, max tilt {t.get('max_tilt_deg', 0):.1f}°")
        if rep.warnings:
            text += f"; {len(rep.warnings)} warning(s): {rep.warnings[0]}"
        return text

    # ------------------------------------------------------------------ files
    def open_file(self, path: str) -> str | None:
        """Open ``path``; the error text (the parser's) if it cannot be read."""
        try:
            m = self.doc.open(path)
        except MissionFileError as exc:
            return str(exc)
        self.flown_mission = None
        for n in m.notes:
            self.say(f"note: {n}")
        self.say(f"opened {path} ({len(m.segments)} segments)")
        return None

    def action_open(self) -> None:
        self.push_screen(PathScreen("open a mission file (.toml, .plan, .waypoints)",
                                    str(self.doc.path or "missions/"), check=self.open_file),
                         lambda path: self.switch_mode("plan") if path else None)

    def save_file(self, path: str) -> str | None:
        try:
            dropped = self.doc.save(path)
        except (MissionFileError, ValueError) as exc:
            return str(exc)
        self.doc.version += 1
        self.say(f"saved {path}")
        for d in dropped:
            self.say(f"note: {d}")
        return None

    def action_save(self) -> None:
        self.push_screen(PathScreen("save as (.toml, .plan, .waypoints)",
                                    str(self.doc.path or f"{self.doc.mission.name}.toml"),
                                    check=self.save_file))

    # ------------------------------------------------------------------ edits
    def _edit(self, fn, *args):
        try:
            out = fn(*args)
        except ValueError as exc:
            self.say(f"refused: {exc}", "error")
            return None
        return out

    @work(group="edit")
    async def edit_segment(self, i: int, insert: bool = False) -> None:
        m = self.doc.mission
        if not insert and m.segments[i].TYPE == "items":
            self.say("raw items (from a .plan / WPL file) cannot be edited here", "warning")
            return
        seg = await self.push_screen_wait(SegmentForm(m, i, None if insert else m.segments[i],
                                                      insert=insert))
        if seg is None:
            return
        if insert:
            self._edit(self.doc.insert_segment, i, seg)
        else:
            self._edit(self.doc.set_segment, i, seg)

    @work(group="edit")
    async def action_edit_settings(self) -> None:
        settings = await self.push_screen_wait(SettingsForm(self.doc.mission))
        if settings is not None:
            self._edit(self.doc.set_settings, settings)

    def delete_segment(self, i: int) -> None:
        self._edit(self.doc.delete_segment, i)

    def move_segment(self, i: int, delta: int) -> int:
        j = self._edit(self.doc.move_segment, i, delta)
        return i if j is None else j

    def action_undo(self) -> None:
        what = self.doc.undo()
        self.say(f"undone: {what}" if what else "nothing to undo")

    def action_redo(self) -> None:
        what = self.doc.redo()
        self.say(f"redone: {what}" if what else "nothing to redo")

    # ------------------------------------------------------------------ transfers
    def begin_transfer(self, what: str) -> CancelToken:
        self.transfer = (what, 0, 1)
        self.transfer_token = CancelToken()
        return self.transfer_token

    def end_transfer(self) -> None:
        self.transfer = None
        self.transfer_token = None

    def transfer_progress(self, what: str, done: int, total: int) -> None:
        """From the transfer's thread: a tuple swap, read by the UI's tick."""
        self.transfer = (what, done, total)

    def action_cancel_transfer(self) -> None:
        if self.transfer_token is not None:
            self.transfer_token.cancel("cancelled by the operator")
            self.say("cancelling the transfer…")

    @work(group="transfer", exclusive=True)
    async def action_upload(self) -> None:
        link = self._link()
        if link is None:
            return
        token = self.begin_transfer("upload")
        try:
            placement, up = await asyncio.to_thread(_upload, link, self.doc.mission,
                                                    self.transfer_progress, token)
        except Cancelled:
            self.say("upload cancelled: the vehicle keeps its previous mission", "warning")
            return
        except FAILURES as exc:
            self.say(f"upload: {failure_text(exc)}", "error")
            return
        finally:
            self.end_transfer()
        self.uploaded(placement, up)
        extra = (f", {up.n_fence} fence" if up.n_fence else "") + (
            f", {up.n_rally} rally" if up.n_rally else "")
        self.say(f"uploaded {up.n_items} mission items{extra}")

    def uploaded(self, placement, up) -> None:
        """An upload done (by write or fly): its mission is the one flown; say the notes of
        its placement and of the params not set (those set show in the params view)."""
        self.flown_mission = up.mission
        for n in placement.notes + [n for n in up.notes if not n.startswith("param ")]:
            self.say(f"note: {n}")

    @work(group="transfer", exclusive=True)
    async def action_download(self) -> None:
        link = self._link()
        if link is None:
            return
        token = self.begin_transfer("download")
        try:
            got = await asyncio.to_thread(download_plan, link, self.transfer_progress, token)
        except Cancelled:
            self.say("download cancelled", "warning")
            return
        except FAILURES as exc:
            self.say(f"download: {exc}", "error")
            return
        finally:
            self.end_transfer()
        if not got.n_items:
            self.say("download: the vehicle has no mission", "error")
            return
        m = got.mission
        self.doc.replace_all(m, "download")
        self.flown_mission = m
        self.say(f"downloaded {len(m.to_items())} items ({len(m.segments)} segments)")
