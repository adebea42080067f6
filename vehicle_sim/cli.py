"""`vehicle-sim` command line: the vehicle process (default) and `reproduce`."""

from __future__ import annotations

import argparse
import sys

from flightplan.extras import missing_extra
from vehicle_sim.plant.params import CONTROLLER_MODES, SENSING_MODES


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="vehicle-sim",
        description="Quadrocopter simulator after Puls & Hein, '3D Trajectory Control for "
                    "Quadrocopter' (IROS 2010). Without a subcommand it runs one vehicle that "
                    "speaks MAVLink 2 like PX4 SITL (to 127.0.0.1:14540 and :14550).")
    p.add_argument("--udp-out", action="append", metavar="HOST:PORT", default=[],
                   help="send to HOST:PORT (repeatable; replaces the default links)")
    p.add_argument("--speed", type=float, default=1.0, metavar="FACTOR",
                   help="simulated time runs FACTOR x wall time (default 1)")
    p.add_argument("--home", metavar="LAT,LON,ALT", default=None,
                   help="start position (the local frame's origin and the first home), WGS84 "
                        "degrees and metres AMSL (default PX4 SITL's: 47.397742,8.545594,488)")
    p.add_argument("--wind", metavar="N,E,D", default=None, help="steady wind in m/s (NED)")
    p.add_argument("--gusts", type=float, default=0.0, metavar="SIGMA",
                   help="gust standard deviation in m/s (default 0)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.add_argument("--sysid", type=int, default=None,
                   help="MAVLink system id for this run (default: the MAV_SYS_ID param, 1)")
    p.add_argument("--instance", type=int, default=0,
                   help="PX4 SITL instance N: sysid + N, API link to 14540 + N (local ports "
                        "14580 + N and 18570 + N); the ground-station link stays 14550")
    p.add_argument("--count", type=int, default=1, metavar="N",
                   help="run N vehicles, one process each (instances --instance .. + N - 1, "
                        "sysids 1..N), in a row to the east of --home")
    p.add_argument("--spacing", type=float, default=None, metavar="M",
                   help="metres between the vehicles of --count (default 5)")
    p.add_argument("--state-dir", metavar="DIR", help="where params and missions persist")
    p.add_argument("--log-dir", metavar="DIR",
                   help="write a PX4 ULog file per flight (arming to disarming) under "
                        "DIR/YYYY-MM-DD/HH_MM_SS.ulg (default: DIR = --state-dir's log/; "
                        "without either, no log)")
    p.add_argument("--controller", choices=CONTROLLER_MODES, default=None,
                   help="trajectory controller (default: the TRJ_CTRL_MODE param)")
    p.add_argument("--sensing", choices=SENSING_MODES, default="full",
                   help="ideal (true state) or full (estimator in the loop; default)")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="stop after S simulated seconds")
    p.add_argument("--quiet", action="store_true", help="no log lines")
    p.add_argument("--param-file", metavar="FILE",
                   help="set these params at start (QGroundControl .params or MAVProxy "
                        "'NAME VALUE' lines, e.g. from `vehicle-sim tune`)")
    p.add_argument("--signing-key-file", metavar="PATH",
                   help="MAVLink 2 signing key: 32 raw bytes, or a passphrase hashed with "
                        "SHA-256 (as MAVProxy's 'signing setup'); default: the key stored in "
                        "--state-dir, or none until a ground station sends SETUP_SIGNING")
    sub = p.add_subparsers(dest="command")
    rp = sub.add_parser("reproduce", help="re-run the paper's section VII simulations")
    rp.add_argument("--json", action="store_true", help="print the results as JSON")
    rp.add_argument("--plots", metavar="DIR", help="write PNGs in the style of Figs. 5-12")
    rp.add_argument("--seed", type=int, default=1, help="noise seed (default 1)")
    from vehicle_sim.sweep.cli import add_parser as add_sweep_parser
    from vehicle_sim.sweep.cli import add_tune_parser

    add_sweep_parser(sub)
    add_tune_parser(sub)
    return p


def _process_config(args):
    from flightplan.signing import load_key_file

    key = load_key_file(args.signing_key_file) if args.signing_key_file else None
    from vehicle_sim.process import ProcessConfig, parse_hostport, parse_triplet

    cfg = ProcessConfig()
    cfg.udp_out = [parse_hostport(u) for u in args.udp_out]
    if not (args.speed > 0 and args.speed <= 1000):
        raise ValueError(f"--speed: must be in (0, 1000] (got {args.speed})")
    cfg.speed = args.speed
    if args.home:
        lat, lon, alt = parse_triplet(args.home, "--home")
        if not (-90 <= lat <= 90 and -180 <= lon <= 180):
            raise ValueError(f"--home: latitude/longitude out of range (got {args.home!r})")
        cfg.home = (lat, lon, alt)
    if args.wind:
        cfg.wind_ned_mps = parse_triplet(args.wind, "--wind")
    if args.gusts < 0:
        raise ValueError("--gusts: must be >= 0")
    cfg.gust_sigma_mps = args.gusts
    if args.sysid is not None and not 1 <= args.sysid + args.instance <= 254:
        raise ValueError("--sysid: sysid + instance must be in 1..254")
    if not 0 <= args.instance < 100:
        raise ValueError("--instance: must be in 0..99")
    cfg.seed, cfg.sysid, cfg.instance = args.seed, args.sysid, args.instance
    cfg.state_dir, cfg.controller, cfg.sensing = args.state_dir, args.controller, args.sensing
    cfg.duration_s, cfg.quiet = args.duration, args.quiet
    cfg.param_file = args.param_file
    cfg.log_dir = args.log_dir
    cfg.signing_key = key
    return cfg


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    missing = missing_extra("sim")                 # a gcs-only install has no simulator
    if missing is None and args.command == "sweep":
        missing = missing_extra("sweep", ["pyarrow", *(["distributed"] if args.dask else [])])
    if missing is not None:
        print(f"vehicle-sim: error: {missing}", file=sys.stderr)
        return 2
    if args.command == "reproduce":
        from vehicle_sim.experiments.reproduce import main as reproduce_main

        try:
            return reproduce_main(args.json, args.plots, args.seed)
        except (ValueError, OSError) as exc:
            print(f"vehicle-sim reproduce: error: {exc}", file=sys.stderr)
            return 2
    if args.command == "sweep":
        from vehicle_sim.sweep.cli import main as sweep_main

        return sweep_main(args)
    if args.command == "tune":
        from vehicle_sim.sweep.cli import tune_main

        return tune_main(args)
    try:
        cfg = _process_config(args)
        if args.count != 1 or args.spacing is not None:
            from vehicle_sim.fleet import DEFAULT_SPACING_M, fleet_configs

            spacing = DEFAULT_SPACING_M if args.spacing is None else args.spacing
            fleet = fleet_configs(cfg, args.count, spacing)
    except ValueError as exc:
        print(f"vehicle-sim: error: {exc}", file=sys.stderr)
        return 2
    if args.count != 1 or args.spacing is not None:
        from vehicle_sim.fleet import run_fleet

        return run_fleet(fleet)
    from vehicle_sim.process import main_process

    return main_process(cfg)


if __name__ == "__main__":
    sys.exit(main())
