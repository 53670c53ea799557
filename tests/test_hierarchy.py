"""The hierarchy beyond Theorem 1: published values, the exact margin, soundness, verification.

Every form is reached through the one engine, :mod:`lessonlib.lmi` (``variant="wirtinger"``
or ``"legendre"``, ``order=N``); the forms' own modules only write the LMIs and verify.
"""

import itertools
import math

import numpy as np
import pytest
from lessonlib.exact import spectrum
from lessonlib.exact.crossings import uniform_delay_margin

from lessonlib import MultiAgentSystem, examples, graphs, lmi
from lessonlib.design import delay_gain
from lessonlib.hierarchy import legendre, wirtinger


def bound(system, mu, variant, order, structure="kron", tol=1e-3, alpha_max=100.0, **kw):
    """The largest certified uniform (or given ``direction``) scale of a form, by lmi."""
    return lmi.max_delay(system, mu, kw.pop("direction", None), variant, structure, tol,
                         alpha_max, order=order, **kw)

A_BENCH = np.array([[-2.0, 0.0], [0.0, -0.9]])
AD_BENCH = np.array([[-1.0, 0.0], [-1.0, -1.0]])


def two_agent(A, BK):
    """Two agents, agent 2 listening to agent 1: z' = A z - BK z(t - tau) (Lbar = 1)."""
    return MultiAgentSystem(A, np.eye(len(A)), BK, graphs.directed_path(2))


@pytest.fixture(scope="module")
def bench():
    """x' = A x + A_d x(t - tau) as z' = A z - BK z(t - tau) with B = I, K = -A_d."""
    return two_agent(A_BENCH, -AD_BENCH)


@pytest.fixture(scope="module")
def bench_exact(bench):
    """The exact constant-delay margin of the benchmark, from the characteristic roots."""
    return float(spectrum.delay_margin(bench))


# ------------------------------------------------------------- published values
# Jensen (order 0): h = 4.47 for constant delay, as printed by E. Fridman and U. Shaked,
# "An improved stabilization method for linear time-delay systems", IEEE TAC 47(11), 2002,
# Example 1, and by M. Wu, Y. He, J.-H. She and G.-P. Liu, Automatica 40(8), 2004, Table 1
# (the same figures tests/test_lmi.py checks Theorem 1 against); 4.472 to three decimals.
# Wirtinger (order 1): 6.059 is the constant-delay bound of A. Seuret and F. Gouaisbaut,
# "Wirtinger-based integral inequality: application to time-delay systems", Automatica 49(9),
# 2013, for this benchmark; the table itself could not be consulted here, so the figure is the
# one quoted for that paper in the project brief, and it is reproduced to 4 digits below.
# Tolerance: half a unit of the last printed digit plus the bisection tolerance.
PUBLISHED_CONSTANT = [(0, 4.472, 5e-4), (1, 6.059, 5e-4)]


@pytest.mark.parametrize("order, h, digits", PUBLISHED_CONSTANT)
def test_legendre_reproduces_published_constant_delay_bounds(bench, order, h, digits):
    tol = 1e-4
    got = bound(bench, 0.0, "legendre", order, tol=tol, alpha_max=20.0, certify="point")
    assert abs(got - h) <= digits + tol
    # with one delay, orders 0 and 1 need no extra LMI at h = 0: the segment gives the same
    seg = bound(bench, 0.0, "legendre", order, tol=tol, alpha_max=20.0)
    assert abs(seg - got) <= 2 * tol


def test_wirtinger_order_0_at_mu_0_is_jensen(bench):
    # with mu = 0 the time-varying Jensen + reciprocal convexity form reaches the constant-delay
    # Jensen bound 4.472 (above): the box with tau' <= 0 costs nothing here
    got = bound(bench, 0.0, "wirtinger", 0, tol=1e-4, alpha_max=20.0)
    assert abs(got - 4.472) <= 5e-4 + 1e-4


