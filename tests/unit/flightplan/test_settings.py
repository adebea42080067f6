"""flightplan.settings: the one navigator-settings type and its check against param bounds."""

import numpy as np
import pytest

from flightplan.nav_params import NAV_PARAMS
from flightplan.settings import SETTING_PARAM, NavigatorSettings


def test_defaults_are_the_nav_params_defaults():
    s = NavigatorSettings()
    for p in NAV_PARAMS:
        if p.nav_key and p.nav_key != "ramp":
            assert getattr(s, p.nav_key) == pytest.approx(float(p.default)), p.name
    assert s.checked() == s


@pytest.mark.parametrize("field,value,words", [
    ("v_cr_mps", 0.0, "MPC_XY_CRUISE"),
    ("v_cr_mps", 25.0, "[0.1, 20] m/s"),
    ("takeoff_alt_m", 0.0, "> 0 m"),
    ("t_alter_s", -1.0, ">= 0"),
    ("ramp", "square", "unknown ramp"),
    ("climb_rate_mps", "2", "must be a number"),
    ("climb_rate_mps", True, "must be a number"),
    ("corner_radius_m", float("nan"), "finite"),
    ("corner_lat_acc_mps2", 0.0, "> 0"),
])
def test_bad_values_name_the_field(field, value, words):
    with pytest.raises(ValueError) as e:
        NavigatorSettings(**{field: value}).checked()
    assert str(e.value).startswith(field + ":")
    assert words in str(e.value)


def test_vehicle_bounds_override_the_table():
    fast = NavigatorSettings(v_cr_mps=15.0)
    assert fast.checked().v_cr_mps == 15.0
    with pytest.raises(ValueError, match=r"\[0.1, 12\] m/s"):
        fast.checked(bounds={"MPC_XY_CRUISE": (0.1, 12.0)})


def test_zero_is_allowed_only_where_it_means_something():
    s = NavigatorSettings(t_alter_s=0, rtl_return_alt_m=0, corner_radius_m=0).checked()
    assert (s.t_alter_s, s.rtl_return_alt_m, s.corner_radius_m) == (0.0, 0.0, 0.0)
    assert set(SETTING_PARAM) <= set(NavigatorSettings._fields)


def test_numpy_numbers_are_numbers_but_bools_are_not():
    from flightplan import checks

    assert checks.direction("dir", np.int64(-1)) == -1
    assert checks.finite("v", np.int32(3), strict=True) == 3.0
    with pytest.raises(ValueError, match="must be a number"):
        checks.finite("v", np.bool_(True), strict=True)
