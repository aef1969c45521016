"""Bad input: every error pushsense raises for it is a `FieldError`, a
`ValueError` that names the offending field.

    try:
        ps.simulate(scenario)
    except ps.FieldError as e:
        e.field    # "finger.radius": the dotted path of the field
        e.reason   # "must be positive, got -0.01"
"""

from __future__ import annotations

from ._core import FieldError


def field_error(field: str, reason: str) -> FieldError:
    """A `FieldError` for `field` (raise it): `str(e)` is `"field: reason"`."""
    e = FieldError(f"{field}: {reason}")
    e.field = field
    e.reason = reason
    return e


__all__ = ["FieldError", "field_error"]
