"""Which runtime a component file runs on: OpenRTM-aist-Python or rtmlite.

A component file imports ``from rtmlite.runtime import OpenRTM_aist, RTC`` and is
otherwise written for OpenRTM-aist-Python. ``RH_RTM_RUNTIME=embedded`` forces rtmlite,
``RH_RTM_RUNTIME=openrtm`` forces OpenRTM-aist-Python; unset (or empty), OpenRTM is used
when it is installed. An installed but broken OpenRTM raises instead of falling back.
"""
import importlib
import importlib.util
import logging
import os
import sys
import threading

ENV_VAR = "RH_RTM_RUNTIME"
CHOICES = ("embedded", "openrtm")


def select(choice=None):
    """(OpenRTM_aist-like module, RTC stubs module) for choice, default $RH_RTM_RUNTIME."""
    if choice is None:
        choice = os.environ.get(ENV_VAR, "")
    choice = choice.strip().lower()
    if choice not in ("",) + CHOICES:
        raise ValueError("%s=%r: use one of %s (or leave it unset for automatic choice)"
                         % (ENV_VAR, choice, ", ".join(CHOICES)))
    if choice == "openrtm" or (not choice and importlib.util.find_spec("OpenRTM_aist") is not None):
        try:
            openrtm = importlib.import_module("OpenRTM_aist")
        except ImportError as err:
            raise ImportError("%s=openrtm but OpenRTM-aist-Python cannot be imported (%s): install "
                              "it, or use %s=embedded for the project's runtime"
                              % (ENV_VAR, err, ENV_VAR)) from err
        return openrtm, importlib.import_module("RTC")
    from rtctree.rtc import RTC

    import rtmlite
    return rtmlite, RTC


OpenRTM_aist, RTC = select()
NAME = "embedded" if OpenRTM_aist.__name__ == "rtmlite" else "openrtm"


def run_standalone(module_init, argv=None):
    """The usual OpenRTM ``main()`` on the selected runtime: init the manager from argv,
    create the components through ``module_init``, serve until the manager ends."""
    manager = OpenRTM_aist.Manager.init(list(sys.argv if argv is None else argv))
    if not logging.getLogger().handlers:   # OpenRTM-aist-Python leaves Python logging alone
        logging.basicConfig(level=logging.INFO,
                            format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    manager.setModuleInitProc(module_init)
    manager.activateManager()
    manager.runManager()
    if NAME == "embedded" and threading.current_thread() is threading.main_thread():
        from rtmlite import rtcd
        rtcd.leave(0)       # as rtcd: no interpreter teardown with omniORB threads about
    return 0
