"""Theorem 1's LMI engine against published values, closed forms and an independent cvxpy model."""

import math

import numpy as np
import pytest

import lessonlib as ll
from lessonlib import MultiAgentSystem, examples, graphs, lmi, theorem1

VARIANTS = [(v, s) for v in theorem1.VARIANTS for s in theorem1.STRUCTURES]


def two_agent(A, BK):
    """Two agents, agent 2 listening to agent 1: z' = A z - BK z(t - tau) (Lbar = 1)."""
    n = len(A)
    return MultiAgentSystem(A, np.eye(n), BK, graphs.directed_path(2))


# ------------------------------------------------------------- published and closed forms
# The standard single-delay benchmark x' = A x + A_d x(t - tau(t)), 0 <= tau <= h, tau' <= mu:
# A = [[-2, 0], [0, -0.9]], A_d = [[-1, 0], [-1, -1]]. Maximum h reported by
#  - E. Fridman and U. Shaked, "An improved stabilization method for linear time-delay
#    systems", IEEE Trans. Autom. Control 47(11):1931-1937, 2002 (Example 1), and
#  - M. Wu, Y. He, J.-H. She and G.-P. Liu, "Delay-dependent criteria for robust stability of
#    time-varying delay systems", Automatica 40(8):1435-1439, 2004 (Table 1, nominal system):
#    h = 4.47 (mu = 0), 3.604 (mu = 0.1), 2.008 (mu = 0.5), 1.180 (mu = 0.9).
# With one edge Theorem 1 is the Jensen / split-integral criterion for this system; the
# figures are given to the digits printed, hence the tolerances (half a unit of the last digit
# plus the bisection tolerance).
PUBLISHED = [(0.0, 4.47, 0.005), (0.1, 3.604, 0.0005), (0.5, 2.008, 0.0005), (0.9, 1.180, 0.0005)]


@pytest.mark.parametrize("mu, h, digits", PUBLISHED)
def test_single_delay_benchmark_matches_published_values(mu, h, digits):
    s = two_agent(np.array([[-2.0, 0.0], [0.0, -0.9]]), -np.array([[-1.0, 0.0], [-1.0, -1.0]]))
    tol = 1e-4
    assert abs(lmi.max_delay(s, mu, tol=tol) - h) <= digits + tol


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.5, 0.9])
def test_scalar_closed_form(mu):
    """z' = -z(t - tau(t)): Theorem 1 certifies exactly taubar < sqrt(2 - mu).

    Derivation: with A = 0, BK = 1 and scalars p, q, r > 0, the Schur complement of the -r
    block leaves [[q - r, r - p], [r - p, -(1 - mu) q - r + h^2 r]] < 0. It needs q < r and
    h^2 < 1 + (1 - mu) q / r - (r - p)^2 / ((r - q) r), whose supremum over q < r, p = r is
    2 - mu (not attained).
    """
    s = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.directed_path(2))
    tol = 1e-5
    got = lmi.max_delay(s, mu, tol=tol)
    assert math.sqrt(2 - mu) - 5 * tol <= got <= math.sqrt(2 - mu)


def test_with_one_edge_the_variants_coincide():
    s = two_agent(np.array([[-2.0, 0.0], [0.0, -0.9]]), np.array([[1.0, 0.0], [1.0, 1.0]]))
    for structure in theorem1.STRUCTURES:
        res = lmi.check(s, 2.0, 0.5, "paper", structure)
        assert res.feasible
        # the same matrices give the same printed LMI in both variants ...
        Mp = theorem1.blocks(s, res.certificate, [2.0], [0.5], "paper").M
        Ms = theorem1.blocks(s, res.certificate, [2.0], [0.5], "sound").M
        np.testing.assert_array_equal(Mp, Ms)
        # ... and the same largest bound (the paper variant is solved in reduced form)
        a = [lmi.max_delay(s, 0.5, variant=v, structure=structure, tol=1e-4)
             for v in theorem1.VARIANTS]
        assert a[0] == pytest.approx(a[1], abs=1e-4)


