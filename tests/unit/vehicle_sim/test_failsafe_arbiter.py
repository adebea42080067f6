"""The failsafe arbiter (vehicle_sim.commander.failsafe.FailsafeArbiter), PX4's
commander/failsafe/framework.cpp: actions ranked by severity, the hold delay, the clearing rules
and user takeover; then, through the commander, what the ranking changes in flight."""

from __future__ import annotations

import numpy as np

from tests.unit.vehicle_sim.test_commander import airborne, texts
from vehicle_sim.commander.failsafe import (
    SEVERITY,
    Action,
    ClearCondition,
    Decision,
    FailsafeArbiter,
)
from vehicle_sim.commander.types import Mode

REVERTS = ClearCondition.WHEN_CONDITION_CLEARS
STAYS = ClearCondition.ON_MODE_CHANGE_OR_DISARM


def dec(action: Action, reason: str, clear: ClearCondition = STAYS) -> Decision:
    return Decision(action, reason, f"{reason}: {action.value}", clear=clear)


def carried(a: FailsafeArbiter, d: Decision | None, before: Mode, after: Mode,
            t_s: float = 0.0) -> None:
    """What the commander does with a decision to carry out: switch, then ``engage``."""
    assert d is not None
    a.engage(d, before, after, True, t_s)


def test_severity_follows_px4_action_order():
    order = [Action.NONE, Action.WARN, Action.POSCTL, Action.HOLD, Action.RTL, Action.LAND,
             Action.DISARM, Action.TERMINATE]
    assert [SEVERITY[x] for x in order] == sorted(SEVERITY[x] for x in order)
    assert len(set(SEVERITY.values())) == len(order)


def test_only_a_more_severe_failsafe_acts_over_the_one_in_force():
    a = FailsafeArbiter()
    rtl = dec(Action.RTL, "battery")
    assert a.trigger(rtl, Mode.MISSION, True, 1.0) is rtl
    carried(a, rtl, Mode.MISSION, Mode.RTL)
    assert a.trigger(dec(Action.HOLD, "datalink"), Mode.RTL, True, 2.0) is None   # milder
    assert a.trigger(dec(Action.RTL, "geofence"), Mode.RTL, True, 3.0) is None    # as severe
    land = dec(Action.LAND, "battery2")
    assert a.trigger(land, Mode.RTL, True, 4.0) is land
    assert a.reason == "battery" and a.in_force.decision is rtl


def test_nothing_acts_disarmed_as_a_warning_or_while_landing_but_disarm_and_terminate():
    a = FailsafeArbiter()
    assert a.trigger(dec(Action.RTL, "battery"), Mode.HOLD, False, 0.0) is None
    assert a.trigger(dec(Action.WARN, "geofence"), Mode.HOLD, True, 0.0) is None
    assert a.trigger(dec(Action.NONE, "manual"), Mode.HOLD, True, 0.0) is None
    assert a.trigger(dec(Action.RTL, "datalink"), Mode.LAND, True, 0.0) is None
    term = dec(Action.TERMINATE, "geofence2", ClearCondition.NEVER)
    assert a.trigger(term, Mode.LAND, True, 0.0) is term


