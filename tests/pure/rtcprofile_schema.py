"""The content model of OpenRTP-aist's RtcProfile schemas (``RtcProfile_basic.xsd``,
``RtcProfile_doc.xsd``, ``RtcProfile_ext.xsd``), written down as data, and a check of an
RTC.xml against it: element order and counts, required and allowed attributes (all
namespace-qualified), enumerations, booleans and dates, ``xsi:type`` derivation. It needs no
schema file and no XML library beyond ElementTree; the opt-in test validates against the
schema files themselves.
"""
import re
import xml.etree.ElementTree as ET

RTC = "http://www.openrtp.org/namespaces/rtc"
DOC = "http://www.openrtp.org/namespaces/rtc_doc"
EXT = "http://www.openrtp.org/namespaces/rtc_ext"
XSI = "http://www.w3.org/2001/XMLSchema-instance"
PREFIXES = {"rtc": RTC, "rtcDoc": DOC, "rtcExt": EXT, "xsi": XSI}
UNBOUNDED = float("inf")
STRING = "string"   # a text-only element


def _q(name):
    prefix, _, local = name.partition(":")
    return "{%s}%s" % (PREFIXES[prefix], local)


class Type:
    """A complex type: ``base`` (extended), its own sequence (or choice) of (element, type,
    min, max), required and optional attributes, attribute value checks."""

    def __init__(self, base=None, sequence=(), choice=(), required=(), optional=(),
                 values=None):
        self.base = base
        self.sequence = [(_q(name), kind, low, high) for name, kind, low, high in sequence]
        self.choice = [(_q(name), kind) for name, kind in choice]
        self.required = {_q(name) for name in required}
        self.optional = {_q(name) for name in optional}
        self.values = {_q(name): check for name, check in (values or {}).items()}


def _enum(*allowed):
    return lambda value: value in allowed


def _boolean(value):
    return value in ("true", "false", "1", "0")


_DATETIME = re.compile(r"^-?\d{4,}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?(Z|[+-]\d\d:\d\d)?$")


def _double(value):
    try:
        float(value)
    except ValueError:
        return False
    return True


POSITION = _enum("LEFT", "RIGHT", "TOP", "BOTTOM")
_COMPARISONS = ("propertyIsEqualTo", "propertyIsNotEqualTo", "propertyIsLessThan",
                "propertyIsGreaterThan", "propertyIsLessThanOrEqualTo",
                "propertyIsGreaterThanOrEqualTo")
_ACTIONS = ("OnInitialize", "OnFinalize", "OnStartup", "OnShutdown", "OnActivated",
            "OnDeactivated", "OnAborting", "OnError", "OnReset", "OnExecute", "OnStateUpdate",
            "OnRateChanged", "OnAction", "OnModeChanged")

