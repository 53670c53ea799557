"""Theorem 1's LMI and the engine, against published values, closed forms and independent code."""

import math

import cvxpy as cp
import numpy as np
import pytest

import lessonlib as ll
from lessonlib import MultiAgentSystem, examples, graphs, lmi, theorem1

FORMS = theorem1.FORMS


def two_agents(A, BK):
    """Agent 2 listens to agent 1: z' = A z - BK z(t - tau), the single-delay system."""
    return MultiAgentSystem(A, np.eye(len(A)), BK, graphs.path(2))


BENCHMARK = two_agents(np.array([[-2.0, 0.0], [0.0, -0.9]]), np.array([[1.0, 0.0], [1.0, 1.0]]))


def random_certificate(system, structure, rng):
    size = system.n if structure == "kron" else (system.N - 1) * system.n

    def spd():
        X = rng.standard_normal((size, size))
        return X @ X.T + 0.1 * np.eye(size)

    names = ["P", *(f"{L}{k + 1}" for L in "QR" for k in range(system.r)),
             *(f"S{k + 1}{j + 1}" for k, j in theorem1.pairs(system.r))]
    return {name: spd() for name in names}


# ------------------------------------------------------------- published and closed forms
# x' = A x + A_d x(t - tau(t)), 0 <= tau <= h, tau' <= mu, A = [[-2, 0], [0, -0.9]],
# A_d = [[-1, 0], [-1, -1]]: the largest h of the Jensen criterion, published by Fridman &
# Shaked (2002, Example 1) and Wu, He, She & Liu (2004, Table 1): 4.47 (mu = 0), 3.604 (0.1),
# 2.008 (0.5), 1.180 (0.9). With one edge Theorem 1 is that criterion (both variants). The
# tolerance is half a unit of the printed digit plus the bisection's.
@pytest.mark.parametrize("mu, h, digit", [(0.0, 4.47, 0.005), (0.1, 3.604, 0.0005),
                                          (0.5, 2.008, 0.0005), (0.9, 1.180, 0.0005)])
def test_single_delay_benchmark_matches_published_values(mu, h, digit):
    tol = 1e-4
    assert abs(lmi.max_delay(BENCHMARK, mu, tol=tol) - h) <= digit + tol


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.5, 0.9])
def test_scalar_closed_form(mu):
    """z' = -z(t - tau(t)): Theorem 1 certifies exactly taubar < sqrt(2 - mu).

    With scalars p, q, r > 0 the Schur complement of the -r block leaves
    [[q - r, r - p], [r - p, -(1 - mu) q - r + h^2 r]] < 0, which needs q < r and
    h^2 < 1 + (1 - mu) q / r - (r - p)^2 / ((r - q) r): supremum 2 - mu, not attained.
    """
    s = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.path(2))
    tol = 1e-5
    assert math.sqrt(2 - mu) - 5 * tol <= lmi.max_delay(s, mu, tol=tol) <= math.sqrt(2 - mu)


def test_with_one_edge_the_variants_coincide():
    for structure in theorem1.STRUCTURES:
        res = lmi.check(BENCHMARK, 2.0, 0.5, "paper", structure)
        printed = theorem1.blocks(BENCHMARK, res.certificate, 2.0, 0.5, "paper")
        sound = theorem1.blocks(BENCHMARK, res.certificate, 2.0, 0.5, "sound")
        np.testing.assert_array_equal(printed.schur, sound.schur)
        a = [lmi.max_delay(BENCHMARK, 0.5, variant=v, structure=structure, tol=1e-4)
             for v in theorem1.VARIANTS]
        assert a[0] == pytest.approx(a[1], abs=1e-4)


