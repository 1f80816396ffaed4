"""Clients of RH_HandCtrlWrapper, apart from the component itself, and the helpers the
demo, the bench and the tests share.

- :mod:`rh_client.cli`: ``rh-gripper``, the omniORB command (open/close/stop/cond/mode/watch);
- :mod:`rh_client.demo`: ``rh-demo``, the whole system on one machine;
- :mod:`rh_client.system`: starting, wiring and stopping the demo system;
- :mod:`rh_client.supervise`: ``rh-supervise``, a system from its RTSProfile, kept wired;
- OpenRTM from the outside: :mod:`rh_client.orb` (the client ORB), :mod:`rh_client.naming`
  (naming services, rtshell paths), :mod:`rh_client.ports` (service ports, taps,
  injectors), :mod:`rh_client.errors`;
- processes: :mod:`rh_client.processes` (omniNames, process groups, free ports, rtshell),
  :mod:`rh_client.rtcconf` (rtc.conf files), :mod:`rh_client.netns` (hosts in network
  namespaces, for the multi-host tests and the bench).
"""
