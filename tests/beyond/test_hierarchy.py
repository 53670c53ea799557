"""The forms beyond Theorem 1 and the gain designed for delay: published values, the exact
limits, nesting, numpy verification, cost guards and bad inputs.

Every form is an object passed to the one engine (``lmi.check``, ``lmi.max_delay``). The
exact limits come from outside the LMI code: the characteristic roots by Chebyshev
collocation (``spectral_abscissa`` below, checked on Hayes 1950), and two classical figures.
"""

import importlib.util
import itertools
import subprocess
import sys

import numpy as np
import pytest

from lessonlib import MultiAgentSystem, _guard, examples, graphs, lmi
from lessonlib.beyond import hierarchy
from lessonlib.beyond.design import delay_gain
from lessonlib.beyond.hierarchy import Legendre, Wirtinger, bessel_legendre_bounds, climb

A_BENCH = np.array([[-2.0, 0.0], [0.0, -0.9]])
AD_BENCH = np.array([[-1.0, 0.0], [-1.0, -1.0]])
#: The benchmark's exact constant-delay margin (the classical 6.1725..., confirmed below by
#: the roots) and the repaired example's exact uniform limit.
BENCH_EXACT = 6.17258
REPAIRED_EXACT = 0.36887


def two_agent(A, BK):
    """Two agents, agent 2 listening to agent 1: z' = A z - BK z(t - tau) (Lbar = 1)."""
    return MultiAgentSystem(A, np.eye(len(A)), BK, graphs.path(2))


@pytest.fixture(scope="module")
def bench():
    """x' = A x + A_d x(t - tau) as two agents, B = I, K = -A_d."""
    return two_agent(A_BENCH, -AD_BENCH)


def spectral_abscissa(system, taus, M=24):
    """Rightmost real part of the roots of eq. (7) with constant delays ``taus``.

    Chebyshev collocation of the solution operator's generator on [-max tau, 0] (Breda, Maset
    & Vermiglio 2005; Trefethen 2000's differentiation matrix), independent of lessonlib.
    """
    rel = system.relative_system
    d, taus = rel.d, np.broadcast_to(np.asarray(taus, dtype=float), (rel.r,))
    h = taus.max()
    if h == 0:
        return np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max()
    x = np.cos(np.pi * np.arange(M + 1) / M)
    theta = h * (x - 1) / 2
    c = np.r_[2.0, np.ones(M - 1), 2.0] * (-1.0) ** np.arange(M + 1)
    D = np.outer(c, 1 / c) / (x[:, None] - x[None, :] + np.eye(M + 1))
    D = (D - np.diag(D.sum(axis=1))) * 2 / h
    w = (-1.0) ** np.arange(M + 1) * np.r_[0.5, np.ones(M - 1), 0.5]

    def lagrange(t):
        diff = t - theta
        if np.any(np.isclose(diff, 0, atol=1e-14)):
            return np.isclose(diff, 0, atol=1e-14).astype(float)
        return (w / diff) / (w / diff).sum()

    G = np.kron(D, np.eye(d))
    G[:d] = np.kron(np.eye(M + 1)[0], rel.A0) + sum(
        np.kron(lagrange(-taus[k]), rel.Ak[k]) for k in range(rel.r))
    return np.linalg.eigvals(G).real.max()


def test_the_root_oracle_reproduces_the_exact_limits():
    hayes = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.path(2))  # z' = -z(t - tau)
    bench = two_agent(A_BENCH, -AD_BENCH)
    for system, limit, step in ((hayes, np.pi / 2, 1e-3), (bench, BENCH_EXACT, 1e-4),
                                (examples.repaired().system, REPAIRED_EXACT, 1e-4)):
        assert spectral_abscissa(system, limit - step) < 0 < spectral_abscissa(system, limit + step)


def assert_segment_stable(system, h, direction=None, points=8):
    """Every constant delay a h d, 0 <= a <= 1, is stable (what segment/box certify)."""
    d = np.ones(system.r) if direction is None else np.asarray(direction)
    for a in np.linspace(0.0, 1.0, points):
        assert spectral_abscissa(system, a * h * d) < 0, (a, h)


