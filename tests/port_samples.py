"""Port data for the tests, good and bad, shared by the pure data-path tests and the
tests that send it to a component process (plain lists: no omniORB here)."""
import math

N = 6
"""The joints of the components the tests start (the default ``jointnum``)."""
GOOD_JV = [0.1] * N
GOOD_WIDTH = 0.035
BAD_SAMPLES = [  # (what, values) for a port of n values: the length of JointVel
    ("empty", lambda n: []),
    ("n-1 values", lambda n: [0.1] * (n - 1)),
    ("n+2 values", lambda n: [0.1] * (n + 2)),
    ("10 000 values", lambda n: [0.1] * 10000),
    ("NaN", lambda n: [0.1] * (n - 1) + [math.nan]),
    ("+inf", lambda n: [math.inf] + [0.1] * (n - 1)),
    ("-inf", lambda n: [0.1] * (n - 1) + [-math.inf]),
    ("huge", lambda n: [1e300] * n),
    ("beyond max double after scaling", lambda n: [1.7e308] * n),
    ("too fast to be real", lambda n: [0.1] * (n - 1) + [50.0]),
]
BAD_THPOS = [  # (what, values) of n+1 values
    (what, lambda n, f=f: f(n + 1)) for what, f in BAD_SAMPLES if what != "too fast to be real"
] + [
    ("width NaN", lambda n: [0.0] * n + [math.nan]),
    ("width 1e6 m", lambda n: [0.0] * n + [1e6]),
    ("width below the stroke", lambda n: [0.0] * n + [-50.0]),
    ("angle 1e300 rad", lambda n: [1e300] + [0.0] * (n - 1) + [GOOD_WIDTH]),
]


def thpos(width, angles=0.0, n=N):
    """A ThPos sample: ``n`` joint angles, then the width."""
    return [angles] * n + [width]
