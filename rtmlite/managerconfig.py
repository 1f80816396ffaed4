"""OpenRTM's manager configuration (``ManagerConfig``/``DefaultConfiguration``): the
command-line options, the rtc.conf search, OpenRTM's defaults under the file's keys, the
checks that reject values this runtime would misread, and the ORB arguments they give.

Pure: it reads files and the environment, and starts nothing; :mod:`rtmlite.manager`
acts on what it returns.
"""
import getopt
import ipaddress
import logging
import os
import shlex

from rtmlite import naming
from rtmlite.affinity import parse_cpus
from rtmlite.properties import Properties, yes_no

log = logging.getLogger(__name__)

RTMLITE_VERSION = "0.1.0"
OPENRTM_VERSION = "2.1.0"   # the OpenRTM release whose behaviour this runtime follows

# OpenRTM 2.x's corba.args: every call bounded at 10 s, no idle-connection scan (1.x: none)
OPENRTM_CORBA_ARGS = "-ORBclientCallTimeOutPeriod 10000 -ORBinConScanPeriod 0"

# OpenRTM's defaults (DefaultConfiguration.py) for the keys this runtime reads or reports.
DEFAULT_CONFIG = [
    ("config.version", OPENRTM_VERSION),
    ("openrtm.name", "rtmlite-" + RTMLITE_VERSION),
    ("openrtm.version", OPENRTM_VERSION),
    ("manager.instance_name", "manager"),
    ("manager.name", "manager"),
    ("manager.is_master", "NO"),
    ("manager.shutdown_on_nortcs", "YES"),
    ("manager.shutdown_auto", "YES"),
    ("manager.auto_shutdown_duration", "20.0"),
    ("manager.modules.load_path", "./"),
    ("manager.components.naming_policy", "process_unique"),
    ("logger.enable", "YES"),
    ("logger.file_name", "./rtc%p.log"),
    ("logger.date_format", "%b %d %H:%M:%S"),
    ("logger.log_level", "INFO"),
    ("naming.enable", "YES"),
    ("naming.type", "corba"),
    ("naming.formats", "%h.host_cxt/%n.rtc"),
    ("naming.update.enable", "YES"),
    ("naming.update.interval", "10.0"),
    ("corba.args", OPENRTM_CORBA_ARGS),
    ("corba.endpoints", "all"),
    ("corba.id", "omniORB"),
    ("corba.nameservers", "localhost"),
    ("exec_cxt.periodic.type", "PeriodicExecutionContext"),
    ("exec_cxt.periodic.rate", "1000"),
    ("exec_cxt.sync_transition", "YES"),
    ("exec_cxt.transition_timeout", "0.5"),
]

# Manager keys every component inherits (Manager.py createComponent, inherit_prop).
INHERITED_KEYS = [
    "config.version", "openrtm.name", "openrtm.version", "os.name", "os.release", "os.version",
    "os.arch", "os.hostname", "corba.endpoints", "corba.endpoints_ipv4",
    "corba.endpoints_ipv6", "corba.id", "exec_cxt.periodic.type",
    "exec_cxt.periodic.rate", "exec_cxt.sync_transition", "exec_cxt.transition_timeout",
    "exec_cxt.periodic.max_catchup", "exec_cxt.periodic.priority", "exec_cxt.periodic.policy",
    "exec_cxt.cpu_affinity", "logger.enable", "logger.log_level", "naming.enable", "naming.type",
    "naming.formats", "manager.instance_name",
]

# Keys whose OpenRTM behaviour this runtime does not have: set explicitly, they are reported.
UNSUPPORTED_KEYS = {
    "manager.preload.modules": "manager preload modules are not implemented",
    "manager.local_service.modules": "local services are not implemented",
    "logger.plugins": "logger plugins are not implemented",
    "corba.master_manager": "master/slave managers are not implemented",
}

BOOL_KEYS = ["logger.enable", "naming.enable", "naming.update.enable", "manager.is_master",
             "manager.shutdown_on_nortcs", "manager.shutdown_auto"]
POSITIVE_NUMBER_KEYS = ["exec_cxt.periodic.rate", "naming.update.interval",
                        "manager.auto_shutdown_duration", "exec_cxt.transition_timeout"]

# OpenRTM log level names -> logging levels (below DEBUG for the three chattiest).
LOG_LEVELS = {"SILENT": logging.CRITICAL + 10, "FATAL": logging.CRITICAL, "ERROR": logging.ERROR,
              "WARN": logging.WARNING, "INFO": logging.INFO, "DEBUG": logging.DEBUG,
              "TRACE": 7, "VERBOSE": 5, "PARANOID": 3}

