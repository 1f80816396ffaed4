"""rtmlite naming and Manager: rtc.conf parsing, ORB arguments, name formats, factories,
instance naming, configuration-file precedence, registration at a real omniNames."""
import logging
import os
import struct

import pytest
from rtctree.rtc import RTC, SDOPackage__POA

import rtsupport
from rh_lab import rtcconf
from rtmlite import ior, manager as mgr_mod, managerconfig, naming, orb as rtorb
from rtmlite.manager import Manager
from rtmlite.managerconfig import ConfigError, ManagerError
from rtmlite.properties import Properties

# ---- pure helpers ---------------------------------------------------------------

def test_to_name_splits_at_slash_and_last_dot():
    name = naming.to_name("my.host.host_cxt/Probe0.rtc")
    assert [(c.id, c.kind) for c in name] == [("my.host", "host_cxt"), ("Probe0", "rtc")]
    assert [(c.id, c.kind) for c in naming.to_name("plain")] == [("plain", "")]
    with pytest.raises(ValueError):
        naming.to_name("a//b")


@pytest.mark.parametrize("address,url", [
    ("127.0.0.1:2810", "corbaloc:iiop:127.0.0.1:2810/NameService"),
    ("localhost", "corbaloc:iiop:localhost:2809/NameService"),
])
def test_corbaloc(address, url):
    assert naming.corbaloc(address) == url


@pytest.mark.parametrize("bad", [":2809", "host:port", "host:70000"])
def test_corbaloc_rejects_bad_addresses(bad):
    with pytest.raises(ValueError):
        naming.corbaloc(bad)


def test_parse_args_options():
    conf, props, ignore = managerconfig.parse_args(
        ["prog", "-f", "x.conf", "-o", "naming.formats: %n.rtc", "-o", "a.b:c:d", "-p", "1234", "-a", "-d"])
    assert conf == "x.conf" and not ignore
    assert props.getProperty("naming.formats") == "%n.rtc"
    assert props.getProperty("a.b") == "c:d"
    assert props.getProperty("corba.endpoints") == ":1234"
    assert props.getProperty("manager.corba_servant") == "NO"
    assert props.getProperty("manager.is_master") == "YES"


@pytest.mark.parametrize("argv,message", [
    (["prog", "-x"], "bad command line"),
    (["prog", "-o", "novalue"], "want -o key:value"),
    (["prog", "-p", "abc"], "port number"),
    (["prog", "-f", "/nonexistent/rtc.conf"], "not found"),
])
def test_bad_command_line_is_a_clear_error(argv, message):
    with pytest.raises(ConfigError, match=message):
        managerconfig.load_config(argv)


