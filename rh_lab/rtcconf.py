"""rtc.conf files for the processes the demo, the bench and the tests start: OpenRTM keys
only, so that OpenRTM's rtcd and rtmlite's read them alike.

A file is built from dicts of keys (later ones win), written one ``key: value`` a line.
"""
from __future__ import annotations

import os
import shlex

from rtmlite.managerconfig import OPENRTM_CORBA_ARGS, split_unix_endpoints

# omniORB's Unix-domain endpoint where every OpenRTM release reads it: corba.args (1.x makes
# each corba.endpoints entry a TCP endpoint)
UNIX_ENDPOINT_ARGS = "-ORBendPoint giop:unix:"


def loopback_keys(naming, formats="%n.rtc", rate=1000.0, log_level="INFO",
                  endpoints="127.0.0.1:", unix=False):
    """The process-wide keys: registered at ``naming`` (host:port) under ``formats``,
    serving on loopback only (``unix``: and omniORB's Unix-domain transport, as the
    project's rtc.conf), logging to stdout, the EC at ``rate`` Hz."""
    keys = {"corba.nameservers": naming,
            "corba.endpoints": endpoints,
            "naming.formats": formats,
            "logger.file_name": "stdout",
            "logger.log_level": log_level,
            "exec_cxt.periodic.rate": "%g" % rate}
    if unix:
        keys["corba.args"] = OPENRTM_CORBA_ARGS + " " + UNIX_ENDPOINT_ARGS
    return keys


def tcp_only(corba_args):
    """``corba_args`` without Unix-domain endpoints, for a process to be reached over TCP
    alone (a netns lab host: the namespaces share the file system, so its socket would
    be reached from every host)."""
    return shlex.join(split_unix_endpoints(shlex.split(corba_args))[0])


def component_keys(module_path, type_name, category, conf_file=None, params=None,
                   preload_by_name=False):
    """The keys that make rtcd load ``module_path`` and create one ``type_name``:
    ``conf_file`` as its configuration file, ``params`` ({name: value}) as its default
    configuration set. ``preload_by_name``: the module by name (``manager.modules.preload:
    X``), so that one already imported, or one on sys.path, is the one used."""
    preload = os.path.basename(module_path)
    if preload_by_name:
        preload = os.path.splitext(preload)[0]
    keys = {"manager.modules.load_path": os.path.dirname(module_path),
            "manager.modules.preload": preload,
            "manager.components.precreate": type_name}
    prefix = "%s.%s." % (category, type_name)
    if conf_file:
        keys[prefix + "config_file"] = conf_file
    for name, value in (params or {}).items():
        keys[prefix + "conf.default." + name] = str(value)
    return keys


def read(path):
    """{key: value} of an rtc.conf's ``key: value`` lines (comments and blanks skipped)."""
    keys = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            key, sep, value = line.partition(":")
            if sep and not line.lstrip().startswith(("#", "!")):
                keys[key.strip()] = value.strip()
    return keys


def write(path, *key_sets, lines=()):
    """Write the merged ``key_sets`` (dicts; later ones win), then ``lines`` as they are;
    the path."""
    merged = {}
    for keys in key_sets:
        merged.update(keys)
    with open(path, "w", encoding="utf-8") as f:
        f.writelines("%s: %s\n" % item for item in merged.items())
        f.writelines("%s\n" % line for line in lines)
    return str(path)