# -------------------------------------------------------------------- the paper's example
@pytest.mark.parametrize("variant, structure", VARIANTS)
def test_printed_example_is_infeasible_for_every_taubar(variant, structure):
    ex = examples.paper()
    for taubar in ([1e-4] * 3, [0.01, 0.0, 0.0], ex.claimed_taubar, ex.sim_delays, [0.0] * 3):
        res = lmi.check(ex.system, taubar, ex.mu, variant, structure)
        assert not res.feasible and res.certificate is None
        assert "not certified" in res.status
    # the reason, computed: no consensus even without delay (see lessonlib.hypotheses docstring)
    assert not ll.hypotheses.report(ex.system)["zero_delay_consensus"].holds
    assert lmi.max_delay(ex.system, ex.mu, variant=variant, structure=structure) == 0.0


def test_why_no_taubar_works_for_the_printed_example():
    """Sigma = 1 kron v makes the LMI's quadratic form >= 0 for every candidate certificate.

    v is an eigenvector of I kron A - Lbar kron BK for an eigenvalue with Re >= 0, and
    Sigma^T (Pi + xi^T Gamma xi) Sigma = v^H (P F + F^T P + sum_k mu_k Q_k) v + |F v|^2_Gamma
    (lessonlib.hypotheses docstring), which is >= 0 when F v = s v with Re s >= 0.
    """
    ex = examples.paper()
    s = ex.system
    F = s.relative_system.delay_free_matrix
    w, V = np.linalg.eig(F)
    v = V[:, np.argmax(w.real)]
    assert w.real.max() > 0
    rng = np.random.default_rng(0)
    for structure in theorem1.STRUCTURES:
        for variant in theorem1.VARIANTS:
            for _ in range(20):
                cert = random_certificate(s, structure, rng)
                B = theorem1.blocks(s, cert, rng.uniform(0, 0.5, 3), ex.mu, variant)
                sig = np.tile(v, 2 * s.r + 1)
                form = np.real(sig.conj() @ B.compact @ sig)
                assert form >= -1e-9


@pytest.mark.parametrize("variant, structure", VARIANTS)
def test_repaired_example_is_feasible_for_small_taubar(variant, structure):
    ex = examples.repaired()
    res = lmi.check(ex.system, [0.05, 0.05, 0.05], ex.mu, variant, structure)
    assert res.feasible, res.status
    assert res.margin > 0 and res.verification.passed
    P = res.certificate.P
    assert np.linalg.eigvalsh(P).min() > 0


@pytest.mark.parametrize("variant", theorem1.VARIANTS)
def test_alternative_reading_kron_never_feasible_full_feasible_small(variant):
    ex = examples.paper_alternative()
    for taubar in ([1e-3] * 3, [0.05] * 3, [0.1, 0.05, 0.02], [0.0] * 3):
        assert not lmi.check(ex.system, taubar, ex.mu, variant, "kron").feasible
    assert lmi.check(ex.system, [0.05] * 3, ex.mu, variant, "full").feasible
    # necessary condition behind it: no common Lyapunov matrix (lessonlib.hypotheses docstring)
    assert not ll.hypotheses.report(ex.system)["common_lyapunov"].holds


# ------------------------------------------------------------------ certificates and blocks
def random_certificate(system, structure, rng):
    size = system.n if structure == "kron" else (system.N - 1) * system.n

    def spd():
        X = rng.standard_normal((size, size))
        return X @ X.T + 0.1 * np.eye(size)

    r = system.r
    return theorem1.Certificate(spd(), tuple(spd() for _ in range(r)),
                                tuple(spd() for _ in range(r)),
                                {kj: spd() for kj in theorem1.pairs(r)}, structure)