# ------------------------------------------------------------- published values
# Jensen (order 0): 4.47 for a constant delay, E. Fridman and U. Shaked (2002), Example 1;
# Wirtinger (order 1): 6.059, A. Seuret and F. Gouaisbaut (2013), with their condition for
# the delay itself (certify="point"). Tolerance: half a unit of the last printed digit plus
# the bisection's tolerance.
@pytest.mark.parametrize("form, published, half_unit", [(Legendre(0, "point"), 4.47, 5e-3),
                                                         (Legendre(1, "point"), 6.059, 5e-4),
                                                         (Wirtinger(0), 4.47, 5e-3)])
def test_published_constant_delay_bounds(bench, form, published, half_unit):
    tol = 1e-4
    got = lmi.max_delay(bench, 0.0, variant=form, tol=tol, alpha_max=20.0)
    assert abs(got - published) <= half_unit + tol
    assert got.decided and not got.capped


@pytest.mark.parametrize("mu, jensen", [(0.1, 3.604), (0.5, 2.008), (0.9, 1.180)])
def test_reciprocal_convexity_improves_on_the_published_jensen_bounds(bench, mu, jensen):
    """Wu, He, She & Liu 2004, Table 1: Jensen-type bounds for tau' <= mu. The reciprocally
    convex forms certify at least as much, order 1 at least order 0, and (the certified set
    holds every constant delay below the bound) nothing above the exact constant-delay limit."""
    tol = 1e-3
    h0 = lmi.max_delay(bench, mu, variant=Wirtinger(0), tol=tol, alpha_max=20.0)
    h1 = lmi.max_delay(bench, mu, variant=Wirtinger(1), tol=tol, alpha_max=20.0)
    assert jensen - tol <= h0 <= h1 + tol
    assert h1 < BENCH_EXACT


def test_the_hierarchy_rises_to_the_exact_limit_and_never_above(bench):
    tol = 1e-4
    for certify in ("point", "segment"):
        bounds = [lmi.max_delay(bench, 0.0, variant=Legendre(N, certify), tol=tol,
                                alpha_max=20.0) for N in range(5)]
        assert all(b2 >= b1 - tol for b1, b2 in itertools.pairwise(bounds))
        assert bounds[-1] <= BENCH_EXACT
        assert BENCH_EXACT - bounds[-1] < 2e-3  # N = 4: within 0.03 % of the exact limit
        assert bounds[2] > bounds[1] + 0.05  # N = 2 is a real step beyond Wirtinger
    assert_segment_stable(bench, bounds[-1])


def test_climbing_finds_the_bound_a_plain_search_finds(bench):
    tol = 1e-3
    for N in (1, 2, 3):
        climbed = climb(bench, Legendre(N), tol=tol, alpha_max=20.0)
        plain = lmi.max_delay(bench, 0.0, variant=Legendre(N), tol=tol, alpha_max=20.0)
        assert abs(climbed - plain) <= tol
        assert lmi.check(bench, float(climbed), 0.0, Legendre(N)).feasible
        assert not lmi.check(bench, float(climbed) + 2 * tol, 0.0, Legendre(N)).feasible


# ------------------------------------------------------------- the repaired example
# Measured with tol 1e-3 (docs/hierarchy.md §5): (order, structure) -> uniform bound, mu = 0.
REPAIRED = {(0, "kron"): 0.1465, (0, "full"): 0.3334, (1, "kron"): 0.2020,
            (1, "full"): 0.3679, (2, "kron"): 0.2070}


def test_the_repaired_example_per_order_and_structure():
    s, tol = examples.repaired().system, 1e-3
    got = {key: climb(s, Legendre(key[0]), structure=key[1], tol=tol) for key in REPAIRED}
    for key, value in REPAIRED.items():
        assert abs(got[key] - value) <= tol, (key, got[key])
        assert got[key] <= REPAIRED_EXACT
    assert got[0, "kron"] <= got[1, "kron"] <= got[2, "kron"] + tol  # nested in N
    assert got[0, "full"] <= got[1, "full"]
    assert got[2, "kron"] < 0.6 * REPAIRED_EXACT  # the I kron X wall (§5)
    assert got[1, "full"] >= 0.99 * REPAIRED_EXACT  # the full structure closes the gap
    assert_segment_stable(s, got[1, "full"])
    assert lmi.max_delay(s, 0.0, variant=Wirtinger(0), tol=tol) == pytest.approx(0.1465,
                                                                                 abs=tol)


