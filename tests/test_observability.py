"""Observability: the rank condition for the disk-polygon systems
(Theorems 3, 6, 8 of the seed paper) from exact Lie derivatives, and the
empirical Gramian of a push.

Conventions: pushsense's `u` is the polar angle on the disk (rad); the
paper's is the arc length `r u`. The printed closed forms are checked in the
paper's arc-length coordinates (`coordinates="arc"`), and in pushsense's
angle they carry one factor `r` less.
"""

import math

import numpy as np
import pushsense as ps
import pytest
import sympy as sp
from conftest import scenario
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pushsense.observability import (
    DiskPolygon,
    FiniteDifferenceJet,
    edge_geometry,
    empirical_gramian,
    lie_derivatives,
    observability_rank,
    paper_differentials,
    symbolic_system,
    theorem8_analysis,
    theorem8_sweep,
    vector_fields,
)
from pushsense.observability import fields as F
from pushsense.observability.friction_jet import friction_order
from scipy.integrate import solve_ivp

SETTINGS = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])

PARAMS = DiskPolygon.from_scenario(scenario())  # support friction 0.3
PARAMS0 = PARAMS.with_(support_friction=0.0)
GEO = edge_geometry(scenario()["object"], 0)
r, h, rho, s, omega, v_T, v_FT, v_FN = F.r, F.h, F.rho, F.s, F.omega, F.v_T, F.v_FT, F.v_FN
STATE6 = ("u", "s", "omega", "v_T", "v_FT", "v_FN")


def states6(draw_s=None):
    s_ = st.floats(GEO["s_min"], GEO["s_max"]) if draw_s is None else draw_s
    return st.fixed_dictionaries(
        {
            "u": st.floats(-math.pi, math.pi),
            "s": s_,
            "omega": st.floats(-2, 2),
            "v_T": st.floats(-0.05, 0.05),
            "v_FT": st.floats(-0.1, 0.1),
            "v_FN": st.floats(-0.1, 0.1),
        }
    )


def zero(expr):
    """Exactly zero: `cancel` decides for rational functions, `simplify`
    for the trigonometric ones."""
    e = sp.cancel(sp.together(expr))
    return e == 0 or sp.simplify(e) == 0


# -- Theorem 3: closed forms ----------------------------------------------------


@pytest.mark.parametrize("fields", ["exact", "paper"])
def test_theorem3_closed_forms_in_the_papers_arc_length(fields):
    """The proof's printed functions and differentials, recomputed with
    support friction in the fields (it drops out of every one)."""
    kw = dict(system="frictionless", fields=fields, coordinates="arc", friction=True)
    d = s**2 + rho**2
    assert zero(lie_derivatives("L_f u", **kw) - omega * r)
    assert zero(lie_derivatives("L_gN L_f u", **kw) - (-r * s / d))
    assert zero(lie_derivatives("L_gN L_f L_gN L_f u", **kw) - r * (r + h) * s * (s**2 - rho**2) / d**3)
    # dL_gN L_f u = (0, r (s^2 - rho^2)/(s^2 + rho^2)^2, 0, 0, 0, 0)
    row = lie_derivatives("L_gN L_f u", differentials=True, **kw)
    assert zero(row[1] - r * (s**2 - rho**2) / d**2) and all(e == 0 for i, e in enumerate(row) if i != 1)
    # dL_gN L_f L_gN L_f u at s = rho = (0, r (r+h)/(4 rho^4), 0, 0, 0, 0)
    row = lie_derivatives("L_gN L_f L_gN L_f u", differentials=True, **kw)
    assert zero(row[1].subs(s, rho) - r * (r + h) / (4 * rho**4)) and all(e == 0 for i, e in enumerate(row) if i != 1)
    # d/dv_T of L_f L_gN L_f u, and of L_f L_gN L_f L_gN L_f u at s = rho
    row = lie_derivatives("L_f L_gN L_f u", differentials=True, **kw)
    assert zero(row[3] - r * (s**2 - rho**2) / d**2)
    row = lie_derivatives("L_f L_gN L_f L_gN L_f u", differentials=True, **kw)
    assert zero(row[3].subs(s, rho) - r * (r + h) / (4 * rho**4))
    # At s = -rho the first set is singular as well (s^2 = rho^2), and the fallback works the same.
    assert zero(row[3].subs(s, -rho) - r * (r + h) / (4 * rho**4))
    # The summary names dL_f L_gT L_f L_gN L_f u instead: also independent at s = +-rho.
    row = lie_derivatives("L_f L_gT L_f L_gN L_f u", differentials=True, **kw)
    assert zero(row[3].subs(s, rho) + r / (2 * rho**3)) and zero(row[3].subs(s, -rho) - r / (2 * rho**3))


