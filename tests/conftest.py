"""Shared scenario builders for the tests."""

import copy
import math

import pytest
from hypothesis import settings

# The same examples on every machine and every run (CI included): a failure
# is reproducible, and a pass does not depend on a local example database.
settings.register_profile("pushsense", derandomize=True, database=None)
settings.load_profile("pushsense")

BASE = {
    "finger": {"type": "disk", "radius": 0.01},
    "object": {"type": "polygon", "vertices": [[0, 0], [0.04, 0], [0.05, 0.03], [0.01, 0.05]], "mass": 0.1},
    "support_friction": 0.3,
    "contact_friction": 0.0,
    "gravity": 9.81,
    "contact": {"edge": 0, "s": 0.004, "u": math.pi / 2},
    "finger_velocity": [0.0, 0.0],
    "finger_motion": [{"duration": 0.8, "acceleration": [0.0, 0.25]}],
    "duration": 0.8,
    "sample_rate": 100,
}


def heptagon(scale=1.0):
    r = [0.03, 0.034, 0.028, 0.036, 0.03, 0.026, 0.033]
    return [
        [scale * r[k] * math.cos(2 * math.pi * k / 7 + 0.2), scale * r[k] * math.sin(2 * math.pi * k / 7 + 0.2)]
        for k in range(7)
    ]


def scenario(**changes):
    d = copy.deepcopy(BASE)
    for k, v in changes.items():
        d[k] = v
    return d


@pytest.fixture(scope="module")
def ps():
    """The library under test: a failed import fails the test, never skips it."""
    try:
        import pushsense
    except ImportError as exc:
        pytest.fail(f"pushsense is not importable: {exc}")
    return pushsense


@pytest.fixture
def base():
    return scenario()
