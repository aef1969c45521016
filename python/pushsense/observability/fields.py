"""The disk-polygon systems of the seed paper as symbolic affine systems
`x_dot = f(x) + a_FT g_T(x) + a_FN g_N(x)`, and their numeric parameters.

Conventions (those of pushsense's `rates_disk_polygon` and
`rates_disk_polygon_rolling`, crates/pushcore/src/mechanics/dynamics.rs):
`u` is the polar angle of the contact on the disk (rad), so `u_dot = omega`;
the paper's `u` is the arc length `r u` (m), available as
`coordinates="arc"`. `T = (-sin u, cos u)`, `N = -(cos u, sin u)` are the
disk's tangent and inward normal at the contact, `h` the signed height of
the contact edge above the centroid, `rho` the radius of gyration, `s` the
contact's position along the edge from the foot of the perpendicular from
the centroid, `R beta = h N - s T` the contact relative to the centroid.
`v_T = v.T`, `v_FT = v_F.T`, `v_FN = v_F.N`; the normal velocity is not free:
`v_N = v_FN + s omega`. `a_FT = a_F.T`, `a_FN = a_F.N` are the inputs.

Support friction per unit mass is `k R I1` (force) and `k I2 / rho^2`
(angular acceleration) with `k = mu g / A`; in the contact frame
`J_T = T.R I1 = -e.I1`, `J_N = N.R I1 = -perp(e).I1`, where `e` is the unit
edge direction in the centroid frame (angle `psi`) and the body-frame
velocity is `v_body = R^T v = -(v_T e + v_N perp(e))`. `I1`, `I2` are the
undefined functions of `friction_jet`, applied to `(v_body, omega)`.

Systems:

- `frictionless`, (26)-(27): state `(u, s, omega, v_T, v_FT, v_FN)`,
  outputs `u, v_FT, v_FN` (the finger's velocity is known to its controller).
- `rolling`, (42): state `(u, s, omega)`, output `u`; the finger's world
  velocity `v_F` is a known parameter (footnote 14), entering only the
  friction through `v = v_F + omega (h T + s N)` (41).
- `sliding`, Section 5.2, derived here (the paper prints only `g_N`):
  Newton-Euler per unit mass with the contact force on the cone edge
  `F = lambda (n + sigma mu_c t)`, `n = -N`, `t = T` (pushsense's sign:
  `sigma = -sign(slip)`, the paper's "+-" is `-sigma`), and the second
  derivative of the contact constraint `v_N = v_FN + s omega`:

      N.v_dot - s omega_dot = a_FN + 2 omega (v_T - v_FT) - omega^2 (r + h)
      lambda = -(rho^2 c + rho^2 k J_N - s k I2) / D,
      D = rho^2 + s^2 - sigma mu_c h s     (the Painleve coefficient),
      c = a_FN + 2 omega (v_T - v_FT) - omega^2 (r + h),
      omega_dot = lambda (s - sigma mu_c h) / rho^2 - k I2 / rho^2,
      v_T_dot = omega v_N + sigma mu_c lambda - k J_T.

`fields="exact"` (default) differentiates `v_FT = v_F.T`, `v_FN = v_F.N` in
the rotating contact frame: `v_FT_dot = a_FT + omega v_FN`,
`v_FN_dot = a_FN - omega v_FT`. The printed (27) has 0 for the drift of
these two rows; `fields="paper"` reproduces it as printed. The two differ
only in rows that none of the paper's differentials reach (see rank.py).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ..friction import object_properties
from ..scenario import load_scenario
from .friction_jet import friction_function

SYSTEMS = ("frictionless", "rolling", "sliding")
FIELDS = ("exact", "paper")
COORDINATES = ("angle", "arc")

# Parameter symbols (shared by all systems).
r, rho = sp.symbols("r rho", positive=True)
h, psi, sigma = sp.symbols("h psi sigma", real=True)
k, mu_c = sp.symbols("k mu_c", nonnegative=True)
v_Fx, v_Fy = sp.symbols("v_Fx v_Fy", real=True)
PARAMETERS = (r, h, rho, psi, k, mu_c, sigma, v_Fx, v_Fy)

# State symbols.
u, U = sp.symbols("u U", real=True)
s, omega, v_T, v_FT, v_FN = sp.symbols("s omega v_T v_FT v_FN", real=True)


@dataclass(frozen=True)
class SymbolicSystem:
    """An affine system: `state` symbols, `drift` f, `inputs` {"gT", "gN"},
    `outputs` {name: expression}; `friction_args` are the arguments
    `(v_body_x, v_body_y, omega)` of the friction functions in it."""

    kind: str
    fields: str
    coordinates: str
    friction: bool
    state: tuple[sp.Symbol, ...]
    state_names: tuple[str, ...]
    drift: tuple[sp.Expr, ...]
    inputs: dict[str, tuple[sp.Expr, ...]]
    outputs: dict[str, sp.Expr]
    friction_args: tuple[sp.Expr, ...]

    @property
    def n(self) -> int:
        return len(self.state)

    def field(self, name: str) -> tuple[sp.Expr, ...]:
        return self.drift if name == "f" else self.inputs[name]

    def __hash__(self):
        return hash((self.kind, self.fields, self.coordinates, self.friction))

    def __eq__(self, other):
        return isinstance(other, SymbolicSystem) and (self.kind, self.fields, self.coordinates, self.friction) == (
            other.kind,
            other.fields,
            other.coordinates,
            other.friction,
        )


def _friction(v_t: sp.Expr, v_n: sp.Expr, w: sp.Expr):
    """`(J_T, J_N, I2)` and the friction arguments for contact-frame
    velocity `(v_t, v_n)` and angular velocity `w`."""
    c, sn = sp.cos(psi), sp.sin(psi)
    args = (-(v_t * c - v_n * sn), -(v_t * sn + v_n * c), w)
    i1x = friction_function("I1x")(*args)
    i1y = friction_function("I1y")(*args)
    i2 = friction_function("I2")(*args)
    j_t = -(c * i1x + sn * i1y)
    j_n = sn * i1x - c * i1y
    return (j_t, j_n, i2), args


@cache
def symbolic_system(
    kind: str = "frictionless", fields: str = "exact", coordinates: str = "angle", friction: bool = True
) -> SymbolicSystem:
    """The symbolic system `kind` ("frictionless" (26)-(27), "rolling" (42),
    "sliding" Section 5.2). `friction=False` leaves the support friction out
    (smaller expressions; the same as `k = 0`)."""
    _check_choice("system", kind, SYSTEMS)
    _check_choice("fields", fields, FIELDS)
    _check_choice("coordinates", coordinates, COORDINATES)
    uu = u if coordinates == "angle" else U
    angle = uu if coordinates == "angle" else uu / r
    u_dot = omega if coordinates == "angle" else r * omega
    zero = sp.Integer(0)

    if kind == "rolling":
        vft = -v_Fx * sp.sin(angle) + v_Fy * sp.cos(angle)
        vfn = -v_Fx * sp.cos(angle) - v_Fy * sp.sin(angle)
        (j_t, j_n, i2), args = _friction(vft + omega * h, vfn + omega * s, omega)
        fr = k * (-h * j_t - s * j_n - i2) if friction else zero
        d = s**2 + h**2 + rho**2
        drift = (u_dot, -omega * r, (r * s * omega**2 + fr) / d)  # (42)
        inputs = {"gT": (zero, zero, -h / d), "gN": (zero, zero, -s / d)}
        return SymbolicSystem(
            kind,
            fields,
            coordinates,
            friction,
            (uu, s, omega),
            ("u", "s", "omega"),
            drift,
            inputs,
            {"u": uu},
            args if friction else (),
        )

    (j_t, j_n, i2), args = _friction(v_T, v_FN + s * omega, omega)
    if not friction:
        j_t = j_n = i2 = zero
    s_dot = v_T - v_FT - omega * (r + h)
    if fields == "exact":
        vft_dot, vfn_dot = omega * v_FN, -omega * v_FT
    else:
        vft_dot, vfn_dot = zero, zero
    if kind == "frictionless":  # (27)
        d = s**2 + rho**2
        w_dot = s / d * (omega**2 * (r + h) - 2 * omega * (v_T - v_FT)) - k * (s * j_n + i2) / d
        vt_dot = omega * v_FN + s * omega**2 - k * j_t
        g_n = (zero, zero, -s / d, zero, zero, sp.Integer(1))
    else:  # sliding, derived in the module docstring
        d = rho**2 + s**2 - sigma * mu_c * h * s
        c0 = 2 * omega * (v_T - v_FT) - omega**2 * (r + h)
        lam0 = -(rho**2 * c0 + rho**2 * k * j_n - s * k * i2) / d
        w_dot = lam0 * (s - sigma * mu_c * h) / rho**2 - k * i2 / rho**2
        vt_dot = omega * (v_FN + s * omega) + sigma * mu_c * lam0 - k * j_t
        g_n = (zero, zero, -(s - sigma * mu_c * h) / d, -sigma * mu_c * rho**2 / d, zero, sp.Integer(1))
    drift = (u_dot, s_dot, w_dot, vt_dot, vft_dot, vfn_dot)
    g_t = (zero, zero, zero, zero, sp.Integer(1), zero)
    state = (uu, s, omega, v_T, v_FT, v_FN)
    names = ("u", "s", "omega", "v_T", "v_FT", "v_FN")
    return SymbolicSystem(
        kind,
        fields,
        coordinates,
        friction,
        state,
        names,
        drift,
        {"gT": g_t, "gN": g_n},
        {"u": uu, "v_FT": v_FT, "v_FN": v_FN},
        args if friction else (),
    )


def _check_choice(name: str, value: Any, choices: Sequence[str]) -> None:
    if value not in choices:
        raise ValueError(f"{name}: must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")


# -- numeric parameters -------------------------------------------------------


def _finite(name: str, x: Any, *, positive: bool = False, nonneg: bool = False) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number, got {x!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}: must be finite, got {x!r}")
    if positive and not v > 0:
        raise ValueError(f"{name}: must be > 0, got {x!r}")
    if nonneg and not v >= 0:
        raise ValueError(f"{name}: must be >= 0, got {x!r}")
    return v


@dataclass(frozen=True)
class DiskPolygon:
    """Numeric parameters of a disk pushing one edge of a polygon (SI units).

    `r` finger radius (m); `h` signed height of the contact edge above the
    centroid (m); `rho` radius of gyration (m); `edge_angle` direction `psi`
    of the edge in the centroid frame (rad); `area` (m^2); `support_friction`
    `mu`; `gravity` (m/s^2); `contact_friction` `mu_c`; `sliding_sign`
    `sigma = +-1` (pushsense's: the tangential force is `sigma mu_c` times
    the normal force, opposite to the slip); `finger_velocity` (m/s, world
    frame; the rolling system only); `object` the scenario's object dict,
    needed for the friction integrals when `support_friction > 0`.
    Build it from a scenario with `DiskPolygon.from_scenario`.
    """

    r: float
    h: float
    rho: float
    edge_angle: float = 0.0
    area: float | None = None
    support_friction: float = 0.0
    gravity: float = 9.81
    contact_friction: float = 0.0
    sliding_sign: int = 1
    finger_velocity: tuple[float, float] = (0.0, 0.0)
    object: Mapping[str, Any] | None = field(default=None, compare=False)

    def __post_init__(self):
        _finite("params.r", self.r, positive=True)
        _finite("params.h", self.h)
        _finite("params.rho", self.rho, positive=True)
        _finite("params.edge_angle", self.edge_angle)
        _finite("params.support_friction", self.support_friction, nonneg=True)
        _finite("params.gravity", self.gravity, nonneg=True)
        _finite("params.contact_friction", self.contact_friction, nonneg=True)
        if self.sliding_sign not in (1, -1):
            raise ValueError(f"params.sliding_sign: must be +1 or -1, got {self.sliding_sign!r}")
        fv = tuple(self.finger_velocity)
        if len(fv) != 2:
            raise ValueError(f"params.finger_velocity: must be a 2-vector, got {self.finger_velocity!r}")
        for i, x in enumerate(fv):
            _finite(f"params.finger_velocity[{i}]", x)
        if self.friction_on:
            if self.area is None or self.object is None:
                raise ValueError(
                    "params.object: the object (and its area) is needed when support_friction > 0; "
                    "use DiskPolygon.from_scenario"
                )
            _finite("params.area", self.area, positive=True)

    @property
    def friction_on(self) -> bool:
        return self.support_friction * self.gravity > 0

    @property
    def k(self) -> float:
        """`mu g / A` (1/(m s^2)): `k I1` is the friction force per unit mass (m/s^2)."""
        return self.support_friction * self.gravity / self.area if self.friction_on else 0.0

    @property
    def theorem8_mu_c(self) -> float:
        """The contact friction `mu_c = (r + h)/rho` of Theorem 8."""
        return (self.r + self.h) / self.rho

    def with_(self, **changes: Any) -> DiskPolygon:
        """A copy with fields replaced."""
        return replace(self, **changes)

    def values(self) -> dict[sp.Symbol, float]:
        """Numeric values of the parameter symbols."""
        return {
            r: self.r,
            h: self.h,
            rho: self.rho,
            psi: self.edge_angle,
            k: self.k,
            mu_c: self.contact_friction,
            sigma: float(self.sliding_sign),
            v_Fx: float(self.finger_velocity[0]),
            v_Fy: float(self.finger_velocity[1]),
        }

    @classmethod
    def from_scenario(cls, scenario: Any, edge: int | None = None, **overrides: Any) -> DiskPolygon:
        """Parameters from a scenario (dict, path or `Scenario`): a disk finger
        and a polygon object; `edge` defaults to `contact.edge`; the finger
        velocity to `finger_velocity`. `overrides` replace fields."""
        d = load_scenario(scenario).to_dict()
        if d["finger"].get("type") != "disk":
            raise ValueError(
                f"finger.type: the disk-polygon systems need a disk finger, got {d['finger'].get('type')!r}"
            )
        obj = d["object"]
        if obj.get("type") != "polygon":
            raise ValueError(f"object.type: the disk-polygon systems need a polygon object, got {obj.get('type')!r}")
        if edge is None:
            edge = d.get("contact", {}).get("edge", 0)
        geo = edge_geometry(obj, edge)
        props = object_properties(obj)
        kw = dict(
            r=float(d["finger"]["radius"]),
            h=geo["h"],
            rho=float(props["rho"]),
            edge_angle=geo["edge_angle"],
            area=float(props["area"]),
            support_friction=float(d.get("support_friction", 0.0)),
            gravity=float(d.get("gravity", 9.81)),
            contact_friction=float(d.get("contact_friction", 0.0)),
            finger_velocity=tuple(float(x) for x in d.get("finger_velocity", (0.0, 0.0))),
            object=obj,
        )
        kw.update(overrides)
        return cls(**kw)


def edge_geometry(obj: Mapping[str, Any], edge: int) -> dict[str, float]:
    """Height `h`, direction `edge_angle` and the range of `s` of polygon
    edge `edge` (from vertex `edge` to `edge + 1`) in the centroid frame."""
    verts = np.asarray(obj["vertices"], float)
    if not (isinstance(edge, (int, np.integer)) and 0 <= edge < len(verts)):
        raise ValueError(f"contact.edge: must be an integer in [0, {len(verts) - 1}], got {edge!r}")
    c = np.asarray(object_properties(obj)["centroid"], float)
    a, b = verts[edge] - c, verts[(edge + 1) % len(verts)] - c
    e = (b - a) / np.linalg.norm(b - a)
    foot = a - e * (a @ e)
    perp = np.array([-e[1], e[0]])
    return {
        "h": float(-foot @ perp),
        "edge_angle": float(math.atan2(e[1], e[0])),
        "s_min": float(a @ e),
        "s_max": float(b @ e),
    }
