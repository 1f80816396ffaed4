"""The client side's three roles import one way: the library (rh_client) nothing of the
commands (rh_tools) or the lab harness (rh_lab); no command another command's module;
the harness, the bench and the simulated components no command. Read from the source
(ast), so nothing is imported."""
import ast
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def imported(path):
    """The dotted names a module imports (``from a.b import c`` gives a.b and a.b.c)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update("%s.%s" % (node.module, alias.name) for alias in node.names)
    return names


def modules(package):
    return sorted((REPO / package).glob("*.py"))


@pytest.mark.parametrize("path", modules("rh_client"), ids=lambda p: p.name)
def test_the_client_library_imports_no_command_and_no_harness(path):
    bad = {name for name in imported(path) if name.split(".")[0] in ("rh_tools", "rh_lab")}
    assert not bad, bad


@pytest.mark.parametrize("path", modules("rh_tools"), ids=lambda p: p.name)
def test_no_command_imports_another_commands_module(path):
    own = "rh_tools." + path.stem
    bad = {name for name in imported(path)
           if name.startswith("rh_tools.") and name not in (own,)}
    assert not bad, bad


@pytest.mark.parametrize("path", modules("rh_lab") + modules("bench") + modules("rh_sim"),
                         ids=lambda p: "%s/%s" % (p.parent.name, p.name))
def test_the_harness_the_bench_and_the_simulators_import_no_command(path):
    bad = {name for name in imported(path) if name.split(".")[0] == "rh_tools"}
    assert not bad, bad
