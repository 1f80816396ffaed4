"""The generated parts of docs/tools.md are what the commands say of themselves: their
``--help`` texts and exit-status tables (docs/gen_tools.py), and each table agrees with
the docstring and the epilog written from it. Integration tier: the commands import
omniORB."""
import importlib
import os
import sys

import pytest

import rtsupport

sys.path.insert(0, os.path.join(rtsupport.REPO, "docs"))
import gen_tools  # noqa: E402


@pytest.mark.skipif(sys.version_info[:2] != (3, 11),
                    reason="argparse's help layout differs between Python versions; "
                           "docs/tools.md is generated with 3.11's")
def test_tools_doc_is_the_generated_one():
    current, new = gen_tools.text()
    assert current == new, "run: python docs/gen_tools.py"


@pytest.mark.parametrize("command", sorted(gen_tools.COMMANDS))
def test_each_exit_status_reaches_the_docstring_and_the_epilog(command):
    module = importlib.import_module(gen_tools.COMMANDS[command])
    epilog = module.build_parser().epilog
    for name, number, meaning in module.EXIT.rows:
        assert module.EXIT[name] == number
        assert "%d  %s" % (number, meaning) in module.__doc__
        assert "%d %s" % (number, meaning) in epilog
