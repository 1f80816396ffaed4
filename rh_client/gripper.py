"""A client of one RH_HandCtrlWrapper: its com_tool_ctrl, its JARA MCI and GripperStatus.

The references are obtained the standard OpenRTM way, by connecting to the service ports
and taking the IORs they publish, so this works against the original C++ component too.
Failures are raised as :mod:`rh_client.errors` (not found, not active, communication);
the commands decide what each means for their exit status.
"""
from __future__ import annotations

from omniORB import CORBA

from rh_client import portio
from rh_client.errors import (
    CommunicationError,
    ConnectError,
    NotActiveError,
    NotFoundError,
    RTCError,
    describe,
    is_not_active,
)
from rh_client.naming import Naming, split_rtshell_path
from rh_client.ports import connect_service, find_port, nv_dict
from rh_hardware import (
    MCI_INSTANCE,
    MCI_PORT,
    MCI_TYPE,
    SERVICE_INSTANCE,
    SERVICE_PORT,
    SERVICE_TYPE,
    STATUS_PORT,
)
from rh_idl import JARA_ARM, _GlobalIDL


def call_failure(err, what):
    """The CORBA exception of a call on a provider, as the client error it means."""
    if is_not_active(err):
        return NotActiveError("%s: the component is not active (its com_tool_ctrl exists only "
                              "while it is ACTIVE; activate it, e.g. with rtact)" % what)
    return CommunicationError("%s: %s" % (what, describe(err)))


class Gripper:
    """A connection to one component's com_tool_ctrl (and, if it has one, GripperStatus)."""

    def __init__(self, orb, naming, component, port=SERVICE_PORT, instance=SERVICE_INSTANCE):
        self.orb = orb
        address, path = split_rtshell_path(component, naming)
        self.path, self.rtc = Naming(orb, address).find_component(path)
        self.address = address
        service_port = find_port(self.rtc, port)
        try:
            self.connection, obj = connect_service(orb, service_port, SERVICE_TYPE,
                                                   instance, name="rh_gripper")
        except NotActiveError:
            raise
        except ConnectError as err:
            raise NotFoundError("%s: %s" % (port, err)) from None
        self.service = obj._narrow(_GlobalIDL.com_tool_ctrl) if obj is not None else None
        if self.service is None:
            self.connection.close()
            raise NotFoundError("%s publishes no com_tool_ctrl" % port)
        self._mci_connection = None

    def mci(self):
        """The component's JARA MCI (Middle) provider, connected on first use."""
        if self._mci_connection is None:
            try:
                port = find_port(self.rtc, MCI_PORT)
                self._mci_connection, obj = connect_service(
                    self.orb, port, MCI_TYPE, MCI_INSTANCE, name="rh_gripper_mci")
            except NotActiveError:
                raise
            except RTCError as err:
                raise NotFoundError("%s (move needs the component's JARA MCI port): %s"
                                    % (MCI_PORT, err)) from None
            self._mci = obj._narrow(JARA_ARM.ManipulatorCommonInterface_Middle)
        return self._mci

    def call(self, operation):
        """Invoke an operation of com_tool_ctrl; its return value."""
        try:
            return getattr(self.service, operation)()
        except CORBA.Exception as err:
            raise call_failure(err, operation) from None

    def status_port(self):
        """The GripperStatus OutPort, or None (e.g. the original C++ component)."""
        try:
            return find_port(self.rtc, STATUS_PORT)
        except NotFoundError:
            return None

    def status_reader(self, port):
        """GripperStatus samples as they arrive (a portio.Reader; close it after)."""
        return portio.Reader(self.orb, [portio.PortRef(port)], name="rh_gripper_status")

    def parameter(self, name, default):
        """A parameter of the component's active configuration set, else ``default``."""
        try:
            conf = self.rtc.get_configuration()
            active = conf.get_active_configuration_set()
            return nv_dict(active.configuration_data).get(name, default).strip()
        except CORBA.Exception:
            return default

    def length_unit(self):
        return self.parameter("length_unit", "m")

    def close(self):
        if self._mci_connection is not None:
            self._mci_connection.close()
        self.connection.close()
