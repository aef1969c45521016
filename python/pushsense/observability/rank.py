"""Lie derivatives and the rank of the observability codistribution (seed
paper Section 3.1, Theorem 2 of Hermann and Krener) for the disk-polygon
systems of `fields`.

The observation space holds the outputs and their repeated Lie derivatives
`L_X1 ... L_Xl y` along `X in {f, g_T, g_N}`; the codistribution at a state
is spanned by their differentials. A *word* names one of them as the paper
writes it: `"L_f L_gN L_f u"` is `L_f(L_gN(L_f u))` (the rightmost field acts
first); `"L_f^2 u"` abbreviates `"L_f L_f u"`. Everything symbolic is exact
(sympy); numbers enter only at the evaluation of the differentials at a
state, where the friction functions and their derivatives come from a jet
source (`friction_jet.FiniteDifferenceJet` unless another is passed).

Numeric rank. The differentials are evaluated in SI units with the columns
scaled by characteristic sizes (`u`: 1 rad, or `r` for `coordinates="arc"`;
`s`: `rho`; `omega`: `V/rho`; velocities: `V`, with `V` the state's speed
scale), each row normalised to unit length, and the rank counted as the
singular values above `rtol` times the largest. The rank is a property of
the codistribution, not of these scales; they only make the tolerance mean
the same thing for every unit.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ..scenario import Scenario
from . import fields as F
from .fields import DiskPolygon, SymbolicSystem, symbolic_system
from .friction_jet import JetSource, finite_difference_jet, friction_atoms

Word = tuple[str, ...]
FIELD_NAMES = ("f", "gN", "gT")  # the search order within one level
_FIELD_ALIASES = {"f": "f", "gN": "gN", "g_N": "gN", "gT": "gT", "g_T": "gT"}


# -- words --------------------------------------------------------------------


def parse_word(text: str, system: SymbolicSystem | None = None) -> tuple[Word, str]:
    """`"L_f L_gN L_f u"` -> `(("f", "gN", "f"), "u")`."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"differentials: each must be a word like 'L_f L_gN L_f u', got {text!r}")
    toks = text.split()
    out = toks[-1]
    word: list[str] = []
    for t in toks[:-1]:
        m = re.fullmatch(r"L_\{?(f|g_?N|g_?T)\}?(?:\^(\d+))?", t)
        if not m:
            raise ValueError(f"differentials: {text!r}: {t!r} is not L_f, L_gN or L_gT (optionally ^n)")
        word += [_FIELD_ALIASES[m.group(1)]] * int(m.group(2) or 1)
    if system is not None and out not in system.outputs:
        raise ValueError(f"differentials: {text!r}: output {out!r} is not one of {tuple(system.outputs)}")
    return tuple(word), out


def word_name(word: Word, output: str) -> str:
    return " ".join([f"L_{x}" for x in word] + [output])


# -- symbolic Lie derivatives -------------------------------------------------