def test_theorem3_differentials_contain_no_friction():
    """The paper's remark after Theorem 3: none of the chosen differentials
    involves the friction integral Gamma or its derivatives."""
    for system in ("frictionless", "sliding", "rolling"):
        for which in ps.observability.rank.PAPER_SETS[system]:
            rows = lie_derivatives(paper_differentials(system, which), system, differentials=True)
            for word, row in rows.items():
                assert friction_order(sp.Add(*row)) is None, (system, word)
    # while the drift itself contains friction, and the differential of L_f^2 u its first derivatives
    assert friction_order(sp.Add(*symbolic_system().drift)) == 0
    assert friction_order(sp.Add(*lie_derivatives("L_f L_f u", differentials=True))) == 1


@given(states6())
@SETTINGS
def test_closed_forms_numerically_in_pushsense_angle(state):
    """Numeric differentials at random states equal the closed forms / r."""
    res = observability_rank("frictionless", state, PARAMS, differentials=["L_gN L_f u", "L_f L_gN L_f u"])
    rr, hh, ro, ss = PARAMS.r, PARAMS.h, PARAMS.rho, state["s"]
    d = ss**2 + ro**2
    rows = res.rows
    assert rows["L_gN L_f u"][1] == pytest.approx((ss**2 - ro**2) / d**2, rel=1e-12)
    assert rows["L_f L_gN L_f u"][3] == pytest.approx((ss**2 - ro**2) / d**2, rel=1e-12, abs=1e-12)
    lam = observability_rank("frictionless", state, PARAMS, differentials=["L_gN L_f L_gN L_f u"]).rows[
        "L_gN L_f L_gN L_f u"
    ]
    expected = (rr + hh) * ((3 * ss**2 - ro**2) / d**3 - 6 * ss**2 * (ss**2 - ro**2) / d**4)
    assert lam[1] == pytest.approx(expected, rel=1e-10, abs=1e-9)


# -- Theorem 3: rank 6 everywhere ---------------------------------------------------


@given(states6(), st.sampled_from([PARAMS0, PARAMS]))
@SETTINGS
def test_theorem3_rank_6_at_random_states(state, params):
    res = observability_rank("frictionless", state, params)
    assert res.rank == 6 and res.full_rank
    assert not res.uses_friction  # found among friction-free differentials (the paper's)
    paper = observability_rank("frictionless", state, params, differentials="paper")
    assert paper.rank == 6
    assert abs(paper.determinants["primary"]) > 0 or abs(paper.determinants["alternative"]) > 0


@pytest.mark.parametrize("sign", [1, -1])
def test_theorem3_at_s_equal_rho_needs_the_alternative_set(sign):
    state = {"u": 0.3, "s": sign * PARAMS.rho, "omega": 0.4, "v_T": 0.01, "v_FT": 0.02, "v_FN": 0.05}
    first = observability_rank("frictionless", state, PARAMS, differentials=paper_differentials("frictionless"))
    alt = observability_rank("frictionless", state, PARAMS, differentials=paper_differentials("frictionless", True))
    summ = observability_rank(
        "frictionless", state, PARAMS, differentials=paper_differentials("frictionless", "summary")
    )
    assert first.rank == 5 and alt.rank == 6 and summ.rank == 6
    # the fallback's s entry is r (r+h)/(4 rho^4), here / r (angle coordinates)
    assert alt.matrix[4][1] == pytest.approx((PARAMS.r + PARAMS.h) / (4 * PARAMS.rho**4), rel=1e-12)
    assert observability_rank("frictionless", state, PARAMS).rank == 6


def test_exact_and_printed_fields_differ_only_in_the_finger_rows():
    ex, pa = symbolic_system(fields="exact"), symbolic_system(fields="paper")
    assert ex.drift[:4] == pa.drift[:4] and pa.drift[4:] == (0, 0)
    assert ex.drift[4] == omega * v_FN and ex.drift[5] == -omega * v_FT
    assert ex.inputs == pa.inputs