# ------------------------------------------------------------- soundness on random systems
def random_system(seed):
    """Three scalar agents, a spanning tree from agent 1 and one random extra edge (r = 3),
    stable without delay."""
    rng = np.random.default_rng(seed)
    while True:
        adj = np.zeros((3, 3))
        adj[1, 0], adj[2, 1] = rng.uniform(0.5, 1.5, 2)
        i, j = [(0, 1), (0, 2), (1, 2), (2, 0)][rng.integers(4)]
        adj[i, j] = rng.uniform(0.3, 1.5)
        s = MultiAgentSystem([[rng.uniform(-1.0, 0.5)]], [[1.0]], [[rng.uniform(0.5, 2.0)]], adj)
        if spectral_abscissa(s, 0.0) < -0.05:
            return s


def random_pair(seed):
    """Two agents with two states, z' = A z - BK z(t - tau), stable without delay."""
    rng = np.random.default_rng(seed)
    while True:
        A, BK = rng.normal(size=(2, 2)), rng.normal(size=(2, 2))
        if np.linalg.eigvals(A - BK).real.max() < -0.1:
            return two_agent(A, BK)


FORMS = [Legendre(N) for N in (0, 1, 2)] + [Wirtinger(0), Wirtinger(1)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_form_is_sound_on_random_networks(seed):
    s = random_system(seed)
    for form, structure in itertools.product(FORMS, ("kron", "full")):
        if form == Wirtinger(1) and structure == "full":
            continue  # 8 corner LMIs with full matrices: seconds per check; on pairs below
        h = lmi.max_delay(s, 0.0, variant=form, structure=structure, tol=3e-3, alpha_max=10.0)
        assert h.decided
        if h > 0:
            assert_segment_stable(s, h, points=5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_form_is_sound_on_random_pairs(seed):
    s = random_pair(seed)
    for form in FORMS:
        h = lmi.max_delay(s, 0.0, variant=form, tol=3e-3, alpha_max=10.0)
        if h > 0:
            assert_segment_stable(s, h, points=5)


# ------------------------------------------------------------- verification
@pytest.mark.parametrize("form, structure", [(Legendre(2), "kron"), (Legendre(1), "full"),
                                             (Wirtinger(1), "kron"), (Wirtinger(0), "full")])
def test_numpy_verifies_what_the_solver_found_and_rejects_tampering(form, structure):
    s = examples.repaired().system
    taubar, mu = np.array([0.15, 0.1, 0.12]), np.zeros(3)
    res = lmi.check(s, taubar, mu, form, structure)
    assert res.feasible and res.verdict.proven and res.verification.passed
    found = res.certificate
    # the solver's LMIs (cvxpy, permutation embedding) and numpy's (explicit blocks) agree
    engine = lmi.compiled(s, form, structure)
    worst = max(np.linalg.eigvalsh((L.value + L.value.T) / 2).max() for L in engine.model.negative)
    assert worst == pytest.approx(res.verification.max_lmi_eig, rel=1e-6)
    assert form.verify(s, found, taubar, mu, structure).passed
    assert not form.verify(s, found | {"R1": 10 * found["R1"]}, taubar, mu, structure).passed
    assert not form.verify(s, found | {"P": -found["P"]}, taubar, mu, structure).passed
    assert not form.verify(s, found, 10 * taubar, mu, structure).passed
    if isinstance(form, Wirtinger):  # the slack X_k is the off-diagonal block of Y_k
        Y = found["Y1"].copy()
        half = len(Y) // 2
        Y[:half, half:] = Y[half:, :half] = 2 * Y[:half, :half]  # X_k = 2 Rt_k: Y_k indefinite
        assert not form.verify(s, found | {"Y1": Y}, taubar, mu, structure).passed


def test_the_two_kron_embeddings_agree():
    s = examples.repaired().system  # N - 1 = 2 copies, n = 2
    rng = np.random.default_rng(0)
    for blocks, symmetric in ((3, True), (2, False)):
        X, embedded = hierarchy._variable("X", blocks, s, "kron", symmetric)
        value = rng.normal(size=X.shape)
        X.value = (value + value.T) / 2 if symmetric else value
        np.testing.assert_array_equal(embedded.value, hierarchy._embed(X.value, blocks, s, "kron"))


def test_models_are_dpp():
    s = examples.repaired().system
    for form in (Legendre(0), Legendre(2, "box"), Wirtinger(0), Wirtinger(1)):
        for structure in ("kron", "full"):
            assert lmi.Engine(s, form, structure).problem.is_dpp()


def test_bessel_legendre_bounds_increase_to_the_integral():
    integral, bounds = bessel_legendre_bounds(lambda u: np.sin(2 * np.pi * u), 1.0, 6)
    assert integral == pytest.approx(0.5, abs=1e-12)
    assert np.all(np.diff(bounds) >= -1e-15) and bounds[-1] < integral
    assert bounds[0] == pytest.approx(0.0, abs=1e-15)  # Jensen sees nothing of a full period
    # order N is exact for a derivative of degree N, and not below it
    integral, bounds = bessel_legendre_bounds(lambda u: 1 - 3 * u ** 2, 2.0, 3)
    assert bounds[2] == pytest.approx(integral, rel=1e-12) and bounds[1] < 0.99 * integral


# ------------------------------------------------------------- cost guards and bad inputs
def test_a_form_too_large_is_refused_by_size_before_anything_is_built(monkeypatch):
    ring = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.ring(12))  # r = 12: 4096 corners
    assert ring.r == 12
    sides, _ = Wirtinger(1).sizes(ring, "kron")
    assert len(sides) == 4096 + 12 and sides[0] == 49 * 11

    def never(*args):
        raise AssertionError("the model was built")

    monkeypatch.setattr(Wirtinger, "model", never)
    with pytest.raises(_guard.TooLarge, match="wirtinger N=1/kron"):
        lmi.check(ring, 0.1, 0.0, Wirtinger(1))
    with pytest.raises(_guard.TooLarge):
        lmi.max_delay(ring, 0.0, variant=Wirtinger(1))


def test_bad_inputs_raise_clear_errors(bench):
    with pytest.raises(ValueError, match=r"orders 0 \(Jensen\) and 1"):
        Wirtinger(2)
    for bad in (-1, 1.5, "1", True):
        with pytest.raises(ValueError, match="order"):
            Wirtinger(bad)
        with pytest.raises(ValueError, match="order"):
            Legendre(bad)
    with pytest.raises(ValueError, match="order"):
        Legendre(hierarchy._MAX_ORDER + 1)
    with pytest.raises(ValueError, match="certify"):
        Legendre(1, "everything")
    with pytest.raises(ValueError, match="constant delays only"):
        lmi.check(bench, 1.0, 0.3, Legendre(1))
    with pytest.raises(ValueError, match="structure"):
        lmi.check(bench, 1.0, 0.0, Legendre(1), "diagonal")
    with pytest.raises(ValueError, match="mu_1"):
        lmi.check(bench, 1.0, 1.0, Wirtinger(1))
    with pytest.raises(ValueError, match="taubar_1"):
        lmi.check(bench, -1.0, 0.0, Wirtinger(0))
    with pytest.raises(ValueError, match="Legendre form"):
        climb(bench, Wirtinger(1))
    assert Legendre(2.0) == Legendre(2) and hash(Wirtinger(1.0)) == hash(Wirtinger(1))


# ------------------------------------------------------------- a gain designed for delay
def decay(system):
    rel = system.relative_system
    return -np.linalg.eigvals(rel.A0 + rel.Ak.sum(axis=0)).real.max()


@pytest.mark.parametrize("example", [examples.repaired, examples.paper_alternative])
def test_the_designed_gain_certifies_more_and_keeps_the_decay_rate(example):
    s, tol = example().system, 1e-3
    given = lmi.max_delay(s, 0.0, variant=Legendre(1), tol=tol)
    res = delay_gain(s.A, s.B, s.adjacency, 0.0, order=1, decay_rate=0.4, epsilons=(0.4,),
                     tol=tol)
    assert res.certified > given + 5 * tol  # under the same form, re-checked from scratch
    assert res.certified.decided and not res.certified.capped
    assert res.design_bound <= res.certified + tol  # the design restricts the analysis
    assert decay(res.system) >= 0.4 - 1e-9
    assert np.array_equal(res.system.K, res.K) and res.form == Legendre(1)
    assert lmi.check(res.system, float(res.certified), 0.0, Legendre(1)).feasible
    assert_segment_stable(res.system, res.certified, points=4)


def test_the_exact_limit_of_a_design_comes_from_the_margins_module():
    s = examples.repaired().system
    res = delay_gain(s.A, s.B, s.adjacency, order=0, decay_rate=0.4, epsilons=(0.5,),
                     tol=1e-2, alpha_max=1.0)
    if importlib.util.find_spec("lessonlib.beyond.margins") is None:
        with pytest.raises(ModuleNotFoundError, match="margins"):
            res.exact()
    else:
        assert res.certified <= res.exact()


def test_bad_design_inputs_raise_clear_errors():
    s = examples.repaired().system
    A, B, adj = s.A, s.B, s.adjacency

    def design(**kw):
        return delay_gain(kw.pop("A", A), B, kw.pop("adjacency", adj), **kw)

    for eps in ((), (-1.0,), (0.5, 0.0), ("a",)):
        with pytest.raises(ValueError, match="epsilons"):
            design(epsilons=eps)
    for rate in (None, "0.4", -0.1, float("nan"), [0.4]):
        with pytest.raises(ValueError, match="decay_rate"):
            design(decay_rate=rate)
    with pytest.raises(ValueError, match="no directed spanning tree, so no gain"):
        design(adjacency=graphs.from_edges([(2, 0), (2, 1)], 3))  # two leaders
    with pytest.raises(ValueError, match="not stabilizable"):
        design(A=np.eye(2), adjacency=adj)  # B = [1, 0]^T cannot move the second state
    with pytest.raises(ValueError, match="constant delays only"):
        design(mu=0.5)
    with pytest.raises(ValueError, match="structure"):
        design(structure="diagonal")
    with pytest.raises(ValueError, match="order"):
        design(order=-1)
    with pytest.raises(ValueError, match="direction"):
        design(direction=[0.0, 0.0, 0.0])
    for tol in (0.0, 1e-20):  # a bisection doubles cannot end: refused, not a hang (sweep)
        with pytest.raises(ValueError, match="tol must be > 2e-11"):
            design(tol=tol)


def test_a_design_too_large_is_refused_before_anything_is_built():
    s = examples.repaired().system
    with pytest.raises(_guard.TooLarge, match="gain design"):
        delay_gain(s.A, s.B, graphs.ring(50))


# ------------------------------------------------------------- Clarabel's chordal merge
def test_an_lmi_on_which_clarabel_panics_is_still_decided():
    """Clarabel 0.11.1's clique-graph merge panics (clique_graph.rs:687, an index -1) on a
    96 x 96 LMI of Legendre(2)/kron for these four agents (tests/fixtures/
    clarabel_chordal_panic.py reproduces it with clarabel alone): the engine's retry must
    still decide. Without chordal decomposition the same check ran into the 60 s limit."""
    adj = graphs.from_edges([(2, 1), (2, 4), (3, 2), (4, 1), (4, 3)], 4, one_based=True)
    lam = np.linalg.eigvals(graphs.laplacian(adj))
    K = examples.lqr_consensus_gain(examples.A_PAPER, examples.B_PAPER,
                                    float(lam[np.abs(lam) > 1e-9].real.min()))
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, adj)
    res = lmi.check(s, 0.1, 0.0, Legendre(2))
    assert res.decided, res.status
    assert res.feasible == res.verification.passed