class LieDerivatives:
    """Cached Lie derivatives, differentials and compiled differentials of
    one symbolic system."""

    _instances: dict[SymbolicSystem, LieDerivatives] = {}

    @classmethod
    def of(cls, system: SymbolicSystem) -> LieDerivatives:
        if system not in cls._instances:
            cls._instances[system] = cls(system)
        return cls._instances[system]

    def __init__(self, system: SymbolicSystem):
        self.system = system
        self._fn: dict[tuple[Word, str], sp.Expr] = {}
        self._diff: dict[tuple[Word, str], tuple[sp.Expr, ...]] = {}
        self._compiled: dict[tuple[Word, str], tuple[Any, tuple[tuple[str, tuple[int, int, int]], ...]]] = {}
        self._args_fn = None
        self._trivial: dict[tuple[Word, str], bool] = {}
        self._order: dict[tuple[Word, str], int | None] = {}

    def function(self, word: Word, output: str) -> sp.Expr:
        """`L_word output` as a sympy expression."""
        key = (tuple(word), output)
        if key not in self._fn:
            if not word:
                self._fn[key] = self.system.outputs[output]
            else:
                inner = self.function(word[1:], output)
                X = self.system.field(word[0])
                self._fn[key] = sp.Add(*[sp.diff(inner, x) * Xi for x, Xi in zip(self.system.state, X) if Xi != 0])
        return self._fn[key]

    def differential(self, word: Word, output: str) -> tuple[sp.Expr, ...]:
        """`d L_word output`: the partial derivatives along the state."""
        key = (tuple(word), output)
        if key not in self._diff:
            fn = self.function(word, output)
            self._diff[key] = tuple(sp.diff(fn, x) for x in self.system.state)
        return self._diff[key]

    def is_trivial(self, word: Word, output: str) -> bool:
        """Zero or constant: its differential vanishes, and so do all its
        Lie derivatives (the search prunes it)."""
        key = (tuple(word), output)
        if key not in self._trivial:
            fn = self.function(word, output)
            self._trivial[key] = not (fn.free_symbols & set(self.system.state)) and not friction_atoms(fn)
        return self._trivial[key]

    def friction_order(self, word: Word, output: str) -> int | None:
        """Highest friction-derivative order in the differential, `None` if
        it contains no friction at all."""
        key = (tuple(word), output)
        if key not in self._order:
            atoms = set().union(*[friction_atoms(e) for e in self.differential(word, output)])
            self._order[key] = max(sum(a.alpha) for a in atoms) if atoms else None
        return self._order[key]

    def compiled(self, word: Word, output: str):
        """A numeric function of (state..., parameters..., jets...) giving the
        differential's row, and the jets (component, alpha) it needs."""
        key = (tuple(word), output)
        if key not in self._compiled:
            self._compiled[key] = self.compile_rows(self.differential(word, output))
        return self._compiled[key]

    def compiled_field(self, name: str):
        """As `compiled`, for the vector field `name` ("f", "gT", "gN")."""
        key = (("field", name), "")
        if key not in self._compiled:
            self._compiled[key] = self.compile_rows(self.system.field(name))
        return self._compiled[key]

    def compile_rows(self, row: Sequence[sp.Expr]):
        """Compile expressions of the state, parameters and friction
        functions into a numeric function; returns it and the jets it takes."""
        atoms = sorted(set().union(*[friction_atoms(e) for e in row]), key=lambda a: (a.component, a.alpha))
        for a in atoms:
            if tuple(a.args) != tuple(self.system.friction_args):
                raise RuntimeError(f"friction function {a} has unexpected arguments")  # pragma: no cover
        jets = tuple((a.component, a.alpha) for a in atoms)
        syms = [sp.Dummy(f"J_{c}_{''.join(map(str, al))}") for c, al in jets]
        row = [e.xreplace(dict(zip(atoms, syms))) for e in row]
        fn = sp.lambdify(list(self.system.state) + list(F.PARAMETERS) + syms, row, modules="math", cse=True)
        return fn, jets

    def friction_args_fn(self):
        if self._args_fn is None:
            self._args_fn = sp.lambdify(
                list(self.system.state) + list(F.PARAMETERS), list(self.system.friction_args), modules="math"
            )
        return self._args_fn


def lie_derivatives(
    words: str | Sequence[str],
    system: str = "frictionless",
    *,
    fields: str = "exact",
    coordinates: str = "angle",
    friction: bool = True,
    differentials: bool = False,
):
    """Symbolic Lie derivatives (or with `differentials=True` their
    differentials, tuples over the state) of the named words, e.g.
    `lie_derivatives("L_gN L_f u")` -> `-s/(rho**2 + s**2)`. A single word
    gives one expression, a list gives a dict by word."""
    sysm = symbolic_system(system, fields, coordinates, friction)
    lie = LieDerivatives.of(sysm)
    single = isinstance(words, str)
    out = {}
    for w in [words] if single else list(words):
        word, y = parse_word(w, sysm)
        out[w] = lie.differential(word, y) if differentials else lie.function(word, y)
    return out[words] if single else out