@pytest.mark.parametrize("variant, structure", VARIANTS)
def test_cvxpy_model_equals_dense_transcription(variant, structure):
    """The solver's model (theorem1.model, cvxpy) and the verifier's blocks are separate codes."""
    s = examples.repaired().system
    rng = np.random.default_rng(1)
    model = theorem1.model(s, variant, structure)
    taubar, mu = np.array([0.3, 0.1, 0.2]), np.array([0.7, 0.8, 0.9])
    cert = random_certificate(s, structure, rng)
    for name, X in cert.matrices().items():
        model.matrices[name].value = X
    for name, value in model.values(taubar, mu).items():
        model.parameters[name].value = value
    F = model.lmis[0].value
    B = theorem1.blocks(s, cert, taubar, mu, variant)
    # the solver's matrix is D M D with D = diag(I, I / alpha), alpha = max taubar
    D = np.ones(B.M.shape[0])
    D[-B.d:] = 1 / taubar.max()
    Mhat = D[:, None] * B.M * D[None, :]
    if variant == "paper":  # the z(t - taubar_k) blocks eliminated by a Schur complement
        d, r = B.d, s.r
        drop = np.concatenate([np.arange((2 * k + 2) * d, (2 * k + 3) * d) for k in range(r)])
        keep = np.setdiff1d(np.arange(Mhat.shape[0]), drop)
        Mkb = Mhat[np.ix_(keep, drop)]
        Mhat = Mhat[np.ix_(keep, keep)] - Mkb @ np.linalg.solve(Mhat[np.ix_(drop, drop)], Mkb.T)
        assert lmi.Theorem1(s, variant, structure).solved_size == (r + 2) * d
    np.testing.assert_allclose(F, Mhat, atol=1e-10)


def test_blocks_follow_the_printed_formulas():
    s = examples.repaired().system
    rng = np.random.default_rng(2)
    cert = random_certificate(s, "kron", rng)
    taubar, mu = [0.3, 0.2, 0.1], [0.7, 0.8, 0.9]
    B = theorem1.blocks(s, cert, taubar, mu, "paper")
    d = (s.N - 1) * s.n  # block size
    I2 = np.eye(s.N - 1)

    def blk(M, p, q):  # 1-based block indices as in the paper
        return M[(p - 1) * d:p * d, (q - 1) * d:q * d]

    P, Q, R, S = cert.P, cert.Q, cert.R, cert.S
    Lb, BK = s.reduced_laplacians, s.BK
    np.testing.assert_allclose(blk(B.Pi, 1, 1), np.kron(I2, s.A.T @ P + P @ s.A + sum(
        Q[k] - R[k] for k in range(3))))
    np.testing.assert_allclose(blk(B.Pi, 1, 4), np.kron(I2, R[1]) - np.kron(Lb[1], P @ BK))
    np.testing.assert_allclose(blk(B.Pi, 4, 4),
                               np.kron(I2, -(1 - 0.8) * Q[1] - 2 * R[1] - S[(0, 1)] - S[(1, 2)]))
    np.testing.assert_allclose(blk(B.Pi, 2, 4), np.kron(I2, S[(0, 1)]))
    np.testing.assert_allclose(blk(B.Pi, 6, 7), np.kron(I2, R[2]))
    np.testing.assert_allclose(blk(B.Pi, 7, 7), -np.kron(I2, R[2]))
    np.testing.assert_allclose(blk(B.Pi, 1, 3), 0)
    Gamma = np.kron(I2, sum(t**2 * R[k] for k, t in enumerate(taubar)) + sum(
        (taubar[k] - taubar[j]) ** 2 * X for (k, j), X in S.items()))
    np.testing.assert_allclose(B.Gamma, Gamma)
    np.testing.assert_allclose(B.xi[:, d:2 * d], -np.kron(Lb[0], BK))
    np.testing.assert_allclose(B.M, B.M.T)
    # the sound variant moves the S terms to the taubar blocks 2k+1
    Bs = theorem1.blocks(s, cert, taubar, mu, "sound")
    np.testing.assert_allclose(blk(Bs.Pi, 3, 5), np.kron(I2, S[(0, 1)]))
    np.testing.assert_allclose(blk(Bs.Pi, 2, 4), 0)
    np.testing.assert_allclose(blk(Bs.Pi, 5, 5), np.kron(I2, -R[1] - S[(0, 1)] - S[(1, 2)]))


