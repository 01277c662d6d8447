"""The CLI reference (reference/cli.md), rendered from the parser ``fiber`` itself uses.

Every subcommand's ``--help`` as the terminal shows it, then a table of its arguments with
their defaults and choices, so the page cannot drift from the command.
"""

import argparse
import os

import mkdocs_gen_files

os.environ["COLUMNS"] = "80"  # argparse wraps the help text to the terminal's width

from fiber.cli import _parser  # noqa: E402


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(parser: argparse.ArgumentParser) -> str:
    rows = ["| argument | default | allowed | help |", "|---|---|---|---|"]
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        name = ", ".join(action.option_strings) or action.dest
        if action.option_strings and action.nargs != 0:
            name += f" {action.metavar or action.dest.upper()}" if not isinstance(
                action.metavar, tuple) else " " + " ".join(action.metavar)
        if action.required and action.option_strings:
            default = "required"
        elif action.default in (None, argparse.SUPPRESS, []) or action.nargs == 0:
            default = ""
        else:
            default = f"`{action.default}`"
        allowed = ", ".join(f"`{c}`" for c in action.choices) if action.choices else ""
        if isinstance(action, argparse._AppendAction):
            allowed = (allowed + " " if allowed else "") + "repeatable"
        rows.append(f"| `{_cell(name)}` | {default} | {allowed} | {_cell(action.help or '')} |")
    return "\n".join(rows)


parser = _parser()
with mkdocs_gen_files.open("reference/cli.md", "w") as fd:
    fd.write("# Command line\n\n")
    fd.write("`pip install .` installs the `fiber` command. This page is generated from its "
             "parser (`fiber.cli`), so it shows what `fiber --help` and "
             "`fiber COMMAND --help` print.\n\n")
    fd.write(f"```text\n$ fiber --help\n{parser.format_help()}```\n\n")
    for name, sub in _subcommands(parser).items():
        fd.write(f"## fiber {name}\n\n```text\n$ fiber {name} --help\n{sub.format_help()}```\n\n")
        fd.write(_table(sub) + "\n\n")
