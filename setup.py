"""Packaging for RH_HandCtrlWrapper.

The service stubs are generated from the project's IDL files (idl/) by omniidl during
the build (never kept by hand), into the package ``rh_idl``. Types that rtctree-aist
already ships with its stubs (OpenRTM's BasicDataType, ExtendedDataTypes and
InterfaceDataTypes: RTC::Time, RTC::GripperGeometry, RTC::GripperState, ...) are
included from rtctree's idl directory and used from ``rtctree.rtc``, not declared again.

The files of a component directory (rtc.conf, RH_HandCtrlWrapper.conf, RTC.xml, idl/) are
copied into the built package ``rh_tools/component/``, where ``rh-handctrlwrapper --init``
finds them in an installed wheel (:func:`component_data`).
"""
import importlib.util
import os
import shutil

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.egg_info import egg_info

ROOT = os.path.dirname(os.path.abspath(__file__))
IDL_FILES = [os.path.join("idl", name) for name in (
    "ComToolCtrl.idl", "Gripper.idl", "ManipulatorCommonInterface_DataTypes.idl",
    "ManipulatorCommonInterface_Middle.idl", "ManipulatorCommonInterface_Common.idl")]
COMPONENT_FILES = ["rtc.conf", "RH_HandCtrlWrapper.conf", "RTC.xml"] + IDL_FILES
COMPONENT_DATA = os.path.join("rh_tools", "component")   # in the built package only
VERSION = "0.1.0"   # the one version number of the distribution
STUB_PACKAGE = "rh_idl"
STUB_MODULES = ("_GlobalIDL", "RTC", "JARA_ARM")   # one package (and its __POA) per IDL module
RTCTREE_IDL = ("BasicDataType", "ExtendedDataTypes", "InterfaceDataTypes")


def rtctree_idl_dir():
    """rtctree-aist's directory of OpenRTM IDL files (its stubs are rtctree.rtc)."""
    spec = importlib.util.find_spec("rtctree")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("rtctree-aist is needed to build the IDL stubs")
    return os.path.join(list(spec.submodule_search_locations)[0], "data", "idl")


def generate_stubs(target_dir):
    """Run omniidl's Python back end on each project IDL file into target_dir/rh_idl."""
    from omniidl import main as omniidl_main

    options = ["-bpython", "-Wbpackage=" + STUB_PACKAGE, "-C", target_dir,
               "-I" + os.path.join(ROOT, "idl"), "-I" + rtctree_idl_dir()]
    options += ["-Wbextern=%s:rtctree.rtc" % name for name in RTCTREE_IDL]
    for idl_file in IDL_FILES:
        status = omniidl_main.main(["omniidl"] + options + [os.path.join(ROOT, idl_file)])
        if status:
            raise RuntimeError("omniidl failed on %s (exit %s)" % (idl_file, status))


def component_data(build_lib):
    """Copy the component directory's files into build_lib/rh_tools/component/."""
    for name in COMPONENT_FILES:
        target = os.path.join(build_lib, COMPONENT_DATA, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(ROOT, name), target)


class BuildPyWithStubs(build_py):
    """build_py that first generates the IDL stubs into the source tree, and adds the
    component directory's files to the built package."""

    def run(self):
        generate_stubs(ROOT)
        super().run()
        if not self.editable_mode:   # an editable install finds them in the checkout
            component_data(self.build_lib)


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

with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as readme:
    LONG_DESCRIPTION = readme.read()

setup(
    name="rh-handctrlwrapper",
    version=VERSION,
    description="RH_HandCtrlWrapper: gripper open/close velocity RT-Component for the NEDO RH arm",
    long_description=LONG_DESCRIPTION,
    long_description_content_type="text/markdown",
    author="RH_HandCtrlWrapper developers",
    license="MIT",
    license_files=["LICENSE"],
    keywords=["OpenRTM", "RT-Component", "RTM", "gripper", "robot arm", "CORBA"],
    classifiers=[
        "Development Status :: 4 - Beta",
        "Intended Audience :: Developers",
        "Intended Audience :: Science/Research",
        "Natural Language :: English",
        "Natural Language :: Japanese",
        "Operating System :: POSIX :: Linux",
        "Programming Language :: Python :: 3",
        "Programming Language :: Python :: 3 :: Only",
        "Programming Language :: Python :: 3.10",
        "Programming Language :: Python :: 3.11",
        "Programming Language :: Python :: 3.12",
        "Topic :: Scientific/Engineering",
        "Topic :: Software Development :: Embedded Systems",
        "Topic :: System :: Hardware :: Hardware Drivers",
    ],
    python_requires=">=3.10",
    py_modules=["RH_HandCtrlWrapper", "gripper_logic", "rh_common_state", "rh_config_policy",
                "rh_data_path", "rh_hardware", "rh_parameters", "rh_services", "rh_unit"],
    packages=["rtmlite", "rh_sim", "rh_client", "rh_tools", "rh_lab", STUB_PACKAGE] + [
        "%s.%s%s" % (STUB_PACKAGE, module, poa) for module in STUB_MODULES
        for poa in ("", "__POA")],
    package_data={"rtmlite": ["README.md"]},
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
            "rh-handctrlwrapper = rh_tools.rh_handctrlwrapper:run",
            "rh-gripper = rh_tools.rh_gripper:main",
            "rh-supervise = rh_tools.rh_supervise:main",
            "rh-demo = rh_tools.rh_demo:main",
            "rh-port = rh_tools.rh_port:main",
        ],
    },
)