# -------------------------------------------------------------------- the paper's example
@pytest.mark.parametrize("variant, structure", FORMS)
def test_printed_example_is_infeasible_for_every_taubar(variant, structure):
    ex = examples.paper()
    for taubar in ([1e-4] * 3, [0.01, 0, 0], ex.claimed_taubar, ex.sim_delays, [0.0] * 3):
        res = lmi.check(ex, taubar, ex.mu, variant, structure)
        assert not res.feasible and res.decided and res.certificate is None
    assert lmi.max_delay(ex, ex.mu, variant=variant, structure=structure) == 0.0


def test_why_no_taubar_works_for_the_printed_example():
    """Sigma = 1 kron v, v an unstable eigenvector of F = I kron A - Lbar kron BK, makes the
    quadratic form of Pi + xi^T Gamma xi >= 0 for every candidate certificate (lesson 04)."""
    ex = examples.paper()
    w, V = np.linalg.eig(ex.system.relative_system.delay_free_matrix)
    v = V[:, np.argmax(w.real)]
    assert w.real.max() > 0
    rng = np.random.default_rng(0)
    sigma = np.tile(v, 2 * ex.system.r + 1)
    for variant, structure in FORMS:
        for _ in range(10):
            cert = random_certificate(ex.system, structure, rng)
            b = theorem1.blocks(ex.system, cert, rng.uniform(0, 0.5, 3), ex.mu, variant)
            assert np.real(sigma.conj() @ b.compact @ sigma) >= -1e-9


@pytest.mark.parametrize("variant, structure", FORMS)
def test_repaired_example_is_certified_for_small_taubar(variant, structure):
    ex = examples.repaired()
    res = lmi.check(ex, [0.05] * 3, ex.mu, variant, structure)
    assert res.feasible and res.margin > 0 and res.verification.passed
    assert np.linalg.eigvalsh(res.certificate["P"]).min() > 0
    assert res.verdict.proven == (variant == "sound")


@pytest.mark.parametrize("variant", theorem1.VARIANTS)
def test_alternative_reading_kron_never_full_for_small_bounds(variant):
    ex = examples.paper_alternative()
    for taubar in ([1e-3] * 3, [0.05] * 3, [0.1, 0.05, 0.02], [0.0] * 3):
        assert not lmi.check(ex, taubar, ex.mu, variant, "kron").feasible
    assert lmi.check(ex, [0.05] * 3, ex.mu, variant, "full").feasible
    assert not ll.hypotheses.report(ex)["common_lyapunov"].holds


def test_sound_is_the_default_and_the_printed_form_is_labelled():
    ex = examples.repaired()
    assert lmi.check(ex, 0.1, ex.mu).form == "sound/kron"
    printed = lmi.check(ex, 0.1, ex.mu, "paper").verdict
    assert printed.status == "certified by the LMI as printed (unproven)"
    assert not printed.proven and printed.mark == "✔?"


# ------------------------------------------------ the cvxpy model against the numpy blocks
@pytest.mark.parametrize("variant, structure", FORMS)
def test_cvxpy_model_equals_the_numpy_transcription(variant, structure):
    """theorem1.model (what the solver sees) and theorem1.blocks (what verifies) are two codes."""
    s = examples.repaired().system
    cert = random_certificate(s, structure, np.random.default_rng(1))
    taubar, mu = np.array([0.3, 0.1, 0.2]), np.array([0.7, 0.8, 0.9])
    model = theorem1.model(s, variant, structure)
    for name, X in cert.items():
        model.variables[name].value = X
    model.set_bounds(taubar, mu)
    b = theorem1.blocks(s, cert, taubar, mu, variant)
    np.testing.assert_allclose(model.compact.value, b.compact, atol=1e-10)
    np.testing.assert_allclose(model.schur.value, b.schur, atol=1e-10)
    np.testing.assert_allclose(model.Gamma.value, b.Gamma, atol=1e-12)
    assert cp.Problem(cp.Minimize(0), [model.compact << 0]).is_dpp()


