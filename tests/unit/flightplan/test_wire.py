"""flightplan.wire and flightplan.px4: the codecs and vocabulary both sides share."""

import math

import pytest
from pymavlink.dialects.v20 import common as mavlink

from flightplan import px4, wire


@pytest.mark.parametrize("frame,x,y,wx,wy", [
    (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, 53.1467, 8.1811, 531467000, 81811000),
    (mavlink.MAV_FRAME_GLOBAL, -33.5, 151.25, -335000000, 1512500000),
    (mavlink.MAV_FRAME_LOCAL_NED, 12.5, -3.25, 125000, -32500),
    # PX4: a MISSION-frame item's x/y are its param5/param6, not scaled
    (mavlink.MAV_FRAME_MISSION, 3.0, 7.0, 3, 7),
])
def test_mission_item_int_xy_scaling_by_frame(frame, x, y, wx, wy):
    assert wire.encode_mission_xy(frame, x, y) == (wx, wy)
    bx, by = wire.decode_mission_xy(frame, wx, wy)
    assert bx == pytest.approx(x, abs=1e-7) and by == pytest.approx(y, abs=1e-7)


def test_mission_item_int_non_finite_position_goes_as_zero():
    assert wire.encode_mission_xy(mavlink.MAV_FRAME_GLOBAL_INT, math.nan, math.inf) == (0, 0)


def test_int32_param_bit_cast_round_trips():
    for v in (0, 1, -1, 2**31 - 1, -(2**31), 123456):
        assert wire.decode_value(mavlink.MAV_PARAM_TYPE_INT32,
                                 wire.encode_value(mavlink.MAV_PARAM_TYPE_INT32, v)) == v
    with pytest.raises(ValueError, match="INT32"):
        wire.encode_value("INT32", 2**31)


def test_px4_custom_mode_packing_and_names():
    for name, (main, sub) in px4.PX4_MODES.items():
        cm = px4.pack_custom_mode(main, sub)
        assert px4.unpack_custom_mode(cm) == (main, sub)
        full = px4.px4_mode_name(cm)
        assert full.endswith(name) or (name == "HOLD" and full == "AUTO.LOITER"), (name, full)
    assert px4.pack_custom_mode(4, 4) == (4 << 16) | (4 << 24)
    assert px4.px4_mode_name(px4.pack_custom_mode(4, 9)) == "AUTO"
    assert px4.px4_mode_name(px4.pack_custom_mode(9, 1)) == "9/1"


def test_fence_and_rally_items_round_trip():
    from flightplan import fence

    shapes = [fence.GeoCircle(53.1, 8.2, 40.0, True),
              fence.GeoPolygon(((53.0, 8.0), (53.0, 8.1), (53.1, 8.1), (53.1, 8.0)), False)]
    items = fence.fence_to_items(shapes)
    assert [it.command for it in items] == [
        mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION] + [
        mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION] * 4
    assert [it.seq for it in items] == list(range(5)) and items[1].param1 == 4.0
    assert fence.fence_from_items(items) == shapes
    bad = [*items, fence.rally_to_items([(53.0, 8.0, 5.0)])[0]]
    with pytest.raises(ValueError, match="fence item 0: unsupported command 5100"):
        fence.fence_from_items(bad)
    assert fence.fence_from_items(bad, strict=False) == shapes
    pts = [(53.0, 8.0, 5.0), (53.2, 8.3, 12.5)]
    rally = fence.rally_to_items(pts)
    assert all(it.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT for it in rally)
    assert fence.rally_from_items(rally) == pts