def write_conf(tmp_path, text, name="rtc.conf"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_load_config_layers_defaults_file_and_options(tmp_path):
    conf = write_conf(tmp_path, "corba.nameservers: 127.0.0.1:1\nexec_cxt.periodic.rate: 500\n")
    config = managerconfig.load_config(["prog", "-f", conf, "-o", "exec_cxt.periodic.rate:250"])
    assert config.getProperty("corba.nameservers") == "127.0.0.1:1"
    assert config.getProperty("exec_cxt.periodic.rate") == "250"
    assert config.getProperty("naming.formats") == "%h.host_cxt/%n.rtc"   # OpenRTM default
    assert config.getProperty("naming.update.interval") == "10.0"
    assert config.getProperty("config_file") == conf
    assert config.getProperty("manager.pid") == str(os.getpid())
    assert config.getProperty("os.hostname") == os.uname()[1]


@pytest.mark.parametrize("line,message", [
    ("exec_cxt.periodic.rate: fast", "exec_cxt.periodic.rate: 'fast' is not a positive number"),
    ("naming.update.interval: 0", "naming.update.interval: '0' is not a positive number"),
    ("naming.enable: maybe", "naming.enable: 'maybe' is not YES or NO"),
    ("logger.log_level: LOUD", "logger.log_level: 'LOUD' is not one of"),
    ("corba.nameservers: 127.0.0.1:x", "corba.nameservers"),
    ("corba.args: -ORBfoo 'unterminated", "corba.args"),
    ("manager.cpu_affinity: 0, one",
     "manager.cpu_affinity: '0, one' has a bad entry: 'one' is not a CPU number"),
])
def test_bad_rtc_conf_names_file_key_and_value(tmp_path, line, message):
    conf = write_conf(tmp_path, line + "\n")
    with pytest.raises(ConfigError) as info:
        managerconfig.load_config(["prog", "-f", conf])
    assert conf in str(info.value) and message in str(info.value)


def test_bad_option_value_names_the_option(tmp_path):
    conf = write_conf(tmp_path, "naming.enable: YES\n")
    with pytest.raises(ConfigError, match=r"^-o option: naming.enable: 'sure' is not YES or NO"):
        managerconfig.load_config(["prog", "-f", conf, "-o", "naming.enable:sure"])


def test_unreadable_rtc_conf(tmp_path):
    path = tmp_path / "rtc.conf"
    path.write_bytes(b"\xff\xfe\xfa")
    with pytest.raises(ConfigError, match="cannot read configuration file"):
        managerconfig.load_config(["prog", "-f", str(path)])


def test_unsupported_settings_are_reported():
    config = Properties()
    for key, value in managerconfig.DEFAULT_CONFIG:
        config.setDefault(key, value)
    config.setProperty("manager.local_service.modules", "X.py")
    config.setProperty("manager.is_master", "YES")
    config.setProperty("manager.components.preconnect", "A0.out?port=B0.in")   # supported
    messages = managerconfig.unsupported_settings(config)
    assert any("local_service" in m for m in messages) and any("is_master" in m for m in messages)
    assert not any("preconnect" in m for m in messages)


@pytest.mark.parametrize("endpoints,expected", [
    ("127.0.0.1:", ["-ORBendPoint", "giop:tcp:127.0.0.1:"]),
    ("127.0.0.1:2000, 127.0.0.2", ["-ORBendPoint", "giop:tcp:127.0.0.1:2000",
                                   "-ORBendPoint", "giop:tcp:127.0.0.2:"]),
    ("all", ["-ORBendPointPublish", "all(addr)"]),
    ("giop:unix:/tmp/x", ["-ORBendPoint", "giop:unix:/tmp/x"]),
])
def test_orb_args(endpoints, expected):
    config = Properties()
    config.setProperty("corba.args", "-ORBclientCallTimeOutPeriod 10000")
    config.setProperty("corba.endpoints", endpoints)
    assert managerconfig.orb_args(config) == ["-ORBclientCallTimeOutPeriod", "10000"] + expected


def test_the_shipped_rtc_conf_publishes_unix_where_openrtm_1_reads_it_too():
    """OpenRTM 1.x makes each corba.endpoints entry ``giop:tcp:<entry>``; the shipped
    rtc.conf's entries are thus host:port only, and its Unix-domain endpoint is in
    corba.args, which every OpenRTM passes to omniORB as it is."""
    config = managerconfig.load_config(["rtcd", "-f", os.path.join(rtsupport.REPO, "rtc.conf")])
    entries = managerconfig.split_list(config.getProperty("corba.endpoints"))
    assert entries and not any(entry.startswith("giop:") for entry in entries)
    others, unix = managerconfig.split_unix_endpoints(managerconfig.orb_args(config))
    assert unix == ["giop:unix:"]
    assert others[-2:] == ["-ORBendPoint", "giop:tcp:127.0.0.1:"]


def test_tcp_only_drops_the_unix_endpoints_and_keeps_the_rest():
    args = '-ORBclientCallTimeOutPeriod 10000 -ORBendPoint giop:unix: ' \
           '-ORBserverTransportRule "localhost unix,tcp" -ORBendPoint giop:unix:/tmp/x'
    assert rtcconf.tcp_only(args) == \
        "-ORBclientCallTimeOutPeriod 10000 -ORBserverTransportRule 'localhost unix,tcp'"


class _BigEndianEncapsulation:
    """A CDR encapsulation written by the CORBA spec's rules (the test's own encoder)."""

    def __init__(self):
        self.data = b"\0"                  # the byte-order octet: big-endian

    def _put(self, fmt, value):
        size = struct.calcsize(fmt)
        self.data += b"\0" * (-len(self.data) % size) + struct.pack(">" + fmt, value)
        return self

    def octets(self, value):
        self._put("I", len(value)).data += value
        return self

    def string(self, text):
        return self.octets(text.encode() + b"\0")

    def ushort(self, value):
        return self._put("H", value)

    def ulong(self, value):
        return self._put("I", value)


def _big_endian_ior():
    """An IOR with an IIOP 1.2 profile at 198.18.0.7:2809 with an alternate address
    198.18.0.8:2810 and another component, then a profile of another protocol (tag 1)
    whose body looks like an address."""
    E = _BigEndianEncapsulation
    alternate = E().string("198.18.0.8").ushort(2810).data
    body = E()
    body.data += bytes([1, 2])
    body.string("198.18.0.7").ushort(2809).octets(b"key").ulong(2)
    body.ulong(3).octets(alternate).ulong(0x41545402).octets(E().string("/tmp/x").data)
    other = E().string("198.18.0.9").ushort(1).data
    reference = E().string("IDL:omg.org/CORBA/Object:1.0").ulong(2)
    reference.ulong(0).octets(body.data).ulong(1).octets(other)
    return "IOR:" + reference.data.hex()


def test_tcp_addresses_of_a_big_endian_ior_with_an_alternate_address():
    assert ior.tcp_addresses(_big_endian_ior()) == [("198.18.0.7", 2809), ("198.18.0.8", 2810)]


def test_tcp_addresses_of_what_is_not_an_ior_is_a_value_error():
    cut = _big_endian_ior()[:-20]
    for text in ("corbaloc:iiop:127.0.0.1:2809/NameService", "IOR:", "IOR:zz", cut):
        with pytest.raises(ValueError):
            ior.tcp_addresses(text)


def test_listening_endpoints_lists_addresses_in_order_and_leaves_host_names_out():
    keys = managerconfig.listening_endpoints([("127.0.0.1", 2809), ("box.example", 1),
                                              ("::1", 2810), ("127.0.0.2", 2811)])
    assert keys == {"corba.endpoints": "127.0.0.1:2809, ::1:2810, 127.0.0.2:2811",
                    "corba.endpoints_ipv4": "127.0.0.1:2809, 127.0.0.2:2811",
                    "corba.endpoints_ipv6": "::1:2810"}
    assert managerconfig.listening_endpoints([("box.example", 1)]) == \
        {"corba.endpoints_ipv4": "", "corba.endpoints_ipv6": ""}


def test_format_name_tokens(monkeypatch):
    monkeypatch.setenv("RTMLITE_TEST_VAR", "env")
    props = Properties()
    for key, value in [("instance_name", "Probe3"), ("type_name", "Probe"), ("implementation_id", "Probe"),
                       ("version", "1.0"), ("vendor", "AIST"), ("category", "test")]:
        props.setProperty(key, value)
    config = Properties()
    config.setProperty("os.hostname", "box")
    config.setProperty("manager.name", "mgr")
    config.setProperty("manager.pid", "42")
    assert mgr_mod.format_name("%h.host_cxt/%n.rtc", props, config) == "box.host_cxt/Probe3.rtc"
    assert mgr_mod.format_name("%t|%m|%v|%V|%c|%M|%p|%i|%N|%%|${RTMLITE_TEST_VAR}|$(RTMLITE_TEST_VAR)",
                               props, config) == "Probe|Probe|1.0|AIST|test|mgr|42|Probe|3|%|env|env"


def test_parse_component_args():
    comp_id, conf = mgr_mod.parse_component_args("Probe?instance_name=P&exec_cxt.periodic.rate=10")
    assert comp_id.getProperty("implementation_id") == "Probe"
    assert conf.getProperty("instance_name") == "P"
    assert conf.getProperty("exec_cxt.periodic.rate") == "10"
    comp_id, _ = mgr_mod.parse_component_args("RTC:AIST:test:Probe:Python:1.0")
    assert [comp_id.getProperty(k) for k in ("vendor", "category", "implementation_id", "version")] == \
        ["AIST", "test", "Probe", "1.0"]
    for bad in ("", "A?b?c", "RTC:only:three"):
        with pytest.raises(ValueError):
            mgr_mod.parse_component_args(bad)


# ---- naming against a real omniNames ------------------------------------------------

@pytest.fixture
def orb():
    yield rtorb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])
    rtorb.shutdown()


