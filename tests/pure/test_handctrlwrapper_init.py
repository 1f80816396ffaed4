"""``rh-handctrlwrapper --init DIR`` in this process: what it writes, the rtc.conf keys it
sets to absolute paths, that it never replaces a file without --force, and its usage statuses.
(The installed command, run as a user runs it: tests/test_wheel.py.)"""
import io
import os

from rh_tools import rh_handctrlwrapper as command

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXIT = command.EXIT


def init(*args):
    out, err = io.StringIO(), io.StringIO()
    status = command.main(["--init"] + [str(a) for a in args], out=out, err=err)
    return status, out.getvalue(), err.getvalue()


def conf_keys(path):
    with open(path, encoding="utf-8") as f:
        return dict(line.split(": ", 1) for line in f.read().splitlines()
                    if line and not line.startswith("#"))


def test_it_writes_the_component_directory_and_says_what_to_run(tmp_path):
    target = tmp_path / "comp"
    status, out, _ = init(target)
    assert status == EXIT["ok"]
    names = sorted(os.path.relpath(os.path.join(d, f), target)
                   for d, _, files in os.walk(target) for f in files)
    idl = sorted("idl/" + n for n in os.listdir(os.path.join(REPO, "idl")) if n.endswith(".idl"))
    assert names == sorted(["RH_HandCtrlWrapper.conf", "RTC.xml", "rtc.conf"] + idl)
    for name in names:
        assert "wrote %s" % (target / name) in out
    assert "rtmlite-rtcd -f %s" % (target / "rtc.conf") in out
    keys, committed = conf_keys(target / "rtc.conf"), conf_keys(os.path.join(REPO, "rtc.conf"))
    assert keys["manager.modules.load_path"] == REPO          # where the module is (editable)
    assert keys["Manipulator.RH_HandCtrlWrapper.config_file"] == \
        str(target / "RH_HandCtrlWrapper.conf")
    assert keys["manager.modules.Python.load_paths"] == REPO   # OpenRTM: searched first
    changed = {"manager.modules.load_path", "manager.modules.Python.load_paths",
               "Manipulator.RH_HandCtrlWrapper.config_file"}
    assert {k: v for k, v in keys.items() if k not in changed} == \
        {k: v for k, v in committed.items() if k not in changed}


def test_nothing_is_replaced_without_force(tmp_path):
    (tmp_path / "RTC.xml").write_text("mine\n")
    status, out, err = init(tmp_path)
    assert status == EXIT["failed"] and out == ""
    assert "already holds RTC.xml; nothing written (--force replaces them)" in err
    assert sorted(os.listdir(tmp_path)) == ["RTC.xml"]
    assert (tmp_path / "RTC.xml").read_text() == "mine\n"
    status, out, _ = init(tmp_path, "--force")
    assert status == EXIT["ok"] and "wrote %s" % (tmp_path / "RTC.xml") in out
    with open(os.path.join(REPO, "RTC.xml"), encoding="utf-8") as f:
        assert (tmp_path / "RTC.xml").read_text(encoding="utf-8") == f.read()


def test_usage_statuses():
    out, err = io.StringIO(), io.StringIO()
    assert command.main(["--init"], out=out, err=err) == EXIT["usage"]
    assert command.main(["--force"], out=out, err=err) == EXIT["usage"]
    assert command.main(["--help"], out=out, err=err) == EXIT["ok"]
    assert "--init DIR" in out.getvalue() and "-o KEY:VALUE" in out.getvalue()
