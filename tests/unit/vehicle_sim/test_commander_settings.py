"""The commander's settings built from the params, and the land detector's verdicts."""

from __future__ import annotations

from flightplan.settings import NavigatorSettings
from vehicle_sim.commander.land_detector import LANDED_CONFIRM_S, detect_landing
from vehicle_sim.commander.settings import FailsafeSettings
from vehicle_sim.commander.types import LandedState
from vehicle_sim.params.store import ParamStore


def test_failsafe_defaults_are_the_param_defaults():
    assert FailsafeSettings.from_params(ParamStore().get) == FailsafeSettings()


def test_navigator_settings_from_the_params_are_the_defaults():
    assert NavigatorSettings(**ParamStore().nav_settings()) == NavigatorSettings()


def test_failsafe_settings_follow_a_param_change():
    store = ParamStore()
    store.set("GF_ACTION", 3)
    store.set("COM_DL_LOSS_T", 20)
    fs = FailsafeSettings.from_params(store.get)
    assert fs.gf_action == 3 and fs.dl_loss_timeout_s == 20.0


def _step(t, on_ground, landed, since=None, took_off=True, armed_since=0.0, height=0.0):
    return detect_landing(t, on_ground, height, landed, since, took_off, armed_since, False,
                          2.0, 10.0)


def test_landing_is_confirmed_after_the_delay_then_disarms():
    d = _step(10.0, True, LandedState.LANDING)
    assert d.landed_state == LandedState.LANDING and d.ground_since_s == 10.0 and not d.disarm
    d = _step(10.0 + LANDED_CONFIRM_S + 0.01, True, LandedState.LANDING, since=10.0)
    assert d.landed_state == LandedState.ON_GROUND and d.landed_now
    assert d.texts == ("Landing detected",) and not d.disarm
    d = _step(12.5, True, LandedState.ON_GROUND, since=10.0)
    assert d.disarm == "Disarmed after landing" and not d.landed_now


def test_no_takeoff_disarms_after_the_preflight_time_and_flight_is_detected():
    d = _step(10.5, True, LandedState.ON_GROUND, since=0.0, took_off=False)
    assert d.disarm == "Disarmed: no takeoff"
    d = _step(3.0, False, LandedState.ON_GROUND, took_off=False, height=0.6)
    assert d.took_off and d.landed_state == LandedState.IN_AIR
    assert d.texts == ("Takeoff detected",) and d.ground_since_s is None
