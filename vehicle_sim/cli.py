"""`vehicle-sim` command line."""

from __future__ import annotations

import argparse
import sys


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="vehicle-sim",
        description="Quadrocopter simulator after Puls & Hein, '3D Trajectory Control for "
                    "Quadrocopter' (IROS 2010).")
    sub = p.add_subparsers(dest="command")
    rp = sub.add_parser("reproduce", help="re-run the paper's section VII simulations")
    rp.add_argument("--json", action="store_true", help="print the results as JSON")
    rp.add_argument("--plots", metavar="DIR", help="write PNGs in the style of Figs. 5-12")
    rp.add_argument("--seed", type=int, default=1, help="noise seed (default 1)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "reproduce":
        from .reproduce import main as reproduce_main

        try:
            return reproduce_main(args.json, args.plots, args.seed)
        except (ValueError, OSError) as exc:
            print(f"vehicle-sim reproduce: error: {exc}", file=sys.stderr)
            return 2
    build_parser().print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