@pytest.mark.parametrize("mu, theorem1_published", [(0.1, 3.604), (0.5, 2.008), (0.9, 1.180)])
def test_reciprocal_convexity_improves_on_the_published_jensen_bounds(bench, bench_exact, mu,
                                                                      theorem1_published):
    """Published time-varying values for the reciprocally convex forms could not be retrieved.

    What can be checked: both orders certify at least the published Jensen bounds of
    Wu, He, She & Liu 2004 (Table 1), order 1 at least order 0 where measured, and nothing
    exceeds the exact constant-delay margin (the certified set contains constant delays).
    """
    h0 = bound(bench, mu, "wirtinger", 0, alpha_max=20.0)
    h1 = bound(bench, mu, "wirtinger", 1, alpha_max=20.0)
    assert theorem1_published - 1e-3 <= h0 <= h1 + 1e-3
    assert h1 < bench_exact


# ------------------------------------------------------------- the hierarchy
def test_hierarchy_is_non_decreasing_and_approaches_the_exact_margin(bench, bench_exact):
    assert bench_exact == pytest.approx(6.1725, abs=1e-4)  # the classical figure, computed
    tol = 1e-4
    for certify in ("point", "segment"):
        bounds = [bound(bench, 0.0, "legendre", N, tol=tol, alpha_max=20.0, certify=certify)
                  for N in range(5)]
        assert all(b2 >= b1 - tol for b1, b2 in itertools.pairwise(bounds))
        assert bounds[-1] <= bench_exact
        assert bench_exact - bounds[-1] < 2e-3  # N = 4 is within 0.03 % of the exact margin
        assert bounds[2] > bounds[1] + 0.05  # N = 2 is a real step beyond Wirtinger


def test_certified_set_along_a_ray_is_an_interval(bench):
    """Bisection assumes it; for the segment semantics it is proved, check it on a grid."""
    h = bound(bench, 0.0, "legendre", 2, alpha_max=20.0)
    for a in np.linspace(0.05, 1.0, 8) * h:
        assert lmi.check(bench, a, 0.0, "legendre", order=2).feasible
    for a in (1.02 * h, 1.2 * h, 1.5 * h):
        assert not lmi.check(bench, a, 0.0, "legendre", order=2).feasible


def test_climbing_the_hierarchy_finds_the_same_bound_as_a_plain_search(bench):
    """max_delay of order N starts from order N - 1's bound (lmi.climb); a bisection from
    scratch with the same engine lands within the tolerance of it."""
    tol = 1e-3
    for N in (1, 2):
        climbed = bound(bench, 0.0, "legendre", N, tol=tol, alpha_max=20.0)
        engine = lmi.compiled(bench, "legendre", order=N)
        plain = lmi.bisect(lambda a, e=engine: e.check(a, 0.0).feasible, tol, 20.0).alpha
        assert abs(climbed - plain) <= tol
        assert engine.check(climbed, 0.0).feasible


# ------------------------------------------------------------- soundness
FORMS = [("legendre", N, s) for N in (0, 1, 2) for s in ("kron", "full")] + \
        [("wirtinger", N, s) for N in (0, 1) for s in ("kron", "full")]


def random_system(seed):
    """Three scalar agents, a spanning tree from agent 1 and one random extra edge (r = 3).

    Drawn until the delay-free consensus holds. Three edges keep the 2^r corners of the
    Wirtinger form at 8.
    """
    rng = np.random.default_rng(seed)
    extra = [(0, 1), (0, 2), (1, 2), (2, 0)]
    while True:
        adj = np.zeros((3, 3))
        adj[1, 0], adj[2, 1] = rng.uniform(0.5, 1.5, 2)
        i, j = extra[rng.integers(len(extra))]
        adj[i, j] = rng.uniform(0.3, 1.5)
        s = MultiAgentSystem([[rng.uniform(-1.0, 0.5)]], [[1.0]], [[rng.uniform(0.5, 2.0)]], adj)
        rel = s.relative_system
        if np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max() < -0.05:
            return s


def assert_sound(system, form, order, structure, tol=1e-3):
    mu = 0.0
    h = bound(system, mu, form, order, structure, tol=tol, alpha_max=10.0)
    exact = float(uniform_delay_margin(system)[0])
    assert h <= exact, (form, order, structure, h, exact)
    if 0 < h < math.inf:
        assert lmi.check(system, h, mu, form, structure, order=order).feasible
        assert spectrum.spectral_abscissa(system, np.full(system.r, h)) < 0
    return h, exact