# -- numeric evaluation -------------------------------------------------------


def _state_vector(system: SymbolicSystem, state: Any, params: DiskPolygon) -> np.ndarray:
    """The state in the system's coordinates from pushsense's (`u` in rad)."""
    names = system.state_names
    if isinstance(state, Mapping):
        unknown = set(state) - set(names)
        if unknown:
            raise ValueError(f"state: unknown key(s) {sorted(unknown)}; the {system.kind} state is {names}")
        missing = [n for n in names if n not in state]
        if missing:
            raise ValueError(f"state.{missing[0]}: missing (the {system.kind} state is {names})")
        vals = [state[n] for n in names]
    else:
        try:
            vals = list(state)
        except TypeError:
            raise ValueError(f"state: must be a mapping or a sequence {names}, got {state!r}") from None
        if len(vals) != len(names):
            raise ValueError(f"state: the {system.kind} state has {len(names)} entries {names}, got {len(vals)}")
    x = np.array([F._finite(f"state.{n}", v) for n, v in zip(names, vals)])
    if system.coordinates == "arc":
        x[0] *= params.r
    return x


def _column_scales(system: SymbolicSystem, x: np.ndarray, params: DiskPolygon) -> np.ndarray:
    rho_ = params.rho
    if system.kind == "rolling":
        speed = abs(x[2]) * rho_ + math.hypot(*params.finger_velocity)
    else:
        speed = math.sqrt(x[3] ** 2 + x[4] ** 2 + x[5] ** 2 + (x[2] * rho_) ** 2)
    if not speed > 0:
        speed = rho_ / 1.0  # one radius of gyration per second
    sc = [params.r if system.coordinates == "arc" else 1.0, rho_, speed / rho_]
    sc += [speed] * (system.n - 3)
    return np.array(sc)


class _Evaluator:
    """Evaluates differentials at one state, the friction jets computed once."""

    def __init__(self, lie: LieDerivatives, x: np.ndarray, params: DiskPolygon, jet: JetSource):
        self.lie, self.x, self.params, self.jet = lie, x, params, jet
        self.pvals = [params.values()[p] for p in F.PARAMETERS]
        self._jets: dict[tuple[str, tuple[int, int, int]], float] = {}

    def _need(self, keys):
        missing = sorted({al for c, al in keys if (c, al) not in self._jets})
        if not missing:
            return
        if self.params.object is None:  # pragma: no cover - guarded by DiskPolygon
            raise ValueError("params.object: needed for the friction integrals")
        vbx, vby, w = self.lie.friction_args_fn()(*self.x, *self.pvals)
        vals = self.jet(self.params.object, [vbx, vby], w, missing)
        for al in missing:
            i1, i2 = vals[al]
            self._jets[("I1x", al)] = float(i1[0])
            self._jets[("I1y", al)] = float(i1[1])
            self._jets[("I2", al)] = float(i2)

    def row(self, word: Word, output: str) -> np.ndarray:
        return self._eval(self.lie.compiled(word, output))

    def field(self, name: str) -> np.ndarray:
        return self._eval(self.lie.compiled_field(name))

    def _eval(self, compiled) -> np.ndarray:
        fn, keys = compiled
        self._need(keys)
        return np.array(fn(*self.x, *self.pvals, *[self._jets[kk] for kk in keys]), dtype=float)


def _rank(m: np.ndarray, rtol: float) -> tuple[int, np.ndarray]:
    if m.size == 0:
        return 0, np.zeros(0)
    sv = np.linalg.svd(m, compute_uv=False)
    return int(np.sum(sv > rtol * sv[0])) if sv[0] > 0 else 0, sv