def test_schur_step():
    """M < 0 iff Pi + xi^T Gamma xi < 0 (Gamma > 0): compare on many random certificates."""
    s = examples.repaired().system
    rng = np.random.default_rng(3)
    feasible = lmi.check(s, [0.1, 0.1, 0.1], examples.MU_PAPER).certificate
    agree = 0
    for trial in range(40):
        cert = feasible if trial == 0 else random_certificate(s, "kron", rng)
        B = theorem1.blocks(s, cert, [0.1, 0.1, 0.1], examples.MU_PAPER)
        assert np.linalg.eigvalsh(B.Gamma).min() > 0
        a = np.linalg.eigvalsh(B.M).max() < 0
        b = np.linalg.eigvalsh(B.compact).max() < 0
        assert a == b
        agree += a
    assert agree >= 1  # the solver's certificate is one where both hold


def test_tampered_certificates_are_rejected():
    ex = examples.repaired()
    res = lmi.check(ex.system, [0.1] * 3, ex.mu)
    cert = res.certificate
    assert lmi.verify(ex.system, cert, [0.1] * 3, ex.mu).passed
    bad_P = theorem1.Certificate(-cert.P, cert.Q, cert.R, cert.S, cert.structure)
    assert not lmi.verify(ex.system, bad_P, [0.1] * 3, ex.mu).passed
    bad_R = theorem1.Certificate(cert.P, cert.Q, tuple(10 * R for R in cert.R), cert.S)
    assert not lmi.verify(ex.system, bad_R, [0.1] * 3, ex.mu).passed
    # the same certificate at a much larger taubar is not a certificate
    assert not lmi.verify(ex.system, cert, [0.6] * 3, ex.mu).passed


# ------------------------------------------------ the cvxpy model, solved by cvxpy itself
def cvxpy_margin(system, taubar, mu, variant, structure, reduced=True):
    """The margin of theorem1.model solved through cvxpy's own solve(), not lmi's fast path."""
    model = theorem1.model(system, variant, structure, reduce=reduced)
    for name, value in model.values(np.asarray(taubar), np.asarray(mu)).items():
        model.parameters[name].value = value
    model.problem.solve(solver="CLARABEL")
    return model.margin.value


@pytest.mark.parametrize("variant, structure", VARIANTS)
def test_margin_agrees_with_an_independent_cvxpy_model(variant, structure):
    ex = examples.repaired()
    for taubar in ([0.1, 0.1, 0.1], [0.2, 0.05, 0.1]):
        ours = lmi.check(ex.system, taubar, ex.mu, variant, structure).margin
        ref = cvxpy_margin(ex.system, np.array(taubar), np.array(ex.mu), variant, structure)
        assert ours == pytest.approx(ref, rel=1e-4, abs=1e-8)


# --------------------------------------------------------------- invariances and searches
def test_paper_variant_elimination_is_exact_at_the_boundary():
    """The reduced LMI (lmi) and the printed one (cvxpy, all blocks) agree on feasibility."""
    ex = examples.repaired()
    d = np.array([1.0, 0.6, 0.8])
    alpha = lmi.max_delay(ex.system, ex.mu, d, "paper", "kron", tol=1e-4)
    assert alpha > 0.1
    inside = cvxpy_margin(ex.system, (alpha - 3e-3) * d, np.array(ex.mu), "paper", "kron",
                          reduced=False)
    outside = cvxpy_margin(ex.system, (alpha + 3e-3) * d, np.array(ex.mu), "paper", "kron",
                           reduced=False)
    assert inside > 1e-7 and outside < 1e-9