TYPES = {
    # RtcProfile_basic.xsd (namespace rtc)
    "rtc:rtc_profile": Type(sequence=[
        ("rtc:BasicInfo", "rtc:basic_info", 1, 1), ("rtc:Actions", "rtc:actions", 1, 1),
        ("rtc:ConfigurationSet", "rtc:configuration_set", 0, 1),
        ("rtc:DataPorts", "rtc:dataport", 0, UNBOUNDED),
        ("rtc:ServicePorts", "rtc:serviceport", 0, UNBOUNDED),
        ("rtc:Language", "rtc:language", 0, 1)], required=["rtc:id", "rtc:version"]),
    "rtc:basic_info": Type(
        required=["rtc:name", "rtc:componentType", "rtc:activityType", "rtc:componentKind",
                  "rtc:category", "rtc:executionType", "rtc:vendor", "rtc:version",
                  "rtc:creationDate", "rtc:updateDate"],
        optional=["rtc:rtcType", "rtc:description", "rtc:executionRate", "rtc:maxInstances",
                  "rtc:abstract", "rtc:hardwareProfile"],
        values={"rtc:componentType": _enum("STATIC", "UNIQUE", "COMMUTATIVE"),
                "rtc:activityType": _enum("PERIODIC", "SPORADIC", "EVENTDRIVEN"),
                "rtc:executionRate": _double, "rtc:maxInstances": str.isdigit,
                "rtc:creationDate": _DATETIME.match, "rtc:updateDate": _DATETIME.match}),
    "rtc:actions": Type(sequence=[("rtc:" + a, "rtc:action_status", 0, 1) for a in _ACTIONS]),
    "rtc:action_status": Type(required=["rtc:implemented"], values={"rtc:implemented": _boolean}),
    "rtc:configuration_set": Type(sequence=[
        ("rtc:Configuration", "rtc:configuration", 0, UNBOUNDED)]),
    "rtc:configuration": Type(sequence=[("rtc:Constraint", "rtc:constraint_type", 0, 1)],
                              required=["rtc:name", "rtc:type", "rtc:defaultValue"],
                              optional=["rtc:unit"]),
    "rtc:dataport": Type(
        sequence=[("rtc:Constraint", "rtc:constraint_type", 0, 1),
                  ("rtc:Event", "rtc:event", 0, UNBOUNDED)],
        required=["rtc:portType", "rtc:name", "rtc:type"],
        optional=["rtc:idlFile", "rtc:interfaceType", "rtc:dataflowType",
                  "rtc:subscriptionType", "rtc:unit"],
        values={"rtc:portType": _enum("DataInPort", "DataOutPort", "EventPort")}),
    "rtc:event": Type(required=["rtc:name", "rtc:source", "rtc:target"],
                      optional=["rtc:condition", "rtc:type"]),
    "rtc:serviceport": Type(sequence=[
        ("rtc:ServiceInterface", "rtc:serviceinterface", 0, UNBOUNDED),
        ("rtc:TransMethods", "rtc:transmission_method", 0, UNBOUNDED)], required=["rtc:name"]),
    "rtc:serviceinterface": Type(required=["rtc:name", "rtc:direction", "rtc:type"],
                                 optional=["rtc:instanceName", "rtc:idlFile"],
                                 values={"rtc:direction": _enum("Provided", "Required")}),
    "rtc:transmission_method": Type(required=["rtc:kind"]),
    "rtc:language": Type(required=["rtc:kind"]),
    "rtc:constraint_type": Type(choice=[
        ("rtc:ConstraintHashType", "rtc:constraint_list"),
        ("rtc:ConstraintListType", "rtc:constraint_list"),
        ("rtc:ConstraintUnitType", "rtc:constraint_unit_type")]),
    "rtc:constraint_list": Type(sequence=[
        ("rtc:Constraint", "rtc:constraint_type", 0, UNBOUNDED)]),
    "rtc:constraint_unit_type": Type(choice=[
        ("rtc:Not", "rtc:not"), ("rtc:And", "rtc:and_or"), ("rtc:Or", "rtc:and_or"),
        ("rtc:propertyIsNullType", "rtc:property_is_null_type"),
        ("rtc:propertyIsLike", "rtc:property_is_like"),
        ("rtc:propertyIsBetween", "rtc:property_is_between")] +
        [("rtc:" + c, "rtc:comparison") for c in _COMPARISONS], optional=["rtc:key"]),
    "rtc:not": Type(sequence=[("rtc:Constraint", "rtc:constraint_type", 1, 1)]),
    "rtc:and_or": Type(sequence=[("rtc:Constraint", "rtc:constraint_type", 2, UNBOUNDED)]),
    "rtc:property_is_null_type": Type(choice=[("rtc:propertyIsNull", STRING)]),
    "rtc:comparison": Type(sequence=[("rtc:Literal", STRING, 1, 1)],
                           required=["rtc:matchCase"], values={"rtc:matchCase": _boolean}),
    "rtc:property_is_like": Type(sequence=[("rtc:Literal", STRING, 1, 1)],
                                 required=["rtc:wildCard", "rtc:singleChar",
                                           "rtc:escapeChar"]),
    "rtc:property_is_between": Type(sequence=[("rtc:LowerBoundary", STRING, 1, 1),
                                              ("rtc:UpperBoundary", STRING, 1, 1)]),
    # RtcProfile_doc.xsd (namespace rtcDoc): each adds an optional rtcDoc:Doc
    "rtcDoc:basic_info_doc": Type("rtc:basic_info", [("rtcDoc:Doc", "rtcDoc:doc_basic", 0, 1)]),
    "rtcDoc:doc_basic": Type(optional=["rtcDoc:description", "rtcDoc:inout", "rtcDoc:algorithm",
                                       "rtcDoc:creator", "rtcDoc:license", "rtcDoc:reference"]),
    "rtcDoc:action_status_doc": Type("rtc:action_status",
                                     [("rtcDoc:Doc", "rtcDoc:doc_action", 0, 1)]),
    "rtcDoc:doc_action": Type(optional=["rtcDoc:description", "rtcDoc:preCondition",
                                        "rtcDoc:postCondition"]),
    "rtcDoc:configuration_doc": Type("rtc:configuration",
                                     [("rtcDoc:Doc", "rtcDoc:doc_configuration", 0, 1)]),
    "rtcDoc:doc_configuration": Type(optional=[
        "rtcDoc:dataname", "rtcDoc:defaultValue", "rtcDoc:description", "rtcDoc:unit",
        "rtcDoc:range", "rtcDoc:constraint"]),
    "rtcDoc:dataport_doc": Type("rtc:dataport", [("rtcDoc:Doc", "rtcDoc:doc_dataport", 0, 1)]),
    "rtcDoc:doc_dataport": Type(optional=[
        "rtcDoc:description", "rtcDoc:type", "rtcDoc:number", "rtcDoc:semantics",
        "rtcDoc:unit", "rtcDoc:occerrence", "rtcDoc:operation"]),
    "rtcDoc:event_doc": Type("rtc:event", [("rtcDoc:Doc", "rtcDoc:doc_eventport", 0, 1)]),
    "rtcDoc:doc_eventport": Type(optional=[
        "rtcDoc:description", "rtcDoc:type", "rtcDoc:number", "rtcDoc:semantics",
        "rtcDoc:unit", "rtcDoc:operation"]),
    "rtcDoc:serviceport_doc": Type("rtc:serviceport",
                                   [("rtcDoc:Doc", "rtcDoc:doc_serviceport", 0, 1)]),
    "rtcDoc:doc_serviceport": Type(optional=["rtcDoc:description", "rtcDoc:ifdescription"]),
    "rtcDoc:serviceinterface_doc": Type("rtc:serviceinterface",
                                        [("rtcDoc:Doc", "rtcDoc:doc_serviceinterface", 0, 1)]),
    "rtcDoc:doc_serviceinterface": Type(optional=[
        "rtcDoc:description", "rtcDoc:docArgument", "rtcDoc:docReturn", "rtcDoc:docException",
        "rtcDoc:docPreCondition", "rtcDoc:docPostCondition"]),
    # RtcProfile_ext.xsd (namespace rtcExt): each adds rtcExt:Properties and a few attributes
    "rtcExt:basic_info_ext": Type("rtcDoc:basic_info_doc", [
        ("rtcExt:VersionUpLogs", STRING, 0, UNBOUNDED),
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)],
        optional=["rtcExt:comment", "rtcExt:saveProject"]),
    "rtcExt:configuration_ext": Type("rtcDoc:configuration_doc", [
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)],
        optional=["rtcExt:comment", "rtcExt:variableName"]),
    "rtcExt:dataport_ext": Type("rtcDoc:dataport_doc", [
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)],
        required=["rtcExt:position"], optional=["rtcExt:comment", "rtcExt:variableName"],
        values={"rtcExt:position": POSITION}),
    "rtcExt:serviceport_ext": Type("rtcDoc:serviceport_doc", [
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)],
        required=["rtcExt:position"], optional=["rtcExt:comment"],
        values={"rtcExt:position": POSITION}),
    "rtcExt:serviceinterface_ext": Type("rtcDoc:serviceinterface_doc", [
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)],
        optional=["rtcExt:comment", "rtcExt:variableName"]),
    "rtcExt:language_ext": Type("rtc:language", [
        ("rtcExt:targets", "rtcExt:target_environment", 0, UNBOUNDED),
        ("rtcExt:Properties", "rtcExt:property", 0, UNBOUNDED)]),
    "rtcExt:target_environment": Type(sequence=[
        ("rtcExt:osVersions", STRING, 0, UNBOUNDED), ("rtcExt:cpus", STRING, 0, UNBOUNDED),
        ("rtcExt:libraries", "rtcExt:library", 0, UNBOUNDED)],
        optional=["rtcExt:langVersion", "rtcExt:os", "rtcExt:other", "rtcExt:cpuOther"]),
    "rtcExt:library": Type(required=["rtcExt:name"],
                           optional=["rtcExt:version", "rtcExt:other"]),
    "rtcExt:property": Type(required=["rtcExt:name"], optional=["rtcExt:value"]),
}


