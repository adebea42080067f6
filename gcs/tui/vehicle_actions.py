"""The app's vehicle actions: commands with confirmation and their ACK shown, the one-key
flight, offboard streaming, mode and vehicle selection, params. Blocking link calls run in
threads (``asyncio.to_thread`` / thread workers), never on the UI's event loop."""

from __future__ import annotations

import asyncio

from textual import work

from gcs.link import PX4_MODES, CancelToken

from .operations import Offboard, fly_plan, start_mission
from .screens.dialogs import ChoiceScreen, ConfirmScreen

# what a vehicle operation may raise (CommandError, LinkError, MissionError, ParamError,
# Refused are RuntimeErrors; a bad value is a ValueError, a socket error an OSError): shown to
# the operator, never ending the app
FAILURES = (RuntimeError, OSError, ValueError)
MODES = sorted(k for k in PX4_MODES if k != "LOITER")


class VehicleActions:
    """Mixed into the app (uses ``session``, ``say``, ``doc``)."""

    offboard: Offboard | None = None
    offboard_starting: CancelToken | None = None      # while the stream starts (o cancels)

    def _link(self):
        link = self.session.link
        if link is None:
            self.say("no vehicle link (start with --connect URL)", "error")
        return link

    @work(group="command")
    async def command(self, label: str, call: str, *args, confirm: str | None = None) -> None:
        """Run ``link.<call>(*args)`` after ``confirm`` (if given); show the ACK result."""
        link = self._link()
        if link is None:
            return
        if confirm and not await self.push_screen_wait(ConfirmScreen(confirm)):
            self.say(f"{label}: not sent")
            return
        try:
            await asyncio.to_thread(getattr(link, call), *args)
        except FAILURES as exc:
            self.say(f"{label}: {exc}", "error")
            return
        self.say(f"{label}: ACCEPTED")

    def action_arm(self) -> None:
        self.command("arm", "arm", confirm="Arm the motors?")

    def action_disarm(self) -> None:
        self.command("disarm", "disarm")

    def action_takeoff(self) -> None:
        self.command("takeoff", "takeoff", confirm="Take off?")

    def action_land(self) -> None:
        self.command("land", "land", confirm="Land here?")

    def action_rtl(self) -> None:
        self.command("RTL", "rtl", confirm="Return to launch?")

    def action_hold(self) -> None:
        self.command("hold", "hold")

    def action_pause(self) -> None:
        """Pause a running mission (HOLD), or continue a paused one (MISSION)."""
        s = self.session.state
        if s.mode == "MISSION":
            self.command("pause mission", "hold")
        else:
            self.command("continue mission", "set_mode", "MISSION")

    @work(group="command")
    async def action_start_mission(self) -> None:
        link = self._link()
        if link is None:
            return
        if not await self.push_screen_wait(ConfirmScreen(
                "Start the vehicle's mission from its first item (arms if disarmed)?")):
            self.say("start mission: not sent")
            return
        try:
            ref = await asyncio.to_thread(start_mission, link, self.flown_mission)
        except FAILURES as exc:
            self.say(f"start mission: {exc}", "error")
            return
        if ref is not None:
            self.session.set_reference(ref)
        self.say("start mission: ACCEPTED (MISSION, armed)")

    @work(group="command")
    async def action_change_mode(self) -> None:
        link = self._link()
        if link is None:
            return
        mode = await self.push_screen_wait(ChoiceScreen("flight mode", MODES))
        if mode:
            try:
                await asyncio.to_thread(link.set_mode, mode)
            except FAILURES as exc:
                self.say(f"mode {mode}: {exc}", "error")
                return
            self.say(f"mode {mode}: ACCEPTED")

    def action_next_vehicle(self) -> None:
        sids = sorted(self.session.vehicles())
        if len(sids) < 2:
            self.say("one vehicle on the link")
            return
        cur = self.session.sysid
        nxt = sids[(sids.index(cur) + 1) % len(sids)] if cur in sids else sids[0]
        self.session.select(nxt)
        self.say(f"showing and commanding vehicle {nxt}")

    @work(group="command")
    async def action_fly_plan(self) -> None:
        """Upload the loaded plan, MISSION, arm: one confirmation."""
        link = self._link()
        if link is None:
            return
        m = self.doc.mission
        if not await self.push_screen_wait(ConfirmScreen(
                f"Fly {m.name!r}: upload it, switch to MISSION and arm?")):
            self.say("fly plan: not started")
            return
        self.switch_mode("fly")                       # watch it fly
        token = self.begin_transfer("upload")
        try:
            up, ref = await asyncio.to_thread(fly_plan, link, m, self.transfer_progress, token)
        except FAILURES as exc:
            self.say(f"fly plan: {exc}", "error")
            return
        finally:
            self.end_transfer()
        self.uploaded(up)
        if ref is not None:
            self.session.set_reference(ref)
        self.say(f"fly plan: {up.n_items} items uploaded, MISSION, armed")

    @work(group="command")
    async def action_offboard(self) -> None:
        """Start streaming the plan as offboard setpoints, or stop the stream."""
        link = self._link()
        if link is None:
            return
        if self.offboard_starting is not None:
            self.offboard_starting.cancel("stopped by the operator")
            self.say("offboard: stopping the start…")
            return
        if self.offboard is not None and self.offboard.running:
            msg = await asyncio.to_thread(self.offboard.stop)
            self.offboard = None
            self.say(msg)
            return
        m = self.doc.mission
        if not await self.push_screen_wait(ConfirmScreen(
                f"Stream {m.name!r} as offboard setpoints (OFFBOARD, arm)?")):
            self.say("offboard: not started")
            return
        ob = Offboard(link, m)
        self.offboard = ob
        self.offboard_starting = token = CancelToken()
        try:
            ref = await asyncio.to_thread(ob.start, token)
        except FAILURES as exc:
            self.offboard = None
            self.say(f"offboard: {exc}", "error")
            if link.state.mode == "OFFBOARD" and link.state.armed:
                try:                                  # the stream stopped: hold, not failsafe
                    await asyncio.to_thread(link.hold)
                except FAILURES as exc2:
                    self.say(f"hold: {exc2}", "error")
            return
        finally:
            self.offboard_starting = None
        self.session.set_reference(ref)
        self.say("offboard: streaming (o stops)")

    # ------------------------------------------------------------------ params
    @work(group="params", exclusive=True)
    async def action_refresh_params(self) -> None:
        link = self._link()
        if link is None:
            return
        self.params_info = "reading params…"
        try:
            self.params = await asyncio.to_thread(link.param_list)
            self.param_meta = await asyncio.to_thread(link.param_metadata)
        except FAILURES as exc:
            self.params_info = f"param list: {exc}"
            self.say(self.params_info, "error")
        else:
            ranges = ("ranges from the vehicle's metadata" if self.param_meta
                      else "ranges of the navigation params only")
            self.params_info = (f"{len(self.params)} params from vehicle {link.target_sysid}"
                                f" ({ranges})")
        self.params_version += 1

    @work(group="params")
    async def set_param(self, name: str, value: int | float) -> None:
        link = self._link()
        if link is None:
            return
        try:
            got = await asyncio.to_thread(link.param_set, name, value)
        except FAILURES as exc:
            self.say(f"param {name}: {exc}", "error")
            return
        self.params = {**self.params, name: got}
        self.params_version += 1
        self.say(f"param {name} = {got:g}")