def test_output_u_alone_and_galilean_invariance():
    """Without support friction, a constant world velocity added to finger
    and object changes nothing: the directions (v_T, v_FT) += c.T, v_FN +=
    c.N annihilate every differential from u, so u alone gives rank <= 4.
    Support friction breaks the symmetry: rank 6 from u alone."""
    sysm = symbolic_system(friction=False)
    lie = ps.observability.rank.LieDerivatives.of(sysm)
    words = [(), ("f",), ("f", "f"), ("gN", "f"), ("f", "f", "f"), ("gN", "f", "f"), ("f", "gN", "f"), ("gT", "f", "f")]
    for w in words:
        row = lie.differential(w, "u")
        assert zero(row[3] + row[4]) and zero(row[5]), w
    state = {"u": 1.6, "s": 0.004, "omega": 0.2, "v_T": 0.01, "v_FT": 0.0, "v_FN": 0.05}
    assert observability_rank("frictionless", state, PARAMS0, outputs=["u"], max_order=3).rank == 4
    res = observability_rank("frictionless", state, PARAMS, outputs=["u"], max_order=3)
    assert res.rank == 6 and res.uses_friction_derivatives


# -- the fields against the simulator ----------------------------------------------


def _compare_with_simulator(system, d, sigma=None):
    p = DiskPolygon.from_scenario(d)
    if sigma is not None:
        p = p.with_(sliding_sign=sigma)
    tr = ps.simulate(d)
    a_f = np.array(d["finger_motion"][0]["acceleration"])
    vf0 = np.array(d["finger_velocity"])
    T = lambda u: np.array([-math.sin(u), math.cos(u)])  # noqa: E731
    N = lambda u: -np.array([math.cos(u), math.sin(u)])  # noqa: E731

    def rhs(t, x):
        if system == "rolling":
            pp, state = p.with_(finger_velocity=tuple(vf0 + a_f * t)), x
        else:
            pp, state = p, x
        f = vector_fields(system, state, pp)
        return f["f"] + (a_f @ T(x[0])) * f["gT"] + (a_f @ N(x[0])) * f["gN"]

    changes = [e["t"] for e in tr.events if e["kind"] == "mode_change"]
    n = int(np.sum(tr.t < changes[0])) if changes else len(tr.t)
    assert n >= 10
    x0 = [tr.u[0], tr.s[0], tr.omega[0]]
    v_t = np.array([np.array([tr.vx[i], tr.vy[i]]) @ T(tr.u[i]) for i in range(n)])
    if system != "rolling":
        x0 += [v_t[0], vf0 @ T(tr.u[0]), vf0 @ N(tr.u[0])]
    sol = solve_ivp(rhs, (0, tr.t[n - 1]), x0, t_eval=tr.t[:n], rtol=1e-11, atol=1e-13, method="DOP853")
    assert set(tr.mode[:n]) == {system}
    np.testing.assert_allclose(sol.y[0], tr.u[:n], atol=1e-8)
    np.testing.assert_allclose(sol.y[1], tr.s[:n], atol=1e-9)
    np.testing.assert_allclose(sol.y[2], tr.omega[:n], atol=1e-7)
    if system != "rolling":
        np.testing.assert_allclose(sol.y[3], v_t, atol=1e-9)


@pytest.mark.parametrize("mu", [0.0, 0.3])
def test_fields_reproduce_the_simulator(mu):
    """Integrating f + a_FT g_T + a_FN g_N (friction from friction_integrals)
    reproduces pushsense.simulate in each mode, so the fields' conventions,
    and the derived sliding fields, are the simulator's."""
    w = 0.3
    base = dict(
        support_friction=mu,
        contact={"edge": 0, "s": 0.004, "u": math.pi / 2},
        finger_velocity=[0.0, 0.05],
        finger_motion=[{"duration": 0.2, "acceleration": [0.05, 0.25]}],
        duration=0.2,
    )
    _compare_with_simulator("frictionless", scenario(object_velocity={"omega": w, "v_t": 0.01}, **base))
    _compare_with_simulator(
        "rolling", scenario(contact_friction=3.0, object_velocity={"omega": w, "v_t": PARAMS.h * w}, **base)
    )
    # slip v_T - v_FT - h omega > 0: the force opposes it, sigma = -1; and the other way
    _compare_with_simulator(
        "sliding",
        scenario(contact_friction=0.15, object_velocity={"omega": w, "v_t": 0.02}, sample_rate=2000, **base),
        sigma=-1,
    )
    _compare_with_simulator(
        "sliding",
        scenario(contact_friction=0.15, object_velocity={"omega": w, "v_t": -0.01}, sample_rate=2000, **base),
        sigma=1,
    )


