"""Failsafe decisions, PX4 style: detectors that *return* actions; the commander applies them.

Nothing here switches a mode. Each detector looks at the vehicle's state and its settings and
returns a ``Decision`` (an ``Action`` with the STATUSTEXT to send), or None. The numbering of
every action parameter is PX4's (src/modules/commander/commander_params.c, failsafe.cpp):

* ``NAV_DLL_ACT`` (data-link loss): 0 disabled, 1 Hold, 2 Return, 3 Land, 5 Terminate,
  6 Disarm (there is no 4). The link is judged on GCS HEARTBEATs (MAV_TYPE_GCS) only, and only
  once one has been seen; it counts as lost after ``COM_DL_LOSS_T`` without one.
  Clearing follows PX4 v1.14/v1.15: when the link returns, a Hold or Land data-link failsafe
  clears by itself and the vehicle resumes the mode it was in (e.g. Mission); Return stays
  until a mode change or disarm. (v1.16+ keeps Hold and Land as well.) Ignored in Land.
* ``COM_LOW_BAT_ACT``: 0 warning only, 1 Return at critical and emergency (deprecated in PX4,
  kept), 2 Land at critical and emergency, 3 Return at critical, Land at emergency. LOW only
  warns. A level that was already reached when the vehicle armed only warns.
* ``GF_ACTION``: 0 none, 1 warning, 2 Hold, 3 Return, 4 Terminate, 5 Land.
* ``COM_OBL_RC_ACT`` (offboard loss after ``COM_OF_LOSS_T``): 0 Position, 1 Altitude,
  2 Stabilized, 3 Return, 4 Land, 5 Hold, 6 Terminate, 7 Disarm. The simulator has no RC and
  no altitude/stabilized modes: 0, 1 and 2 all become position hold (POSCTL). It is a mode
  fallback as in PX4: when setpoints arrive again the vehicle returns to Offboard (unless the
  mode was changed meanwhile).

* Offboard loss, second stage (``QT_OBL_LAND_T``, not a PX4 param; off by default): PX4's
  position fallback waits for the pilot's sticks (and, without RC, for ``NAV_RCL_ACT``), so
  by default the hold lasts until setpoints return or the mode changes, as in PX4; with
  ``QT_OBL_LAND_T`` > 0 a hold fallback that lasts that long lands (beyond PX4).
* ``NAV_RCL_ACT`` (manual control loss; numbering as NAV_DLL_ACT, default 2 Return): MANUAL_CONTROL
  sticks count as lost after ``COM_RC_LOSS_T`` without one (PX4 rcAndDataLinkCheck.cpp), but
  the failsafe acts only once sticks were seen: lost when the vehicle armed, the loss is
  ignored until sticks come (failsafe.cpp ``_manual_control_lost_at_arming``). Not in modes
  ``COM_RCL_EXCEPT`` excepts (bit 0 Mission, bit 1 Hold and Takeoff, bit 2 Offboard), never
  with ``COM_RC_IN_MODE`` 4. Clearing as the data-link failsafe: Hold and Land clear when the
  sticks return, Return stays until a mode change.
* Position loss (PX4 ``checkModeFallback``: Mission, Hold, RTL, Offboard cannot run without a
  horizontal position; Land, or Descend without a local position, is what is left; PX4 has no
  action param for it). The estimate counts as lost when the estimator stopped dead reckoning
  (no GPS position or velocity fused for ``EKF2_NOAID_TOUT``) or its horizontal uncertainty
  exceeds ``COM_POS_FS_EPH``. The commander flies it as PX4's Descend (FlightTaskDescend,
  reported as AUTO.LAND): no horizontal control, the attitude level and the heading held, the
  thrust holding MPC_LAND_SPEED on the estimated vertical speed (``DescendSource``); the
  vehicle coasts against its drag. A mode fallback: it clears when the estimate returns.

The arbiter (``FailsafeArbiter``, PX4's src/modules/commander/failsafe/framework.cpp) decides
which decision is carried out, holds the failsafe in force and clears it:

* Actions are ranked by severity as PX4's ``FailsafeBase::Action`` (``SEVERITY``: Warn, the
  position fallback, Hold, Return, Land, Disarm, Terminate). Every failsafe whose condition
  lasts is kept (``active``); when one triggers, the most severe of them is carried out if it
  is more severe than the one in force, else the new one is only announced (PX4's "subsumed
  condition"). While the vehicle lands (Land mode) only Disarm and Terminate act (PX4 turns an
  RTL into a warning in AUTO_LAND; here nothing milder than Land acts there).
* Clearing (``ClearCondition``, PX4's ``ClearCondition``): a failsafe that clears with its
  condition (mode fallbacks: offboard and position loss; Hold and Land on data-link or manual
  control loss, PX4 v1.14/v1.15) takes the vehicle back to the mode it interrupted (PX4's user
  intended mode) when its condition goes, if the vehicle is still in the mode the failsafe
  set, unless another failsafe still fails (the most severe of those is carried out then);
  the others stay until a mode change or disarm.
* User takeover: a mode command ends the failsafe in force (``takeover``); it does not come
  back while its condition lasts (the detectors fire once per loss), a new failsafe acts again.
* Hold delay (PX4's ``COM_FAIL_ACT_T``): with ``delay_s`` > 0 an action that may be delayed
  (not Hold, Disarm, Terminate) is preceded by Hold for that long (``due`` gives it then); a
  mode command meanwhile cancels it. The commander runs with 0 (no PX4 param for it yet).

Not as PX4: PX4 re-selects from its table every cycle; here selection runs when a failsafe
triggers or clears (the detectors report edges), so after a takeover a failing condition acts
again only when another failsafe triggers or the one in force clears. Loss of an RC receiver
is not modelled (the simulator has none; MANUAL_CONTROL is its only stick input).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

from pymavlink.dialects.v20 import common as mavlink

from vehicle_sim.commander.types import Mode

__all__ = [
    "Action",
    "SEVERITY",
    "ClearCondition",
    "Decision",
    "ActiveFailsafe",
    "FailsafeArbiter",
    "ACTION_WORDS",
    "DLL_WALL_GRACE_S",
    "datalink_action",
    "low_battery_action",
    "geofence_action",
    "offboard_loss_action",
    "DataLinkMonitor",
    "BatteryMonitor",
    "PositionMonitor",
    "ManualControlMonitor",
    "offboard_land_due",
    "offboard_check",
    "GeofenceMonitor",
]

#: A GCS heartbeat counts as missing only after this much wall time as well (s): ground
#: stations send heartbeats at 1 Hz of *their* clock, so at a high --speed COM_DL_LOSS_T of
#: simulated time can pass between two of them.
DLL_WALL_GRACE_S = 2.5


class Action(enum.Enum):
    """What the commander should do."""

    NONE = "none"
    WARN = "warn"
    HOLD = "hold"
    POSCTL = "posctl"
    RTL = "rtl"
    LAND = "land"
    TERMINATE = "terminate"
    DISARM = "disarm"


#: How severe each action is (PX4 FailsafeBase::Action: "actions further down take
#: precedence"); a failsafe acts only when its action is more severe than the one in force.
SEVERITY = {Action.NONE: 0, Action.WARN: 1, Action.POSCTL: 2, Action.HOLD: 3, Action.RTL: 4,
            Action.LAND: 5, Action.DISARM: 6, Action.TERMINATE: 7}


class ClearCondition(enum.Enum):
    """When a failsafe in force ends (PX4 FailsafeBase::ClearCondition)."""

    WHEN_CONDITION_CLEARS = "when_condition_clears"   # back to the interrupted mode
    ON_MODE_CHANGE_OR_DISARM = "on_mode_change_or_disarm"
    NEVER = "never"


@dataclass(frozen=True)
class Decision:
    """An action for the commander, the failsafe it comes from and the text to announce."""

    action: Action
    reason: str                  # "datalink", "battery", "geofence", "offboard", "position", ...
    text: str
    severity: int = mavlink.MAV_SEVERITY_WARNING
    clears: bool = False         # the failsafe's condition has gone: undo it if it may clear
    clear: ClearCondition = ClearCondition.ON_MODE_CHANGE_OR_DISARM   # when the action ends


def _clear_for(action: Action, reverts: bool) -> ClearCondition:
    """PX4's clear condition of a link-loss action: Hold and Land clear with the condition
    when ``reverts`` (v1.14/v1.15), Terminate never, the rest on a mode change or disarm."""
    if action == Action.TERMINATE:
        return ClearCondition.NEVER
    if reverts and action in (Action.HOLD, Action.LAND):
        return ClearCondition.WHEN_CONDITION_CLEARS
    return ClearCondition.ON_MODE_CHANGE_OR_DISARM


@dataclass(frozen=True)
class ActiveFailsafe:
    """The failsafe in force: its decision, the mode it interrupted (PX4's user intended
    mode), the mode it set and since when (simulated s)."""

    decision: Decision
    user_mode: Mode
    mode: Mode
    since_s: float

    @property
    def reason(self) -> str:
        return self.decision.reason


class FailsafeArbiter:
    """Which failsafe decision acts, the failsafe in force, its hold delay and its clearing
    (PX4's FailsafeBase; see the module docstring). It never switches a mode: ``trigger``,
    ``due`` and ``clears`` say what the commander must carry out, ``engage`` records what it
    did."""

    def __init__(self, delay_s: float = 0.0) -> None:
        self.delay_s = float(delay_s)
        self.in_force: ActiveFailsafe | None = None
        self.reason: str | None = None           # the last failsafe carried out (None: none)
        self.active: dict[str, Decision] = {}    # every failsafe not cleared, by reason
        self.failing: set[str] = set()           # ... of those, the ones whose condition lasts
        self.delayed: Decision | None = None     # the action a hold delay stands in for
        self.delay_until_s: float | None = None
        self._user_mode: Mode | None = None      # the interrupted mode the next engage keeps

    @staticmethod
    def _acts(d: Decision, mode: Mode, armed: bool) -> bool:
        if d.action in (Action.NONE, Action.WARN) or not armed:
            return False
        return mode != Mode.LAND or d.action in (Action.TERMINATE, Action.DISARM)

    def trigger(self, d: Decision, mode: Mode, armed: bool, t_s: float) -> Decision | None:
        """A detector's failsafe ``d`` (its condition began) in ``mode``: the decision to
        carry out now (the Hold that precedes it during a delay), or None: only announced (no
        action, disarmed, landing, or not more severe than the failsafe in force)."""
        self.active[d.reason] = d
        self.failing.add(d.reason)
        if not self._acts(d, mode, armed):
            return None
        # as PX4's getSelectedAction: the most severe failing action wins (the first on a tie)
        d = max((a for r, a in self.active.items() if r in self.failing
                 and self._acts(a, mode, armed)), key=lambda a: SEVERITY[a.action])
        held = self.delayed.action if self.delayed is not None else Action.NONE
        floor = max(SEVERITY[self.in_force.decision.action] if self.in_force else 0,
                    SEVERITY[held])
        if SEVERITY[d.action] <= floor:
            return None
        if self.delay_s > 0.0 and d.action not in (Action.HOLD, Action.DISARM, Action.TERMINATE):
            self.delayed, self.delay_until_s = d, t_s + self.delay_s
            if self.in_force is not None and self.in_force.decision.action == Action.HOLD:
                return None                      # already holding: wait there
            return replace(d, action=Action.HOLD,
                           text=f"{d.text} in {self.delay_s:.0f} s: holding")
        self.delayed = self.delay_until_s = None
        return d

    def due(self, t_s: float, armed: bool) -> Decision | None:
        """The delayed action once its hold has lasted ``delay_s`` (None before, or none)."""
        if self.delayed is None or self.delay_until_s is None or t_s < self.delay_until_s:
            return None
        d, self.delayed, self.delay_until_s = self.delayed, None, None
        return d if armed else None

    def engage(self, d: Decision, user_mode: Mode, mode: Mode, armed: bool,
               t_s: float) -> None:
        """Record that ``d`` was carried out: the vehicle went from ``user_mode`` to ``mode``.
        Over a failsafe in force (an escalation, the action after its hold delay) or
        re-selected when another cleared, it keeps the mode the first one interrupted (PX4's
        user intended mode does not change with a failsafe)."""
        self.reason = d.reason
        kept, self._user_mode = self._user_mode, None
        if not armed:
            self.in_force, self.delayed, self.delay_until_s = None, None, None
            return
        if self.in_force is not None:
            kept = self.in_force.user_mode
        self.in_force = ActiveFailsafe(d, kept if kept is not None else user_mode, mode, t_s)

    def clears(self, reason: str, mode: Mode, armed: bool) -> Mode | Decision | None:
        """The condition of failsafe ``reason`` has gone. A failsafe that clears with its
        condition is dropped; if it was the one in force, the most severe failsafe still
        failing is returned to carry out (PX4 re-selects), else the mode to go back to when
        the vehicle is still (armed) in the mode the failsafe set. None: nothing to do."""
        self.failing.discard(reason)
        d = self.active.get(reason)
        if d is not None and d.clear == ClearCondition.WHEN_CONDITION_CLEARS:
            del self.active[reason]
        f = self.in_force
        if f is None or f.reason != reason or \
                f.decision.clear != ClearCondition.WHEN_CONDITION_CLEARS:
            return None
        self.in_force, self.reason = None, None
        self.delayed = self.delay_until_s = None
        if not armed or mode != f.mode:
            return None
        rest = [a for r, a in self.active.items() if r in self.failing
                and self._acts(a, f.user_mode, armed)]     # as if back in the user's mode
        if rest:
            self._user_mode = f.user_mode
            return max(rest, key=lambda a: SEVERITY[a.action])
        return f.user_mode

    def takeover(self) -> None:
        """A mode command (PX4's user takeover): the failsafe in force and a delayed action
        end, failsafes whose condition has gone are dropped; the last reason stays reported."""
        self.in_force, self.delayed, self.delay_until_s = None, None, None
        self.active = {r: a for r, a in self.active.items() if r in self.failing}

    def reset(self) -> None:
        """Arming: no failsafe."""
        self.in_force, self.delayed, self.delay_until_s = None, None, None
        self.active, self.failing, self.reason = {}, set(), None


#: How an action is announced ("Failsafe: ..., landing").
ACTION_WORDS = {Action.HOLD: "holding", Action.POSCTL: "holding position",
                Action.RTL: "returning", Action.LAND: "landing",
                Action.TERMINATE: "terminating flight", Action.DISARM: "disarming"}

_DLL_ACTIONS = {0: Action.NONE, 1: Action.HOLD, 2: Action.RTL, 3: Action.LAND,
                5: Action.TERMINATE, 6: Action.DISARM}
_GF_ACTIONS = {0: Action.NONE, 1: Action.WARN, 2: Action.HOLD, 3: Action.RTL,
               4: Action.TERMINATE, 5: Action.LAND}
_OBL_ACTIONS = {0: Action.POSCTL, 1: Action.POSCTL, 2: Action.POSCTL, 3: Action.RTL,
                4: Action.LAND, 5: Action.HOLD, 6: Action.TERMINATE, 7: Action.DISARM}


def datalink_action(nav_dll_act: int) -> Action:
    """``NAV_DLL_ACT`` -> action; an unknown value (e.g. 4) is taken as Hold, the safe choice."""
    return _DLL_ACTIONS.get(int(nav_dll_act), Action.HOLD)


def geofence_action(gf_action: int) -> Action:
    """``GF_ACTION`` -> action; unknown values warn."""
    return _GF_ACTIONS.get(int(gf_action), Action.WARN)


def offboard_loss_action(com_obl_rc_act: int) -> Action:
    """``COM_OBL_RC_ACT`` -> action; unknown values hold position."""
    return _OBL_ACTIONS.get(int(com_obl_rc_act), Action.POSCTL)


def low_battery_action(com_low_bat_act: int, charge_state: int) -> Action:
    """``COM_LOW_BAT_ACT`` and a MAV_BATTERY_CHARGE_STATE -> action (PX4 numbering)."""
    crit = charge_state == mavlink.MAV_BATTERY_CHARGE_STATE_CRITICAL
    emerg = charge_state >= mavlink.MAV_BATTERY_CHARGE_STATE_EMERGENCY
    act = int(com_low_bat_act)
    if not (crit or emerg) or act == 0:
        return Action.WARN if charge_state >= mavlink.MAV_BATTERY_CHARGE_STATE_LOW \
            else Action.NONE
    if act == 1:
        return Action.RTL
    if act == 2:
        return Action.LAND
    if act == 3:
        return Action.LAND if emerg else Action.RTL
    return Action.WARN


class DataLinkMonitor:
    """GCS link loss and regain from GCS HEARTBEAT arrival times."""

    def __init__(self) -> None:
        self.lost = False

    def update(self, t_s: float, wall_s: float, last_hb_t_s: float | None,
               last_hb_wall_s: float | None, loss_t_s: float, nav_dll_act: int,
               in_land: bool) -> Decision | None:
        """One check. ``t_s``/``wall_s``: now in simulated / wall (monotonic) time (s);
        ``last_hb_*``: when the last GCS heartbeat arrived (None: never, so never lost);
        ``loss_t_s``: ``COM_DL_LOSS_T`` (s, simulated). Returns the loss decision once when
        the link goes (action per ``NAV_DLL_ACT``; none while landing) and a ``clears``
        decision once when it returns."""
        if last_hb_t_s is None or last_hb_wall_s is None:
            return None
        silent = t_s - last_hb_t_s > loss_t_s and wall_s - last_hb_wall_s > DLL_WALL_GRACE_S
        if silent and not self.lost:
            self.lost = True
            act = Action.NONE if in_land else datalink_action(nav_dll_act)
            words = f", {ACTION_WORDS[act]}" if act in ACTION_WORDS else ""
            return Decision(act, "datalink", f"GCS connection lost{words}",
                            mavlink.MAV_SEVERITY_CRITICAL, clear=_clear_for(act, True))
        if not silent and self.lost:
            self.lost = False
            return Decision(Action.NONE, "datalink", "GCS connection regained",
                            mavlink.MAV_SEVERITY_INFO, clears=True)
        return None


class BatteryMonitor:
    """Battery warning levels (MAV_BATTERY_CHARGE_STATE) turned into ``COM_LOW_BAT_ACT``
    actions, each level once. The level at arming is taken as known: only a worse one acts
    (PX4 only warns about a battery that was already low when it armed)."""

    def __init__(self) -> None:
        self.level = mavlink.MAV_BATTERY_CHARGE_STATE_OK

    def armed(self, charge_state: int) -> None:
        """Remember the level at arming."""
        self.level = max(int(charge_state), mavlink.MAV_BATTERY_CHARGE_STATE_OK)

    def reset(self) -> None:
        """A fresh pack."""
        self.level = mavlink.MAV_BATTERY_CHARGE_STATE_OK

    def update(self, charge_state: int, com_low_bat_act: int) -> Decision | None:
        """A decision when the warning level got worse, else None."""
        if charge_state <= self.level:
            return None
        self.level = charge_state
        names = {mavlink.MAV_BATTERY_CHARGE_STATE_LOW: "low",
                 mavlink.MAV_BATTERY_CHARGE_STATE_CRITICAL: "critical",
                 mavlink.MAV_BATTERY_CHARGE_STATE_EMERGENCY: "dangerously low"}
        act = low_battery_action(com_low_bat_act, charge_state)
        words = f", {ACTION_WORDS[act]}" if act in ACTION_WORDS else ""
        sev = mavlink.MAV_SEVERITY_WARNING if charge_state == \
            mavlink.MAV_BATTERY_CHARGE_STATE_LOW else mavlink.MAV_SEVERITY_CRITICAL
        return Decision(act, "battery", f"Battery {names.get(charge_state, 'low')}{words}", sev)


def offboard_land_due(t_s: float, fallback_since_s: float | None, land_after_s: float) -> bool:
    """Whether an offboard-loss hold fallback that began at ``fallback_since_s`` (simulated
    s; None: none) has lasted ``QT_OBL_LAND_T`` = ``land_after_s`` (<= 0: never) at ``t_s``."""
    return fallback_since_s is not None and land_after_s > 0 and \
        t_s - fallback_since_s >= land_after_s


def offboard_check(t_s: float, mode: Mode, fresh: bool, in_force: ActiveFailsafe | None,
                   com_obl_rc_act: int, land_after_s: float) -> Decision | None:
    """The offboard-loss failsafe at ``t_s``: in Offboard without ``fresh`` setpoints the
    ``COM_OBL_RC_ACT`` fallback (it clears when setpoints return); while that fallback is in
    force, a ``clears`` decision once they are back, or Land once a hold fallback lasted
    ``QT_OBL_LAND_T`` = ``land_after_s`` (``offboard_land_due``). None otherwise."""
    if mode == Mode.OFFBOARD and not fresh:
        act = offboard_loss_action(com_obl_rc_act)
        return Decision(act, "offboard", "Failsafe: offboard setpoints lost, "
                        + ACTION_WORDS.get(act, ""),
                        clear=ClearCondition.WHEN_CONDITION_CLEARS)
    if in_force is None or in_force.reason != "offboard":
        return None
    if fresh:
        return Decision(Action.NONE, "offboard", "Offboard setpoints regained",
                        mavlink.MAV_SEVERITY_INFO, clears=True)
    if mode == in_force.mode and mode in (Mode.HOLD, Mode.POSCTL) and \
            offboard_land_due(t_s, in_force.since_s, land_after_s):
        return Decision(Action.LAND, "offboard_land",
                        "Failsafe: offboard setpoints still lost, landing")
    return None


class GeofenceMonitor:
    """Geofence breaches: a decision once per breach (``GF_ACTION``; none at all with 0)."""

    def __init__(self) -> None:
        self.breached = False

    def update(self, why: str | None, gf_action: int) -> Decision | None:
        """``why``: the fence broken in words (None: inside)."""
        if not why:
            self.breached = False
            return None
        if self.breached:
            return None
        self.breached = True
        if gf_action == 0:          # PX4: no geofence checks at all with GF_ACTION 0
            return None
        return Decision(geofence_action(gf_action), "geofence", f"Geofence breached: {why}",
                        mavlink.MAV_SEVERITY_CRITICAL)


class PositionMonitor:
    """Loss and return of the horizontal position estimate (the position-loss failsafe)."""

    def __init__(self) -> None:
        self.lost = False

    def update(self, aided: bool, eph_m: float, eph_limit_m: float) -> Decision | None:
        """One check: ``aided`` (the estimator still dead-reckons within EKF2_NOAID_TOUT),
        ``eph_m`` its horizontal 1-sigma uncertainty against ``COM_POS_FS_EPH`` =
        ``eph_limit_m`` (m; <= 0: not checked). The Land decision once when the estimate is
        lost, a ``clears`` decision once when it is back."""
        ok = aided and (eph_limit_m <= 0 or eph_m <= eph_limit_m)
        if not ok and not self.lost:
            self.lost = True
            return Decision(Action.LAND, "position", "Failsafe: no position estimate, "
                            "descending", mavlink.MAV_SEVERITY_CRITICAL,
                            clear=ClearCondition.WHEN_CONDITION_CLEARS)
        if ok and self.lost:
            self.lost = False
            return Decision(Action.NONE, "position", "Position estimate regained",
                            mavlink.MAV_SEVERITY_INFO, clears=True)
        return None


class ManualControlMonitor:
    """Manual control (MANUAL_CONTROL sticks) loss and regain, as PX4's failsafe.cpp judges
    ``manual_control_signal_lost``: the failsafe condition is "lost, armed, not lost when it
    armed, not in an excepted mode" (and, here, in the air: on the ground the commander runs
    no failsafe); it acts when that condition starts, e.g. at liftoff with the sticks gone."""

    def __init__(self) -> None:
        self.lost = True               # no sticks yet
        self.lost_at_arming = True     # PX4: ignored until sticks were seen since arming
        self.seen = False              # any stick input ever (for the lost/regained texts)
        self.fired = False             # the action was returned for this loss
        self.lost_since_s: float | None = None

    def update(self, t_s: float, fresh: bool, armed: bool, excepted: bool, nav_rcl_act: int,
               rc_in_mode: int, flying: bool = True) -> Decision | None:
        """One check at ``t_s`` (simulated s): ``fresh`` stick input present (within
        ``COM_RC_LOSS_T``), ``armed``, ``excepted`` (``COM_RCL_EXCEPT`` covers the mode),
        ``flying`` (off the ground).
        Returns the loss decision (action per ``NAV_RCL_ACT``) once when the failsafe
        condition starts, a plain "lost" notice when sticks go without it, and a ``clears``
        decision once when they return after a loss."""
        was_lost = self.lost
        self.lost = not fresh
        if not armed or not self.lost:
            # while disarmed the state at arming is tracked; sticks seen: no longer optional
            self.lost_at_arming = self.lost
        if not self.lost or not armed:
            self.fired = False
        # the condition's rising edge, once per loss (PX4's checkFailsafe: a mode change that
        # ends the action does not bring it back while the sticks stay lost)
        started = self.lost and armed and flying and not self.lost_at_arming \
            and not excepted and rc_in_mode != 4 and not self.fired
        self.fired = self.fired or started
        out = None
        if self.lost and not was_lost:
            self.lost_since_s = t_s
        if started:
            act = datalink_action(nav_rcl_act)
            words = f", {ACTION_WORDS[act]}" if act in ACTION_WORDS else ""
            out = Decision(act, "manual", f"Manual control lost{words}",
                           mavlink.MAV_SEVERITY_CRITICAL, clear=_clear_for(act, True))
        elif self.lost and not was_lost and self.seen:
            out = Decision(Action.NONE, "manual", "Manual control lost",
                           mavlink.MAV_SEVERITY_WARNING)
        elif not self.lost and was_lost and self.seen:
            gone = t_s - self.lost_since_s if self.lost_since_s is not None else 0.0
            out = Decision(Action.NONE, "manual", f"Manual control regained after {gone:.1f} s",
                           mavlink.MAV_SEVERITY_INFO, clears=True)
        if not self.lost:
            self.seen = True
        return out
