"""Clients of RH_HandCtrlWrapper, apart from the component itself.

- :mod:`rh_client.cli`: ``rh-gripper``, the omniORB command (open/close/stop/cond/mode/watch);
- :mod:`rh_client.rtc`: OpenRTM from the outside (naming, service ports, taps, injectors);
- :mod:`rh_client.system`: starting, wiring and stopping the demo system;
- :mod:`rh_client.demo`: ``rh-demo``, the whole system on one machine.
"""
