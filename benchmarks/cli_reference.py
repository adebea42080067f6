"""The CLI reference page's body (``docs/cli.md``), generated from the argparse parsers of
``gcs`` and ``vehicle-sim``: one section per command and subcommand with its usage and a table
of every argument. ``update_readme.py`` writes it between the page's ``results:cli-reference``
markers; ``tests/test_docs.py`` checks that it is current and names every flag.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator

USAGE_WIDTH = 96          # fixed, so the page does not depend on the terminal


def parsers() -> list[tuple[str, argparse.ArgumentParser]]:
    """(program name, parser) of each console script, as pyproject.toml's [project.scripts]."""
    from gcs.cli.parser import build_parser as gcs_parser
    from vehicle_sim.cli import build_parser as vehicle_sim_parser

    return [("gcs", gcs_parser()), ("vehicle-sim", vehicle_sim_parser())]


def subcommands(parser: argparse.ArgumentParser) -> Iterator[tuple[str, str | None,
                                                                   argparse.ArgumentParser]]:
    """(name, one-line help, parser) of each subcommand of ``parser``, in definition order."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, helps.get(name), sub


def walk(prog: str, parser: argparse.ArgumentParser,
         summary: str | None = None) -> Iterator[tuple[str, str | None, argparse.ArgumentParser]]:
    """(command path, one-line help, parser) of ``parser`` and, depth first, every subcommand."""
    yield prog, summary, parser
    for name, helptext, sub in subcommands(parser):
        yield from walk(f"{prog} {name}", sub, helptext)


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _help(action: argparse.Action, parser: argparse.ArgumentParser) -> str:
    text = action.help or ""
    if "%" in text:
        params = dict(vars(action), prog=parser.prog)
        text = text % params
    return text


def _argument(action: argparse.Action) -> str:
    if action.option_strings:
        names = ", ".join(f"`{o}`" for o in action.option_strings)
        if action.nargs == 0:
            return names
        metavar = action.metavar or action.dest.upper()
        if isinstance(metavar, tuple):
            metavar = " ".join(metavar)
        return f"{names} `{metavar}`"
    name = action.metavar or action.dest
    return f"`{name}`"


def _choices(action: argparse.Action) -> str:
    if action.choices is None:
        return ""
    return "one of " + ", ".join(f"`{c}`" for c in action.choices)


def _default(action: argparse.Action) -> str:
    d = action.default
    if d is None or d is False or d == [] or d == argparse.SUPPRESS or action.nargs == 0:
        return ""
    return f"`{d}`"


def _usage(parser: argparse.ArgumentParser) -> str:
    fmt = argparse.HelpFormatter(parser.prog, width=USAGE_WIDTH)
    fmt.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    return fmt.format_help().strip()


def command_markdown(path: str, summary: str | None, parser: argparse.ArgumentParser) -> str:
    """One command's section: heading, what it does, usage, argument table."""
    depth = path.count(" ")
    lines = [f"{'#' * (2 + min(depth, 2))} `{path}`", ""]
    about = parser.description or summary
    if about:
        lines += [_cell(about), ""]
    lines += ["```text", _usage(parser), "```", ""]
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        meaning = "; ".join(t for t in (_help(action, parser), _choices(action)) if t)
        rows.append(f"| {_argument(action)} | {_default(action)} | {_cell(meaning)} |")
    subs = list(subcommands(parser))
    if rows:
        lines += ["| argument | default | meaning |", "|---|---|---|", *rows, ""]
    if subs:
        lines += ["Subcommands: " + ", ".join(f"`{name}`" for name, _, _ in subs) + ".", ""]
    return "\n".join(lines)


def cli_reference_markdown() -> str:
    """The whole generated body of ``docs/cli.md``."""
    out = []
    for prog, parser in parsers():
        for path, summary, sub in walk(prog, parser):
            out.append(command_markdown(path, summary, sub))
    return "\n".join(out).rstrip("\n") + "\n"
