"""RTC.xml against what it describes: the committed file is what docs/gen_rtcxml.py writes
from the tables, and its ports, interfaces, parameters, profile and execution rate are those
of the running component (rtmlite-rtcd with the committed rtc.conf), read as a tool reads
them: get_ports, get_configuration, get_component_profile."""
import importlib.util
import os
import sys
import xml.etree.ElementTree as ET

import pytest

import rtsupport

RTC_XML = os.path.join(rtsupport.REPO, "RTC.xml")
NS = {"rtc": "http://www.openrtp.org/namespaces/rtc",
      "rtcExt": "http://www.openrtp.org/namespaces/rtc_ext"}
INSTANCE = "RH_HandCtrlWrapper0"


def attr(node, name):
    prefix, _, local = name.partition(":")
    return node.get("{%s}%s" % (NS[prefix], local))


def test_the_committed_rtc_xml_is_the_generated_one():
    docs = os.path.join(rtsupport.REPO, "docs")
    if docs not in sys.path:
        sys.path.insert(0, docs)
    generator = importlib.import_module("gen_rtcxml")
    with open(RTC_XML, encoding="utf-8") as f:
        committed = f.read()
    assert generator.rtc_xml(committed) == committed, "run: python docs/gen_rtcxml.py"


@pytest.fixture
def running(fresh_naming_service, processes, orb):
    """The component as rtc.conf starts it (rtmlite-rtcd, in the checkout), its RTObject."""
    from rtctree.rtc import RTC

    from rh_client.naming import Naming
    naming = fresh_naming_service.address
    proc = processes.start([os.path.join(rtsupport.BIN, "rtmlite-rtcd"), "-f", "rtc.conf",
                            "-o", "corba.nameservers:" + naming, "-o", "naming.formats:%n.rtc"],
                           name="rtcd")
    names = Naming(orb, naming)
    obj = rtsupport.wait_until(lambda: names.resolve(INSTANCE + ".rtc") or not proc.alive(),
                               30, interval=0.1, what="the component registered")
    assert proc.alive(), proc.output()
    return obj._narrow(RTC.RTObject)


def _repository_id_to_idl(type_id):
    """``IDL:RTC/TimedDoubleSeq:1.0`` -> ``RTC::TimedDoubleSeq`` (RTC.xml's spelling)."""
    return type_id.split(":")[1].replace("/", "::") if type_id.startswith("IDL:") else type_id


def test_its_ports_interfaces_and_parameters_are_the_running_components(running):
    from rtctree.rtc import RTC
    profile = ET.parse(RTC_XML).getroot()
    ports = {}
    for port in running.get_ports():
        prof = port.get_port_profile()
        props = {nv.name: nv.value.value() for nv in prof.properties}
        kind = props["port.port_type"]
        data_type = _repository_id_to_idl(props.get("dataport.data_type", ""))
        interfaces = sorted((i.instance_name, i.type_name, "Provided" if i.polarity ==
                             RTC.PROVIDED else "Required") for i in prof.interfaces)
        ports[prof.name.split(".", 1)[1]] = (kind, data_type, interfaces)
    described = {}
    for node in profile.findall("rtc:DataPorts", NS):
        described[attr(node, "rtc:name")] = (attr(node, "rtc:portType"), attr(node, "rtc:type"),
                                             [])
    for node in profile.findall("rtc:ServicePorts", NS):
        described[attr(node, "rtc:name")] = ("CorbaPort", "", sorted(
            (attr(i, "rtc:instanceName"), attr(i, "rtc:type"), attr(i, "rtc:direction"))
            for i in node.findall("rtc:ServiceInterface", NS)))
    assert ports == described

    active = running.get_configuration().get_active_configuration_set()
    values = {nv.name: nv.value.value() for nv in active.configuration_data}
    assert values == {attr(c, "rtc:name"): attr(c, "rtc:defaultValue") for c in
                      profile.findall("rtc:ConfigurationSet/rtc:Configuration", NS)}

    component = running.get_component_profile()
    basic = profile.find("rtc:BasicInfo", NS)
    assert (component.type_name, component.vendor, component.category, component.version,
            component.description) == tuple(attr(basic, "rtc:" + key) for key in (
                "name", "vendor", "category", "version", "description"))
    assert running.get_owned_contexts()[0].get_rate() == \
        float(attr(basic, "rtc:executionRate"))
