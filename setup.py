"""Packaging for RH_HandCtrlWrapper.

The com_tool_ctrl stubs are generated from idl/ComToolCtrl.idl by omniidl during
the build (never kept by hand), into the package ``rh_idl``.
"""
import os

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.egg_info import egg_info

ROOT = os.path.dirname(os.path.abspath(__file__))
IDL_FILE = os.path.join("idl", "ComToolCtrl.idl")
STUB_PACKAGE = "rh_idl"


def generate_stubs(target_dir):
    """Run omniidl's Python back end on the project IDL into target_dir/rh_idl."""
    from omniidl import main as omniidl_main

    status = omniidl_main.main(
        ["omniidl", "-bpython", "-Wbpackage=" + STUB_PACKAGE, "-C", target_dir,
         os.path.join(ROOT, IDL_FILE)])
    if status:
        raise RuntimeError("omniidl failed on %s (exit %s)" % (IDL_FILE, status))


class BuildPyWithStubs(build_py):
    """build_py that first generates the IDL stubs into the source tree."""

    def run(self):
        generate_stubs(ROOT)
        super().run()


class EggInfoWithStubs(egg_info):
    """egg_info lists the packages, so the stub package must exist before it runs."""

    def run(self):
        generate_stubs(ROOT)
        super().run()


DEMO = ["matplotlib"]   # rh-demo's PNG plot (imported where the plot is drawn)
BENCH = ["numpy"]       # bench/'s statistics
TEST = ["pytest", "pytest-timeout", "hypothesis"] + DEMO + BENCH   # the suite runs both
CHECKS = ["ruff", "mypy"]
EXTRAS = {"demo": DEMO, "bench": BENCH, "test": TEST, "dev": TEST + CHECKS}

setup(
    name="rh-handctrlwrapper",
    version="0.1.0",
    description="RH_HandCtrlWrapper: gripper open/close velocity RT-Component for the NEDO RH arm",
    python_requires=">=3.10",
    py_modules=["RH_HandCtrlWrapper", "gripper_logic", "rh_data_path", "rh_hardware",
                "rh_parameters", "rh_unit"],
    packages=["rtmlite", "rh_sim", "rh_client", STUB_PACKAGE,
              STUB_PACKAGE + "._GlobalIDL", STUB_PACKAGE + "._GlobalIDL__POA"],
    package_data={"rtmlite": ["README.md"]},
    data_files=[("share/rh-handctrlwrapper", ["rtc.conf", "RH_HandCtrlWrapper.conf", IDL_FILE])],
    cmdclass={"build_py": BuildPyWithStubs, "egg_info": EggInfoWithStubs},
    install_requires=[
        "jeteve-omniorb>=4.3.3",
        "rtctree-aist>=4.2.5",
        "rtshell-aist>=4.2.10",
        "rtsprofile-aist>=4.1.6",
        "PyYAML",  # rtsprofile (rtcryo/rtresurrect) imports yaml without declaring it
    ],
    extras_require=EXTRAS,
    entry_points={
        "console_scripts": [
            "rtmlite-rtcd = rtmlite.rtcd:run",
            "rh-gripper = rh_client.cli:main",
            "rh-supervise = rh_client.supervise:main",
            "rh-demo = rh_client.demo:main",
        ],
    },
)
