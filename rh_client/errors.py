"""The errors of the client helpers, and how CORBA failures read to a person."""
from __future__ import annotations

import omniORB
from omniORB import CORBA


class RTCError(Exception):
    """Base of the client helpers' errors."""


class NotFoundError(RTCError, LookupError):
    """A naming service, component or port that cannot be found."""


class NotActiveError(RTCError):
    """The component is not ACTIVE: OpenRTM providers exist only while it is."""


class ConnectError(RTCError):
    """A port refused a connection, or published nothing usable."""


def is_not_active(err):
    """Whether a CORBA exception from a provider call means "component not active"."""
    return isinstance(err, CORBA.OBJECT_NOT_EXIST)


def describe(err):
    """A short human form of a CORBA exception."""
    if isinstance(err, CORBA.SystemException):
        return "%s (%s)" % (type(err).__name__, omniORB.minorCodeToString(err) or err.minor())
    return "%s: %s" % (type(err).__name__, err)


class CommunicationError(RTCError):
    """A call that reached no answer: the peer is unreachable, hung or gone."""
