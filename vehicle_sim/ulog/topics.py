"""The PX4 uORB topics vehicle-sim logs, laid out as PX4's message generator lays them out
(PX4 Tools/msg/px_generate_uorb_topic_helper.py): the fields of the msg definition (PX4
msg/versioned/*.msg, msg/MissionResult.msg) sorted by the size of their element type, largest
first and otherwise in definition order, and a ``_padding0`` byte array at the end up to a
multiple of 8 bytes.  A ULog format message names them in that order; a data message carries
them packed little-endian, without the trailing padding (as PX4's logger writes them).

Units and frames are PX4's: positions m NED, velocities m/s, angles rad, quaternions (w, x, y,
z) body FRD -> NED, latitude/longitude deg, altitude m AMSL, timestamps us since boot.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

__all__ = ["Topic", "TOPICS", "topic"]

# msg type -> (C type as a ULog format names it, struct code, size in bytes)
_TYPES: dict[str, tuple[str, str, int]] = {
    "uint64": ("uint64_t", "Q", 8), "int64": ("int64_t", "q", 8), "float64": ("double", "d", 8),
    "uint32": ("uint32_t", "I", 4), "int32": ("int32_t", "i", 4), "float32": ("float", "f", 4),
    "uint16": ("uint16_t", "H", 2), "int16": ("int16_t", "h", 2),
    "uint8": ("uint8_t", "B", 1), "int8": ("int8_t", "b", 1), "bool": ("bool", "?", 1),
}
_ALIGN = 8                       # PX4 pads every topic struct to 8 bytes (its uint64 timestamp)


@dataclass(frozen=True)
class Topic:
    """One uORB topic: its fields as (msg type, name, array length or 0) in msg order."""

    name: str
    msg_fields: tuple[tuple[str, str, int], ...]
    fields: tuple[tuple[str, str, int], ...] = field(init=False)   # PX4's sorted order
    padding: int = field(init=False)                                # trailing bytes
    packer: struct.Struct = field(init=False)
    _plan: tuple = field(init=False, repr=False)                    # (name, n, conv, default)

    def __post_init__(self) -> None:
        if not self.msg_fields or self.msg_fields[0][:2] != ("uint64", "timestamp"):
            raise ValueError(f"{self.name}: the first field must be uint64 timestamp")
        ordered = tuple(sorted(self.msg_fields, key=lambda f: -_TYPES[f[0]][2]))
        size = sum(_TYPES[t][2] * max(1, n) for t, _, n in ordered)
        object.__setattr__(self, "fields", ordered)
        object.__setattr__(self, "padding", (-size) % _ALIGN)
        codes = "".join(f"{max(1, n)}{_TYPES[t][1]}" if n else _TYPES[t][1]
                        for t, _, n in ordered)
        object.__setattr__(self, "packer", struct.Struct("<" + codes))
        plan = []
        for t, name, n in ordered:
            conv = float if t.startswith("float") else bool if t == "bool" else int
            plan.append((name, n, conv, [conv(0)] * n if n else conv(0)))
        object.__setattr__(self, "_plan", tuple(plan))

    def format_text(self) -> str:
        """The ULog format message body: ``name:type field;...`` (padding included)."""
        parts = [f"{_TYPES[t][0]}[{n}] {name}" if n else f"{_TYPES[t][0]} {name}"
                 for t, name, n in self.fields]
        if self.padding:
            parts.append(f"uint8_t[{self.padding}] _padding0")
        return f"{self.name}:" + "".join(p + ";" for p in parts)

    def pack(self, values: dict) -> bytes:
        """The data bytes of one sample (trailing padding left out); a field missing from
        ``values`` is 0 (false), an array field takes a sequence of its length."""
        flat: list = []
        for name, n, conv, default in self._plan:
            v = values.get(name)
            if v is None:
                if n:
                    flat.extend(default)
                else:
                    flat.append(default)
            elif n:
                flat.extend([conv(x) for x in v])
            else:
                flat.append(conv(v))
        return self.packer.pack(*flat)


def _f(spec: str) -> tuple[tuple[str, str, int], ...]:
    """Fields from ``"type name; type[n] name; ..."`` (msg types)."""
    out = []
    for part in spec.split(";"):
        part = part.strip()
        if not part:
            continue
        typ, name = part.split()
        n = 0
        if "[" in typ:
            typ, n_txt = typ[:-1].split("[")
            n = int(n_txt)
        if typ not in _TYPES:
            raise ValueError(f"{name}: unknown msg type {typ!r}")
        out.append((typ, name, n))
    return tuple(out)


# PX4 msg/versioned/VehicleLocalPosition.msg (also vehicle_local_position_groundtruth)
_LOCAL_POSITION = _f("""
    uint64 timestamp; uint64 timestamp_sample; bool xy_valid; bool z_valid; bool v_xy_valid;
    bool v_z_valid; float32 x; float32 y; float32 z; float32[2] delta_xy; uint8 xy_reset_counter;
    float32 delta_z; uint8 z_reset_counter; float32 vx; float32 vy; float32 vz; float32 z_deriv;
    float32[2] delta_vxy; uint8 vxy_reset_counter; float32 delta_vz; uint8 vz_reset_counter;
    float32 ax; float32 ay; float32 az; float32 heading; float32 heading_var;
    float32 unaided_heading; float32 delta_heading; uint8 heading_reset_counter;
    bool heading_good_for_control; float32 tilt_var; bool xy_global; bool z_global;
    uint64 ref_timestamp; float64 ref_lat; float64 ref_lon; float32 ref_alt;
    bool dist_bottom_valid; float32 dist_bottom; float32 dist_bottom_var;
    float32 delta_dist_bottom; uint8 dist_bottom_reset_counter; uint8 dist_bottom_sensor_bitfield;
    float32 eph; float32 epv; float32 evh; float32 evv; bool dead_reckoning; float32 vxy_max;
    float32 vz_max; float32 hagl_min; float32 hagl_max_z; float32 hagl_max_xy""")
# PX4 msg/versioned/VehicleAttitude.msg (also vehicle_attitude_groundtruth)
_ATTITUDE = _f("""uint64 timestamp; uint64 timestamp_sample; float32[4] q;
    float32[4] delta_q_reset; uint8 quat_reset_counter""")
# PX4 msg/versioned/VehicleGlobalPosition.msg (also vehicle_global_position_groundtruth)
_GLOBAL_POSITION = _f("""
    uint64 timestamp; uint64 timestamp_sample; float64 lat; float64 lon; float32 alt;
    float32 alt_ellipsoid; bool lat_lon_valid; bool alt_valid; float32 delta_alt;
    float32 delta_terrain; uint8 lat_lon_reset_counter; uint8 alt_reset_counter;
    uint8 terrain_reset_counter; float32 eph; float32 epv; float32 terrain_alt;
    bool terrain_alt_valid; bool dead_reckoning""")

TOPICS: tuple[Topic, ...] = (
    Topic("vehicle_local_position", _LOCAL_POSITION),
    Topic("vehicle_local_position_groundtruth", _LOCAL_POSITION),
    Topic("vehicle_attitude", _ATTITUDE),
    Topic("vehicle_attitude_groundtruth", _ATTITUDE),
    Topic("vehicle_global_position", _GLOBAL_POSITION),
    Topic("vehicle_global_position_groundtruth", _GLOBAL_POSITION),
    # PX4 msg/versioned/TrajectorySetpoint.msg
    Topic("trajectory_setpoint", _f("""uint64 timestamp; float32[3] position;
        float32[3] velocity; float32[3] acceleration; float32[3] jerk; float32 yaw;
        float32 yawspeed""")),
    # PX4 msg/versioned/VehicleAttitudeSetpoint.msg
    Topic("vehicle_attitude_setpoint", _f("""uint64 timestamp; float32 yaw_sp_move_rate;
        float32[4] q_d; float32[3] thrust_body; bool reset_integral;
        bool fw_control_yaw_wheel""")),
    # PX4 msg/versioned/VehicleStatus.msg
    Topic("vehicle_status", _f("""
        uint64 timestamp; uint64 armed_time; uint64 takeoff_time; uint8 arming_state;
        uint8 latest_arming_reason; uint8 latest_disarming_reason; uint64 nav_state_timestamp;
        uint8 nav_state_user_intention; uint8 nav_state; uint8 executor_in_charge;
        uint32 valid_nav_states_mask; uint32 can_set_nav_states_mask;
        uint16 failure_detector_status; uint8 hil_state; uint8 vehicle_type; bool failsafe;
        bool failsafe_and_user_took_over; uint8 failsafe_defer_state; bool gcs_connection_lost;
        uint8 gcs_connection_lost_counter; bool high_latency_data_link_lost; bool is_vtol;
        bool is_vtol_tailsitter; bool in_transition_mode; bool in_transition_to_fw;
        uint8 system_type; uint8 system_id; uint8 component_id; bool safety_button_available;
        bool safety_off; bool power_input_valid; bool usb_connected;
        bool open_drone_id_system_present; bool open_drone_id_system_healthy;
        bool parachute_system_present; bool parachute_system_healthy;
        bool avoidance_system_required; bool avoidance_system_valid;
        bool rc_calibration_in_progress; bool calibration_enabled;
        bool pre_flight_checks_pass""")),
    # PX4 msg/versioned/VehicleLandDetected.msg
    Topic("vehicle_land_detected", _f("""uint64 timestamp; bool freefall; bool ground_contact;
        bool maybe_landed; bool landed; bool in_ground_effect; bool in_descend;
        bool has_low_throttle; bool vertical_movement; bool horizontal_movement;
        bool rotational_movement; bool close_to_ground_or_skipped_check; bool at_rest""")),
    # PX4 msg/versioned/HomePosition.msg
    Topic("home_position", _f("""uint64 timestamp; float64 lat; float64 lon; float32 alt;
        float32 x; float32 y; float32 z; float32 roll; float32 pitch; float32 yaw;
        bool valid_alt; bool valid_hpos; bool valid_lpos; bool manual_home;
        uint32 update_count""")),
    # PX4 msg/MissionResult.msg
    Topic("mission_result", _f("""uint64 timestamp; uint16 mission_update_counter;
        uint16 geofence_update_counter; uint64 home_position_counter; int32 seq_reached;
        uint16 seq_current; uint16 seq_total; bool valid; bool warning; bool finished;
        bool failure; bool item_do_jump_changed; uint16 item_changed_index;
        uint16 item_do_jump_remaining; uint8 execution_mode""")),
)

_BY_NAME = {t.name: t for t in TOPICS}


def topic(name: str) -> Topic:
    """The logged topic ``name``; KeyError if vehicle-sim does not log it."""
    return _BY_NAME[name]