@dataclass
class RankResult:
    """The rank of the observability codistribution at a state.

    `rank` out of `n`; `differentials` the words of a basis found (in the
    order chosen), `matrix` their differentials at the state (rows, SI units
    in the system's coordinates); `singular_values` of the scaled, row-
    normalised matrix of every differential evaluated (`evaluated`);
    `friction_orders[word]` the highest friction-derivative order in that
    differential (`None`: no friction at all); `determinants` (for
    `differentials="paper"`) the determinants of the paper's sets (SI);
    `rows` every evaluated differential by word.
    """

    system: str
    n: int
    rank: int
    state: dict[str, float]
    differentials: list[str]
    matrix: np.ndarray
    singular_values: np.ndarray
    evaluated: list[str]
    friction_orders: dict[str, int | None]
    scales: np.ndarray
    rtol: float
    determinants: dict[str, float] = field(default_factory=dict)
    rows: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def full_rank(self) -> bool:
        return self.rank == self.n

    @property
    def uses_friction(self) -> bool:
        return any(o is not None for o in self.friction_orders.values())

    @property
    def uses_friction_derivatives(self) -> bool:
        return any(o is not None and o >= 1 for o in self.friction_orders.values())


PAPER_SETS = {
    # Theorem 3's proof: the first set, the fallback of its body for s = +-rho
    # (d/dv_T L_f L_gN L_f L_gN L_f u = r (r+h)/(4 rho^4) there), and the one its
    # summary names instead (d/dv_T L_f L_gT L_f L_gN L_f u = -r/(2 rho^3) at s = rho).
    "frictionless": {
        "primary": ["u", "v_FT", "v_FN", "L_f u", "L_gN L_f u", "L_f L_gN L_f u"],
        "alternative": ["u", "v_FT", "v_FN", "L_f u", "L_gN L_f L_gN L_f u", "L_f L_gN L_f L_gN L_f u"],
        "summary": ["u", "v_FT", "v_FN", "L_f u", "L_gN L_f L_gN L_f u", "L_f L_gT L_f L_gN L_f u"],
    },
    # Theorem 8's (the words of Theorem 3's body)
    "sliding": {
        "primary": ["u", "v_FT", "v_FN", "L_f u", "L_gN L_f u", "L_f L_gN L_f u"],
        "alternative": ["u", "v_FT", "v_FN", "L_f u", "L_gN L_f L_gN L_f u", "L_f L_gN L_f L_gN L_f u"],
    },
    # Theorem 6's: du, dL_f u, dL_gT L_f u (or dL_gN L_f u if s = 0)
    "rolling": {
        "primary": ["u", "L_f u", "L_gT L_f u"],
        "alternative": ["u", "L_f u", "L_gN L_f u"],
    },
}


def paper_differentials(system: str = "frictionless", which: str | bool = "primary") -> list[str]:
    """The paper's choice of differentials: Theorem 3 (frictionless), 8
    (sliding), 6 (rolling). `which`: "primary"; "alternative", the fallback
    where the first is singular (`|s| = rho` frictionless, `s = sigma mu_c h
    +- rho` sliding, `s = 0` rolling); "summary" (frictionless only), the
    fallback as Theorem 3's summary sentence names it. `True` means
    "alternative"."""
    F._check_choice("system", system, F.SYSTEMS)
    which = "alternative" if which is True else "primary" if which is False else which
    F._check_choice("which", which, tuple(PAPER_SETS[system]))
    return list(PAPER_SETS[system][which])


def _as_params(params: Any) -> DiskPolygon:
    if isinstance(params, DiskPolygon):
        return params
    if isinstance(params, (str, os.PathLike, Scenario)):
        return DiskPolygon.from_scenario(params)
    if isinstance(params, Mapping):
        if "finger" in params or "object" in params and "r" not in params:
            return DiskPolygon.from_scenario(params)
        unknown = set(params) - set(DiskPolygon.__dataclass_fields__)
        if unknown:
            raise ValueError(f"params: unknown key(s) {sorted(unknown)}")
        return DiskPolygon(**params)
    raise ValueError(
        f"params: must be a DiskPolygon, a dict of its fields or a scenario dict, got {type(params).__name__}"
    )