def test_sliding_input_field_is_the_papers():
    """The derived g_N equals the printed one of Section 5.2, whose "+-" is
    pushsense's -sigma, with tan(phi) = mu_c."""
    phi = sp.symbols("phi", positive=True)
    for sg in (1, -1):
        tan_phi = sp.sin(phi) / sp.cos(phi)
        g = [e.subs({F.sigma: sg, F.mu_c: tan_phi}) for e in symbolic_system("sliding").inputs["gN"]]
        pm = -sg
        den = s**2 * sp.cos(phi) + pm * h * s * sp.sin(phi) + rho**2 * sp.cos(phi)
        assert zero(g[2] - (-(s * sp.cos(phi) + pm * h * sp.sin(phi)) / den))
        assert zero(g[3] - pm * sp.sin(phi) * rho**2 / den)
        assert g[5] == 1 and g[0] == g[1] == g[4] == 0
    # mu_c = 0: sliding is the frictionless system
    for a, b in zip(symbolic_system("sliding").drift, symbolic_system("frictionless").drift):
        assert zero(a.subs(F.mu_c, 0) - b)


# -- Theorem 6 (rolling) ---------------------------------------------------------


@given(
    st.floats(-math.pi, math.pi),
    st.floats(GEO["s_min"], GEO["s_max"]),
    st.floats(-2, 2),
    st.sampled_from([PARAMS0, PARAMS]),
)
@SETTINGS
def test_theorem6_rolling_rank_3(u, s_, w, params):
    p = params.with_(finger_velocity=(0.01, 0.05))
    state = {"u": u, "s": s_, "omega": w}
    res = observability_rank("rolling", state, p, differentials="paper")
    assert res.rank == 3 and not res.uses_friction
    # rows du = (1, 0, 0), dL_f u = (0, 0, 1), dL_gT L_f u = (0, 2 h s / D^2, 0) (angle coordinates)
    dd = s_**2 + p.h**2 + p.rho**2
    assert res.determinants["primary"] == pytest.approx(-2 * p.h * s_ / dd**2, rel=1e-9, abs=1e-9)
    assert observability_rank("rolling", state, p).rank == 3


def test_theorem6_at_s_zero_uses_g_N():
    p = PARAMS.with_(finger_velocity=(0.0, 0.05))
    res = observability_rank("rolling", {"u": 1.5, "s": 0.0, "omega": 0.3}, p, differentials="paper")
    assert res.determinants["primary"] == 0.0 and res.determinants["alternative"] != 0.0 and res.rank == 3
    assert res.determinants["alternative"] == pytest.approx(1 / (p.h**2 + p.rho**2), rel=1e-12)
    assert zero(lie_derivatives("L_gT L_f u", "rolling", coordinates="arc") - (-r * h / (s**2 + h**2 + rho**2)))


# -- Theorem 8 (sliding) -----------------------------------------------------------


