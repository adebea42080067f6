"""The ground station's number fields (command line, param editor, settings form, MAVProxy
fence files, param files) read numbers with ``flightplan.checks.finite``: one rule and one
wording for "not a number" and "not finite", naming the field."""

from __future__ import annotations

import pytest

from flightplan.param_file import ParamFileError, read_param_file
from flightplan.settings import NavigatorSettings
from gcs.cli.common import InputError, number
from gcs.formats.mavproxy_fence import _num
from gcs.tui.screens.settings_form import build_settings
from gcs.tui.widgets.params.param_table import check_value


def settings_with(key: str, text: str) -> NavigatorSettings:
    base = NavigatorSettings()
    values = {k: str(v) for k, v in base._asdict().items()}
    values[key] = text
    return build_settings(values, base)


def param_file(tmp_path, text: str):
    p = tmp_path / "bad.params"
    p.write_text(f"1 1 TRJ_KP_XY {text} 9\n")
    return read_param_file(p)


READERS = [
    ("param set: VALUE", InputError, lambda t, _: number(t, "param set: VALUE")),
    ("line 3: lat", ValueError, lambda t, _: _num("line 3", "lat", t)),
    ("MPC_XY_CRUISE", ValueError, lambda t, _: check_value("MPC_XY_CRUISE", 5.0, t)),
    ("v_cr_mps", ValueError, lambda t, _: settings_with("v_cr_mps", t)),
    ("bad.params:1: value", ParamFileError, lambda t, tmp: param_file(tmp, t)),
]


@pytest.mark.parametrize("name, error, read", READERS, ids=[r[0] for r in READERS])
def test_every_number_field_words_its_refusal_the_same(tmp_path, name, error, read):
    with pytest.raises(error) as bad:
        read("fast", tmp_path)
    assert str(bad.value).endswith(f"{name}: must be a number (got 'fast')")
    with pytest.raises(error) as inf:
        read("inf", tmp_path)
    assert str(inf.value).endswith(f"{name}: must be finite (got inf)")
