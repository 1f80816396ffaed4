"""RTC.xml against OpenRTP-aist's RtcProfile schemas: the element order and attributes of
the schemas' content model (rtcprofile_schema, no schema file needed), the tables it is
generated from (every parameter, every port of rh_hardware), and, opt-in, the schema files
themselves (``RH_RTCPROFILE_XSD`` = the folder holding RtcProfile_basic/_doc/_ext.xsd;
validated with lxml, else xmlschema)."""
import os
import xml.etree.ElementTree as ET

import pytest

import rh_hardware as rh
import rh_parameters as params
import rtcprofile_schema as schema

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RTC_XML = os.path.join(REPO, "RTC.xml")
NS = {"rtc": schema.RTC, "rtcDoc": schema.DOC, "rtcExt": schema.EXT}


@pytest.fixture(scope="module")
def profile():
    return ET.parse(RTC_XML).getroot()


def attr(node, name):
    prefix, _, local = name.partition(":")
    return node.get("{%s}%s" % (NS[prefix], local))


def test_it_follows_the_schemas_element_order_and_attributes(profile):
    assert schema.check(profile) == []


@pytest.mark.parametrize("change, problem", [
    (lambda root: root.insert(0, root.find("rtc:Actions", NS)), "out of the schema's order"),
    (lambda root: root.find("rtc:DataPorts", NS).attrib.pop("{%s}position" % schema.EXT),
     "required attribute rtcExt:position missing"),
    (lambda root: root.find("rtc:Language", NS).set("{%s}path" % schema.RTC, "x"),
     "attribute rtc:path is not in the schema"),
    (lambda root: root.find("rtc:BasicInfo", NS).set("{%s}updateDate" % schema.RTC, "today"),
     "rtc:updateDate='today' is not a valid value"),
    (lambda root: root.find("rtc:ConfigurationSet/rtc:Configuration", NS).append(
        ET.Element("{%s}Constraint" % schema.RTC)), "out of the schema's order"),
])
def test_the_check_finds_what_a_validating_reader_rejects(change, problem):
    root = ET.parse(RTC_XML).getroot()
    change(root)
    assert any(problem in p for p in schema.check(root)), schema.check(root)


def test_every_parameter_with_its_default_unit_constraint_and_widget(profile):
    configs = profile.findall("rtc:ConfigurationSet/rtc:Configuration", NS)
    assert [attr(c, "rtc:name") for c in configs] == list(params.PARAMETER_NAMES)
    for config, p in zip(configs, params.PARAMETERS, strict=True):
        assert (attr(config, "rtc:type"), attr(config, "rtc:defaultValue")) == (p.type, p.default)
        assert attr(config, "rtc:unit") == ("" if p.unit == "-" else
                                            p.unit.replace("length", "length_unit"))
        assert attr(config.find("rtcDoc:Doc", NS), "rtcDoc:range") == p.check
        assert config.find("rtc:Constraint", NS) is not None
        widget = config.find("rtcExt:Properties", NS)
        assert (attr(widget, "rtcExt:name"), attr(widget, "rtcExt:value")) == \
            ("__widget__", p.widget)


def test_every_port_of_the_hardware_tables(profile):
    data = [(attr(p, "rtc:name"), attr(p, "rtc:portType"), attr(p, "rtc:type"))
            for p in profile.findall("rtc:DataPorts", NS)]
    assert data == [(p.name, "DataInPort" if p.direction == "in" else "DataOutPort",
                     p.type_name) for p in rh.DATA_PORTS]
    services = [(attr(p, "rtc:name"), [(attr(i, "rtc:instanceName"), attr(i, "rtc:type"),
                                        attr(i, "rtc:direction"), attr(i, "rtc:idlFile"))
                                       for i in p.findall("rtc:ServiceInterface", NS)])
                for p in profile.findall("rtc:ServicePorts", NS)]
    assert services == [(p.name, [(i, p.type_name, "Provided", "idl/" + p.idl_file)
                                  for i in p.instances]) for p in rh.SERVICE_PORTS]
    for port in rh.SERVICE_PORTS:
        assert os.path.isfile(os.path.join(REPO, "idl", port.idl_file))


def test_the_execution_context_is_the_committed_rtc_confs(profile):
    basic = profile.find("rtc:BasicInfo", NS)
    assert float(attr(basic, "rtc:executionRate")) == params.EC_RATE_HZ
    assert attr(basic, "rtc:executionType") == "PeriodicExecutionContext"


def _validator():
    try:
        from lxml import etree
    except ImportError:
        etree = None
    if etree is not None:
        def validate(folder, path):
            xsd = etree.XMLSchema(etree.parse(os.path.join(folder, "RtcProfile_ext.xsd")))
            ok = xsd.validate(etree.parse(path))
            return [] if ok else [str(e) for e in xsd.error_log]
        return validate
    try:
        import xmlschema
    except ImportError:
        return None

    def validate(folder, path):
        xsd = xmlschema.XMLSchema(os.path.join(folder, "RtcProfile_ext.xsd"))
        return [str(e) for e in xsd.iter_errors(path)]
    return validate


def test_it_validates_against_openrtp_aists_schema_files():
    folder = os.environ.get("RH_RTCPROFILE_XSD")
    if not folder:
        pytest.skip("opt-in: set RH_RTCPROFILE_XSD to the folder of OpenRTP-aist's "
                    "RtcProfile_basic.xsd, RtcProfile_doc.xsd and RtcProfile_ext.xsd")
    validate = _validator()
    if validate is None:
        pytest.skip("validating against the XSD needs lxml or xmlschema "
                    "(pip install lxml); neither is installed")
    for name in ("RtcProfile_basic.xsd", "RtcProfile_doc.xsd", "RtcProfile_ext.xsd"):
        assert os.path.isfile(os.path.join(folder, name)), "RH_RTCPROFILE_XSD lacks " + name
    assert validate(folder, RTC_XML) == []