def test_theorem8_determinant_vanishes_only_at_tan_phi_equal_r_plus_h_over_rho():
    """Phi = L_gN L_f u and Lambda = L_gN L_f L_gN L_f u depend on s alone;
    the paper's two sets have determinants -Phi'^2 and -Lambda'^2, which
    vanish together only where the resultant of their numerators does."""
    mu = F.mu_c
    a = theorem8_analysis(1)
    assert set(a["critical_s"]) == {mu * h - rho, mu * h + rho}
    assert zero(a["Phi"] - (-(s - mu * h) / (rho**2 + s**2 - mu * h * s)))
    assert zero(a["det_primary"] + sp.diff(a["Phi"], s) ** 2)
    alt = sp.lambdify([s, r, h, rho, mu], a["det_alternative"])
    lam1 = sp.lambdify([s, r, h, rho, mu], sp.diff(a["Lambda"], s))
    rng = np.random.default_rng(1)
    for _ in range(20):
        x = rng.uniform([-0.03, 0.005, 0.005, 0.01, 0.0], [0.03, 0.02, 0.03, 0.03, 3.0])
        assert alt(*x) == pytest.approx(-(lam1(*x) ** 2), rel=1e-9)
    # at the root s* = rho + mu_c h of Phi': zero exactly at mu_c = (r + h)/rho
    assert zero(a["det_alternative_at_s_star"] + 4 * (r + h - mu * rho) ** 2 / (rho**2 * (2 * rho + mu * h) ** 6))
    # resultant: r + h + mu_c rho > 0; mu_c h = 2 rho puts the other root on the Painleve point D = 0
    assert zero(
        a["resultant"] + 4 * rho**6 * (mu * h - 2 * rho) * (mu * h + 2 * rho) * (r + h - mu * rho) * (r + h + mu * rho)
    )
    d = (rho**2 + s**2 - mu * h * s).subs(s, mu * h - rho).subs(mu, 2 * rho / h)
    assert zero(d)


@given(states6(), st.floats(0.0, 4.0), st.sampled_from([1, -1]), st.sampled_from([PARAMS0, PARAMS]))
@SETTINGS
def test_theorem8_sliding_rank_6_at_random_states(state, mu, sg, params):
    p = params.with_(contact_friction=mu, sliding_sign=sg)
    dd = p.rho**2 + state["s"] ** 2 - sg * mu * p.h * state["s"]
    if dd <= 0.05 * p.rho**2:  # at or past the Painleve point the sliding fields do not exist
        return
    assert observability_rank("sliding", state, p).rank == 6
    if abs(mu - p.theorem8_mu_c) > 1e-3:
        assert observability_rank("sliding", state, p, differentials="paper").rank == 6


def test_theorem8_rank_drops_there_and_only_there_along_a_sweep():
    crit = PARAMS.theorem8_mu_c
    grid = sorted(list(np.linspace(0.0, 4.0, 21)) + [crit, crit * (1 - 1e-4), crit * (1 + 1e-4)])
    for sg in (1, -1):
        sw = theorem8_sweep(PARAMS.with_(sliding_sign=sg), grid)
        at = np.isclose(sw["mu_c"], crit, rtol=1e-12, atol=0)
        assert list(sw["rank"][at]) == [5] and np.all(sw["rank"][~at] == 6)
        assert np.all(np.abs(sw["det_primary"]) < 1e-18)  # the primary set is singular at s* by construction
        formula = (
            -4
            * (PARAMS.r + PARAMS.h - sw["mu_c"] * PARAMS.rho) ** 2
            / (PARAMS.rho**2 * (2 * PARAMS.rho + sw["mu_c"] * PARAMS.h) ** 6)
        )
        np.testing.assert_allclose(sw["det_alternative"], formula, rtol=1e-8, atol=1e-12 * np.max(np.abs(formula)))


@pytest.mark.parametrize("w", [0.3, 0.0])
def test_theorem8_state_keeps_rank_6_through_other_differentials(w):
    """At the critical state the paper's differentials span only 5
    dimensions, but others (dL_f^2 u, or dL_gN L_f^2 u when omega = 0) give
    the sixth: the rank condition still holds there (Theorem 8 is only
    sufficient)."""
    mu = PARAMS0.theorem8_mu_c
    p = PARAMS0.with_(contact_friction=mu)
    state = {"u": 1.6, "s": p.rho + mu * p.h, "omega": w, "v_T": 0.02, "v_FT": 0.0, "v_FN": 0.05}
    assert observability_rank("sliding", state, p, differentials="paper").rank == 5
    full = observability_rank("sliding", state, p, max_order=3)
    assert full.rank == 6
    assert ("L_f L_f u" if w else "L_gN L_f L_f u") in full.differentials


# -- friction derivatives -----------------------------------------------------------


