"""Opt-in: RTSystemEditor's calls against RH_HandCtrlWrapper on the real OpenRTM-aist-Python
(openrtm_mixed's system, as in test_openrtm_component: the wrapper on OpenRTM, the
stand-ins on rtmlite), to document where OpenRTM differs from rtmlite for an RTSE user.

The difference measured: OpenRTM's ``get_active_configuration_set`` raises NotAvailable
between RTSE's ``set_configuration_set_values`` and ``activate_configuration_set`` (an RTSE
poll landing there drops the component from the diagram); rtmlite answers the active set
(tests/test_rtse.py runs the same Apply with the poll on rtmlite). Everything else RTSE's
poll reads answers on both; both answer false to RTSE's empty probe profile and true to its
observer registration. Skipped unless an interpreter with OpenRTM_aist is available
(openrtm_mixed.problem())."""
import pytest
from omniORB import CORBA
from rtctree.rtc import SDOPackage

import rtsupport
from corba_peer import nv_dict
from openrtm_mixed import problem, start_mixed, stop_mixed
from rh_client.naming import Naming
from rtse_client import Poll, apply, make_observer, rtse_observer_profile
from system_probes import WRAPPER

pytestmark = [
    pytest.mark.openrtm,
    pytest.mark.skipif(problem() is not None, reason="opt-in test of RTSE's calls on real "
                       "OpenRTM-aist-Python: %s" % problem()),
]


@pytest.fixture
def wrapper(orb, naming_service, tmp_path, processes):
    system = start_mixed(naming_service, tmp_path, processes)
    try:
        yield Naming(orb, system.naming).find_component(WRAPPER)[1]
    finally:
        stop_mixed(system)


def test_openrtm_raises_not_available_in_the_apply_window(orb, wrapper, observer_stubs):
    _, skeletons = observer_stubs
    observer = make_observer(skeletons)
    orb.resolve_initial_references("RootPOA").activate_object(observer)
    assert wrapper.get_configuration().add_service_profile(SDOPackage.ServiceProfile("", "", [], None)) is False
    # OpenRTM accepts RTSE's registration too (its events are not checked here: in this
    # setup none arrived within 8 s, which is left open)
    assert wrapper.get_configuration().add_service_profile(rtse_observer_profile(observer._this())) is True
    poll = Poll({WRAPPER: wrapper})
    poll.poll_one(WRAPPER, wrapper)                 # every call of the poll answers ...
    conf = wrapper.get_configuration()
    current = {s.id: nv_dict(s.configuration_data) for s in conf.get_configuration_sets()}
    edited = dict(current["default"], grip_vel="0.02")
    cs = SDOPackage.ConfigurationSet("default", "", [SDOPackage.NameValue(k, CORBA.Any(CORBA.TC_string, v))
                                                     for k, v in edited.items()])
    assert conf.set_configuration_set_values(cs) is True
    with pytest.raises(SDOPackage.NotAvailable):    # ... except here: RTSE would drop it
        conf.get_active_configuration_set()
    assert conf.activate_configuration_set("default") is True
    assert conf.get_active_configuration_set().id == "default"
    apply(conf, dict(current, default=edited), "default")     # RTSE's whole Apply still works
    rtsupport.wait_until(lambda: nv_dict(conf.get_active_configuration_set().configuration_data)
                         ["grip_vel"] == "0.02", 5.0, what="the applied value")
    poll.poll_one(WRAPPER, wrapper)