def test_a_failsafe_that_clears_with_its_condition_resumes_the_interrupted_mode():
    a = FailsafeArbiter()
    hold = dec(Action.HOLD, "datalink", REVERTS)
    carried(a, a.trigger(hold, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.HOLD)
    assert a.clears("manual", Mode.HOLD, True) is None          # not the one in force
    assert a.clears("datalink", Mode.HOLD, True) == Mode.MISSION
    assert a.in_force is None and a.reason is None


def test_no_resume_after_a_mode_change_or_for_a_failsafe_that_stays():
    a = FailsafeArbiter()
    hold = dec(Action.HOLD, "datalink", REVERTS)
    carried(a, a.trigger(hold, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.HOLD)
    assert a.clears("datalink", Mode.RTL, True) is None         # not in the mode it set
    rtl = dec(Action.RTL, "datalink")
    carried(a, a.trigger(rtl, Mode.MISSION, True, 1.0), Mode.MISSION, Mode.RTL)
    assert a.clears("datalink", Mode.RTL, True) is None         # Return stays
    assert a.in_force.decision is rtl and a.reason == "datalink"


def test_user_takeover_ends_the_failsafe_in_force():
    a = FailsafeArbiter()
    hold = dec(Action.HOLD, "datalink", REVERTS)
    carried(a, a.trigger(hold, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.HOLD)
    a.takeover()
    assert a.in_force is None and a.reason == "datalink"        # still reported
    assert a.clears("datalink", Mode.HOLD, True) is None        # nothing to resume
    # a milder failsafe acts again once the one in force was taken over from
    pos = dec(Action.POSCTL, "offboard", REVERTS)
    assert a.trigger(pos, Mode.OFFBOARD, True, 2.0) is pos


def descend_over(first: Decision, user_mode: Mode, first_mode: Mode) -> FailsafeArbiter:
    """An arbiter with ``first`` carried out in ``user_mode`` (to ``first_mode``), then the
    position loss's Descend over it."""
    a = FailsafeArbiter()
    carried(a, a.trigger(first, user_mode, True, 0.0), user_mode, first_mode)
    land = dec(Action.LAND, "position", REVERTS)
    carried(a, a.trigger(land, first_mode, True, 1.0), first_mode, Mode.LAND)
    return a


def test_an_escalation_keeps_the_mode_the_first_failsafe_interrupted():
    a = descend_over(dec(Action.POSCTL, "offboard", REVERTS), Mode.OFFBOARD, Mode.POSCTL)
    assert a.clears("offboard", Mode.LAND, True) is None       # setpoints back meanwhile
    assert a.clears("position", Mode.LAND, True) == Mode.OFFBOARD


def test_the_most_severe_failing_condition_is_selected_when_one_triggers():
    a = FailsafeArbiter()
    rtl = dec(Action.RTL, "battery")
    carried(a, a.trigger(rtl, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.RTL)
    a.takeover()                                 # the pilot flies the mission on
    # as PX4's getSelectedAction: the battery's Return (its condition lasts) outranks Hold
    assert a.trigger(dec(Action.HOLD, "datalink", REVERTS), Mode.MISSION, True, 1.0) is rtl


def test_when_the_failsafe_in_force_clears_a_failing_one_takes_over():
    hold = dec(Action.HOLD, "manual", REVERTS)
    a = descend_over(hold, Mode.MISSION, Mode.HOLD)
    then = a.clears("position", Mode.LAND, True)
    assert then is hold                          # the sticks are still lost: hold
    carried(a, then, Mode.LAND, Mode.HOLD, 2.0)
    assert a.in_force.user_mode == Mode.MISSION  # ... and its clearing resumes the mission
    assert a.clears("manual", Mode.HOLD, True) == Mode.MISSION


def test_a_cleared_condition_does_not_come_back():
    a = FailsafeArbiter()
    hold = dec(Action.HOLD, "manual", REVERTS)
    carried(a, a.trigger(hold, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.HOLD)
    a.takeover()
    assert a.clears("manual", Mode.MISSION, True) is None
    rtl = dec(Action.RTL, "geofence")
    carried(a, a.trigger(rtl, Mode.MISSION, True, 1.0), Mode.MISSION, Mode.RTL)
    a.takeover()
    assert a.clears("geofence", Mode.MISSION, True) is None     # back inside
    a.takeover()                                                # dropped at a mode change
    assert a.trigger(dec(Action.HOLD, "datalink"), Mode.MISSION, True, 2.0).reason == \
        "datalink"


def test_reset_at_arming_forgets_everything():
    a = FailsafeArbiter()
    rtl = dec(Action.RTL, "battery")
    carried(a, a.trigger(rtl, Mode.MISSION, True, 0.0), Mode.MISSION, Mode.RTL)
    a.reset()
    assert a.in_force is None and a.reason is None and not a.active and not a.failing
    hold = dec(Action.HOLD, "datalink")
    assert a.trigger(hold, Mode.MISSION, True, 1.0) is hold


def test_engage_disarmed_keeps_nothing_in_force():
    a = FailsafeArbiter()
    d = dec(Action.DISARM, "datalink")
    a.engage(a.trigger(d, Mode.HOLD, True, 0.0), Mode.HOLD, Mode.HOLD, False, 0.0)
    assert a.in_force is None and a.reason == "datalink"


def test_hold_delay_holds_first_then_carries_out_the_action():
    a = FailsafeArbiter(delay_s=5.0)
    rtl = dec(Action.RTL, "battery")
    first = a.trigger(rtl, Mode.MISSION, True, 10.0)
    assert first.action == Action.HOLD and first.reason == "battery"
    assert "in 5 s: holding" in first.text
    carried(a, first, Mode.MISSION, Mode.HOLD, 10.0)
    assert a.due(14.9, True) is None
    assert a.trigger(dec(Action.RTL, "geofence"), Mode.HOLD, True, 12.0) is None  # pending
    assert a.due(15.0, True) is rtl
    carried(a, rtl, Mode.HOLD, Mode.RTL, 15.0)
    assert a.in_force.user_mode == Mode.MISSION and a.due(20.0, True) is None


def test_hold_delay_is_cancelled_by_a_takeover_or_by_the_condition_clearing():
    a = FailsafeArbiter(delay_s=5.0)
    carried(a, a.trigger(dec(Action.RTL, "battery"), Mode.MISSION, True, 0.0),
            Mode.MISSION, Mode.HOLD)
    a.takeover()
    assert a.due(10.0, True) is None
    a = FailsafeArbiter(delay_s=5.0)
    land = dec(Action.LAND, "position", REVERTS)
    carried(a, a.trigger(land, Mode.MISSION, True, 20.0), Mode.MISSION, Mode.HOLD, 20.0)
    assert a.clears("position", Mode.HOLD, True) == Mode.MISSION
    assert a.due(30.0, True) is None


def test_hold_delay_never_delays_hold_disarm_or_terminate():
    for act in (Action.HOLD, Action.DISARM, Action.TERMINATE):
        a = FailsafeArbiter(delay_s=5.0)
        d = dec(act, "datalink")
        assert a.trigger(d, Mode.MISSION, True, 0.0) is d


# --- through the commander ----------------------------------------------------------------
def test_a_milder_failsafe_does_not_interrupt_a_return_in_force():
    """Battery critical returns (COM_LOW_BAT_ACT 3); the GCS link lost on the way with
    NAV_DLL_ACT 1 (Hold) is announced but does not stop the return (PX4: Return outranks
    Hold). Before the arbiter, the later Hold won and the vehicle stopped on its way home."""
    c, f = airborne(low_bat_action=3, dl_loss_action=1, dl_loss_timeout_s=3.0)
    c.reposition(np.array([60.0, 0.0, -10.0]), None)
    f.run(15.0, heartbeat=True)
    f.battery = 0.06
    f.run(0.5, heartbeat=True)
    assert c.mode == Mode.RTL and c.failsafe == "battery"
    f.run(5.0)                                   # no GCS heartbeat for > COM_DL_LOSS_T
    assert any("GCS connection lost" in t for t in texts(c))
    assert c.mode == Mode.RTL and c.failsafe == "battery"