def test_invariance_under_relabelling_agents_2_to_N():
    rng = np.random.default_rng(5)
    adj = graphs.random_digraph(4, 0.1, seed=11)  # few edges: the full structure stays quick
    K = examples.lqr_consensus_gain(examples.A_PAPER, examples.B_PAPER,
                                    float(np.real(graphs.laplacian_spectrum(adj)[1])))
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, adj)
    perm = np.concatenate(([0], 1 + rng.permutation(3)))  # new label of old agent a: perm[a]
    new = np.zeros_like(adj)
    new[np.ix_(perm, perm)] = adj
    t = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, new)
    # the same physical edge gets the same delay bound in both labellings
    taubar = rng.uniform(0.02, 0.08, s.r)
    where = {(int(perm[i]), int(perm[j])): k for k, (i, j) in enumerate(s.edges)}
    taubar_t = np.array([taubar[where[e]] for e in t.edges])
    mu = rng.uniform(0, 0.9, s.r)
    mu_t = np.array([mu[where[e]] for e in t.edges])
    for structure in theorem1.STRUCTURES:
        a = lmi.check(s, taubar, mu, "sound", structure)
        b = lmi.check(t, taubar_t, mu_t, "sound", structure)
        assert a.feasible == b.feasible
        assert a.margin == pytest.approx(b.margin, rel=1e-4, abs=1e-9)
    assert lmi.max_delay(s, mu, tol=1e-2) == pytest.approx(lmi.max_delay(t, mu_t, tol=1e-2),
                                                            abs=1e-2)


@pytest.mark.parametrize("variant, structure", [("paper", "kron"), ("sound", "full")])
def test_certified_set_is_an_interval_along_rays(variant, structure):
    """Bisection's assumption, checked on a grid for several directions."""
    ex = examples.repaired()
    prob = lmi.compiled(ex.system, variant, structure)
    for direction in ([1, 1, 1], [1, 0.5, 0.2]):
        d = np.array(direction, dtype=float)
        grid = np.linspace(0.01, 0.8, 15)
        flags = [prob.check(a * d, ex.mu).feasible for a in grid]
        assert flags[0] and not flags[-1]
        first_false = flags.index(False)
        assert not any(flags[first_false:]), flags  # no certified point after the first gap
        alpha = lmi.max_delay(ex.system, ex.mu, d, variant, structure)
        assert grid[first_false - 1] <= alpha + 1e-3 and alpha <= grid[first_false]


def test_max_delay_is_within_tol_of_the_boundary():
    ex = examples.repaired()
    tol = 1e-3
    a = lmi.max_delay(ex.system, ex.mu, tol=tol)
    assert lmi.check(ex.system, [a] * 3, ex.mu).feasible
    assert not lmi.check(ex.system, [a + tol] * 3, ex.mu).feasible
    # the direction is used as given: doubling it halves alpha
    a2 = lmi.max_delay(ex.system, ex.mu, direction=[2, 2, 2], tol=tol / 2)
    assert a2 == pytest.approx(a / 2, abs=tol)


def test_max_delay_edge_and_region():
    ex = examples.repaired()
    tol = 1e-3
    k1 = lmi.max_delay_edge(ex.system, ex.mu, 0, taubar=[0, 0.05, 0.05], tol=tol)
    assert lmi.check(ex.system, [k1, 0.05, 0.05], ex.mu).feasible
    assert not lmi.check(ex.system, [k1 + tol, 0.05, 0.05], ex.mu).feasible
    reg = lmi.region(ex.system, ex.mu, 0, 1, n_rays=6)
    assert reg.radii.shape == (6,) and np.all(reg.radii > 0)
    # the ray along edge 1 alone is max_delay_edge with the others at 0
    along = lmi.max_delay_edge(ex.system, ex.mu, 0, tol=tol)
    assert reg.radii[0] == pytest.approx(along, abs=2 * tol)
    np.testing.assert_allclose(np.hypot(reg.x, reg.y), reg.radii)


def test_paper_ordering_note():
    ex = examples.repaired()
    res = lmi.check(ex.system, [0.05, 0.1, 0.05], ex.mu, "paper")
    assert "ordering" in res.status
    assert "ordering" not in lmi.check(ex.system, [0.1, 0.05, 0.05], ex.mu, "paper").status
    assert "ordering" not in lmi.check(ex.system, [0.05, 0.1, 0.05], ex.mu, "sound").status


