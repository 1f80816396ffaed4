"""rh-handctrlwrapper: run RH_HandCtrlWrapper standalone, or write a directory to run it from.

    rh-handctrlwrapper [-f rtc.conf] [-o key:value ...] [-p PORT] [-a] [-d] [-i]
    rh-handctrlwrapper --init DIR [--force]

Without ``--init`` it is ``python RH_HandCtrlWrapper.py`` of the installed component:
the arguments go to the manager as they are (OpenRTM's options), on OpenRTM-aist-Python
when it is importable and on rtmlite otherwise (:mod:`rtmlite.runtime`), from any working
directory.

``--init DIR`` writes a component directory as RTCBuilder lays one out: ``rtc.conf``,
``RH_HandCtrlWrapper.conf``, ``RTC.xml`` and ``idl/``. Its rtc.conf names the installed
module's directory as ``manager.modules.load_path`` and as OpenRTM's
``manager.modules.Python.load_paths`` (which OpenRTM searches first; left empty, it walks
the working directory recursively), and the configuration file by its absolute path. So
``rtmlite-rtcd -f DIR/rtc.conf``, ``rh-handctrlwrapper -f DIR/rtc.conf`` and
OpenRTM-aist-Python's ``rtcd_python``/``rtcd2_python -f DIR/rtc.conf`` work from any
working directory. A file that exists is never replaced without ``--force``.
"""
from __future__ import annotations

import argparse
import importlib.resources
import importlib.util
import logging
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

from rh_client.exitcodes import ExitCodes

EXIT = ExitCodes(
    ("ok", 0, "done (the manager ended, or --init wrote DIR)"),
    ("failed", 1, "--init failed: a file exists and no --force (nothing written), or a file "
                  "cannot be found, read or written"),
    ("usage", 2, "bad options"),
)
__doc__ += "\n" + EXIT.docstring()

PROG = "rh-handctrlwrapper"
MODULE = "RH_HandCtrlWrapper"
CONF_FILE = MODULE + ".conf"
CONF_KEY = "Manipulator.%s.config_file" % MODULE
LOAD_PATH_KEY = "manager.modules.load_path"
PYTHON_LOAD_PATHS_KEY = "manager.modules.Python.load_paths"   # OpenRTM's, searched first
TOP_FILES = ("rtc.conf", CONF_FILE, "RTC.xml")

MANAGER_OPTIONS = """\
manager options (OpenRTM's, passed on as they are):
  -f FILE        the rtc.conf to read (default: OpenRTM's search, ./rtc.conf first)
  -o KEY:VALUE   set an rtc.conf key, e.g. -o corba.nameservers:127.0.0.1:2809
  -p PORT        the ORB's port (corba.endpoints :PORT)
  -a             no manager servant;  -d  master manager;  -i  no error for a missing -f file
"""


def module_directory() -> Path:
    """The directory of the installed component module (without importing it)."""
    spec = importlib.util.find_spec(MODULE)
    if spec is None or not spec.origin:
        raise FileNotFoundError("the %s module is not installed" % MODULE)
    return Path(spec.origin).resolve().parent


def component_files() -> dict[str, Path]:
    """{path in the directory: the file it is copied from}: the wheel's copies
    (``rh_tools/component/``), else those of the checkout the module runs from."""
    packaged = Path(str(importlib.resources.files(__package__ or "rh_tools"))) / "component"
    root = packaged if (packaged / "RTC.xml").is_file() else module_directory()
    files = {name: root / name for name in TOP_FILES}
    files.update(("idl/" + idl.name, idl) for idl in sorted((root / "idl").glob("*.idl")))
    missing = [str(path) for path in files.values() if not path.is_file()]
    if missing or not any(name.startswith("idl/") for name in files):
        raise FileNotFoundError("the component's files are missing: %s"
                                % ", ".join(missing or [str(root / "idl")]))
    return files


def rtc_conf_text(template: str, directory: Path, load_path: Path) -> str:
    """The committed rtc.conf with the load path and the configuration file made absolute
    (``load_path``, ``directory``/RH_HandCtrlWrapper.conf), under a header of its own."""
    lines = template.splitlines()
    while lines and lines[0].startswith("#"):
        lines.pop(0)                                  # the checkout's own header
    header = ["# rtc.conf for the installed RH_HandCtrlWrapper, written by `%s --init`." % PROG,
              "# OpenRTM-aist keys only, read alike by OpenRTM's rtcd_python / rtcd2_python",
              "# and by rtmlite-rtcd or %s -f, from any directory. The module is the" % PROG,
              "# installed one: OpenRTM searches manager.modules.Python.load_paths first (empty,",
              "# it would walk the working directory recursively), rtmlite and OpenRTM then",
              "# manager.modules.load_path. The configuration file is this directory's."]
    replaced = {LOAD_PATH_KEY: str(load_path), CONF_KEY: str(directory / CONF_FILE)}
    body = []
    for line in lines:
        key = line.partition(":")[0].strip()
        if key in replaced and not line.lstrip().startswith("#"):
            line = "%s: %s" % (key, replaced.pop(key))
            if key == LOAD_PATH_KEY:
                body.append(line)
                line = "%s: %s" % (PYTHON_LOAD_PATHS_KEY, load_path)
        body.append(line)
    body += ["%s: %s" % item for item in replaced.items()]   # keys the template lacked
    return "\n".join(header + body) + "\n"