def irc_boundary_distance(obj, vx, vy, w):
    """Distance (m) from the instantaneous rotation centre (-v_y, v_x) / w
    to the polygon's boundary."""
    pts = np.asarray(ps.object_properties(obj)["outline"], float)
    if math.hypot(vx, vy) > 1e3 * abs(w):  # beyond a kilometre: no crossing
        return math.inf
    c = np.array([-vy / w, vx / w])
    d = math.inf
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        t = np.clip(np.dot(c - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        d = min(d, float(np.linalg.norm(c - (a + t * (b - a)))))
    return d


@given(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(-3, 3))
@settings(max_examples=15, deadline=None)
def test_friction_jet_obeys_euler_homogeneity(vx, vy, w):
    """I1, I2 are homogeneous of degree 0 in (v, omega): z.grad I = 0 and
    z.grad(d_j I) = -d_j I."""
    if math.hypot(vx, vy) + abs(w) * 0.03 < 1e-3:
        return
    obj = scenario()["object"]
    # I1, I2 are only C^1 where the instantaneous rotation centre crosses the
    # boundary: the finite-difference reference's stencils straddle it within
    # a tenth of rho of the boundary (a fresh clone's examples put it 37 um
    # and 0.6 mm away, with 1e-4 and 3e-4 relative errors).
    if abs(w) > 0 and irc_boundary_distance(obj, vx, vy, w) < 0.1 * ps.object_properties(obj)["rho"]:
        return
    jet = FiniteDifferenceJet()
    z = np.array([vx, vy, w])
    e = np.eye(3, dtype=int)
    first = jet(obj, [vx, vy], w, [tuple(x) for x in e])
    scale = np.abs(jet(obj, [vx, vy], w, [(0, 0, 0)])[(0, 0, 0)][1]) + 1e-6
    g2 = sum(z[i] * first[tuple(e[i])][1] for i in range(3))
    g1 = sum(z[i] * first[tuple(e[i])][0] for i in range(3))
    assert abs(g2) < 1e-7 * scale and np.all(np.abs(g1) < 1e-7 * 0.0017)
    for j in range(3):
        sec = jet(obj, [vx, vy], w, [tuple(e[i] + e[j]) for i in range(3)])
        lhs = sum(z[i] * sec[tuple(e[i] + e[j])][1] for i in range(3))
        dj = first[tuple(e[j])][1]
        assert abs(lhs + dj) < 1e-5 * (abs(dj) + scale / (abs(z[j]) + 1e-2))


def test_friction_derivative_source_is_swappable():
    calls = []

    def jet(obj, v, w, alphas):
        alphas = list(alphas)
        calls.append(alphas)
        return ps.observability.finite_difference_jet(obj, v, w, alphas)

    state = {"u": 1.6, "s": 0.004, "omega": 0.2, "v_T": 0.01, "v_FT": 0.0, "v_FN": 0.05}
    res = observability_rank("frictionless", state, PARAMS, differentials=["L_f L_f u"], friction_jet=jet)
    assert calls and (1, 0, 0) in calls[0]
    zero_jet = lambda obj, v, w, alphas: {a: (np.zeros(2), 0.0) for a in alphas}  # noqa: E731
    res0 = observability_rank("frictionless", state, PARAMS, differentials=["L_f L_f u"], friction_jet=zero_jet)
    frictionless = observability_rank("frictionless", state, PARAMS0, differentials=["L_f L_f u"])
    np.testing.assert_allclose(res0.matrix, frictionless.matrix, rtol=1e-12, atol=1e-15)
    assert not np.allclose(res.matrix, res0.matrix)


# -- the empirical Gramian ------------------------------------------------------------


def _push(**changes):
    d = scenario(
        support_friction=0.0,
        contact={"edge": 0, "s": 0.004, "u": math.pi / 2},
        object_velocity={"omega": 0.3, "v_t": PARAMS.h * 0.3},
        finger_velocity=[0.0, 0.05],
        finger_motion=[{"duration": 0.5, "acceleration": [0.05, 0.25]}],
        duration=0.5,
    )
    d.update(changes)
    return d


def test_gramian_of_a_generic_push_is_positive_definite():
    g = empirical_gramian(_push())
    assert g.coordinates == ["u", "s", "omega", "v_t"] and g.W.shape == (4, 4)
    np.testing.assert_allclose(g.W, g.W.T, rtol=1e-12)
    assert g.smallest > 1e-6 and g.relative_smallest > 1e-6 and not g.warnings
    # insensitive to eps: a derivative, not noise
    g2 = empirical_gramian(_push(), eps=1e-3)
    np.testing.assert_allclose(g2.singular_values, g.singular_values, rtol=1e-3)


def test_gramian_drops_when_rolling_removes_v_t():
    """With contact friction the push rolls: v_t is tied to omega by the
    no-slip condition (Theorem 6's state is (u, s, omega)), and a v_t
    perturbation is wiped out by the contact friction's impulse. The
    Gramian loses one dimension, along that impulse: (d omega, d v_t)
    against (-h / rho^2, 1)."""
    free = empirical_gramian(_push())
    rolling = empirical_gramian(_push(contact_friction=3.0))
    assert rolling.relative_smallest < 1e-6 * free.relative_smallest
    sv = rolling.singular_values
    assert sv[2] > 1e-4 * sv[0] and sv[3] < 1e-8 * sv[2]  # three directions stay, one is lost
    d = rolling.weakest_direction * np.array([rolling.scales[c] for c in rolling.coordinates])  # in SI
    assert abs(d[0]) < 1e-3 * abs(d[2]) and abs(d[1]) < 1e-3 * abs(d[3])
    assert d[3] / d[2] == pytest.approx(-(PARAMS.rho**2) / PARAMS.h, rel=0.1)


def test_gramian_from_rest_uses_the_pose_only():
    g = empirical_gramian(scenario())
    assert g.coordinates == ["u", "s"] and g.smallest > 0
    g = empirical_gramian(scenario(), coordinates=["s"])
    assert g.W.shape == (1, 1) and g.smallest > 0


def test_gramian_for_other_pairs():
    d = scenario(
        finger={"type": "ellipse", "a": 0.012, "b": 0.008},
        object={"type": "ellipse", "a": 0.03, "b": 0.018, "mass": 0.1},
        contact={"s": -1.2, "u": math.pi / 2},
    )
    g = empirical_gramian(d)
    assert g.scales["s"] == 1.0 and g.smallest > 0


# -- bad input ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: observability_rank("rolls", {}, PARAMS), "system"),
        (lambda: observability_rank("rolling", {"u": 0, "s": 0}, PARAMS), "state.omega"),
        (lambda: observability_rank("rolling", {"u": 0, "s": 0, "omega": float("nan")}, PARAMS), "state.omega"),
        (lambda: observability_rank("rolling", {"u": 0, "s": 0, "omega": 1, "w": 2}, PARAMS), "state"),
        (lambda: observability_rank("rolling", [0, 0], PARAMS), "state"),
        (lambda: observability_rank("rolling", [0, 0, 1], {"r": -1, "h": 0.01, "rho": 0.02}), "params.r"),
        (
            lambda: observability_rank(
                "rolling", [0, 0, 1], {"r": 0.01, "h": 0.01, "rho": 0.02, "support_friction": 0.3}
            ),
            "params.object",
        ),
        (lambda: observability_rank("rolling", [0, 0, 1], {"r": 0.01, "h": 0.01, "rho": 0.02, "size": 3}), "params"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS.with_(sliding_sign=0)), "params.sliding_sign"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, differentials=["L_q u"]), "differentials"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, differentials=["L_f v_FT"]), "differentials"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, outputs=["s"]), "outputs"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, max_order=-1), "max_order"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, fields="printed"), "fields"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, coordinates="m"), "coordinates"),
        (lambda: observability_rank("rolling", [0, 0, 1], PARAMS, rtol=2.0), "rtol"),
        (lambda: observability_rank("frictionless", [0, 0, 0, 0, 0, 0], PARAMS, outputs=["u"]), "state"),
        (
            lambda: DiskPolygon.from_scenario(
                scenario(finger={"type": "line", "normal": [0, 1]}, contact={"edge": 0, "u": 0.0})
            ),
            "finger.type",
        ),
        (lambda: DiskPolygon.from_scenario(scenario(), edge=9), "contact.edge"),
        (lambda: empirical_gramian(_push(), eps=0), "eps"),
        (lambda: empirical_gramian(_push(), eps="x"), "eps"),
        (lambda: empirical_gramian(_push(), coordinates=["theta"]), "coordinates"),
        (lambda: empirical_gramian(_push(), scales={"s": -1}), "scales.s"),
        (lambda: empirical_gramian(_push(), scales={"x": 1}), "scales"),
        (lambda: empirical_gramian(_push(contact={"edge": 0, "s": 0.004})), "contact"),
        (lambda: empirical_gramian(_push(support_friction=-1)), "support_friction"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.").replace("[", r"\[")):
        call()