# ---------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(mu=[0.7, 0.8, 1.0]), r"mu_3 = 1 must lie in \[0, 1\)"),
        (dict(mu=[0.7, -0.1, 0.5]), r"mu_2 = -0.1 must lie in \[0, 1\)"),
        (dict(taubar=[0.1, -0.1, 0.1]), "taubar_2 = -0.1 is negative"),
        (dict(taubar=[0.1, 0.1]), r"one value per edge \(r = 3"),
        (dict(mu=[0.5, 0.5]), r"mu needs one value per edge \(r = 3"),
        (dict(taubar=[0.1, np.nan, 0.1]), "finite"),
        (dict(variant="printed"), "variant must be one of"),
        (dict(structure="dense"), "structure must be one of"),
    ],
)
def test_bad_input(kwargs, message):
    ex = examples.repaired()
    args = dict(taubar=[0.1] * 3, mu=ex.mu) | kwargs
    with pytest.raises(ValueError, match=message):
        lmi.check(ex.system, **args)


def test_single_agent_and_no_edges():
    one = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="at least two agents"):
        lmi.check(one, [], [])
    none = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], np.zeros((2, 2)))
    with pytest.raises(ValueError, match="no edges"):
        lmi.max_delay(none, [])


def test_solver_failure_is_a_status_not_an_exception(monkeypatch):
    ex = examples.repaired()
    prob = lmi.Theorem1(ex.system, max_iter=1)
    res = prob.check([0.1] * 3, ex.mu)
    assert not res.feasible and not res.decided and "MaxIterations" in res.status
    assert res.verdict.holds is None and res.verdict.status == "unknown"

    def explode(*args, **kwargs):
        raise RuntimeError("simulated Clarabel failure")

    monkeypatch.setattr(ll._conic.clarabel, "DefaultSolver", explode)
    res = lmi.Theorem1(ex.system).check([0.1] * 3, ex.mu)
    assert not res.feasible
    assert "simulated Clarabel failure" in res.status


def test_the_zero_delay_shortcut_agrees_with_a_full_search():
    """max_delay stops after one solve when taubar = 0 (Pi < 0) is not certified."""
    ex = examples.paper_alternative()
    quick = lmi.max_delay_search(ex.system, ex.mu, structure="kron")
    assert quick.alpha == 0.0 and quick.checks == 1
    prob = lmi.compiled(ex.system, "paper", "kron")
    full = lmi.bisect(lambda a: prob.check(a * np.ones(3), ex.mu).feasible, 1e-3, 100.0)
    assert full.alpha == 0.0 and full.checks > 5


# ------------------------------------------------------------- arguments of blocks / verify
@pytest.fixture(scope="module")
def repaired_certificate():
    ex = examples.repaired()
    return ex, lmi.check(ex.system, 0.1, ex.mu, "sound").certificate


def test_blocks_takes_scalar_bounds_like_check(repaired_certificate):
    ex, cert = repaired_certificate
    scalar = theorem1.blocks(ex.system, cert, 0.1, 0.5, "sound")
    full = theorem1.blocks(ex.system, cert, [0.1] * 3, [0.5] * 3, "sound")
    np.testing.assert_array_equal(scalar.M, full.M)


@pytest.mark.parametrize(("taubar", "mu", "match"), [
    ([0.1, 0.1], 0.5, "taubar"), ([np.nan] * 3, 0.5, "taubar"), (0.1, "a", "mu"),
    (-0.1, 0.5, "taubar"), (0.1, 1.0, "mu")])
def test_blocks_checks_its_bounds(repaired_certificate, taubar, mu, match):
    ex, cert = repaired_certificate
    with pytest.raises(ValueError, match=match):
        theorem1.blocks(ex.system, cert, taubar, mu, "sound")