def test_blocks_follow_the_printed_formulas():
    s = examples.repaired().system
    cert = random_certificate(s, "kron", np.random.default_rng(2))
    taubar, mu = [0.3, 0.2, 0.1], [0.7, 0.8, 0.9]
    b = theorem1.blocks(s, cert, taubar, mu, "paper")
    d, I2 = b.d, np.eye(s.N - 1)

    def blk(M, p, q):  # 1-based, as in the paper
        return M[(p - 1) * d:p * d, (q - 1) * d:q * d]

    P, Q, R = cert["P"], [cert[f"Q{k}"] for k in (1, 2, 3)], [cert[f"R{k}"] for k in (1, 2, 3)]
    S = {(k, j): cert[f"S{k + 1}{j + 1}"] for k, j in theorem1.pairs(3)}
    Lb, BK = s.reduced_laplacians, s.BK
    np.testing.assert_allclose(blk(b.Pi, 1, 1), np.kron(I2, s.A.T @ P + P @ s.A
                                                        + sum(Q[k] - R[k] for k in range(3))))
    np.testing.assert_allclose(blk(b.Pi, 1, 4), np.kron(I2, R[1]) - np.kron(Lb[1], P @ BK))
    np.testing.assert_allclose(blk(b.Pi, 4, 4), np.kron(I2, -(1 - 0.8) * Q[1] - 2 * R[1]
                                                        - S[0, 1] - S[1, 2]))
    np.testing.assert_allclose(blk(b.Pi, 2, 4), np.kron(I2, S[0, 1]))
    np.testing.assert_allclose(blk(b.Pi, 6, 7), np.kron(I2, R[2]))
    np.testing.assert_allclose(blk(b.Pi, 7, 7), -np.kron(I2, R[2]))
    np.testing.assert_allclose(blk(b.Pi, 1, 3), 0)
    gamma = sum(t ** 2 * R[k] for k, t in enumerate(taubar)) + sum(
        (taubar[k] - taubar[j]) ** 2 * X for (k, j), X in S.items())
    np.testing.assert_allclose(b.Gamma, np.kron(I2, gamma))
    np.testing.assert_allclose(b.xi[:, d:2 * d], -np.kron(Lb[0], BK))
    sound = theorem1.blocks(s, cert, taubar, mu, "sound")  # S terms on the taubar blocks
    np.testing.assert_allclose(blk(sound.Pi, 3, 5), np.kron(I2, S[0, 1]))
    np.testing.assert_allclose(blk(sound.Pi, 2, 4), 0)
    np.testing.assert_allclose(blk(sound.Pi, 5, 5), np.kron(I2, -R[1] - S[0, 1] - S[1, 2]))


def test_schur_step_on_random_certificates():
    """(8) < 0 iff Pi + xi^T Gamma xi < 0 when Gamma > 0."""
    s = examples.repaired().system
    rng = np.random.default_rng(3)
    found = lmi.check(s, 0.1, examples.MU_PAPER).certificate
    both = 0
    for trial in range(40):
        cert = found if trial == 0 else random_certificate(s, "kron", rng)
        b = theorem1.blocks(s, cert, 0.1, examples.MU_PAPER)
        assert np.linalg.eigvalsh(b.Gamma).min() > 0
        a, c = np.linalg.eigvalsh(b.schur).max() < 0, np.linalg.eigvalsh(b.compact).max() < 0
        assert a == c
        both += a
    assert both >= 1


@pytest.mark.parametrize("variant", theorem1.VARIANTS)
def test_the_schur_form_8_certifies_what_the_engine_does(variant):
    """LMI (8) solved by cvxpy itself, beside the engine's eq. (20), either side of the bound."""
    ex = examples.repaired()
    bound = lmi.max_delay(ex, ex.mu, variant=variant, tol=1e-4)
    model = theorem1.model(ex.system, variant)
    t = cp.Variable()
    X = list(model.variables.values())
    problem = cp.Problem(cp.Maximize(t), [*(V >> t * np.eye(2) for V in X),
                                          (model.schur + model.schur.T) / 2 << -t * np.eye(32),
                                          sum(cp.trace(V) for V in X) == 1])
    for alpha, expected in ((bound - 2e-3, True), (bound + 2e-3, False)):
        model.set_bounds(np.full(3, alpha), np.array(ex.mu))
        problem.solve(solver=cp.CLARABEL)
        assert (t.value > lmi.MARGIN_TOL) == expected
        assert lmi.check(ex, alpha, ex.mu, variant).feasible == expected


