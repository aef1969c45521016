"""Observability of pushing (seed paper Sections 3 and 5).

Two views of how well a push reveals the object's pose and motion:

- `observability_rank`: the rank of the observability codistribution of the
  disk-polygon systems (frictionless (26)-(27), rolling (42), sliding
  Section 5.2) at a state, from exact symbolic Lie derivatives
  (`lie_derivatives`); Theorems 3, 6 and 8 (`paper_differentials`,
  `theorem8_analysis`, `theorem8_sweep`).
- `empirical_gramian`: the empirical observability Gramian of one push of
  any finger-object pair, from simulations with perturbed initial states.

    from pushsense.observability import observability_rank, empirical_gramian
    x = {"u": 1.6, "s": 0.004, "omega": 0.2, "v_T": 0.01, "v_FT": 0.0, "v_FN": 0.05}
    observability_rank("frictionless", x, "examples/disk_polygon.json").rank   # 6
    empirical_gramian("examples/midpush.json").smallest

Layout: `fields` (the symbolic systems and their parameters), `friction_jet`
(friction integrals as sympy functions, numeric derivative sources), `rank`
(Lie derivatives, the rank, Theorems 3, 6, 8), `gramian` (the empirical
Gramian). Importing this package imports sympy (about 0.3 s); `pushsense`
itself does not.
"""

from .fields import DiskPolygon, edge_geometry, symbolic_system
from .friction_jet import FiniteDifferenceJet, finite_difference_jet, friction_function
from .gramian import GramianResult, empirical_gramian
from .rank import (
    RankResult,
    lie_derivatives,
    observability_rank,
    paper_differentials,
    parse_word,
    theorem8_analysis,
    theorem8_sweep,
    vector_fields,
)

__all__ = [
    "DiskPolygon",
    "FiniteDifferenceJet",
    "GramianResult",
    "RankResult",
    "edge_geometry",
    "empirical_gramian",
    "finite_difference_jet",
    "friction_function",
    "lie_derivatives",
    "observability_rank",
    "paper_differentials",
    "parse_word",
    "symbolic_system",
    "theorem8_analysis",
    "theorem8_sweep",
    "vector_fields",
]