def _chain(type_name):
    """The type and its bases, base first."""
    chain = []
    while type_name:
        chain.insert(0, type_name)
        type_name = TYPES[type_name].base
    return chain


def _name(qname):
    uri, _, local = qname[1:].partition("}")
    prefix = next((p for p, u in PREFIXES.items() if u == uri), uri)
    return "%s:%s" % (prefix, local)


def check(root):
    """The problems of the RTC.xml tree ``root`` (an ElementTree element), as strings;
    empty when it follows the schemas."""
    problems = []
    if root.tag != _q("rtc:RtcProfile"):
        return ["the root is %s, not rtc:RtcProfile" % _name(root.tag)]
    _check(root, "rtc:rtc_profile", "rtc:RtcProfile", problems)
    return problems


def _check(node, declared, where, problems):
    if declared == STRING:
        if len(node) or node.attrib:
            problems.append("%s: text only, has children or attributes" % where)
        return
    actual = node.get(_q("xsi:type"), declared)
    if actual not in TYPES or declared not in _chain(actual):
        problems.append("%s: xsi:type %s is not %s or derived from it" % (where, actual, declared))
        return
    chain = [TYPES[name] for name in _chain(actual)]
    allowed = set().union(*(t.required | t.optional for t in chain))
    for name in set().union(*(t.required for t in chain)) - set(node.attrib):
        problems.append("%s: required attribute %s missing" % (where, _name(name)))
    for name, value in node.attrib.items():
        if name == _q("xsi:type"):
            continue
        if name not in allowed:
            problems.append("%s: attribute %s is not in the schema" % (where, _name(name)))
            continue
        test = next((t.values[name] for t in chain if name in t.values), None)
        if test is not None and not test(value):
            problems.append("%s: %s=%r is not a valid value" % (where, _name(name), value))
    children = list(node)
    choice = [c for t in chain for c in t.choice]
    if choice:
        kinds = dict(choice)
        if len(children) != 1 or children[0].tag not in kinds:
            problems.append("%s: wants exactly one of %s" % (
                where, ", ".join(_name(tag) for tag, _ in choice)))
        else:
            _check(children[0], kinds[children[0].tag], where + "/" + _name(children[0].tag),
                   problems)
        return
    sequence = [item for t in chain for item in t.sequence]
    index = 0
    for tag, kind, low, high in sequence:
        count = 0
        while index < len(children) and children[index].tag == tag:
            if count < high:
                _check(children[index], kind, "%s/%s[%d]" % (where, _name(tag), count + 1),
                       problems)
            count += 1
            index += 1
        if not low <= count <= high:
            problems.append("%s: %d %s, the schema wants %s to %s" % (
                where, count, _name(tag), low, "unbounded" if high == UNBOUNDED else high))
    for child in children[index:]:
        problems.append("%s: %s is out of the schema's order or not allowed here" % (
            where, _name(child.tag)))


def check_text(text):
    return check(ET.fromstring(text.encode("utf-8")))