def observability_rank(
    system: str = "frictionless",
    state: Any = None,
    params: Any = None,
    *,
    differentials: None | str | Sequence[str] = None,
    outputs: Sequence[str] | None = None,
    max_order: int = 5,
    fields: str = "exact",
    coordinates: str = "angle",
    friction_jet: JetSource = finite_difference_jet,
    rtol: float = 1e-8,
) -> RankResult:
    """Rank of the observability codistribution of a disk-polygon system at
    `state`.

    `system`: "frictionless" (26)-(27), state `(u, s, omega, v_T, v_FT,
    v_FN)`; "rolling" (42), state `(u, s, omega)`; "sliding" (Section 5.2).
    `state`: a dict by those names or a sequence in that order, SI units, `u`
    the polar angle (rad) whatever `coordinates`. `params`: a `DiskPolygon`,
    a dict of its fields, or a scenario (dict, path or `Scenario`; see
    `DiskPolygon.from_scenario`).

    `differentials`: `None` searches the observation space level by level
    (words up to `max_order` fields), first among differentials free of
    support friction, then among all, keeping each that raises the rank and
    stopping at full rank; `"paper"` evaluates the paper's sets together
    (see `paper_differentials`) and the determinant of each; a list of
    words evaluates exactly those. `outputs` restricts the outputs (default:
    all of the system's: `u, v_FT, v_FN`, or `u` for rolling).
    `friction_jet`: the source of friction derivatives (see friction_jet.py).
    Raises `ValueError` naming the field for bad input.
    """
    F._check_choice("system", system, F.SYSTEMS)
    if state is None:
        raise ValueError("state: required")
    if params is None:
        raise ValueError("params: required")
    p = _as_params(params)
    if not (isinstance(max_order, int) and 0 <= max_order <= 8):
        raise ValueError(f"max_order: must be an integer in [0, 8], got {max_order!r}")
    if not (isinstance(rtol, float) or isinstance(rtol, int)) or not 0 < rtol < 1:
        raise ValueError(f"rtol: must be in (0, 1), got {rtol!r}")
    if not callable(friction_jet):
        raise ValueError("friction_jet: must be callable (obj, v_body, omega, alphas) -> {alpha: (dI1, dI2)}")
    sysm = symbolic_system(system, fields, coordinates, p.friction_on)
    if outputs is None:
        outputs = list(sysm.outputs)
    else:
        outputs = list(outputs)
        for y in outputs:
            if y not in sysm.outputs:
                raise ValueError(f"outputs: {y!r} is not an output of the {system} system {tuple(sysm.outputs)}")
    x = _state_vector(sysm, state, p)
    lie = LieDerivatives.of(sysm)
    ev = _Evaluator(lie, x, p, friction_jet)
    scales = _column_scales(sysm, x, p)

    rows: dict[str, np.ndarray] = {}
    orders: dict[str, int | None] = {}

    def scaled(r_):
        v = r_ * scales
        nrm = np.linalg.norm(v)
        return v / nrm if nrm > 0 else v

    def evaluate(word, y):
        name = word_name(word, y)
        if name not in rows:
            rows[name] = ev.row(word, y)
            orders[name] = lie.friction_order(word, y)
        return name

    basis: list[str] = []
    dets: dict[str, float] = {}

    def try_add(name):
        if len(basis) == sysm.n:
            return
        cand = np.array([scaled(rows[b]) for b in basis] + [scaled(rows[name])])
        if _rank(cand, rtol)[0] > len(basis):
            basis.append(name)

    if differentials is None:
        # Breadth-first over words, pruning zero and constant functions;
        # pass 1 keeps to differentials without friction, pass 2 takes all.
        for pass_ in (1, 2):
            level = [((), y) for y in outputs]
            for depth in range(max_order + 1):
                nxt = []
                for word, y in level:
                    if lie.is_trivial(word, y):
                        continue
                    fo = lie.friction_order(word, y)
                    if pass_ == 1 and fo is not None:
                        continue
                    try_add(evaluate(word, y))
                    if len(basis) == sysm.n:
                        break
                    if depth < max_order:
                        nxt += [((X,) + word, y) for X in FIELD_NAMES]
                if len(basis) == sysm.n:
                    break
                level = nxt
            if len(basis) == sysm.n or not p.friction_on:
                break
    else:
        if isinstance(differentials, str) and differentials == "paper":
            sets = {k_: list(v) for k_, v in PAPER_SETS[system].items()}
            words = list(dict.fromkeys(sum(sets.values(), [])))
        elif isinstance(differentials, str):
            words, sets = [differentials], {}
        else:
            words, sets = list(differentials), {}
        for w in words:
            word, y = parse_word(w, sysm)
            try_add(evaluate(word, y))
        for label, ws in sets.items():
            dets[label] = float(np.linalg.det(np.array([rows[w] for w in ws])))

    allm = np.array([scaled(v) for v in rows.values()]) if rows else np.zeros((0, sysm.n))
    rank, sv = _rank(allm, rtol)
    sv = np.concatenate([sv[: sysm.n], np.zeros(max(0, sysm.n - len(sv)))])
    return RankResult(
        system=system,
        n=sysm.n,
        rank=rank,
        state=dict(zip(sysm.state_names, map(float, x))),
        differentials=basis,
        matrix=np.array([rows[b] for b in basis]).reshape(len(basis), sysm.n),
        singular_values=sv,
        evaluated=list(rows),
        friction_orders={b: orders[b] for b in basis},
        scales=scales,
        rtol=float(rtol),
        determinants=dets,
        rows=rows,
    )


