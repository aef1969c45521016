"""The empirical observability Gramian of one push, from the simulator.

For initial-state coordinates `x_i` (the contract's `contact.u`,
`contact.s`, `object_velocity.omega`, `object_velocity.v_t`) the push is
simulated from `x_i +- eps_i` (all runs at once with `simulate_many`) and the
output `u(t)` sampled at the scenario's sample times `t_k`. The sensitivity
of the output to coordinate `i` is the central difference

    S_i(t_k) = (u(t_k; x + eps_i e_i) - u(t_k; x - eps_i e_i)) / (2 eps_i)

(for a disk or ellipse finger the difference is wrapped to (-pi, pi]), and

    W_raw = sum_k S(t_k) S(t_k)^T dt,         dt = 1 / sample_rate,

the empirical local observability Gramian (Krener and Ide's, for one fixed
input; `rad^2 s` per product of the coordinates' units). To compare
coordinates of different units it is reported scaled,

    W = C W_raw C / T_obs,     C = diag(scale_i),  T_obs = n_samples dt,

a dimensionless matrix: `W_ii` is the mean square output change (rad^2) per
one-scale perturbation of coordinate `i`. Default scales: `u`: 1 rad (a line
finger's `u` is a distance: `rho`), `s`: `rho` (polygon; an ellipse's `s` is
an angle: 1 rad), `omega`: `1/T`, `v_t`: `rho/T`, with `rho` the radius of
gyration and `T` the scenario's duration. `eps_i = eps * scale_i`.

The smallest singular value of `W` says how well this push reveals the
initial state: a zero one means some perturbation (its singular vector,
`weakest_direction`) leaves the output unchanged to first order. Unlike the
rank condition, which ranges over all inputs, the Gramian judges the one
push given.

A push from rest (object and finger at rest) has no velocity coordinates by
default: the support friction's direction is not differentiable at rest, so
a velocity perturbation there is not a small one.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..friction import object_properties
from ..scenario import load_scenario
from ..simulate import simulate_many

COORDINATES = ("u", "s", "omega", "v_t")


@dataclass
class GramianResult:
    """`W` (scaled, dimensionless) and `W_raw` (SI), their coordinates,
    `singular_values` of `W` (descending), `smallest`, `condition`
    (largest / smallest, inf if singular), `weakest_direction` (unit vector
    in scaled coordinates), `sensitivities` (n_samples x n_coords, rad per
    unit of each coordinate), `t` (sample times used), `scales`, `eps`,
    `warnings`."""

    coordinates: list[str]
    W: np.ndarray
    W_raw: np.ndarray
    singular_values: np.ndarray
    smallest: float
    condition: float
    weakest_direction: np.ndarray
    sensitivities: np.ndarray
    t: np.ndarray
    scales: dict[str, float]
    eps: float
    warnings: list[str] = field(default_factory=list)

    @property
    def relative_smallest(self) -> float:
        """Smallest over largest singular value (0 if W vanishes)."""
        top = self.singular_values[0] if len(self.singular_values) else 0.0
        return float(self.smallest / top) if top > 0 else 0.0


def _perturbed(d: Mapping[str, Any], coord: str, delta: float) -> dict:
    e = copy.deepcopy(dict(d))
    if coord in ("u", "s"):
        e["contact"] = dict(e["contact"])
        e["contact"][coord] = float(e["contact"][coord]) + delta
    else:
        ov = dict(e.get("object_velocity") or {})
        ov.setdefault("omega", 0.0)
        ov.setdefault("v_t", 0.0)
        ov[coord] = float(ov[coord]) + delta
        e["object_velocity"] = ov
    return e


def _default_scales(d: Mapping[str, Any]) -> dict[str, float]:
    props = object_properties(d["object"])
    rho = float(props["rho"])
    dur = float(load_scenario(d).duration)
    return {
        "u": rho if d["finger"].get("type") == "line" else 1.0,
        "s": 1.0 if d["object"].get("type") == "ellipse" else rho,
        "omega": 1.0 / dur,
        "v_t": rho / dur,
    }


def empirical_gramian(
    scenario: Any,
    eps: float = 1e-4,
    coordinates: Sequence[str] | None = None,
    scales: Mapping[str, float] | None = None,
    parallel: bool = True,
) -> GramianResult:
    """The empirical observability Gramian of the push `scenario` (a dict,
    a JSON/TOML path or a `Scenario`, with `contact` {edge, s, u} and
    optionally `object_velocity` {omega, v_t}).

    `coordinates`: which initial-state coordinates to perturb, from
    `("u", "s", "omega", "v_t")`; default all, or `("u", "s")` for a push
    from rest. `eps`: the relative perturbation (each coordinate moves by
    `+- eps * scale`). `scales`: overrides of the default scales (module
    docstring). Runs `2 * len(coordinates) + 1` simulations, in parallel with
    `simulate_many` unless `parallel=False`. Raises `ValueError` naming the
    field for bad input (including a perturbed scenario the simulator
    rejects, e.g. `s` past the end of the edge).
    """
    d = load_scenario(scenario).to_dict()
    try:
        eps = float(eps)
    except (TypeError, ValueError):
        raise ValueError(f"eps: must be a number, got {eps!r}") from None
    if not (math.isfinite(eps) and 0 < eps <= 0.1):
        raise ValueError(f"eps: must be in (0, 0.1], got {eps!r}")
    if "contact" not in d or "s" not in d["contact"] or "u" not in d["contact"]:
        raise ValueError("contact: the Gramian needs a scenario with contact {edge, s, u}")

    (nominal,) = simulate_many([d], parallel=False)
    if not nominal.success:
        raise ValueError(f"scenario: the nominal push failed: {nominal.message}")
    at_rest = nominal.omega[0] == 0.0 and nominal.vx[0] == 0.0 and nominal.vy[0] == 0.0
    warnings: list[str] = []
    if coordinates is None:
        coordinates = ["u", "s"] if at_rest else list(COORDINATES)
    else:
        if isinstance(coordinates, str):
            coordinates = [coordinates]
        coordinates = list(coordinates)
        if not coordinates:
            raise ValueError("coordinates: must not be empty")
        for c in coordinates:
            if c not in COORDINATES:
                raise ValueError(f"coordinates: {c!r} is not one of {COORDINATES}")
        if len(set(coordinates)) != len(coordinates):
            raise ValueError(f"coordinates: repeated entries in {coordinates}")
        if at_rest and any(c in ("omega", "v_t") for c in coordinates):
            warnings.append(
                "the push starts from rest: velocity perturbations switch the start from the "
                "initial-motion problem to a moving state (not differentiable there)"
            )
    sc = _default_scales(d)
    if scales is not None:
        if not isinstance(scales, Mapping):
            raise ValueError(f"scales: must be a mapping by coordinate, got {type(scales).__name__}")
        for k_, v in scales.items():
            if k_ not in COORDINATES:
                raise ValueError(f"scales: {k_!r} is not one of {COORDINATES}")
            try:
                fv = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"scales.{k_}: must be a number, got {v!r}") from None
            if not (math.isfinite(fv) and fv > 0):
                raise ValueError(f"scales.{k_}: must be finite and > 0, got {v!r}")
            sc[k_] = fv

    runs = []
    for c in coordinates:
        step = eps * sc[c]
        runs += [_perturbed(d, c, +step), _perturbed(d, c, -step)]
    try:
        trajs = simulate_many(runs, parallel=parallel)
    except ValueError as exc:
        raise ValueError(f"coordinates: a perturbed push is invalid ({exc}); reduce eps") from None

    n = min([len(nominal.t)] + [len(tr.t) for tr in trajs])
    if n < 2:
        raise ValueError("scenario: fewer than two samples before the push stopped")
    if any(len(tr.t) != len(nominal.t) for tr in trajs):
        warnings.append(f"some perturbed pushes stopped early (an event): the Gramian uses the first {n} samples")
    for tr in trajs:
        if not tr.success:
            warnings.append(f"a perturbed push failed: {tr.message}")
    sr = float(d.get("sample_rate", 100.0))
    dt = 1.0 / sr
    angular = d["finger"].get("type") != "line"

    sens = np.empty((n, len(coordinates)))
    for i, c in enumerate(coordinates):
        du = trajs[2 * i].u[:n] - trajs[2 * i + 1].u[:n]
        if angular:
            du = (du + math.pi) % (2 * math.pi) - math.pi
        sens[:, i] = du / (2 * eps * sc[c])
    w_raw = sens.T @ sens * dt
    cvec = np.array([sc[c] for c in coordinates])
    w = (cvec[:, None] * w_raw * cvec[None, :]) / (n * dt)
    evals, evecs = np.linalg.eigh(w)
    order = np.argsort(evals)[::-1]
    sv = np.clip(evals[order], 0.0, None)
    smallest = float(sv[-1])
    cond = float(sv[0] / smallest) if smallest > 0 else math.inf
    weakest = evecs[:, order[-1]]
    weakest = weakest * (1 if weakest[np.argmax(np.abs(weakest))] >= 0 else -1)
    return GramianResult(
        coordinates=list(coordinates),
        W=w,
        W_raw=w_raw,
        singular_values=sv,
        smallest=smallest,
        condition=cond,
        weakest_direction=weakest,
        sensitivities=sens,
        t=nominal.t[:n].copy(),
        scales={c: sc[c] for c in coordinates},
        eps=eps,
        warnings=warnings,
    )
