#!/usr/bin/env python3
"""Regenerate RTC.xml, the component's profile in the RtcProfile format RTCBuilder writes
(OpenRTP-aist's RtcProfile_basic/_doc/_ext schemas, ``rtc:version`` 0.3), from the tables
the component is built from: the data and service ports of :mod:`rh_hardware`
(``DATA_PORTS``, ``SERVICE_PORTS``), every parameter of ``rh_parameters.PARAMETERS``
(default, unit, constraint, widget), the component's profile and the callbacks its class
implements (``RH_HandCtrlWrapper``), and the execution context of the committed rtc.conf.
``--check`` only reports a difference (exit 1).

    python docs/gen_rtcxml.py [--check]

``rtc:updateDate`` is kept from the committed file while nothing else changes, so the
output is the same on every run; any other change stamps the time of the run.
"""
from __future__ import annotations

import datetime
import os
import re
import sys
import xml.etree.ElementTree as ET

import generated

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.path.join(REPO, "RTC.xml")

NS = {"rtc": "http://www.openrtp.org/namespaces/rtc",
      "rtcExt": "http://www.openrtp.org/namespaces/rtc_ext",
      "rtcDoc": "http://www.openrtp.org/namespaces/rtc_doc",
      "xsi": "http://www.w3.org/2001/XMLSchema-instance"}
SCHEMA_VERSION = "0.3"          # what RTCBuilder of OpenRTM 2.x writes
CREATION_DATE = "2026-12-21T00:00:00+00:00"
LICENSE = "MIT"
CREATOR = "RH_HandCtrlWrapper developers"
REFERENCE = "docs/spec.md (the component's specification); README.md"
ACTIONS = ("OnInitialize", "OnFinalize", "OnStartup", "OnShutdown", "OnActivated",
           "OnDeactivated", "OnAborting", "OnError", "OnReset", "OnExecute", "OnStateUpdate",
           "OnRateChanged", "OnAction", "OnModeChanged")
"""RtcProfile's callbacks, in the schema's order; the component's method is ``on`` + the
rest of the name (``onInitialize``)."""

for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def q(name: str) -> str:
    """``rtc:name`` -> ElementTree's ``{uri}name``."""
    prefix, _, local = name.partition(":")
    return "{%s}%s" % (NS[prefix], local)


def element(parent, tag, attributes=(), text=None):
    """A child of ``parent`` (None: a root) with ``attributes`` ((name, value) in order)."""
    node = ET.Element(q(tag)) if parent is None else ET.SubElement(parent, q(tag))
    for name, value in attributes:
        node.set(q(name), str(value))
    if text is not None:
        node.text = text
    return node


# --- constraints: RTSystemEditor's __constraints__ syntax -> rtc:Constraint --------------

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(r"^(?:(?P<low>%s)(?P<lop><=|<))?x(?:(?P<hop><=|<)(?P<high>%s))?$"
                    % (_NUMBER, _NUMBER))
_LOWER = {"<": "propertyIsGreaterThan", "<=": "propertyIsGreaterThanOrEqualTo"}
_UPPER = {"<": "propertyIsLessThan", "<=": "propertyIsLessThanOrEqualTo"}


def _unit_constraint(parent, comparison, literal, match_case="false"):
    unit = element(element(parent, "rtc:Constraint"), "rtc:ConstraintUnitType")
    element(element(unit, "rtc:" + comparison, [("rtc:matchCase", match_case)]),
            "rtc:Literal", text=literal)


