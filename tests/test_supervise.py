"""rh-supervise's command line; what it does to a system is shown across hosts in
tests/test_multihost.py (outages, a restarted host)."""
from rh_lab.system import LINKS, members, system_profile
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
