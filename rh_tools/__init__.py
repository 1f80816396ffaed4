"""The commands, one module each, like rtshell's: ``rh-handctrlwrapper`` (the component's
launcher and ``--init``, :mod:`rh_tools.rh_handctrlwrapper`), ``rh-gripper``
(:mod:`rh_tools.rh_gripper`), ``rh-port`` (:mod:`rh_tools.rh_port`), ``rh-demo``
(:mod:`rh_tools.rh_demo`) and ``rh-supervise`` (:mod:`rh_tools.rh_supervise`). Each imports
the client library (:mod:`rh_client`) and, where it starts processes, the lab harness
(:mod:`rh_lab`); none imports another command's module."""
