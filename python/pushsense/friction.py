"""Support-friction integrals (seed paper, eqs 16-18)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import _core
from .errors import field_error


def _object_dict(obj: Any) -> Mapping[str, Any]:
    if isinstance(obj, Mapping):
        return obj
    raise field_error("object", f"must be a scenario's object dict, got {type(obj).__name__}")


def friction_integrals(obj: Mapping[str, Any], v: Sequence[float], omega: float) -> tuple[np.ndarray, float]:
    """The integrals `I1 = ∫ v̂_p dA` (2-vector) and `I2 = ∫ p × v̂_p dA`.

    `obj` is a scenario's `object` dict; `v` and `omega` are the centroid
    velocity and angular velocity in the object's centroid frame, `p` is
    measured from the centroid, `v_p = v + omega × p`. Friction on the object
    is then `-mu (m/A) g R I1` and its torque `-mu (m/A) g I2`. Polygons use a
    closed form (a quadrature far from the rotation centre, where the closed
    form cancels); ellipses a one-dimensional quadrature of eq 18.
    """
    return _core.friction_integrals(_object_dict(obj), v, omega)


def object_properties(obj: Mapping[str, Any]) -> dict:
    """Area, centroid (input frame), radius of gyration `rho`, mass, whether
    convex, and the outline in the centroid frame."""
    return _core.object_properties(_object_dict(obj))