def test_tampered_certificates_are_rejected():
    ex = examples.repaired()
    cert = lmi.check(ex, 0.1, ex.mu).certificate
    assert theorem1.verify(ex.system, cert, 0.1, ex.mu).passed
    assert not theorem1.verify(ex.system, cert | {"P": -cert["P"]}, 0.1, ex.mu).passed
    assert not theorem1.verify(ex.system, cert | {"R1": 10 * cert["R1"]}, 0.1, ex.mu).passed
    assert not theorem1.verify(ex.system, cert, 0.6, ex.mu).passed


@pytest.mark.parametrize(("change", "match"), [
    (lambda c: c | {"P": c["P"] + np.array([[0.0, 0.5], [0.0, 0.0]])}, "symmetric"),
    (lambda c: c | {"P": np.full((2, 2), np.nan)}, "finite"),
    (lambda c: {k: v for k, v in c.items() if k != "Q3"}, "holds"),
    (lambda c: c | {"P": np.eye(3)}, "shape"),
    (lambda c: c | {"P": np.eye(4)}, "mix"),
    (lambda c: c | {"P": "x"}, "certificate matrix P must be a numeric array"),
    (lambda c: None, "the certificate must map names to matrices.*got NoneType"),
])
def test_a_malformed_certificate_is_refused(change, match):
    ex = examples.repaired()
    cert = lmi.check(ex, 0.1, ex.mu).certificate
    with pytest.raises(ValueError, match=match):
        theorem1.verify(ex.system, change(cert), 0.1, ex.mu)


@pytest.mark.parametrize("r", [-1, 2.5, "3"])
def test_block_names_need_a_count_of_edges(r):  # pairs(-1) was [], block_labels(-1) ['z(t)']
    for f in (theorem1.pairs, theorem1.block_labels):
        with pytest.raises(ValueError, match=r"r \(the number of edges\) must be"):
            f(r)


# --------------------------------------------------------------- invariances and searches
def test_invariance_under_relabelling_agents_2_to_N():
    rng = np.random.default_rng(5)
    adj = graphs.random_digraph(4, 0.1, seed=11)
    K = examples.lqr_consensus_gain(examples.A_PAPER, examples.B_PAPER,
                                    float(graphs.laplacian_spectrum(adj)[1].real))
    s = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, adj)
    perm = np.concatenate(([0], 1 + rng.permutation(3)))
    new = np.zeros_like(adj)
    new[np.ix_(perm, perm)] = adj
    t = MultiAgentSystem(examples.A_PAPER, examples.B_PAPER, K, new)
    where = {(int(perm[i]), int(perm[j])): k for k, (i, j) in enumerate(s.edges)}
    taubar, mu = rng.uniform(0.02, 0.08, s.r), rng.uniform(0, 0.9, s.r)
    order = [where[e] for e in t.edges]
    for structure in theorem1.STRUCTURES:
        a = lmi.check(s, taubar, mu, "sound", structure)
        b = lmi.check(t, taubar[order], mu[order], "sound", structure)
        assert a.feasible == b.feasible
        assert a.margin == pytest.approx(b.margin, rel=1e-4, abs=1e-9)