def test_bessel_legendre_bounds_refuse_a_derivative_that_is_not_finite():
    """A NaN derivative once gave NaN bounds (found by benchmarks/sweep.py)."""
    with pytest.raises(ValueError, match="derivative must return finite numbers"):
        bessel_legendre_bounds(lambda s: np.full((len(s), 2), np.nan), 1.0, 2)
    with pytest.raises(ValueError, match=r"one value or row per u; got shape \(\)"):
        bessel_legendre_bounds(lambda s: 1.0, 1.0, 2)  # numpy's "cannot reshape" before


def test_theorem1_without_its_pair_matrices_certifies_what_legendre_order_0_does():
    """docs/hierarchy.md section 6 and lesson 07 section 5: the S_kj are the whole difference."""
    s = examples.repaired().system
    full = lmi.max_delay(s, 0.0, None, "sound", "kron", 1e-3)
    zero = lmi.max_delay(s, 0.0, None, Legendre(0), "kron", 1e-3)
    code = ("import lessonlib as ll, lessonlib.theorem1 as t1\n"
            "t1.pairs = lambda r: []  # before anything is compiled\n"
            "s = ll.examples.repaired().system\n"
            "print(float(ll.lmi.max_delay(s, 0.0, None, 'sound', 'kron', 1e-3)))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert full > 1.2 * zero and float(done.stdout) == pytest.approx(zero, abs=1e-3)
