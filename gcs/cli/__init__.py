"""`gcs`: the ground station's headless command line, a thin layer over the gcs library.

    gcs plan IN [-o OUT] [--check]
    gcs upload IN [--keep-home]
    gcs download -o OUT
    gcs param list | get NAME | set NAME VALUE
    gcs command arm | disarm | takeoff [ALT] | land | rtl | hold | mode NAME
    gcs fly IN [--offboard] [--keep-home] [--takeover] [--on-cancel hold|rtl|land|none]
            [--tlog PATH] [--summary-json PATH] [--report DIR]
    gcs report TLOG -o DIR [--plan FILE]

Every command that talks to a vehicle takes --connect URL (pymavlink syntax, default
udpin:0.0.0.0:14550) and --sysid N. Exit codes: 0 success, 1 a flight that did not complete or
an infeasible plan with --check, or a flight interrupted by Ctrl-C, 2 bad input (file,
arguments), 3 no vehicle, a busy local port (udpin, udp, tcpin), a serial device that does
not open, an armed vehicle without --takeover, or a refused command.

One module per concern: ``parser`` (flags, entry point, exit codes), ``common`` (what the
subcommands share), ``connect`` (opening the link), ``mission`` (plan, upload, download),
``vehicle`` (param, command), ``fly`` and ``report``.

Ctrl-C during `gcs fly` puts the vehicle in HOLD (--on-cancel: hold, rtl, land or none) and
still writes the summary, with completed false and the reason.

A TOML plan is defined in metres from its home: `gcs fly` and `gcs upload` place it at the
vehicle's home (HOME_POSITION) when that is elsewhere, and say so; --keep-home flies it where
the file says.  A plan whose first waypoint is farther from the vehicle's home than the
vehicle's MIS_DIST_1WP (PX4's default 900 m if the vehicle has none) is refused with both
positions (exit 1, as an infeasible plan).
"""

from .parser import build_parser, main

__all__ = ["build_parser", "main"]