@pytest.mark.parametrize("variant, structure", [("paper", "kron"), ("sound", "full")])
def test_certified_set_is_an_interval_along_rays(variant, structure):
    """The bisection's assumption, checked on a grid."""
    ex = examples.repaired()
    engine = lmi.compiled(ex, variant, structure)
    for d in (np.ones(3), np.array([1, 0.5, 0.2])):
        grid = np.linspace(0.01, 0.8, 15)
        flags = [engine.check(a * d, ex.mu).feasible for a in grid]
        first = flags.index(False)
        assert flags[0] and not any(flags[first:])
        alpha = lmi.max_delay(ex, ex.mu, d, variant, structure)
        assert grid[first - 1] <= alpha + 1e-3 and alpha <= grid[first]


def test_max_delay_is_within_tol_of_the_boundary():
    ex = examples.repaired()
    a = lmi.max_delay(ex, ex.mu, tol=1e-3)
    assert lmi.check(ex, a, ex.mu).feasible and not lmi.check(ex, a + 1e-3, ex.mu).feasible
    assert lmi.max_delay(ex, ex.mu, [2, 2, 2], tol=5e-4) == pytest.approx(a / 2, abs=1e-3)
    assert a.decided and not a.capped
    assert lmi._search_checks(100.0, 1e-3) - 2 <= a.checks <= lmi._search_checks(100.0, 1e-3)


def test_region_rays():
    ex = examples.repaired()
    reg = lmi.region(ex, ex.mu, 0, 1, n_rays=4)
    assert len(reg.radii) == 4 and all(r > 0 for r in reg.radii)
    along = lmi.max_delay(ex, ex.mu, [1, 0, 0], tol=1e-2)
    assert reg.radii[0] == pytest.approx(along, abs=2e-2)
    x, y = reg.points()
    np.testing.assert_allclose(np.hypot(x, y), np.array(reg.radii, dtype=float))
    shifted = lmi.region(ex, ex.mu, 0, 1, n_rays=2, others=[0, 0, 0.1])
    assert shifted.radii[0] < reg.radii[0] + 2e-2
    for theta, radius in zip(shifted.angles, shifted.radii, strict=True):
        point = [radius * np.cos(theta), radius * np.sin(theta), 0.1]
        assert lmi.check(ex, point, ex.mu).feasible


def test_a_certified_search_limit_is_the_bound_flagged_not_infinity():
    ex = examples.repaired()
    got = lmi.max_delay(ex, ex.mu, alpha_max=1e-3)
    assert float(got) == 1e-3 and got.capped and got.decided and "capped" in repr(got)


def test_the_zero_delay_shortcut():
    got = lmi.max_delay(examples.paper_alternative(), examples.MU_PAPER)
    assert got == 0.0 and got.checks == 1


# ----------------------------------------------------------------- failures and bad input
def test_solver_stopped_and_failed_are_unknown(monkeypatch):
    ex = examples.repaired()
    monkeypatch.setitem(lmi._SOLVER_OPTIONS, "max_iter", 1)
    res = lmi.Engine(ex.system).check(0.1, ex.mu)
    assert not res.feasible and not res.decided and res.answer == "unknown"
    assert res.verdict.holds is None
    monkeypatch.setitem(lmi._SOLVER_OPTIONS, "max_iter", 200)
    engine = lmi.Engine(ex.system)

    def explode(*args, **kwargs):
        raise cp.SolverError("simulated Clarabel failure")

    monkeypatch.setattr(engine.problem, "solve", explode)
    res = engine.check(0.1, ex.mu)
    assert not res.decided and "simulated Clarabel failure" in res.status


def test_an_undecided_check_leaves_the_search_undecided(monkeypatch):
    ex = examples.repaired()
    engine = lmi.Engine(ex.system)
    real = engine.check

    def stopped_above(taubar, mu):
        res = real(taubar, mu)
        if np.max(taubar) > 0.05:
            return lmi._LMIResult(False, False, math.nan, None, "unknown: stopped", res.taubar,
                                 res.mu, res.form, True, 0.0, 0.0)
        return res

    monkeypatch.setattr(engine, "check", stopped_above)
    got = lmi._search(engine, np.array(ex.mu), np.ones(3), 1e-3, 100.0)
    assert float(got) <= 0.05 and not got.decided