def _edited(cert, **changes):
    fields = {"P": cert.P, "Q": cert.Q, "R": cert.R, "S": cert.S, "structure": cert.structure}
    return theorem1.Certificate(**{**fields, **changes})


@pytest.mark.parametrize(("change", "match"), [
    (lambda c: {"P": c.P + np.array([[0.0, 0.5], [0.0, 0.0]])}, "P is not symmetric"),
    (lambda c: {"P": np.full_like(c.P, np.nan)}, "P.*finite"),
    (lambda c: {"Q": c.Q[:2]}, "Q"),
    (lambda c: {"S": {}}, "S"),
    (lambda c: {"P": np.eye(3)}, "P.*shape"),
    (lambda c: {"structure": "full"}, "shape"),
])
def test_verify_and_blocks_refuse_a_malformed_certificate(repaired_certificate, change, match):
    ex, cert = repaired_certificate
    bad = _edited(cert, **change(cert))
    with pytest.raises(ValueError, match=match):
        lmi.verify(ex.system, bad, 0.1, ex.mu, "sound")
    with pytest.raises(ValueError, match=match):
        theorem1.blocks(ex.system, bad, 0.1, ex.mu, "sound")


def test_a_certificate_must_be_a_certificate(repaired_certificate):
    ex, _ = repaired_certificate
    with pytest.raises(ValueError, match="certificate"):
        lmi.verify(ex.system, None, 0.1, ex.mu)


def test_rounding_level_asymmetry_is_not_refused(repaired_certificate):
    ex, cert = repaired_certificate
    P = cert.P.copy()
    P[0, 1] += 1e-13 * np.abs(P).max()
    assert lmi.verify(ex.system, _edited(cert, P=P), 0.1, ex.mu, "sound").passed


@pytest.mark.parametrize("variant", theorem1.VARIANTS)
@pytest.mark.parametrize("tiny", [1e-100, 1e-170, 1e-200, 5e-324])
def test_certification_does_not_flip_at_tiny_taubar(variant, tiny):
    # taubar^2 underflows below 1e-162; the LMI at taubar -> 0 is Pi < 0, decided at taubar = 0
    ex = examples.repaired()
    at_zero = lmi.check(ex.system, 0.0, ex.mu, variant)
    assert at_zero.feasible
    assert lmi.check(ex.system, tiny, ex.mu, variant).feasible
    assert lmi.check(ex.system, [tiny, 0.0, tiny], ex.mu, variant).feasible


# ------------------------------------------------------ the searches' limits (issue 12)
@pytest.mark.parametrize("alpha_max", [0.0, -1.0, np.nan, np.inf, "a"])
def test_a_search_limit_must_be_positive_and_finite(alpha_max):
    ex = examples.repaired()
    for call in (lambda: lmi.max_delay(ex.system, ex.mu, alpha_max=alpha_max),
                 lambda: lmi.max_delay_edge(ex.system, ex.mu, 0, alpha_max=alpha_max),
                 lambda: lmi.region(ex.system, ex.mu, n_rays=2, alpha_max=alpha_max)):
        with pytest.raises(ValueError, match="alpha_max"):
            call()


def test_a_certified_search_limit_is_returned_as_the_bound_not_infinity():
    # certified at alpha_max proves every alpha <= alpha_max (an interval from the origin);
    # it says nothing beyond, so the bound is alpha_max itself, flagged
    ex = examples.repaired()
    exact = float(ll.exact.spectrum.delay_margin(ex.system))
    got = lmi.max_delay(ex.system, ex.mu, variant="sound", alpha_max=1e-3)
    assert float(got) == 1e-3 and got.capped and got.decided
    assert "alpha_max" in got.reason and float(got) <= exact
    edge = lmi.max_delay_edge(ex.system, ex.mu, 0, variant="sound", alpha_max=1e-3)
    assert float(edge) == 1e-3 and edge.capped
    reg = lmi.region(ex.system, ex.mu, n_rays=2, variant="sound", alpha_max=1e-3)
    np.testing.assert_array_equal(reg.radii, [1e-3, 1e-3])
    assert reg.capped.all()


