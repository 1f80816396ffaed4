"""RH_HandCtrlWrapper's configuration policy: which values of the bound parameters become
the configuration in force, and when. Pure (no CORBA, no OpenRTM): the component hands in
the strings its bound variables hold and applies the settings that come back.

- A value that does not parse or check is refused, logged once per refused value, and the
  value in force stays.
- The activation parameters (jointnum, length_unit, speed_limit) are taken only at an
  activation; a change before it is logged once and waits. The first activation fails
  without a valid layout.
- The init parameters (interfaces) are taken only when the component is created.
- A conflict between parameters refuses the parameter it names when that one changed, else
  every changed one (an unchanged value cannot be what made the set wrong), and the rest is
  taken.
- rtmlite's validator hook asks :meth:`ConfigPolicy.judge` whether to refuse a value at
  once, among the configurations it may join.

The messages go to the component's logger, "RH_HandCtrlWrapper": they are the component's.
"""
from __future__ import annotations

import logging
from collections.abc import Callable, Mapping

import rh_hardware as rh
from rh_parameters import (
    ACTIVATION_PARAMS,
    DEFAULT_RAW,
    INIT_PARAMS,
    LENGTH_UNIT_PARAMS,
    PARAMETER_NAMES,
    Settings,
    SettingsError,
    in_unit,
    parse_settings,
    parse_value,
    refusal,
)

log = logging.getLogger("RH_HandCtrlWrapper")

Stored = Callable[[str, str], object]
"""How the hook reads the active configuration set as stored: ``(name, default)`` -> the
value (OpenRTM's and rtmlite's ``Properties.getProperty``)."""


class ConfigPolicy:
    """The configuration in force (``in_force``, ``settings``) and what waits or was refused.

    :meth:`take_init` at creation, :meth:`take` at each activation and whenever the bound
    values changed while active, :meth:`judge` from rtmlite's validator hook.
    """

    def __init__(self) -> None:
        self.in_force: dict[str, str] = dict(DEFAULT_RAW)
        """The strings of the configuration in force."""
        self.settings: Settings = parse_settings(DEFAULT_RAW)
        """The configuration in force, parsed."""
        self._refused: dict[str, str] = {}   # name -> string refused (logged once)
        self._pending: dict[str, str] = {}   # activation/init parameter -> string waiting
        self._taken_once = False

    def take_init(self, raw: Mapping[str, str]) -> Settings:
        """At creation: the init parameters of ``raw`` (a refused one keeps its default);
        the settings they make."""
        for name in INIT_PARAMS:
            try:
                parse_value(name, raw[name])
                self.in_force[name] = raw[name]
            except SettingsError as err:
                log.error("configuration refused, %s=%s stays in force: %s",
                          name, self.in_force[name], err)
        self.settings = parse_settings(self.in_force)
        return self.settings

    def take(self, raw: Mapping[str, str], activation: bool) -> Settings | None:
        """Take the bound configuration ``raw``: every value that parses and checks, with
        the value in force kept for each one that does not (logged once per refused value).

        The activation parameters are taken only when ``activation``, the init ones never;
        the new settings when the configuration in force changed, else None. Raises
        SettingsError naming the layout parameter when a first activation has no valid
        layout (nothing is taken then).
        """
        in_force = self.in_force
        candidate = dict(raw)
        for name in INIT_PARAMS:
            self._wait(name, raw[name], "%s=%s applies only when the component is created")
            candidate[name] = in_force[name]
        for name in ACTIVATION_PARAMS:
            if not activation:
                self._wait(name, raw[name], "%s=%s will apply at the next activation")
                candidate[name] = in_force[name]
            elif not self._taken_once:
                parse_value(name, raw[name])
        settings = self._settle(candidate, raw)
        for name in PARAMETER_NAMES:
            if candidate[name] == raw[name]:
                self._refused.pop(name, None)
        changed = None
        if candidate != in_force:
            if not activation:
                log.info("configuration applied: %s", ", ".join(
                    "%s=%s" % (n, candidate[n]) for n in PARAMETER_NAMES
                    if candidate[n] != in_force[n]))
            self.in_force, self.settings = candidate, settings
            changed = settings
        self._taken_once = True
        if activation:
            self._pending.clear()
        return changed

    def _wait(self, name: str, text: str, message: str) -> None:
        """``name`` = ``text`` is not taken now: say so once per new value."""
        if text != self.in_force[name] and self._pending.get(name) != text:
            log.info(message, name, text)
        self._pending[name] = text

    def _settle(self, candidate: dict[str, str], raw: Mapping[str, str]) -> Settings:
        """The settings of ``candidate``, after putting back the value in force of each
        parameter a refusal names (of every changed one when it names an unchanged one),
        until the rest checks: it always does in the end, as the set in force is valid."""
        in_force = self.in_force
        while True:
            try:
                return parse_settings(candidate)
            except SettingsError as err:
                changed = [n for n in PARAMETER_NAMES if candidate[n] != in_force[n]]
                for name in [err.name] if err.name in changed else changed:
                    if self._refused.get(name) != raw[name]:
                        log.error("configuration refused, %s=%s stays in force: %s",
                                  name, in_force[name], err)
                    self._refused[name] = raw[name]
                    candidate[name] = in_force[name]

    def judge(self, name: str, text: str, stored: Stored, active: bool) -> str | None:
        """rtmlite's validator hook: why ``name`` = ``text`` is refused at once, or None.
        Refused when it does not parse, or when a bound or conflict names it among every
        configuration it may join (:meth:`contexts_of`), so that rtconf reports it at
        once; the rest is judged where it applies (:meth:`take`). Only reads: the hook
        may run on an ORB thread."""
        if name not in PARAMETER_NAMES:
            return None
        reasons = [refusal(name, text, c) for c in self.contexts_of(name, stored, active)]
        return reasons[0] if all(reasons) else None

    def contexts_of(self, name: str, stored: Stored, active: bool) -> list[dict[str, str]]:
        """The configurations a new value of ``name`` may join: the active set as
        ``stored`` (what applies next; a stored value that does not parse counts as the
        one in force). While ``active``, with the activation parameters in force, under
        which a live value applies at once. While inactive, a length or speed is judged in
        every length unit, since the same set may change the unit: it is refused at once
        only when it is wrong in all of them, the rest where it applies (at activation)."""
        in_force = self.in_force
        context = {}
        for other in PARAMETER_NAMES:
            text = str(stored(other, in_force[other]))
            try:
                parse_value(other, text)
            except SettingsError:
                text = in_force[other]
            context[other] = text
        if active and name not in ACTIVATION_PARAMS:
            context.update((other, in_force[other]) for other in ACTIVATION_PARAMS)
            return [context]
        if name not in LENGTH_UNIT_PARAMS:
            return [context]
        return [in_unit(context, unit) for unit in rh.LengthUnit]