class Token(SDOPackage__POA.SDOService):
    """An object to bind: any CORBA object will do for the naming tests."""


def test_name_server_binds_creates_contexts_and_rebinds(orb, fresh_naming_service):
    server = naming.NameServer(orb, fresh_naming_service.address)
    first, second = rtorb.activate(Token()), rtorb.activate(Token())
    server.bind("h.host_cxt/sub.cxt/X0.rtc", first)
    assert server.is_bound("h.host_cxt/sub.cxt/X0.rtc", first)
    server.bind("h.host_cxt/sub.cxt/X0.rtc", second)           # a stale entry is overwritten
    assert server.is_bound("h.host_cxt/sub.cxt/X0.rtc", second)
    server.bind("h.host_cxt/X1.rtc", first)                     # existing context reused
    server.unbind("h.host_cxt/sub.cxt/X0.rtc")
    assert server.resolve("h.host_cxt/sub.cxt/X0.rtc") is None
    server.unbind("h.host_cxt/sub.cxt/X0.rtc")                  # unbinding twice is fine
    assert server.is_bound("h.host_cxt/X1.rtc", first)


def test_naming_manager_survives_missing_service_and_registers_when_it_starts(orb, caplog):
    service = rtsupport.NamingService()                         # port chosen, not started yet
    manager = naming.NamingManager(orb, [service.address], retry_interval=10.0)
    obj = rtorb.activate(Token())
    with caplog.at_level(logging.INFO, logger="rtmlite.naming"):
        assert manager.bind("X0.rtc", obj) == []
        manager.update()                                        # still down: no second error
        errors = [r for r in caplog.records if r.levelno == logging.ERROR]
        assert len(errors) == 1
        assert service.address in errors[0].getMessage() and "X0.rtc" in errors[0].getMessage()
        assert "without this registration, retried every 10.0 s" in errors[0].getMessage()
        service.start()
        try:
            manager.update()
            assert naming.NameServer(orb, service.address).is_bound("X0.rtc", obj)
            assert "reachable again" in caplog.text
            # a restart without its old entries: the names come back at the next update
            service.stop()
            service = rtsupport.NamingService(port=service.port).start()
            manager.update()
            assert naming.NameServer(orb, service.address).is_bound("X0.rtc", obj)
            manager.unbind_all()
            assert naming.NameServer(orb, service.address).resolve("X0.rtc") is None
        finally:
            service.stop()