# getopt options of OpenRTM's ManagerConfig: -a no manager servant, -d master, -f file,
# -i ignore a missing rtc.conf, -o key:value, -p port.
_OPTIONS = "adif:o:p:"
_CONFIG_SEARCH = ["./rtc.conf", "/etc/rtc.conf", "/etc/rtc/rtc.conf", "/usr/local/etc/rtc.conf",
                  "/usr/local/etc/rtc/rtc.conf"]


class ManagerError(RuntimeError):
    """The manager cannot do what it was asked."""


class ConfigError(ManagerError, ValueError):
    """Bad command-line options or rtc.conf contents."""


def split_list(value, unique=False):
    """OpenRTM's comma lists: stripped, empties dropped; unique=True drops repeats (order kept)."""
    items = []
    for item in str(value).split(","):
        item = item.strip()
        if item and not (unique and item in items):
            items.append(item)
    return items


def to_bool(value):
    """YES/NO (any case) -> bool; anything else is a ConfigError."""
    switch = yes_no(value)
    if switch is None:
        raise ConfigError("%r is not YES or NO" % value)
    return switch


def parse_args(argv):
    """OpenRTM's options -> (rtc.conf path or "", overrides Properties, ignore missing conf)."""
    try:
        opts, rest = getopt.getopt(list(argv[1:]), _OPTIONS)
    except getopt.GetoptError as err:
        raise ConfigError("bad command line: %s (options: -f rtc.conf, -o key:value, -p port, "
                          "-a, -d, -i)" % err) from err
    conf_file, overrides, ignore_missing = "", Properties(), False
    for opt, arg in opts:
        if opt == "-f":
            conf_file = arg
        elif opt == "-o":
            key, sep, value = arg.partition(":")
            if not sep or not key.strip():
                raise ConfigError("bad -o %r: want -o key:value" % arg)
            overrides.setProperty(key.strip(), value.strip())
        elif opt == "-p":
            if not arg.isdigit():
                raise ConfigError("bad -p %r: want a port number" % arg)
            overrides.setProperty("corba.endpoints", ":" + arg)
        elif opt == "-a":
            overrides.setProperty("manager.corba_servant", "NO")
        elif opt == "-d":
            overrides.setProperty("manager.is_master", "YES")
        elif opt == "-i":
            ignore_missing = True
    if rest:
        log.debug("ignoring non-option arguments %s", rest)
    return conf_file, overrides, ignore_missing


def find_config_file(conf_file, ignore_missing=False):
    """The rtc.conf to read: -f's file (which must exist), else OpenRTM's search path, else ""."""
    if conf_file:
        if os.path.isfile(conf_file):
            return conf_file
        if ignore_missing:
            return ""
        raise ConfigError("configuration file %s not found (given with -f)" % conf_file)
    env = os.environ.get("RTC_MANAGER_CONFIG")
    for candidate in ([env] if env else []) + _CONFIG_SEARCH:
        if os.path.isfile(candidate):
            return candidate
    return ""


def load_config(argv):
    """OpenRTM defaults <- rtc.conf <- system information <- -o options; validated."""
    conf_file, overrides, ignore_missing = parse_args(argv or ["rtmlite"])
    config = Properties()
    for key, value in DEFAULT_CONFIG:
        config.setDefault(key, value)
    path = find_config_file(conf_file, ignore_missing)
    if path:
        try:
            with open(path, encoding="utf-8") as stream:
                config.load(stream)
        except (OSError, UnicodeDecodeError) as err:
            raise ConfigError("cannot read configuration file %s: %s" % (path, err)) from err
    uname = os.uname()
    for key, value in zip(("os.name", "os.hostname", "os.release", "os.version", "os.arch"), uname,
                          strict=True):
        config.setProperty(key, value)
    config.setProperty("manager.pid", str(os.getpid()))
    config.mergeProperties(overrides)
    config.setProperty("config_file", path)
    validate_config(config, path or "defaults", overrides)
    return config


