"""Configurations for the pure tests of the parameters and the data path, built the way
the component builds them (rh_parameters.parse_settings on the raw strings)."""
import rh_parameters as params

MM_LENGTHS = {"max_width": "70", "grip_vel": "10", "tolerance": "0.5", "stall_distance": "0.5"}
"""The default lengths in mm (the defaults are in m)."""


def settings_for(unit="m", **overrides):
    """Settings from the defaults with ``length_unit`` = ``unit`` (and the default lengths
    in it) and ``overrides`` (any value, as its str) on top."""
    raw = dict(params.DEFAULT_RAW, length_unit=unit)
    if unit == "mm":
        raw.update(MM_LENGTHS)
    raw.update({k: str(v) for k, v in overrides.items()})
    return params.parse_settings(raw)
