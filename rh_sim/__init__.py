"""Stand-ins for running RH_HandCtrlWrapper without the robot, as components of their own.

- :mod:`rh_sim.RHUnitSim`: the RH manipulation unit, simulated (JointGripVel in, ThPos
  out), built on :class:`rh_unit.SimulatedUnit` (or
  another backend of :func:`rh_unit.open_backend`).
- :mod:`rh_sim.RMRCStandIn`: a joint-velocity source in place of RMRC (Th in, JointVel
  out): zeros, constant velocities or a gentle sine.

Both are ordinary OpenRTM components (``<Name>Init(manager)`` for rtcd, ``main()`` for
``python -m rh_sim.<Name> -f rtc.conf``). They import nothing of the wrapper component.
"""

PROFILE_KEYS = ("version", "1.0.0", "vendor", "rh-handctrlwrapper", "category", "Simulator",
                "activity_type", "PERIODIC", "kind", "DataFlowComponent", "max_instance", "1",
                "language", "Python", "lang_type", "SCRIPT")


def component_spec(type_name, description, params):
    """An OpenRTM spec list from a type name and a ``((name, default), ...)`` table."""
    spec = ["implementation_id", type_name, "type_name", type_name, "description", description]
    spec += list(PROFILE_KEYS)
    for name, default in params:
        spec += ["conf.default." + name, default]
    return spec + [""]


def bind_parameters(component, params):
    """Bind each parameter of the table as a string; returns {name: holder list}."""
    holders = {}
    for name, default in params:
        holders[name] = [default]
        component.bindParameter(name, holders[name], default)
    return holders


def per_joint(text, jointnum, name):
    """``"0.1"`` (every joint) or ``"a1,...,an"`` -> n floats; ValueError naming ``name``."""
    try:
        values = [float(part) for part in str(text).split(",")]
    except ValueError:
        raise ValueError("%s=%r: want one number or %d comma-separated numbers"
                         % (name, text, jointnum)) from None
    if len(values) == 1:
        values *= jointnum
    if len(values) != jointnum:
        raise ValueError("%s=%r: want one value or %d, got %d" % (name, text, jointnum,
                                                                 len(values)))
    return values