def random_pair(seed):
    """Two agents with two states each, z' = A z - BK z(t - tau) stable without delay."""
    rng = np.random.default_rng(seed)
    while True:
        A, BK = rng.normal(size=(2, 2)), rng.normal(size=(2, 2))
        if np.linalg.eigvals(A - BK).real.max() < -0.1:
            return two_agent(A, BK)


# Wirtinger order 1 with full matrices on three agents (8 corner LMIs) costs ~1 s per solve in
# Clarabel even with scalar agents; it is checked on the two-agent systems instead.
CHEAP_FORMS = [f for f in FORMS if not (f[0] == "wirtinger" and f[1] == 1 and f[2] == "full")]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_form_is_below_the_exact_limit_on_random_networks(seed):
    s = random_system(seed)
    for form, order, structure in CHEAP_FORMS:
        assert_sound(s, form, order, structure, tol=3e-3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_form_is_below_the_exact_limit_on_random_two_agent_systems(seed):
    s = random_pair(seed)
    for form, order, structure in FORMS:
        assert_sound(s, form, order, structure, tol=3e-3)


@pytest.mark.parametrize("form, order, structure", [f for f in FORMS
                                                    if f[2] == "kron" or f[1] == 0])
def test_every_form_is_below_the_exact_limit_on_the_repaired_example(form, order, structure):
    h, _ = assert_sound(examples.repaired().system, form, order, structure, tol=1e-2)
    assert h > 0.1  # and each form does certify something


def test_full_structure_reaches_95_percent_of_the_exact_limit():
    s = examples.repaired().system
    exact = float(uniform_delay_margin(s)[0])
    h = bound(s, 0.0, "legendre", 1, "full")
    assert 0.95 * exact <= h <= exact
    # the kron structure is bounded far below, whatever the order (docs/hierarchy.md §5)
    assert bound(s, 0.0, "legendre", 2, "kron") < 0.6 * exact


# ------------------------------------------------------------- verification
@pytest.mark.parametrize("form, order, structure", [("legendre", 2, "kron"),
                                                    ("legendre", 1, "full"),
                                                    ("wirtinger", 1, "kron"),
                                                    ("wirtinger", 0, "full")])
def test_numpy_lmis_equal_the_cvxpy_lmis(form, order, structure):
    """The solver's LMIs (the form's cvxpy model) and the verifier's (its own numpy assembly)
    are separate codes: at the matrices the engine found they agree entry by entry."""
    s = examples.repaired().system
    taubar, mu = np.array([0.15, 0.1, 0.12]), np.zeros(3)
    res = lmi.check(s, taubar, mu, form, structure, order=order)
    assert res.feasible and res.verdict.proven
    model = lmi.compiled(s, form, structure, order=order).model
    for name, X in res.certificate.matrices().items():
        model.matrices[name].value = X
    for name, value in model.values(taubar, mu).items():
        model.parameters[name].value = value
    mats = res.certificate.matrices()
    if form == "legendre":
        dense = [legendre.lmi_matrices(s, mats, np.array(v) * taubar, structure, order)
                 for v in legendre.corners(3, "segment", order)]
    else:
        dense = wirtinger.lmi_matrices(s, mats, taubar, mu, structure, order)
    assert len(model.lmis) == len(dense)
    for expr, B in zip(model.lmis, dense, strict=True):
        np.testing.assert_allclose(expr.value, B, atol=1e-9 * max(1.0, np.abs(B).max()))


@pytest.mark.parametrize("form, order", [("legendre", 1), ("wirtinger", 1)])
def test_verify_rejects_a_tampered_certificate(form, order):
    s = examples.repaired().system
    res = lmi.check(s, 0.15, 0.0, form, "kron", order=order)
    assert res.feasible and res.verification.passed
    module = legendre if form == "legendre" else wirtinger
    mats = res.certificate.matrices()
    assert module.verify(s, mats, 0.15, 0.0, "kron", order).passed
    assert lmi.verify(s, res.certificate, 0.15, 0.0).passed  # the engine's dispatch
    bad = dict(mats, R1=10 * mats["R1"])  # breaks the LMI, keeps every matrix positive
    assert not module.verify(s, bad, 0.15, 0.0, "kron", order).passed
    worse = dict(mats, P=-mats["P"])
    assert not module.verify(s, worse, 0.15, 0.0, "kron", order).passed
    # the same certificate does not pass at a much larger delay
    assert not module.verify(s, mats, 1.5, 0.0, "kron", order).passed
    assert not lmi.verify(s, res.certificate, 1.5, 0.0).passed


def test_models_are_dpp():
    s = examples.repaired().system
    for form, order in (("legendre", 0), ("legendre", 2), ("wirtinger", 0), ("wirtinger", 1)):
        for structure in ("kron", "full"):
            assert lmi.form_model(s, form, structure, order).problem.is_dpp()


# ------------------------------------------------------------- bad inputs
def test_bad_inputs_raise_clear_errors(bench):
    def check(taubar, mu, variant, structure="kron", **kw):
        return lmi.check(bench, taubar, mu, variant, structure, **kw)

    with pytest.raises(ValueError, match="structure"):
        check(1.0, 0.0, "legendre", "diagonal", order=1)
    with pytest.raises(ValueError, match="order"):
        check(1.0, 0.0, "legendre", order=-1)
    with pytest.raises(ValueError, match="order"):
        check(1.0, 0.0, "legendre", order=1.5)
    with pytest.raises(ValueError, match=r"orders 0\.\.1"):
        check(1.0, 0.0, "wirtinger", order=2)
    with pytest.raises(ValueError, match="has no order"):
        check(1.0, 0.0, "sound", order=1)
    with pytest.raises(ValueError, match="constant delays only"):
        check(1.0, 0.3, "legendre", order=1)
    with pytest.raises(ValueError, match="mu_1"):
        check(1.0, 1.0, "wirtinger", order=1)
    with pytest.raises(ValueError, match="mu_1"):
        check(1.0, -0.1, "wirtinger", order=1)
    with pytest.raises(ValueError, match="taubar_1"):
        check(-1.0, 0.0, "wirtinger", order=1)
    with pytest.raises(ValueError, match="certify"):
        check(1.0, 0.0, "legendre", order=1, certify="everything")
    with pytest.raises(ValueError, match="applies to variant='legendre' only"):
        check(1.0, 0.0, "wirtinger", order=1, certify="point")
    with pytest.raises(ValueError, match="variant must be one of"):
        check(1.0, 0.0, "bessel")
    with pytest.raises(ValueError, match="variant"):
        delay_gain(bench.A, bench.B, bench.adjacency, 0.0, variant="paper")
    with pytest.raises(ValueError, match="constant delays only"):
        delay_gain(bench.A, bench.B, bench.adjacency, 0.5)


# ------------------------------------------------------------- a gain designed for delay
@pytest.mark.parametrize("example", [examples.repaired, examples.paper_alternative])
def test_designed_gain_certifies_more_than_the_given_gain(example):
    ex = example()
    s = ex.system
    given = bound(s, 0.0, "legendre", 1)
    # one point of the line search on eps (the best of the default grid here): the claims
    # below hold for the gain it gives, whatever the grid
    res = delay_gain(s.A, s.B, s.adjacency, 0.0, structure="kron", order=1,
                     epsilons=(2.5,), tol=1e-3)
    assert res.certified > given + 0.05
    assert res.design_bound <= res.certified + 1e-3 <= res.exact + 1e-3
    # re-checked from scratch with the designed gain
    assert lmi.check(res.system, res.certified, 0.0, "legendre", order=1).feasible
    assert np.array_equal(res.system.K, res.K)
    assert res.exact == pytest.approx(float(uniform_delay_margin(res.system)[0]))


@pytest.mark.parametrize("example", [examples.repaired, examples.paper_alternative])
def test_designed_gain_keeps_the_required_decay_rate(example):
    s = example().system
    given = bound(s, 0.0, "legendre", 1)
    res = delay_gain(s.A, s.B, s.adjacency, 0.0, structure="kron", order=1, decay_rate=0.4,
                     epsilons=(0.4,), tol=1e-3)
    rel = res.system.relative_system
    rate = -np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max()
    assert rate >= 0.4 - 1e-6
    assert given < res.certified <= res.exact
    assert res.design_bound <= res.certified + 1e-3


def test_design_model_is_dpp():
    from lessonlib.design import design_model
    s = examples.repaired().system
    for structure in ("kron", "full"):
        assert design_model(s, structure, 1, "segment")[0].is_dpp()
