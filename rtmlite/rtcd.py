"""rtmlite-rtcd: OpenRTM's rtcd on rtmlite -- a manager that loads component modules.

Reads the same rtc.conf as OpenRTM's rtcd_python: ``manager.modules.preload`` modules are
imported and their ``<Module>Init(manager)`` called, ``manager.components.precreate``
components created. Runs until every component has exited or a SIGINT/SIGTERM.
"""
import logging
import os
import sys


def main(argv=None):
    """Run the manager; 0 after a clean shutdown, 2 on bad options or configuration."""
    argv = list(sys.argv if argv is None else argv)
    choice = os.environ.get("RH_RTM_RUNTIME", "").strip().lower()
    if choice == "openrtm":
        print("rtmlite-rtcd: RH_RTM_RUNTIME=openrtm: use OpenRTM's rtcd2_python for that runtime",
              file=sys.stderr)
        return 2
    # Modules loaded here must build on this manager's runtime, not on an installed OpenRTM.
    os.environ["RH_RTM_RUNTIME"] = "embedded"
    from rtmlite.manager import Manager
    from rtmlite.managerconfig import ConfigError
    try:
        manager = Manager.init(argv)
    except ConfigError as err:
        print("rtmlite-rtcd: %s" % err, file=sys.stderr)
        return 2
    manager.activateManager()
    manager.runManager()
    return 0


def leave(status):
    """End the process with status, without interpreter teardown.

    Called once the manager has exited every component, unbound the names and destroyed
    the ORB. Tearing the interpreter down after that is not safe with omniORB: a Python
    thread still inside an omniORB call (a notification to a peer that hangs, waiting for
    its timeout) is ended by CPython, once finalisation has begun, with pthread_exit(); its
    forced unwinding through omniORB's C++ frames reaches a noexcept frame and the
    process aborts ("terminate called without an active exception", SIGABRT) instead of
    exiting with status.
    """
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


def run(argv=None):
    """Console-script entry: main(argv), then leave() without interpreter teardown."""
    leave(main(argv))


if __name__ == "__main__":
    run()