def vector_fields(
    system: str,
    state: Any,
    params: Any,
    *,
    fields: str = "exact",
    coordinates: str = "angle",
    friction_jet: JetSource = finite_difference_jet,
) -> dict[str, np.ndarray]:
    """The drift `f` and input fields `gT`, `gN` at `state` (numeric, SI,
    the system's coordinates): `x_dot = f + a_FT gT + a_FN gN`. The friction
    values come from `friction_jet` (multi-index (0, 0, 0))."""
    F._check_choice("system", system, F.SYSTEMS)
    p = _as_params(params)
    sysm = symbolic_system(system, fields, coordinates, p.friction_on)
    ev = _Evaluator(LieDerivatives.of(sysm), _state_vector(sysm, state, p), p, friction_jet)
    return {name: ev.field(name) for name in ("f", "gT", "gN")}


# -- Theorem 8 ----------------------------------------------------------------


@cache
def theorem8_analysis(sigma_value: int = 1) -> dict[str, sp.Expr]:
    """The symbolic mechanism of Theorem 8 for sliding side `sigma`.

    With `Phi(s) = L_gN L_f u` and `Lambda(s) = L_gN L_f L_gN L_f u` (both
    functions of `s` alone), the determinant of the paper's primary set is
    `-Phi'(s)^2` and of its alternative set `-Lambda'(s)^2` (angle
    coordinates, state order `(u, s, omega, v_T, v_FT, v_FN)`). Rank is lost
    where both vanish: the resultant in `s` of their numerators is zero.
    Returns the sympy expressions `Phi`, `Lambda`, `det_primary`,
    `det_alternative`, the numerators `n_primary(s)`, `n_alternative(s)`,
    their `resultant` (factored), the `critical_s` roots of `n_primary`, and
    `det_alternative_at_s_star`, the alternative determinant at the root
    `s* = sigma (rho + mu_c h)`:
    `-4 (r + h - mu_c rho)^2 / (rho^2 (2 rho + mu_c h)^6)`, zero exactly at
    Theorem 8's `mu_c = tan(phi) = (r + h)/rho`. (The resultant's other
    factors: `r + h + mu_c rho`, never zero for `mu_c >= 0`, `r + h > 0`; and
    `mu_c h = 2 rho`, where the other root `s = sigma (mu_c h - rho)` meets
    the Painleve singularity `D = 0` and the sliding fields are undefined.)
    """
    if sigma_value not in (1, -1):
        raise ValueError(f"sigma: must be +1 or -1, got {sigma_value!r}")
    sysm = symbolic_system("sliding", "exact", "angle", False)
    lie = LieDerivatives.of(sysm)
    sub = {F.sigma: sigma_value}
    pairs = {"primary": paper_differentials("sliding"), "alternative": paper_differentials("sliding", True)}
    out: dict[str, sp.Expr] = {}
    out["Phi"] = sp.factor(sp.cancel(lie.function(("gN", "f"), "u").subs(sub)))
    out["Lambda"] = sp.factor(sp.cancel(lie.function(("gN", "f", "gN", "f"), "u").subs(sub)))
    for label, ws in pairs.items():
        m = sp.Matrix([[e.subs(sub) for e in lie.differential(*parse_word(w, sysm))] for w in ws])
        out[f"det_{label}"] = m.det(method="berkowitz")  # unsimplified
    n1 = sp.numer(sp.together(sp.diff(out["Phi"], F.s)))
    n2 = sp.numer(sp.together(sp.diff(out["Lambda"], F.s)))
    out["n_primary"], out["n_alternative"] = sp.factor(n1), sp.expand(n2)
    out["resultant"] = sp.factor(sp.resultant(sp.expand(n1), sp.expand(n2), F.s))
    out["critical_s"] = sp.solve(n1, F.s)
    s_star = sigma_value * (F.rho + F.mu_c * F.h)
    out["s_star"] = s_star
    out["det_alternative_at_s_star"] = sp.factor(sp.cancel(out["det_alternative"].subs(F.s, s_star)))
    out["det_primary"] = sp.factor(sp.cancel(out["det_primary"]))
    return out


