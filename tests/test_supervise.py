"""rh-supervise's command line, its start on a system left with a stale half; what it
does to a system across hosts is shown in tests/test_multihost.py (outages, a restarted
host)."""
import os

from rtctree.rtc import RTC

import rtsupport
from rh_client.naming import Naming
from rh_client.orb import get_orb
from rh_lab import system as rhsystem
from rh_lab.system import LINKS, UNIT, WRAPPER, members, system_profile
from rh_tools import rh_supervise


def test_an_unreadable_profile_and_bad_usage_exit_2(tmp_path, capsys):
    missing = str(tmp_path / "none.xml")
    assert rh_supervise.main([missing]) == 2
    assert "cannot read %s" % missing in capsys.readouterr().err
    assert rh_supervise.main([]) == 2


def test_the_links_are_the_profile_connectors_with_their_paths_and_properties():
    profile = system_profile("198.18.0.1:2809", group=members())
    links = rh_supervise.links_of(profile)
    assert [(link.source_port, link.target_port) for link in links] == [
        ("%s.%s" % (src, sport), "%s.%s" % (dst, dport)) for src, sport, dst, dport in LINKS]
    first = links[0]
    assert first.source_path == "198.18.0.1:2809/%s.rtc" % LINKS[0][0]
    assert first.properties["dataport.subscription_type"] == "new"


def test_stale_halves_are_dropped_before_rtresurrect(naming_service, tmp_path):
    """The state a hang or a link outage leaves: the wrapper's ThPos lists the
    profile's connector, the unit's ThPos does not. rh-supervise drops that half with
    notify_disconnect on the wrapper's port before its rtresurrect (where OpenRTM would
    refuse the connection), then restores and activates the system."""
    system = rhsystem.System(workdir=str(tmp_path), naming=naming_service.address,
                             start_naming=False, rate=250.0)
    supervisor = None
    try:
        system.ensure_naming()
        system.launch()
        system.wait_registered()
        system.restore()
        naming = Naming(get_orb(), system.naming)
        ports = {}
        for instance in (WRAPPER, UNIT):
            rtc = naming.find_component(instance)[1]
            ports[instance] = {p.get_port_profile().name.split(".")[1]: p
                               for p in rtc.get_ports()}
        thpos_u, thpos_w = ports[UNIT]["ThPos"], ports[WRAPPER]["ThPos"]
        (connector,) = thpos_w.get_connector_profiles()
        assert thpos_u.notify_disconnect(connector.connector_id) == RTC.RTC_OK
        # the wrapper's half back alone, with the profile's id (the last port: no peer told)
        code, _ = thpos_w.notify_connect(RTC.ConnectorProfile(
            connector.name, connector.connector_id, [thpos_u, thpos_w],
            [p for p in connector.properties if not p.name.startswith("dataport.corba_cdr.")]))
        assert code == RTC.RTC_OK
        assert thpos_u.get_connector_profiles() == []
        supervisor = rtsupport.Process([os.path.join(rtsupport.BIN, "rh-supervise"),
                                        "--interval", "0.2", system.profile_path], name="sup")
        rtsupport.wait_until(lambda: "keeping 4 connectors" in supervisor.output()
                             or not supervisor.alive(), 60, what="the supervisor's start")
        output = supervisor.output()
        dropped = "ThPos: dropping the half left of connector %s" % connector.connector_id
        assert dropped in output, output
        assert output.index(dropped) < output.index("rtresurrect %s: done" % system.profile_path)
        rtsupport.wait_until(lambda: {c.connector_id for c in thpos_u.get_connector_profiles()}
                             & {c.connector_id for c in thpos_w.get_connector_profiles()},
                             10, what="ThPos wired by rtresurrect")
        assert len(thpos_w.get_connector_profiles()) == 1
    finally:
        if supervisor is not None:
            supervisor.stop()
        system.stop()