def constraint(parent, check: str) -> None:
    """rtc:Constraint for ``check`` as RTCBuilder writes it: ``(a,b)`` -> Or of EqualTo,
    ``a<=x<=b`` -> Between, ``a<x`` -> GreaterThan, a mixed range -> And of the two. The
    component's names are case-sensitive ("Mm" is not "mm"): matchCase is true for them."""
    check = check.replace(" ", "")
    if check.startswith("(") and check.endswith(")"):
        values = [v for v in check[1:-1].split(",") if v]
        if len(values) == 1:
            _unit_constraint(parent, "propertyIsEqualTo", values[0], "true")
            return
        either = element(element(element(parent, "rtc:Constraint"), "rtc:ConstraintUnitType"),
                         "rtc:Or")
        for value in values:
            _unit_constraint(either, "propertyIsEqualTo", value, "true")
        return
    match = _RANGE.match(check)
    if not match or not (match["low"] or match["high"]):
        raise ValueError("constraint %r is not one RTC.xml can express" % check)
    if match["low"] and match["high"] and match["lop"] == match["hop"] == "<=":
        unit = element(element(parent, "rtc:Constraint"), "rtc:ConstraintUnitType")
        between = element(unit, "rtc:propertyIsBetween")
        element(between, "rtc:LowerBoundary", text=match["low"])
        element(between, "rtc:UpperBoundary", text=match["high"])
        return
    bounds = ([(_LOWER[match["lop"]], match["low"])] if match["low"] else []) + \
             ([(_UPPER[match["hop"]], match["high"])] if match["high"] else [])
    if len(bounds) == 1:
        _unit_constraint(parent, *bounds[0])
        return
    both = element(element(element(parent, "rtc:Constraint"), "rtc:ConstraintUnitType"),
                   "rtc:And")
    for comparison, literal in bounds:
        _unit_constraint(both, comparison, literal)


# --- the sources -------------------------------------------------------------------------

def _sources():
    sys.path.insert(0, REPO)
    import RH_HandCtrlWrapper as component
    import rh_hardware
    import rh_parameters
    from rh_lab import rtcconf
    from rtmlite.runtime import OpenRTM_aist
    return (component, rh_hardware, rh_parameters, OpenRTM_aist.DataFlowComponentBase,
            rtcconf.read(os.path.join(REPO, "rtc.conf")))


def implemented_actions(cls, base) -> dict[str, bool]:
    """{action: whether ``cls`` overrides its callback of ``base``}."""
    result = {}
    for action in ACTIONS:
        method = "on" + action[2:]
        result[action] = getattr(cls, method, None) is not getattr(base, method, None)
    return result


def _unit(unit: str) -> str:
    """A parameter's unit as RTC.xml gives it: lengths in ``length_unit``, none empty."""
    return "" if unit == "-" else unit.replace("length", "length_unit")


# --- the profile -------------------------------------------------------------------------

