"""``gcs``'s argument parser and entry point: each subcommand's flags, its handler, and the exit
code of every error (bad input 2, a vehicle or link problem 3, Ctrl-C 1)."""

from __future__ import annotations

import argparse
import sys

from ..fly.cancel import ON_CANCEL
from ..link.constants import DEFAULT_URL
from ..link.errors import CommandError, LinkError, MissionError, ParamError
from ..tui.web import DEFAULT_WEB_HOST
from . import fly, mission, proxy, report, signing, tui, vehicle
from .common import EXIT_FAILED, EXIT_INPUT, EXIT_VEHICLE, InputError


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand; each sets ``fn``, its handler."""
    p = argparse.ArgumentParser(prog="gcs", description="Ground station for fixed-wing-style "
                                "quadrocopter trajectories (Puls & Hein, IROS 2010).")
    sub = p.add_subparsers(dest="command", required=True)

    def vehicle_args(sp):
        sp.add_argument("--connect", default=DEFAULT_URL, metavar="URL",
                        help=f"pymavlink connection (default {DEFAULT_URL})")
        sp.add_argument("--sysid", type=int, default=None, metavar="N",
                        help="the vehicle's system id (default: the first autopilot heard on "
                        "the link)")
        sp.add_argument("--signing-key-file", metavar="PATH",
                        help="MAVLink 2 signing key: 32 raw bytes, or a passphrase hashed with "
                        "SHA-256 (as MAVProxy's 'signing setup'); signs what is sent, drops "
                        "what the vehicle did not sign with it")
        sp.add_argument("--timeout", type=float, default=15.0, metavar="S",
                        help="seconds to wait for the vehicle (default 15)")

    def keep_home_arg(sp):
        sp.add_argument("--keep-home", action="store_true",
                        help="fly a TOML plan where the file says instead of placing it at "
                        "the vehicle's home")

    def home_file_arg(sp):
        sp.add_argument("--home", metavar="LAT,LON,ALT",
                        help="home (deg, deg, m AMSL) for a file that gives none: a WPL row 0 "
                        "or .plan home at 0, 0, a null home altitude, a fence or rally list")

    sp = sub.add_parser("plan", help="convert, validate and show a mission file")
    sp.add_argument("input", metavar="IN")
    home_file_arg(sp)
    sp.add_argument("-o", "--output", metavar="OUT", help="write to OUT (.toml, .plan, "
                    ".waypoints)")
    sp.add_argument("--check", action="store_true", help="exit 1 unless the plan is feasible")
    sp.set_defaults(fn=mission.cmd_plan)
    sp = sub.add_parser("upload", help="upload a mission file to the vehicle")
    sp.add_argument("input", metavar="IN")
    home_file_arg(sp)
    sp.add_argument("--force", action="store_true", help="upload even if infeasible")
    keep_home_arg(sp)
    vehicle_args(sp)
    sp.set_defaults(fn=mission.cmd_upload)
    sp = sub.add_parser("download", help="download the vehicle's mission to a file")
    sp.add_argument("-o", "--output", metavar="OUT", required=True)
    vehicle_args(sp)
    sp.set_defaults(fn=mission.cmd_download)
    sp = sub.add_parser("param", help="list, get, set, show (its metadata), load (a file) or "
                        "save vehicle params")
    sp.add_argument("action", choices=("list", "get", "set", "show", "load", "save"))
    sp.add_argument("name", nargs="?",
                    help="the param (get, set, show) or the file (load, save)")
    sp.add_argument("value", nargs="?")
    vehicle_args(sp)
    sp.set_defaults(fn=vehicle.cmd_param)
    sp = sub.add_parser("command", help="arm, disarm, takeoff, land, rtl, hold, mode NAME")
    sp.add_argument("action", choices=("arm", "disarm", "takeoff", "land", "rtl", "hold",
                                       "mode"))
    sp.add_argument("arg", nargs="?", help="takeoff altitude (m above home) or mode name")
    sp.add_argument("--force", action="store_true", help="force arm/disarm")
    vehicle_args(sp)
    sp.set_defaults(fn=vehicle.cmd_command)
    sp = sub.add_parser("fly", help="fly a mission file: upload or stream, land, report")
    sp.add_argument("input", metavar="IN", nargs="+",
                    help="the plan; with --vehicles one plan for all or one per vehicle")
    sp.add_argument("--vehicles", metavar="SYSIDS",
                    help="fly several vehicles at once on the one link, e.g. 1,2,3: each "
                         "flies its plan placed at its own home")
    sp.add_argument("--offboard", action="store_true",
                    help="stream the trajectory as offboard setpoints instead of uploading")
    sp.add_argument("--tlog", metavar="PATH", help="telemetry log (default logs/flight-*.tlog)")
    sp.add_argument("--summary-json", metavar="PATH", help="write the flight summary as JSON")
    sp.add_argument("--report", metavar="DIR", help="write plots and summary.md to DIR")
    sp.add_argument("--takeover", action="store_true",
                    help="fly even if the vehicle is armed already (flying): the plan starts "
                    "where it is")
    sp.add_argument("--on-cancel", choices=ON_CANCEL, default="hold",
                    help="what the vehicle does when the flight is interrupted (Ctrl-C): "
                    "hold (default, PX4 HOLD/AUTO.LOITER), rtl, land, or none (left as it is)")
    keep_home_arg(sp)
    vehicle_args(sp)
    sp.set_defaults(fn=fly.cmd_fly)
    sp = sub.add_parser("tui", help="the terminal ground station (fly, plan, params views)")
    sp.add_argument("input", metavar="FILE", nargs="?", help="a mission file to open")
    sp.add_argument("--tlog", metavar="PATH", help="telemetry log (default logs/tui-*.tlog)")
    sp.add_argument("--web", type=int, metavar="PORT", help="serve the app in a browser")
    sp.add_argument("--web-host", default=DEFAULT_WEB_HOST, metavar="HOST",
                    help=f"address --web listens on (default {DEFAULT_WEB_HOST}, this machine "
                    "only; 0.0.0.0 for every network, with a warning: the page has no login)")
    vehicle_args(sp)
    sp.set_defaults(fn=tui.cmd_tui)
    sp = sub.add_parser("signing", help="set up or turn off the vehicle's MAVLink 2 signing")
    sp.add_argument("action", choices=("setup", "off"),
                    help="setup: send the key of --key-file in SETUP_SIGNING and use it; off: "
                    "send the all-zero key (signing off); a vehicle that signs already takes "
                    "either only when --signing-key-file holds its current key")
    sp.add_argument("--key-file", metavar="PATH", help="the new key (setup)")
    vehicle_args(sp)
    sp.set_defaults(fn=signing.cmd_signing)
    sp = sub.add_parser("report", help="plots and summary of a .tlog")
    sp.add_argument("tlog", metavar="TLOG")
    sp.add_argument("-o", "--output", metavar="DIR", required=True)
    sp.add_argument("--plan", metavar="FILE", help="the mission file that was flown")
    sp.set_defaults(fn=report.cmd_report)
    sp = sub.add_parser("proxy", help="a lossy UDP proxy between a ground station and a "
                        "vehicle (loss, duplicates, reordering, delay, truncation, corruption)")
    proxy.add_arguments(sp)
    sp.set_defaults(fn=proxy.cmd_proxy)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run ``gcs`` with ``argv`` (default sys.argv); returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return args.fn(args)
    except InputError as exc:
        print(f"gcs {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except (LinkError, CommandError, MissionError, ParamError) as exc:
        print(f"gcs {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_VEHICLE
    except KeyboardInterrupt:
        print(f"gcs {args.command}: interrupted", file=sys.stderr)
        return EXIT_FAILED