# ---- the Manager with a stand-in component ----------------------------------------

class FakeComponent:
    """Just the CORE contract the Manager relies on, recording what it was given."""

    instances = []

    def __init__(self, manager):
        self.manager = manager
        self.props = Properties()
        self.name = None
        self.calls = []
        self.servant = Token()
        self.objref = None
        FakeComponent.instances.append(self)

    def setProperties(self, props):
        self.props.mergeProperties(props)
        self.calls.append("setProperties")

    def getProperties(self):
        return self.props

    def setInstanceName(self, name):
        self.name = name
        self.calls.append("setInstanceName")

    def getInstanceName(self):
        return self.name

    def initialize(self):
        self.calls.append("initialize")
        return RTC.RTC_ERROR if self.props.getProperty("fail_init") == "YES" else RTC.RTC_OK

    def getObjRef(self):
        if self.objref is None:
            self.objref = rtorb.activate(self.servant)
        return self.objref

    def exit(self):
        self.calls.append("exit")
        self.manager.notifyFinalized(self)
        return RTC.RTC_OK


SPEC = ["implementation_id", "Fake", "type_name", "Fake", "description", "stand-in",
        "version", "1.0", "vendor", "test", "category", "cat", "conf.default.gain", "1", ""]


@pytest.fixture
def manager_factory(tmp_path, fresh_naming_service):
    """Manager.init with an rtc.conf of the test; shut down at teardown."""
    made = []

    def make(extra="", argv=()):
        conf = write_conf(tmp_path, "corba.nameservers: %s\ncorba.endpoints: 127.0.0.1:\n"
                                    "logger.file_name: stdout\n%s" % (fresh_naming_service.address, extra))
        manager = Manager.init(["prog", "-f", conf] + list(argv))
        made.append(manager)
        manager.registerFactory(Properties(defaults_str=SPEC), FakeComponent, lambda comp: None)
        return manager

    yield make
    for manager in made:
        manager.shutdown()
    FakeComponent.instances.clear()