def profile_tree(update_date: str) -> ET.Element:
    component, rh, params, base, conf = _sources()
    spec = component.rh_handctrlwrapper_spec
    info = dict(zip(spec[0::2], spec[1::2], strict=False))   # the list ends in ""
    name, vendor, category, version = (info["type_name"], info["vendor"], info["category"],
                                       info["version"])
    root = element(None, "rtc:RtcProfile", [
        ("rtc:id", "RTC:%s:%s:%s:%s" % (vendor, category, name, version)),
        ("rtc:version", SCHEMA_VERSION)])

    basic = element(root, "rtc:BasicInfo", [
        ("xsi:type", "rtcExt:basic_info_ext"),
        ("rtc:name", name), ("rtc:componentType", "STATIC"),
        ("rtc:activityType", info["activity_type"]), ("rtc:componentKind", info["kind"]),
        ("rtc:category", category), ("rtc:description", info["description"]),
        ("rtc:executionRate", "%.1f" % float(conf["exec_cxt.periodic.rate"])),
        ("rtc:executionType", conf["exec_cxt.periodic.type"]),
        ("rtc:maxInstances", info["max_instance"]), ("rtc:vendor", vendor),
        ("rtc:version", version), ("rtc:creationDate", CREATION_DATE),
        ("rtc:updateDate", update_date)])
    element(basic, "rtcDoc:Doc", [
        ("rtcDoc:description",
         "Controls the open/close velocity of the gripper of the NEDO Reference Hardware "
         "(RH) arm, used together with an RMRC component: JointGripVel = RMRC's joint "
         "velocities followed by the gripper velocity its state machine commands; Th = the "
         "measured joint angles. com_tool_ctrl opens, closes and stops the gripper."),
        ("rtcDoc:inout", "in: JointVel (from RMRC), ThPos (from the RH unit); out: Th (to "
                         "RMRC), JointGripVel (to the RH unit), GripperStatus"),
        ("rtcDoc:algorithm", "each cycle: the newest valid ThPos and JointVel in, the "
                             "gripper state machine (gripper_logic.py) stepped, the outputs "
                             "written; stale or invalid input is never passed on"),
        ("rtcDoc:creator", CREATOR), ("rtcDoc:license", LICENSE),
        ("rtcDoc:reference", REFERENCE)])

    actions = element(root, "rtc:Actions")
    for action, implemented in implemented_actions(component.RH_HandCtrlWrapper,
                                                   base).items():
        element(actions, "rtc:" + action, [("xsi:type", "rtcDoc:action_status_doc"),
                                           ("rtc:implemented", str(implemented).lower())])

    configuration = element(root, "rtc:ConfigurationSet")
    for p in params.PARAMETERS:
        unit = _unit(p.unit)
        node = element(configuration, "rtc:Configuration", [
            ("xsi:type", "rtcExt:configuration_ext"), ("rtc:name", p.name),
            ("rtc:type", p.type), ("rtc:defaultValue", p.default), ("rtc:unit", unit),
            ("rtcExt:variableName", p.name)])
        constraint(node, p.check)
        element(node, "rtcDoc:Doc", [
            ("rtcDoc:dataname", p.name), ("rtcDoc:defaultValue", p.default),
            ("rtcDoc:description", "%s; applies: %s" % (p.doc, p.applies)),
            ("rtcDoc:unit", unit), ("rtcDoc:range", p.check),
            ("rtcDoc:constraint", p.check if p.limits == "-" else
             "%s; %s" % (p.check, p.limits))])
        element(node, "rtcExt:Properties", [("rtcExt:name", "__widget__"),
                                            ("rtcExt:value", p.widget)])

    for port in rh.DATA_PORTS:
        inport = port.direction == "in"
        node = element(root, "rtc:DataPorts", [
            ("xsi:type", "rtcExt:dataport_ext"),
            ("rtc:portType", "DataInPort" if inport else "DataOutPort"),
            ("rtc:name", port.name), ("rtc:type", port.type_name),
            ("rtcExt:position", "LEFT" if inport else "RIGHT")])
        offered = "" if port.offered_by is None else \
            " (offered when interfaces includes %s)" % port.offered_by
        element(node, "rtcDoc:Doc", [
            ("rtcDoc:description", port.description + offered),
            ("rtcDoc:type", port.type_name),
            ("rtcDoc:number", "" if port.length == "-" else
             port.length + (" (n = jointnum)" if "n" in port.length else ""))])

    for port in rh.SERVICE_PORTS:
        node = element(root, "rtc:ServicePorts", [
            ("xsi:type", "rtcExt:serviceport_ext"), ("rtc:name", port.name),
            ("rtcExt:position", "RIGHT")])
        for instance in port.instances:
            element(node, "rtc:ServiceInterface", [
                ("xsi:type", "rtcExt:serviceinterface_ext"), ("rtc:name", instance),
                ("rtc:direction", "Provided"), ("rtc:instanceName", instance),
                ("rtc:idlFile", "idl/" + port.idl_file), ("rtc:type", port.type_name)])
        element(node, "rtcDoc:Doc", [("rtcDoc:description", "provider %s%s" % (
            port.type_name, "" if port.offered_by is None else
            " (offered when interfaces includes %s)" % port.offered_by))])

    element(root, "rtc:Language", [("xsi:type", "rtcExt:language_ext"),
                                   ("rtc:kind", info["language"])])
    return root


def render(update_date: str) -> str:
    root = profile_tree(update_date)
    ET.indent(root, space="    ")
    return ('<?xml version="1.0" encoding="UTF-8" standalone="yes"?>\n'
            + ET.tostring(root, encoding="unicode") + "\n")


_UPDATE = re.compile(r'rtc:updateDate="([^"]*)"')


def rtc_xml(committed: str | None = None) -> str:
    """RTC.xml's text: with the committed file's updateDate when nothing else differs."""
    if committed:
        match = _UPDATE.search(committed)
        if match and render(match[1]) == committed:
            return committed
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    return render(now.isoformat())


def main(argv=None):
    return generated.main(lambda: {TARGET: rtc_xml(generated.committed(TARGET))}, argv)


if __name__ == "__main__":
    sys.exit(main())