@pytest.mark.parametrize("kwargs, message", [
    ({"mu": [0.7, 0.8, 1.0]}, r"mu_3 = 1 must be \[0, 1\) \(Theorem 1 needs mu_k < 1\)"),
    ({"mu": [0.7, -0.1, 0.5]}, "mu_2 = -0.1"),
    ({"taubar": [0.1, -0.1, 0.1]}, "taubar_2 = -0.1"),
    ({"taubar": [0.1, 0.1]}, r"one value per edge \(r = 3"),
    ({"taubar": [0.1, np.nan, 0.1]}, "finite"),
    ({"variant": "printed"}, "variant must be one of"),
    ({"structure": "dense"}, "structure must be one of"),
])
def test_bad_input(kwargs, message):
    ex = examples.repaired()
    with pytest.raises(ValueError, match=message):
        lmi.check(ex.system, **({"taubar": 0.1, "mu": ex.mu} | kwargs))


def test_single_agent_and_no_edges():
    one = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="two agents and an edge"):
        lmi.check(one, [], [])
    with pytest.raises(ValueError, match="two agents and an edge"):
        lmi.max_delay(one.replace(adjacency=np.zeros((2, 2))), [])


@pytest.mark.parametrize("tol, alpha_max, match", [
    (1e-300, 100.0, "double precision"), (0.0, 100.0, "tol"), (1e-3, 0.0, "alpha_max"),
    (1e-3, np.inf, "alpha_max"), (1e-3, "a", "alpha_max")])
def test_search_arguments(tol, alpha_max, match):
    ex = examples.repaired()
    with pytest.raises(ValueError, match=match):
        lmi.max_delay(ex, ex.mu, tol=tol, alpha_max=alpha_max)


@pytest.mark.parametrize("variant", theorem1.VARIANTS)
@pytest.mark.parametrize("tiny", [1e-100, 1e-200, 5e-324])
def test_certification_does_not_flip_at_tiny_taubar(variant, tiny):
    ex = examples.repaired()
    assert lmi.check(ex, 0.0, ex.mu, variant).feasible
    assert lmi.check(ex, tiny, ex.mu, variant).feasible
    assert lmi.check(ex, [tiny, 0.0, tiny], ex.mu, variant).feasible


def test_a_huge_taubar_is_not_certified_and_overflow_is_refused_by_name():
    ex = examples.repaired()
    assert not lmi.check(ex, 1e10, ex.mu).feasible
    cert = lmi.check(ex, 0.1, ex.mu).certificate
    with pytest.raises(ValueError, match="Gamma"):
        theorem1.blocks(ex.system, cert, 1e160, ex.mu)


def ring(N, n=2):
    A = -np.eye(n) + np.diag(np.ones(n - 1), 1)
    return MultiAgentSystem(A, np.eye(n), 0.3 * np.eye(n), graphs.ring(N))


def test_a_large_lmi_is_refused_before_it_is_built_and_no_limits_lifts_the_guard():
    with pytest.raises(ll.TooLarge, match=r"estimated at .* s.*no_limits"):
        lmi.check(ring(12), 0.1, 0.5, "sound", "full")
    with pytest.raises(ll.TooLarge, match="search"):
        lmi.region(examples.repaired(), examples.MU_PAPER, n_rays=2000)


def test_the_numpy_check_refuses_an_unknown_variant():
    """theorem1.blocks/verify read any variant but "paper" as sound (found by the sweep)."""
    ex = examples.repaired()
    found = lmi.check(ex, 0.1, ex.mu).certificate
    for call in (theorem1.blocks, theorem1.verify):
        with pytest.raises(ValueError, match=r"variant must be one of \('paper', 'sound'\)"):
            call(ex.system, found, 0.1, ex.mu, "x")
