"""README.ja.md, the Japanese page for OpenRTM users: every command its code blocks show
exists and takes the options shown (the project's console scripts in setup.py, parsed by
their own parsers; make targets in the Makefile; rtshell's commands in rtshell-aist's
entry points; OpenRTM's rtcd and pip by name), it uses the terms of OpenRTM's Japanese
documentation, and the English pages it links to exist."""
import os
import re
import shlex
from importlib import metadata

import pytest

import rtsupport

PAGE = os.path.join(rtsupport.REPO, "README.ja.md")
OPENRTM_TERMS = ("データポート", "サービスポート", "コンフィギュレーション", "実行コンテキスト")
OTHERS = {   # commands of other software the page shows, and whose they are
    "pip": "pip", "cd": "the shell",
    "rtcd2_python": "OpenRTM-aist-Python 2.x", "rtcd_python": "OpenRTM-aist-Python 1.x",
}


def _read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def commands():
    """[argv] of every command in the page's code blocks (comments, ``;``/``&&`` lists
    and leading VAR=value assignments taken apart)."""
    found = []
    for block in re.findall(r"^```[^\n]*\n(.*?)^```", _read(PAGE), re.S | re.M):
        for line in block.splitlines():
            line = line.split("  #")[0].strip()
            for part in re.split(r";|&&", line):
                words = shlex.split(part, comments=True)
                while words and re.match(r"^[A-Za-z_]\w*=", words[0]):
                    words.pop(0)
                if words:
                    found.append(words)
    return found


def console_scripts():
    """{name: "module:function"} of setup.py's console_scripts."""
    return dict(re.findall(r'"([\w-]+) = ([\w.]+:\w+)"', _read(os.path.join(rtsupport.REPO,
                                                                              "setup.py"))))


def make_targets():
    return set(re.findall(r"^([\w.-]+):", _read(os.path.join(rtsupport.REPO, "Makefile")),
                          re.M))


def test_the_page_shows_the_commands_of_its_sections():
    shown = {argv[0] for argv in commands()}
    assert {"make", "pip", "rh-handctrlwrapper", "rtmlite-rtcd", "rtcd2_python", "rtcon",
            "rtact", "rh-gripper"} <= shown


def test_every_command_it_shows_exists():
    scripts = console_scripts()
    rtshell = {ep.name for ep in metadata.distribution("rtshell-aist").entry_points
               if ep.group == "console_scripts"}
    for argv in commands():
        name = argv[0]
        if name == "make":
            assert set(argv[1:]) <= make_targets(), argv
        else:
            assert name in scripts or name in rtshell or name in OTHERS, argv


@pytest.mark.parametrize("argv", [a for a in commands() if a[0] in ("rh-gripper",
                                                                     "rh-handctrlwrapper",
                                                                     "rtmlite-rtcd")],
                         ids=" ".join)
def test_the_projects_commands_take_the_options_it_shows(argv):
    """Parsed by the command's own parser; the manager's options (-f, -o) by OpenRTM's
    option parser as rtmlite has it."""
    module_name, function = console_scripts()[argv[0]].split(":")
    if argv[0] == "rh-handctrlwrapper" and "--init" in argv or argv[0] == "rh-gripper":
        module = __import__(module_name, fromlist=["build_parser"])
        module.build_parser().parse_args(argv[1:])      # SystemExit(2) when refused
    else:
        from rtmlite.managerconfig import parse_args
        conf_file, _, _ = parse_args(argv)
        assert conf_file.endswith("rtc.conf"), argv


def test_it_uses_openrtms_japanese_terms_and_links_to_the_english_reference():
    text = _read(PAGE)
    for term in OPENRTM_TERMS:
        assert term in text, term
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert "README.md" in links and "docs/reference.md" in links
    for link in links:
        assert os.path.isfile(os.path.join(rtsupport.REPO, link)), link
