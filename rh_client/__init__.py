"""A small CORBA client library for OpenRTM components, as rtctree is: the client ORB
(:mod:`rh_client.orb`), naming services and rtshell paths (:mod:`rh_client.naming`),
service ports, taps and injectors (:mod:`rh_client.ports`), reading and writing data ports
(:mod:`rh_client.portio`, :mod:`rh_client.datatypes`, :mod:`rh_client.portlog`), a client
of RH_HandCtrlWrapper (:mod:`rh_client.gripper`), the codes it answers with
(:mod:`rh_client.codes`), the errors (:mod:`rh_client.errors`), the commands' exit-status
tables (:mod:`rh_client.exitcodes`), interrupts (:mod:`rh_client.interrupts`) and plots
(:mod:`rh_client.plot`). It imports nothing of the commands (:mod:`rh_tools`) or the lab
harness (:mod:`rh_lab`)."""