def ns(service):
    return naming.NameServer(rtorb.orb(), service.address)


def test_manager_is_a_process_singleton(manager_factory):
    manager = manager_factory()
    assert Manager.init(["other"]) is manager and Manager.instance() is manager


def test_instance_names_lowest_free_slot_and_registration(manager_factory, fresh_naming_service):
    manager = manager_factory()
    host = os.uname()[1]
    first, second = manager.createComponent("Fake"), manager.createComponent("Fake")
    assert (first.name, second.name) == ("Fake0", "Fake1")
    assert first.calls == ["setProperties", "setInstanceName", "initialize"]
    assert ns(fresh_naming_service).is_bound("%s.host_cxt/Fake0.rtc" % host, first.getObjRef())
    assert first.props.getProperty("naming.names") == "%s.host_cxt/Fake0.rtc" % host
    first.exit()
    assert ns(fresh_naming_service).resolve("%s.host_cxt/Fake0.rtc" % host) is None
    assert manager.createComponent("Fake").name == "Fake0"          # the freed slot again
    named = manager.createComponent("Fake?instance_name=Special")
    assert named.name == "Special"
    assert manager.createComponent("Fake?instance_name=Special") is named
    assert sorted(c.name for c in manager.getComponents()) == ["Fake0", "Fake1", "Special"]


def test_components_inherit_the_endpoints_the_orb_listens_on(manager_factory):
    """The configured ``127.0.0.1:`` names no port; OpenRTM publishes the port chosen."""
    manager = manager_factory()
    props = manager.createComponent("Fake").props
    endpoints = props.getProperty("corba.endpoints")
    host, port = endpoints.rsplit(":", 1)
    assert host == "127.0.0.1" and rtsupport.port_open(int(port))
    assert props.getProperty("corba.endpoints_ipv4") == endpoints
    assert props.findNode("corba.endpoints_ipv6") is None      # empty values are not inherited
    reference = rtorb.orb().object_to_string(rtorb.poa().create_reference("IDL:Fake:1.0"))
    assert ior.tcp_addresses(reference) == [(host, int(port))]


def test_an_object_reference_the_reader_cannot_read_leaves_the_configured_endpoints(
        manager_factory, monkeypatch, caplog):
    def unreadable(text):
        raise ValueError("a profile of an unknown form")
    monkeypatch.setattr(ior, "tcp_addresses", unreadable)
    with caplog.at_level(logging.WARNING, logger="rtmlite.manager"):
        props = manager_factory().createComponent("Fake").props
    assert props.getProperty("corba.endpoints") == "127.0.0.1:"
    assert ("cannot read the ORB's addresses from its object reference (a profile of an "
            "unknown form); corba.endpoints stays '127.0.0.1:'") in caplog.text


def test_several_formats_and_nameservers(tmp_path, manager_factory, fresh_naming_service):
    other = rtsupport.NamingService().start()
    try:
        manager = manager_factory(argv=["-o", "corba.nameservers:%s,%s" % (fresh_naming_service.address,
                                                                             other.address),
                                        "-o", "naming.formats:%n.rtc, top.cxt/%t_%n.rtc"])
        comp = manager.createComponent("Fake")
        for service in (fresh_naming_service, other):
            assert ns(service).is_bound("Fake0.rtc", comp.getObjRef())
            assert ns(service).is_bound("top.cxt/Fake_Fake0.rtc", comp.getObjRef())
        manager.shutdown()
        for service in (fresh_naming_service, other):
            assert ns_after_shutdown(service, "Fake0.rtc") is None
    finally:
        other.stop()


def ns_after_shutdown(service, path):
    orb = rtorb.init(["-ORBendPoint", "giop:tcp:127.0.0.1:"])
    try:
        return naming.NameServer(orb, service.address).resolve(path)
    finally:
        rtorb.shutdown()