def validate_config(config, source, overrides=None):
    """Reject values this runtime would otherwise misread; ConfigError names key, value and
    where it came from (the rtc.conf file, or -o)."""
    def fail(key, why):
        origin = "-o option" if overrides is not None and overrides.getProperty(key) else source
        raise ConfigError("%s: %s: %r %s" % (origin, key, config.getProperty(key), why))

    for key in BOOL_KEYS:
        try:
            to_bool(config.getProperty(key))
        except ConfigError:
            fail(key, "is not YES or NO")
    for key in POSITIVE_NUMBER_KEYS:
        try:
            ok = float(config.getProperty(key)) > 0
        except ValueError:
            ok = False
        if not ok:
            fail(key, "is not a positive number")
    try:
        parse_cpus(config.getProperty("manager.cpu_affinity"))
    except ValueError as err:
        fail("manager.cpu_affinity", "has a bad entry: %s" % err)
    if config.getProperty("logger.log_level").strip().upper() not in LOG_LEVELS:
        fail("logger.log_level", "is not one of " + ", ".join(LOG_LEVELS))
    if config.getProperty("naming.type").strip() != "corba":
        fail("naming.type", "is not supported (only corba)")
    for address in split_list(config.getProperty("corba.nameservers")):
        try:
            naming.corbaloc(address)
        except ValueError as err:
            fail("corba.nameservers", "has a bad entry: %s" % err)
    try:
        shlex.split(config.getProperty("corba.args"))
    except ValueError as err:
        fail("corba.args", "cannot be split into arguments: %s" % err)


def unsupported_settings(config):
    """Messages for rtc.conf settings whose OpenRTM behaviour this runtime does not have."""
    messages = ["%s is ignored: %s" % (key, why) for key, why in UNSUPPORTED_KEYS.items()
                if config.getProperty(key)]
    if to_bool(config.getProperty("manager.is_master")):
        messages.append("manager.is_master YES is ignored: the RTM::Manager servant is not implemented")
    if config.getProperty("manager.components.naming_policy") != "process_unique":
        messages.append("manager.components.naming_policy %s is ignored: only process_unique"
                        % config.getProperty("manager.components.naming_policy"))
    return messages


def client_call_timeout(config):
    """The ORB's call timeout in seconds from corba.args (``-ORBclientCallTimeOutPeriod``,
    milliseconds, OpenRTM's default 10000); None when not given or 0 (no limit)."""
    args = shlex.split(config.getProperty("corba.args"))
    value = None
    for index, arg in enumerate(args):
        if arg.lstrip("-") == "ORBclientCallTimeOutPeriod" and index + 1 < len(args):
            value = args[index + 1]
    try:
        millis = int(value) if value is not None else 0
    except ValueError:
        return None
    return millis / 1000.0 if millis > 0 else None


def _is_orb_endpoint(endpoint):
    return any(endpoint.startswith(head) for head in
               ("giop:", "iiop://", "diop://", "uiop://", "ssliop://", "shmiop://", "htiop://",
                "inet:"))


def split_unix_endpoints(args):
    """ORB arguments split into (the others, the ``giop:unix:`` endpoints' values), from
    corba.endpoints and corba.args alike."""
    out, unix = [], []
    pairs = iter(args)
    for arg in pairs:
        if arg == "-ORBendPoint":
            value = next(pairs, "")
            (unix if value.startswith("giop:unix:") else out).extend([arg, value])
        else:
            out.append(arg)
    return out, unix[1::2]


def orb_args(config):
    """ORB arguments from corba.args and corba.endpoints (Manager.py createORBOptions)."""
    args = shlex.split(config.getProperty("corba.args"))
    endpoints = split_list(config.getProperty("corba.endpoints") + "," +
                           config.getProperty("corba.endpoint"), unique=True)
    for endpoint in endpoints:
        if ":" not in endpoint:
            endpoint += ":"
        if endpoint.lower() == "all:":
            args += ["-ORBendPointPublish", "all(addr)"]
        elif _is_orb_endpoint(endpoint):
            args += ["-ORBendPoint", endpoint]
        else:
            args += ["-ORBendPoint", "giop:tcp:" + endpoint]
    return args


def listening_endpoints(addresses):
    """OpenRTM's ``corba.endpoints``, ``corba.endpoints_ipv4`` and ``corba.endpoints_ipv6``
    once the ORB listens, from the (host, port) addresses its object references carry:
    "host:port" lists, comma-separated, in the reference's order. Host names are left
    out, as OpenRTM lists addresses only; with no address left, ``corba.endpoints`` is
    not among the keys (the configured value stays)."""
    found = {4: [], 6: [], "all": []}
    for host, port in addresses:
        try:
            version = ipaddress.ip_address(host).version
        except ValueError:
            continue
        endpoint = "%s:%d" % (host, port)
        found[version].append(endpoint)
        found["all"].append(endpoint)
    keys = {"corba.endpoints_ipv4": ", ".join(found[4]),
            "corba.endpoints_ipv6": ", ".join(found[6])}
    if found["all"]:
        keys["corba.endpoints"] = ", ".join(found["all"])
    return keys