def _stopping_solver(monkeypatch, above: float):
    """Make every check with max taubar > above come back undecided (solver stopped)."""
    real = lmi.Theorem1.check

    def check(self, taubar, mu):
        res = real(self, taubar, mu)
        if float(np.max(np.atleast_1d(taubar))) > above:
            return lmi.LMIResult(False, False, np.nan, None, "unknown: the solver stopped with "
                                 "status MaxTime (it hit its limit)", res.taubar, res.mu,
                                 res.variant, res.structure, 0.0, 0.0, solver="MaxTime")
        return res

    monkeypatch.setattr(lmi.Theorem1, "check", check)


def test_an_undecided_check_leaves_the_search_undecided(monkeypatch):
    ex = examples.repaired()
    true_bound = float(lmi.max_delay(ex.system, ex.mu, variant="sound", tol=1e-3))
    _stopping_solver(monkeypatch, 0.5 * true_bound)
    lmi._compiled.cache_clear()
    got = lmi.max_delay(ex.system, ex.mu, variant="sound", tol=1e-3)
    # a certified lower bound, said to be one: not "not certified" above it
    assert float(got) <= 0.5 * true_bound and not got.decided
    assert "solver stopped" in got.reason and "MaxTime" in got.reason
    edge = lmi.max_delay_edge(ex.system, ex.mu, 0, variant="sound")
    assert not edge.decided and "solver stopped" in edge.reason
    reg = lmi.region(ex.system, ex.mu, n_rays=3, variant="sound")
    assert not reg.decided.any()
    lmi._compiled.cache_clear()


def test_an_undecided_check_at_zero_decides_nothing(monkeypatch):
    ex = examples.repaired()
    _stopping_solver(monkeypatch, -1.0)
    lmi._compiled.cache_clear()
    got = lmi.max_delay(ex.system, ex.mu, variant="sound")
    assert float(got) == 0.0 and not got.decided and "solver stopped" in got.reason
    lmi._compiled.cache_clear()


# ---------------------------------------------------------- cost limits (issue 12)
def ring(N, n=2):
    A = -np.eye(n) + np.diag(np.ones(n - 1), 1)
    return MultiAgentSystem(A, np.eye(n), 0.3 * np.eye(n), graphs.directed_ring(N))


@pytest.mark.parametrize(("N", "variant"), [(14, "paper"), (11, "sound"), (30, "paper")])
def test_an_lmi_that_cvxpy_cannot_compile_is_refused_before_it_aborts(N, variant):
    # beyond these sizes cvxpy's compiler aborts the whole process (std::bad_alloc, measured):
    # a clear refusal instead, before anything is built
    with pytest.raises(ValueError, match=r"cvxpy.*No option lifts it"):
        lmi.check(ring(N), 0.1, 0.5, variant)


def test_an_lmi_too_slow_or_large_for_the_default_limits_names_the_option():
    with pytest.raises(ValueError, match=r"lmi.check: .*variables.*allow_large=True"):
        lmi.check(ring(8), 0.1, 0.5, "sound", "full")


def test_a_search_estimates_all_its_checks():
    with pytest.raises(ValueError, match=r"max_delay: about \d+ LMI checks.*allow_large=True"):
        lmi.max_delay(ring(6), 0.5, variant="sound", structure="full")
    with pytest.raises(ValueError, match=r"region: .*rays.*allow_large=True"):
        lmi.region(examples.repaired().system, examples.MU_PAPER, n_rays=400)


def test_the_lmi_cost_estimate_is_within_a_factor_of_a_few():
    import time

    s = ring(5)
    for variant, structure in VARIANTS:
        cost = lmi.lmi_cost(s, variant, structure)
        lmi._compiled.cache_clear()
        start = time.perf_counter()
        lmi.check(s, 0.1, 0.5, variant, structure)
        took = time.perf_counter() - start
        assert cost.seconds / 10 < took < 5 * cost.seconds, (variant, structure, cost, took)
    lmi._compiled.cache_clear()
