"""rtmlite: the project's OpenRTM-aist-compatible RT-component runtime (omniORBpy).

The names a data-flow component uses from ``OpenRTM_aist`` (see README.md for the
subset). They are loaded on first use, so ``import rtmlite.naming`` stays light;
a name outside the subset raises AttributeError saying so, never a silent stand-in.
"""
import importlib
import time

_EXPORTS = {
    "Manager": "rtmlite.manager",
    "Properties": "rtmlite.properties",
    "DataFlowComponentBase": "rtmlite.rtobject",
    "InPort": "rtmlite.dataports",
    "OutPort": "rtmlite.dataports",
    "CorbaPort": "rtmlite.corbaport",
    "CorbaConsumer": "rtmlite.corbaport",
    "ConnectorDataListener": "rtmlite.listeners",
    "ConnectorDataListenerT": "rtmlite.listeners",
    "ConnectorListener": "rtmlite.listeners",
    "ConnectorListenerStatus": "rtmlite.listeners",
    "ConnectorDataListenerType": "rtmlite.listeners",
    "ConnectorListenerType": "rtmlite.listeners",
}

__all__ = sorted(list(_EXPORTS) + ["setTimestamp", "Delete"])


def setTimestamp(data):
    """Stamp data.tm with the current time (sec, nsec), as OpenRTM_aist.setTimestamp."""
    data.tm.sec, data.tm.nsec = divmod(time.time_ns(), 1_000_000_000)


def Delete(comp):
    """The delete function given to registerFactory; components need no explicit deletion."""


def __getattr__(name):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError("rtmlite does not implement OpenRTM_aist.%s (the supported subset is "
                             "listed in rtmlite/README.md)" % name)
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