def test_configuration_precedence(tmp_path, manager_factory):
    write_conf(tmp_path, "conf.default.gain: typefile\nconf.default.a: typefile\n"
                         "conf.default.b: typefile\nconf.default.c: typefile\n", "type.conf")
    write_conf(tmp_path, "conf.default.b: instfile\nconf.default.c: instfile\n", "inst.conf")
    manager = manager_factory(
        "cat.Fake.config_file: type.conf\ncat.Fake.conf.default.a: typeinline\n"
        "cat.Fake0.config_file: %s\ncat.Fake0.conf.default.c: instinline\n"
        "exec_cxt.periodic.rate: 200\n" % (tmp_path / "inst.conf"))
    comp = manager.createComponent("Fake?conf.default.gain=arg&conf.default.z=arg")
    props = comp.props
    assert props.getProperty("conf.default.gain") == "typefile"    # a file beats the factory spec
    assert props.getProperty("conf.default.z") == "arg"
    assert props.getProperty("conf.default.a") == "typeinline"
    assert props.getProperty("conf.default.b") == "instfile"
    assert props.getProperty("conf.default.c") == "instinline"
    assert props.getProperty("exec_cxt.periodic.rate") == "200"     # inherited from the manager
    assert props.getProperty("description") == "stand-in"
    assert props.getProperty("config_file") == "type.conf,%s" % (tmp_path / "inst.conf")
    # a second instance gets only the type layer
    assert manager.createComponent("Fake").props.getProperty("conf.default.c") == "typefile"


def test_missing_component_config_file_is_logged(manager_factory, caplog):
    manager = manager_factory("cat.Fake.config_file: /nonexistent/fake.conf\n")
    with caplog.at_level(logging.ERROR):
        comp = manager.createComponent("Fake")
    assert comp is not None
    assert "cat.Fake.config_file: cannot read /nonexistent/fake.conf" in caplog.text


def test_create_failures_return_none_with_a_message(manager_factory, caplog):
    manager = manager_factory()
    with caplog.at_level(logging.ERROR):
        assert manager.createComponent("Nope") is None
        assert manager.createComponent("Fake?fail_init=YES") is None
    assert "no factory for Nope (registered: Fake)" in caplog.text
    assert "initialize() returned RTC_ERROR" in caplog.text
    assert FakeComponent.instances[-1].calls[-1] == "exit"
    assert manager.createComponent("Fake").name == "Fake0"           # the slot was given back
    assert not manager.registerFactory(Properties(defaults_str=SPEC), FakeComponent, None)


def test_last_component_exit_shuts_the_manager_down(manager_factory):
    manager = manager_factory()
    comp = manager.createComponent("Fake")
    manager.runManager(True)
    comp.exit()
    manager.join()
    assert Manager._instance is None


def test_modules_preload_and_precreate(tmp_path, manager_factory):
    (tmp_path / "mods").mkdir()
    (tmp_path / "mods" / "helper_mod.py").write_text("VALUE = 7\n")
    (tmp_path / "mods" / "FakeMod.py").write_text(
        "import helper_mod\n"
        "import test_rtmlite_manager as t\n"
        "from rtmlite.properties import Properties\n"
        "def FakeModInit(manager):\n"
        "    spec = list(t.SPEC)\n"
        "    spec[1] = spec[3] = 'FakeMod'\n"
        "    manager.registerFactory(Properties(defaults_str=spec), t.FakeComponent, None)\n")
    (tmp_path / "mods" / "Plain.py").write_text(        # no PlainInit: OpenRTM's direct load
        "import test_rtmlite_manager as t\n"
        "plain_spec = ['implementation_id', 'Plain', 'type_name', 'Plain', 'category', 'cat', '']\n"
        "Plain = t.FakeComponent\n")
    manager = manager_factory("manager.modules.load_path: %s\nmanager.modules.preload: FakeMod.py, Plain\n"
                              "manager.components.precreate: FakeMod, Fake?instance_name=Pre, Plain\n"
                              % (tmp_path / "mods"))
    ran = []
    manager.setModuleInitProc(lambda m: ran.append(sorted(p.getProperty("type_name")
                                                           for p in m.getFactoryProfiles())))
    assert manager.activateManager()
    assert ran == [["Fake", "FakeMod", "Plain"]]          # the init proc runs after preload
    assert sorted(c.name for c in manager.getComponents()) == ["FakeMod0", "Plain0", "Pre"]
    assert manager.load("Missing.py") == RTC.RTC_ERROR
    assert manager.load("Plain.py") == RTC.BAD_PARAMETER   # an explicit load needs PlainInit


