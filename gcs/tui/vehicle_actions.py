"""The app's vehicle actions: commands with confirmation and their ACK shown, the one-key
flight, offboard streaming, mode and vehicle selection, params. The flights are
``gcs.fly``'s, as ``gcs fly`` flies them; here the keys, the confirmations and what is shown.
Blocking link calls run in threads (``asyncio.to_thread`` / thread workers), never on the UI's
event loop."""

from __future__ import annotations

import asyncio

from textual import work

from gcs.fly.flight import launch_mission, start_mission
from gcs.fly.offboard import OffboardStreamer, start_offboard, stop_offboard
from gcs.fly.placement import start_position
from gcs.fly.prepare import Refused, prepare_flight
from gcs.link import PX4_MODES, CancelToken, VehicleLink
from gcs.plan import Mission

from .screens.dialogs import ChoiceScreen, ConfirmScreen
from .tracking import Reference

# what a vehicle operation may raise (CommandError, LinkError, MissionError, ParamError,
# Refused are RuntimeErrors; a bad value or a plan outside the vehicle's range
# (``gcs.fly.ranges.OutOfRange``) is a ValueError, a socket error an OSError): shown to the
# operator, never ending the app
FAILURES = (RuntimeError, OSError, ValueError)
MODES = sorted(k for k in PX4_MODES if k != "LOITER")


def failure_text(exc: BaseException) -> str:
    """What went wrong, in one line: a refused plan with its feasibility errors."""
    if isinstance(exc, Refused) and exc.placement.infeasible:
        return f"{exc}: " + "; ".join(exc.placement.infeasible)
    return str(exc)


def _start_stored_mission(link: VehicleLink, mission: Mission | None) -> Reference | None:
    """The vehicle's mission from its first item (``start_mission``; armed if disarmed). With
    ``mission`` (the plan uploaded) the planned path from where the vehicle stands is the
    tracking reference."""
    path = None
    if mission is not None and mission.segments and not link.state.armed:
        path = mission.planned_path(start_pos_ned=start_position(link))
    t0 = start_mission(link, takeover=True)
    return Reference(path, t0) if path is not None else None


def _fly_plan(link: VehicleLink, mission: Mission, progress, cancel: CancelToken):
    """The one-key flight (``prepare_flight``, ``launch_mission``): (flight, uploaded,
    tracking reference or None when it took over an armed vehicle)."""
    flight = prepare_flight(link, mission, takeover=link.state.armed)
    up, t0 = launch_mission(link, flight, progress, cancel)
    ref = None if flight.takeover or not flight.mission.segments else \
        Reference(flight.planned_path(), t0)
    return flight, up, ref


def _start_offboard(link: VehicleLink, mission: Mission,
                    cancel: CancelToken) -> tuple[OffboardStreamer, Reference]:
    """The plan streamed as offboard setpoints (``prepare_flight``, ``start_offboard``)."""
    flight = prepare_flight(link, mission, takeover=link.state.armed)
    streamer = start_offboard(link, flight.trajectory,
                              home_local_ned=flight.placement.vehicle_home_local_ned,
                              takeover=flight.takeover, cancel=cancel)
    return streamer, Reference(flight.planned_path(), streamer.t0_vehicle)


class VehicleActions:
    """Mixed into the app (uses ``session``, ``say``, ``doc``)."""

    offboard: OffboardStreamer | None = None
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
            ref = await asyncio.to_thread(_start_stored_mission, link, self.flown_mission)
        except FAILURES as exc:
            self.say(f"start mission: {failure_text(exc)}", "error")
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
        """Show and command the next vehicle heard on the link (the first one when the one
        asked for is not heard)."""
        sids = sorted(self.session.vehicles())
        cur = self.session.sysid
        others = [sid for sid in sids if sid != cur]
        if not others:
            self.say("one vehicle on the link" if sids else "no vehicle on the link")
            return
        nxt = next((sid for sid in others if sid > cur), others[0])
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
            flight, up, ref = await asyncio.to_thread(_fly_plan, link, m,
                                                      self.transfer_progress, token)
        except FAILURES as exc:
            self.say(f"fly plan: {failure_text(exc)}", "error")
            return
        finally:
            self.end_transfer()
        self.uploaded(flight.placement, up)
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
        if self.offboard is not None:
            streamer, self.offboard = self.offboard, None
            what = await asyncio.to_thread(stop_offboard, link, streamer)
            self.say(f"offboard stream stopped: {what}")
            return
        m = self.doc.mission
        if not await self.push_screen_wait(ConfirmScreen(
                f"Stream {m.name!r} as offboard setpoints (OFFBOARD, arm)?")):
            self.say("offboard: not started")
            return
        self.offboard_starting = token = CancelToken()
        try:
            streamer, ref = await asyncio.to_thread(_start_offboard, link, m, token)
        except FAILURES as exc:
            self.say(f"offboard: {failure_text(exc)}", "error")
            return
        finally:
            self.offboard_starting = None
        self.offboard = streamer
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
