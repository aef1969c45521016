"""Support friction inside the symbolic fields: the integrals `I1`, `I2` of
(18) as undefined functions, and numeric sources of their derivatives.

Symbolic side. `I1 = (I1x, I1y)` and `I2` are functions of the object's
body-frame velocity `(v_x, v_y)` and angular velocity `omega` (the arguments
of `pushsense.friction_integrals`). Each is a sympy `Function` whose class
carries the multi-index `alpha = (a, b, c)` of its partial derivative
`d^(a+b+c) / dv_x^a dv_y^b domega^c`; differentiating it gives the class of
the next multi-index, so sympy's chain rule keeps the structure exact
(`friction_function("I1x", (0, 1, 2))` is `d^3 I1x / dv_y domega^2`) and no
`Subs` objects appear.

Numeric side. A *jet source* is a callable

    jet(obj, v_body, omega, alphas) -> {alpha: (dI1 (2,), dI2)}

returning, for each multi-index in `alphas`, the derivative of `I1` (a
2-vector, m^2 per (m/s)^a (m/s)^b (rad/s)^c) and of `I2` (m^3 per the same)
at the body-frame velocity `v_body` (m/s) and `omega` (rad/s); alpha
`(0, 0, 0)` is the value itself. `FiniteDifferenceJet` (the default) builds
the derivatives from `pushsense.friction_integrals`; an exact derivative
kernel in the Rust core can replace it by passing another callable with the
same signature wherever a `friction_jet=` argument is taken.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from functools import cache
from typing import Any

import numpy as np
import sympy as sp
from sympy.calculus.finite_diff import finite_diff_weights

from ..friction import friction_integrals, object_properties

#: The three friction functions, in the order of their numeric triple.
COMPONENTS = ("I1x", "I1y", "I2")

Alpha = tuple[int, int, int]
JetValues = dict[Alpha, tuple[np.ndarray, float]]
JetSource = Callable[[Mapping[str, Any], Sequence[float], float, Iterable[Alpha]], JetValues]


class FrictionFunction(sp.Function):
    """Base of the friction functions; `component` and `alpha` are class
    attributes of each concrete subclass (see `friction_function`)."""

    nargs = 3
    component: str = ""
    alpha: Alpha = (0, 0, 0)

    def fdiff(self, argindex=1):
        a = list(self.alpha)
        a[argindex - 1] += 1
        return friction_function(self.component, tuple(a))(*self.args)


@cache
def friction_function(component: str, alpha: Alpha = (0, 0, 0)) -> type:
    """The sympy function class of `d^alpha component`, one class per
    (component, alpha), so equal derivatives are equal expressions."""
    if component not in COMPONENTS:
        raise ValueError(f"component: must be one of {COMPONENTS}, got {component!r}")
    name = component if sum(alpha) == 0 else f"{component}_{alpha[0]}{alpha[1]}{alpha[2]}"
    return type(name, (FrictionFunction,), {"component": component, "alpha": tuple(alpha)})


def friction_atoms(expr: sp.Basic) -> set:
    """The friction-function applications in `expr`."""
    return {a for a in expr.atoms(sp.Function) if isinstance(a, FrictionFunction)}


def friction_order(expr: sp.Basic) -> int | None:
    """Highest derivative order of the friction functions in `expr`; `None`
    when `expr` contains no friction at all (0 means values only)."""
    atoms = friction_atoms(expr)
    return max(sum(a.alpha) for a in atoms) if atoms else None


# -- numeric derivatives ------------------------------------------------------


@cache
def _central_weights(order: int) -> tuple[tuple[int, float], ...]:
    """(offset, weight) of the second-order central stencil of `order` on
    the integer points -p..p, p = ceil(order/2); exact rationals from sympy."""
    if order == 0:
        return ((0, 1.0),)
    p = (order + 1) // 2
    pts = list(range(-p, p + 1))
    w = finite_diff_weights(order, pts, 0)[order][-1]
    return tuple((j, float(c)) for j, c in zip(pts, w) if c != 0)


def _object_radius(obj: Mapping[str, Any]) -> float:
    out = object_properties(obj)["outline"]
    return max(math.hypot(x, y) for x, y in out)


class FiniteDifferenceJet:
    """Derivatives of `friction_integrals` by Richardson-extrapolated central
    differences.

    For `alpha = (a, b, c)` of total order `m` the stencil is the tensor
    product of one-dimensional second-order central stencils (orders a, b, c)
    with steps `h_i = delta_m * V` for `v_x`, `v_y` and `delta_m * V / R` for
    `omega`, where `V = |v| + |omega| R` is the speed scale of the object's
    points and `R` its radius about the centroid; `delta_m = eps^(1/(m+4))`
    (`eps = 1e-14`, the integrals' relative accuracy) balances the rounding
    error `eps / delta^m` against the truncation error `delta^4` left after
    one Richardson step `(4 D(h/2) - D(h)) / 3` (the central stencils' error
    is even in `h`). Measured on the test quadrilateral at random
    velocities (two step choices, eps 1e-14 and 1e-11, compared): median
    relative differences 3e-10 (m = 1), 2e-8 (m = 2), 3e-7 (m = 3), the worst
    ones 1e-6, 2e-4, 5e-2, where the differences straddle a loss of
    smoothness.

    The integrals are only once continuously differentiable where the
    instantaneous rotation centre crosses the object's boundary (and the
    core switches between its closed form and far-field rule at 4.5 object
    radii, which is smooth only to rounding): there the derivatives of order
    >= 2 do not exist (or are rounding noise divided by `h^m`) and the
    differences return a stencil average. Evaluations are cached per point (the last point only).
    """

    def __init__(self, eps: float = 1e-14):
        if not (eps > 0 and math.isfinite(eps)):
            raise ValueError(f"eps: must be finite and > 0, got {eps!r}")
        self.eps = eps
        self._key = None
        self._cache: dict[tuple[float, float, float], tuple[np.ndarray, float]] = {}
        self._radius: dict[str, float] = {}

    def _f(self, obj, z: tuple[float, float, float]) -> tuple[np.ndarray, float]:
        hit = self._cache.get(z)
        if hit is None:
            i1, i2 = friction_integrals(obj, [z[0], z[1]], z[2])
            hit = (np.asarray(i1, float), float(i2))
            self._cache[z] = hit
        return hit

    def _diff(self, obj, z0, steps, alpha) -> tuple[np.ndarray, float]:
        stencils = [_central_weights(a) for a in alpha]
        d1 = np.zeros(2)
        d2 = 0.0
        for ja, wa in stencils[0]:
            for jb, wb in stencils[1]:
                for jc, wc in stencils[2]:
                    z = (z0[0] + ja * steps[0], z0[1] + jb * steps[1], z0[2] + jc * steps[2])
                    i1, i2 = self._f(obj, z)
                    w = wa * wb * wc
                    d1 = d1 + w * i1
                    d2 += w * i2
        scale = steps[0] ** alpha[0] * steps[1] ** alpha[1] * steps[2] ** alpha[2]
        return d1 / scale, d2 / scale

    def __call__(
        self, obj: Mapping[str, Any], v_body: Sequence[float], omega: float, alphas: Iterable[Alpha]
    ) -> JetValues:
        z0 = (float(v_body[0]), float(v_body[1]), float(omega))
        oid = json.dumps(obj, sort_keys=True, default=str)
        if oid not in self._radius:
            self._radius = {oid: _object_radius(obj)}
        big_r = self._radius[oid]
        speed = math.hypot(z0[0], z0[1]) + abs(z0[2]) * big_r
        if not speed > 0:
            raise ValueError("state: the object is at rest, where the friction integrals (18) are undefined")
        key = (oid, z0)
        if key != self._key:
            self._key, self._cache = key, {}
        out: JetValues = {}
        for alpha in alphas:
            alpha = tuple(int(a) for a in alpha)
            m = sum(alpha)
            if m == 0:
                out[alpha] = self._f(obj, z0)
                continue
            delta = self.eps ** (1.0 / (m + 4))
            steps = (delta * speed, delta * speed, delta * speed / big_r)
            half = tuple(h / 2 for h in steps)
            a1, a2 = self._diff(obj, z0, steps, alpha)
            b1, b2 = self._diff(obj, z0, half, alpha)
            out[alpha] = ((4 * b1 - a1) / 3, (4 * b2 - a2) / 3)
        return out


#: The default jet source.
finite_difference_jet = FiniteDifferenceJet()
