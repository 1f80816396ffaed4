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


def run():
    """Console-script entry: main(), then leave without interpreter teardown.

    The manager has already exited every component, unbound the names and destroyed the
    ORB; tearing down the interpreter after that can still make omniORB's C++ runtime
    abort ("terminate called without an active exception") when a thread of its own is
    being reaped, which would turn a clean shutdown into SIGABRT.
    """
    status = main()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)


if __name__ == "__main__":
    run()