def test_unsupported_manager_method_fails_loudly(manager_factory):
    manager = manager_factory()
    with pytest.raises(AttributeError, match="does not implement OpenRTM_aist.Manager.createContext"):
        manager.createContext("PeriodicExecutionContext")


def test_logging_configuration(tmp_path, manager_factory):
    log_file = tmp_path / "rtc%p.log"
    manager_factory("logger.file_name: %s\nlogger.log_level: DEBUG\n" % log_file)
    logging.getLogger("rtmlite.test").debug("hello debug")
    real = tmp_path / ("rtc%d.log" % os.getpid())
    assert "DEBUG: rtmlite.test: hello debug" in real.read_text()
    assert logging.getLogger().level == logging.DEBUG


def test_log_level_names_map_to_logging():
    assert managerconfig.LOG_LEVELS["WARN"] == logging.WARNING
    assert managerconfig.LOG_LEVELS["PARANOID"] < managerconfig.LOG_LEVELS["VERBOSE"] < \
        managerconfig.LOG_LEVELS["TRACE"] < logging.DEBUG
    assert managerconfig.LOG_LEVELS["SILENT"] > logging.CRITICAL


# ---- runtime selection ------------------------------------------------------------

def test_runtime_selection(monkeypatch):
    import rtmlite
    from rtmlite import runtime
    assert runtime.select("embedded")[0] is rtmlite
    assert runtime.select("embedded")[1] is RTC
    with pytest.raises(ValueError, match="RH_RTM_RUNTIME"):
        runtime.select("other")
    if runtime.importlib.util.find_spec("OpenRTM_aist") is None:
        with pytest.raises(ImportError, match="RH_RTM_RUNTIME=openrtm but OpenRTM-aist-Python cannot"):
            runtime.select("openrtm")
        assert runtime.select("")[0] is rtmlite
    monkeypatch.setenv("RH_RTM_RUNTIME", "embedded")
    assert runtime.select()[0] is rtmlite


def test_public_api_fails_loudly_outside_the_subset():
    import rtmlite
    with pytest.raises(AttributeError, match="does not implement OpenRTM_aist.CdrBufferFactory"):
        _ = rtmlite.CdrBufferFactory
    data = RTC.TimedDoubleSeq(RTC.Time(0, 0), [])
    rtmlite.setTimestamp(data)
    assert data.tm.sec > 0 and 0 <= data.tm.nsec < 1_000_000_000


def test_preconnect_entries_parse_as_openrtm_reads_them():
    from rtmlite.manager import parse_component_path, parse_preconnect, split_port_spec
    first, ports, settings = parse_preconnect(
        "c0.out?port=c1.in&port1=rtcname://h:2809/x.host_cxt/c2.in&subscription_type=new"
        "&dataport.buffer.length=4&&")
    assert first == "c0.out" and ports == ["c1.in", "rtcname://h:2809/x.host_cxt/c2.in"]
    assert settings == {"dataport.subscription_type": "new", "dataport.buffer.length": "4",
                        "dataport.dataflow_type": "push", "dataport.interface_type": "corba_cdr"}
    assert parse_preconnect("c0.out")[1:] == ([], {"dataport.dataflow_type": "push",
                                                   "dataport.interface_type": "corba_cdr"})
    with pytest.raises(ValueError):
        parse_preconnect("?port=c1.in")
    assert split_port_spec("c0.out") == ("c0", "c0.out")
    assert split_port_spec("rtcname://127.0.0.1:2809/x.host_cxt/c2.in") == (
        "rtcname://127.0.0.1:2809/x.host_cxt/c2", "c2.in")
    assert split_port_spec("/127.0.0.1:2809/x.host_cxt/c2.rtc:in") == (
        "/127.0.0.1:2809/x.host_cxt/c2.rtc", "in")
    assert parse_component_path("c0") == (None, None)
    assert parse_component_path("rtcname://h:2809/x.host_cxt/c2") == ("h:2809", "x.host_cxt/c2.rtc")
    assert parse_component_path("rtcname://*/*/c2") == ("*", "*/c2.rtc")
    assert parse_component_path("/h:2809/c2.rtc") == ("h:2809", "c2.rtc")
    for bad in ("rtcloc://h:2809/c2", "rtcname://h:2809", "/h:2809/c2"):
        with pytest.raises(ManagerError):
            parse_component_path(bad)