def theorem8_sweep(
    params: Any, mu_c_values: Iterable[float], state: Mapping[str, float] | None = None, *, rtol: float = 1e-8
) -> dict[str, np.ndarray]:
    """The paper's differentials for sliding along a sweep of `mu_c`.

    For each `mu_c` the state is `state` (defaults: `u = pi/2`,
    `omega = 0.3`, `v_T = 0.02`, `v_FT = 0`, `v_FN = 0.05`) with `s` moved to
    `s* = sigma (rho + mu_c h)`, the root of `Phi'` where the primary set is
    singular: the only states where the paper's sets can lose rank for that
    `mu_c` (`theorem8_analysis`). Returns arrays `mu_c`, `s`, `rank` (of the
    paper's sets together), `det_primary`, `det_alternative` (SI, angle
    coordinates) and the scalar `critical_mu_c = (r + h)/rho`.
    """
    p = _as_params(params)
    base = {"u": math.pi / 2, "omega": 0.3, "v_T": 0.02, "v_FT": 0.0, "v_FN": 0.05}
    if state is not None:
        base.update({k_: v for k_, v in state.items() if k_ != "s"})
    sg = p.sliding_sign
    res = {"mu_c": [], "s": [], "rank": [], "det_primary": [], "det_alternative": []}
    for mu in mu_c_values:
        mu = F._finite("mu_c_values", mu, nonneg=True)
        q = p.with_(contact_friction=mu)
        st = dict(base, s=sg * (p.rho + mu * p.h))
        rr = observability_rank("sliding", st, q, differentials="paper", rtol=rtol)
        res["mu_c"].append(mu)
        res["s"].append(st["s"])
        res["rank"].append(rr.rank)
        res["det_primary"].append(rr.determinants["primary"])
        res["det_alternative"].append(rr.determinants["alternative"])
    out = {k_: np.array(v) for k_, v in res.items()}
    out["critical_mu_c"] = p.theorem8_mu_c
    return out