def init_directory(directory: str | os.PathLike[str], force: bool = False,
                   out: TextIO = sys.stdout, err: TextIO = sys.stderr) -> int:
    """Write the component directory; the exit status (:data:`EXIT`)."""
    target = Path(directory).expanduser().absolute()
    try:
        sources = component_files()
        load_path = module_directory()
    except FileNotFoundError as error:
        print("%s: %s" % (PROG, error), file=err)
        return EXIT["failed"]
    existing = [name for name in sources if (target / name).exists()]
    if existing and not force:
        print("%s: %s already holds %s; nothing written (--force replaces them)"
              % (PROG, target, ", ".join(existing)), file=err)
        return EXIT["failed"]
    try:
        for name, source in sources.items():
            path = target / name
            path.parent.mkdir(parents=True, exist_ok=True)
            text = source.read_text(encoding="utf-8")
            if name == "rtc.conf":
                text = rtc_conf_text(text, target, load_path)
            path.write_text(text, encoding="utf-8")
            print("wrote %s" % path, file=out)
    except OSError as error:
        print("%s: %s" % (PROG, error), file=err)
        return EXIT["failed"]
    conf = target / "rtc.conf"
    print("\nThe component registers at the naming service of rtc.conf (corba.nameservers:\n"
          "127.0.0.1:2809): start one first, or add -o corba.nameservers:HOST:PORT. Next:\n"
          "  rtmlite-rtcd -f %s\n"
          "or, with OpenRTM-aist-Python installed:\n"
          "  rtcd2_python -f %s" % (conf, conf), file=out)
    return EXIT["ok"]


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``--init`` (the manager's options are the manager's own)."""
    parser = argparse.ArgumentParser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="%(prog)s [-f FILE] [-o KEY:VALUE ...] [-p PORT] [-a] [-d] [-i]\n"
              "       %(prog)s --init DIR [--force]",
        description="Run RH_HandCtrlWrapper standalone (the manager options below), or write "
                    "a directory to run it from (--init).",
        epilog=MANAGER_OPTIONS + "\n" + EXIT.sentence())
    parser.add_argument("--init", metavar="DIR", required=True,
                        help="write DIR/rtc.conf, DIR/%s, DIR/RTC.xml and DIR/idl/" % CONF_FILE)
    parser.add_argument("--force", action="store_true",
                        help="replace files that exist (without it nothing is replaced)")
    return parser


def _version() -> str:
    from importlib import metadata
    try:
        return metadata.version("rh-handctrlwrapper")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def main(argv: Sequence[str] | None = None, out: TextIO = sys.stdout,
         err: TextIO = sys.stderr) -> int:
    """``--init`` (and ``-h``, ``--version``) here; anything else is the manager's."""
    args = list(sys.argv[1:] if argv is None else argv)
    if any(arg == "--init" or arg.startswith("--init=") for arg in args):
        parser = build_parser()
        try:
            options = parser.parse_args(args)
        except SystemExit as stop:
            return EXIT["usage"] if stop.code else EXIT["ok"]
        return init_directory(options.init, options.force, out, err)
    if args and args[0] in ("-h", "--help"):
        build_parser().print_help(out)
        return EXIT["ok"]
    if args and args[0] == "--version":
        print("%s %s" % (PROG, _version()), file=out)
        return EXIT["ok"]
    if "--force" in args:
        print("%s: --force goes with --init DIR" % PROG, file=err)
        return EXIT["usage"]
    import RH_HandCtrlWrapper
    from rtmlite.managerconfig import ConfigError
    try:
        return RH_HandCtrlWrapper.main([PROG] + args)
    except ConfigError as error:        # rtmlite's: a bad option or rtc.conf value
        print("%s: %s" % (PROG, error), file=err)
        return EXIT["usage"]


def run() -> None:
    """Console-script entry: main(), then leave without interpreter teardown, as
    rtmlite-rtcd does: the manager has shut down by then, and omniORB's threads being
    reaped at teardown can turn that clean end into SIGABRT."""
    status = main()
    logging.shutdown()
    from rh_client.orb import exit_process  # omniORB only now: main() may not need it
    exit_process(status)


if __name__ == "__main__":
    run()
