#!/usr/bin/env python3
"""Regenerate the parts of docs/tools.md that the commands themselves define: each
command's ``--help`` (and each subcommand's) and its exit-status table, between the
``<!-- tool: NAME -->`` ... ``<!-- /tool -->`` markers. ``--check`` only reports
(exit 1). The help is formatted 100 columns wide, as Python 3.11's argparse writes it.

    python docs/gen_tools.py [--check]
"""
import argparse
import importlib
import os
import re
import sys

import generated

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOOLS_MD = os.path.join(REPO, "docs", "tools.md")
COMMANDS = {   # command -> its module in rh_tools
    "rh-handctrlwrapper": "rh_tools.rh_handctrlwrapper",
    "rh-gripper": "rh_tools.rh_gripper",
    "rh-port": "rh_tools.rh_port",
    "rh-demo": "rh_tools.rh_demo",
    "rh-supervise": "rh_tools.rh_supervise",
}
BLOCK = re.compile(r"(<!-- tool: (?P<name>[\w-]+) -->\n).*?(<!-- /tool -->)", re.S)
WIDTH = "100"


def _helps(parser):
    """The parser's help, then each subcommand's, as (title, text)."""
    yield parser.prog, parser.format_help()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield "%s %s" % (parser.prog, name), sub.format_help()


def block(command):
    """The generated Markdown of one command: its help texts and its exit statuses."""
    module = importlib.import_module(COMMANDS[command])
    parts = []
    for title, text in _helps(module.build_parser()):
        parts.append("`%s --help`:\n\n```\n%s```\n" % (title, text))
    parts.append("Exit status:\n\n" + module.EXIT.markdown())
    return "\n".join(parts)


def text():
    """docs/tools.md with every block regenerated."""
    if REPO not in sys.path:
        sys.path.insert(0, REPO)
    with open(TOOLS_MD, encoding="utf-8") as f:
        current = f.read()
    found = set()

    def fill(match):
        found.add(match.group("name"))
        return match.group(1) + block(match.group("name")) + match.group(3)

    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        new = BLOCK.sub(fill, current)
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns
    missing = set(COMMANDS) - found
    if missing:
        raise SystemExit("docs/tools.md lacks the markers of %s" % ", ".join(sorted(missing)))
    return current, new


def main(argv=None):
    return generated.main(lambda: {TOOLS_MD: text()[1]}, argv)


if __name__ == "__main__":
    sys.exit(main())
