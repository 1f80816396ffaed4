"""Hypothesis profiles. The full run tries as many examples as each property test asks
for; the fast tier (``make test-fast`` passes ``--hypothesis-profile=fast``) a few of
each, so that it stays a matter of seconds. Registered on import, by tests/conftest.py,
before Hypothesis's pytest plugin loads the profile named on the command line."""
from hypothesis import settings

settings.register_profile("fast", max_examples=20)


def examples(full: int) -> int:
    """What a test that asks for ``full`` examples tries: ``full``, or the loaded profile's
    number when that profile asks for fewer than Hypothesis's default (the fast tier)."""
    loaded = settings().max_examples
    return full if loaded >= settings.get_profile("default").max_examples else loaded
