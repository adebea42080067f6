"""The documentation site (issue 17): the CLI reference page is generated from the argparse
parsers and names every flag of every command; the generated parts are current."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
import cli_reference  # noqa: E402
from results_md import read_sections  # noqa: E402

CLI_MD = ROOT / "docs" / "cli.md"


def _commands(prog: str, parser: argparse.ArgumentParser):
    """(command path, parser) of every command and subcommand, walked here on its own."""
    yield prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(f"{prog} {name}", sub)


def _sections(page: str) -> dict[str, str]:
    """Each command's section of the page: heading `` `gcs fly` `` -> its text."""
    parts = re.split(r"^#{2,4} `([^`]+)`$", page, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2], strict=True))


def test_the_cli_reference_page_is_the_parsers():
    have = read_sections(CLI_MD.read_text())["cli-reference"]
    assert have == cli_reference.cli_reference_markdown(), \
        "docs/cli.md is out of date: run .venv/bin/python benchmarks/update_readme.py"


def test_every_flag_of_every_command_is_in_its_section_of_the_cli_reference():
    from gcs.cli.parser import build_parser as gcs_parser
    from vehicle_sim.cli import build_parser as vehicle_sim_parser

    sections = _sections(CLI_MD.read_text())
    seen = 0
    for prog, parser in (("gcs", gcs_parser()), ("vehicle-sim", vehicle_sim_parser())):
        for path, sub in _commands(prog, parser):
            assert path in sections, f"{path}: no section in docs/cli.md"
            for action in sub._actions:
                if isinstance(action, argparse._HelpAction):
                    continue                     # -h, --help: the page says every command has it
                for flag in action.option_strings:
                    assert f"`{flag}`" in sections[path], f"{path} {flag}: not in docs/cli.md"
                    seen += 1
    assert seen > 100                 # gcs's ten subcommands and vehicle-sim's three
