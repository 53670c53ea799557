"""Property-based tests (hypothesis) over random graphs, gains and delays (issue 12).

Bounded to about a minute in total: few examples where each costs a simulation or an LMI
search, many where each is a matrix identity or an argument check. Four properties:

* Lemma 1's identities hold on random weighted digraphs;
* the simulation's verdict agrees with the sign of the exact spectral abscissa of the
  relative-state system whenever that abscissa is clearly away from zero, unstable agents
  (A not Hurwitz) included;
* the certified bound of the sound variant of Theorem 1 never exceeds the exact limit for
  constant delays along the same ray;
* every public function, given a bad argument, answers or raises ValueError/TypeError
  naming that argument.
"""

from __future__ import annotations

import math

import beyond_oracles
import numpy as np
import oracles
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from property_budget import cases
from scipy.optimize import linear_sum_assignment

import lessonlib as ll
from lessonlib import graphs, hypotheses, inequalities, lemma1, lmi, protocol, simulation, theorem1
from lessonlib.beyond import compare, margins, roots

SLOW_OK = [HealthCheck.too_slow]
FAST = settings(max_examples=cases(40), deadline=None, suppress_health_check=SLOW_OK)
SLOW = settings(max_examples=cases(20), deadline=None, suppress_health_check=SLOW_OK)


# --------------------------------------------------------------------------- strategies
@st.composite
def adjacencies(draw, min_agents: int = 2, max_agents: int = 5, tree: bool = False):
    """A random weighted digraph; with ``tree`` it has a directed spanning tree."""
    N = draw(st.integers(min_agents, max_agents))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    p = draw(st.floats(0.0, 1.0))
    adj = (rng.random((N, N)) < p) * rng.uniform(0.3, 2.0, (N, N))
    np.fill_diagonal(adj, 0.0)
    if tree:
        for i in range(1, N):  # agent i listens to an earlier agent: a tree rooted at 1
            adj[i, rng.integers(i)] = max(adj[i, rng.integers(i)], rng.uniform(0.3, 2.0))
    return adj


@st.composite
def systems(draw, max_agents: int = 4, max_states: int = 2):
    """A random multi-agent system with a spanning tree (A may be unstable)."""
    adj = draw(adjacencies(2, max_agents, tree=True))
    n = draw(st.integers(1, max_states))
    m = draw(st.integers(1, n))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    K = rng.normal(size=(m, n))
    return ll.MultiAgentSystem(A, B, K, adj)


def multiset_close(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    if a.shape != b.shape:
        return False
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    return bool(np.all(cost[rows, cols] <= tol))


# ------------------------------------------------------------------------- Lemma 1
@FAST
@given(adjacencies(1, 7), st.integers(1, 3), st.integers(0, 2**31 - 1))
def test_lemma1_identities_on_random_graphs(adj, n, seed):
    N = adj.shape[0]
    rng = np.random.default_rng(seed)
    s = ll.MultiAgentSystem(rng.normal(size=(n, n)), rng.normal(size=(n, 1)),
                            rng.normal(size=(1, n)), adj)
    U, W = lemma1.U(N), lemma1.W(N)
    np.testing.assert_array_equal(U @ W, np.eye(N - 1))
    Lk = s.edge_laplacians
    np.testing.assert_allclose(Lk.sum(axis=0) if s.r else np.zeros((N, N)), s.laplacian,
                               atol=1e-12)
    np.testing.assert_allclose(s.reduced_laplacians, U @ Lk @ W, atol=1e-12)  # Lbar_k = U L_k W
    np.testing.assert_allclose(s.reduced_laplacian, U @ s.laplacian @ W, atol=1e-12)
    # eig(Lbar) = eig(L) with one zero removed, for every Laplacian
    lam_L = np.linalg.eigvals(s.laplacian)
    i0 = int(np.argmin(np.abs(lam_L)))
    scale = max(1.0, float(np.abs(lam_L).max()))
    assert multiset_close(np.linalg.eigvals(s.reduced_laplacian), np.delete(lam_L, i0),
                          1e-6 * scale)
    # z = (U kron I) x and back, and the relative system's right-hand side (trials)
    x = rng.normal(size=(N, n))
    z = lemma1.to_relative(x)
    np.testing.assert_allclose(z, (np.kron(U, np.eye(n)) @ x.ravel()).reshape(N - 1, n))
    np.testing.assert_allclose(np.tile(x[0], N) + np.kron(W, np.eye(n)) @ z.ravel(), x.ravel(),
                               atol=1e-12)  # x = 1 kron x_1 + (W kron I) z
    if N > 1 and s.r:
        assert oracles.verify_lemma1(s, trials=2, seed=seed % 1000).holds
        # the protocol agent by agent equals the Kronecker form, eq. (7)
        xd = rng.normal(size=(s.r, N, n))
        np.testing.assert_allclose(
            oracles.agent_derivatives(s, x, xd).ravel(),
            s.global_system.rhs(x.ravel(), xd.reshape(s.r, -1)), atol=1e-10)
        # the delay-free modes: eig(I kron A - Lbar kron BK) = union of eig(A - lambda BK)
        assert lemma1.modes(s).mismatch < 1e-6


# ------------------------------------------------------------ the simulation verdict
@SLOW
@given(systems(max_agents=3, max_states=2), st.floats(0.0, 0.4))
def test_the_simulation_verdict_agrees_with_the_exact_abscissa(system, tau):
    found = roots.characteristic_roots(system, tau, 1)
    a = found.abscissa
    assume(abs(a) > 0.2 and found.verdict.holds is not None)
    # the agents themselves may be unstable: their common motion grows like exp(max Re eig A)
    assume(float(np.linalg.eigvals(system.A).real.max()) < 3.0)
    t_end = min(60.0, max(20.0, 15.0 / abs(a)))
    rng = np.random.default_rng(0)
    x0 = rng.normal(size=(system.N, system.n))
    with ll.no_limits():
        traj = simulation.simulate(system, [tau] * system.r, x0, t_end)
    v = traj.verdict()
    want = "converging" if a < 0 else "diverging"
    assert v.status == want, (a, v, system)


# ------------------------------------------------------- soundness of the sound variant
@SLOW
@given(systems(max_agents=3, max_states=2), st.booleans(), st.integers(0, 2**31 - 1),
       st.floats(0.0, 0.9))
def test_the_sound_bound_never_exceeds_the_exact_limit(system, uniform, seed, mu):
    # constant delays satisfy every rate bound mu >= 0, so any mu gives a valid comparison
    assume(hypotheses.is_hurwitz(system.delay_free_matrix)[0])
    d = None if uniform else np.random.default_rng(seed).uniform(0.2, 1.0, system.r)
    bound = lmi.max_delay(system, mu, d, variant="sound", structure="kron", tol=1e-2,
                          alpha_max=10.0)
    exact = margins.delay_margin(system, d)
    assert float(bound) <= float(exact) * (1 + compare._EXCEED_RTOL), (bound, exact)


# ------------------------------------------------------------------ bad arguments
EX = ll.examples.repaired()
S, MU = EX.system, (0.7, 0.8, 0.9)
CERT = lmi.check(S, 0.1, MU, "sound").certificate
X0 = np.array(ll.examples.X0)
F = inequalities.random_function("polynomial", 2)
DDE = ll.dde.LinearDDE([[0.0]], [[[-1.0]]])

#: (function, argument name, call with the bad value in that argument's place)
CALLS = [
    ("MultiAgentSystem", "A", lambda v: ll.MultiAgentSystem(v, EX.system.B, EX.system.K,
                                                            graphs.paper_graph())),
    ("MultiAgentSystem", "K", lambda v: ll.MultiAgentSystem(EX.system.A, EX.system.B, v,
                                                            graphs.paper_graph())),
    ("MultiAgentSystem", "adjacency", lambda v: ll.MultiAgentSystem(EX.system.A, EX.system.B,
                                                                    EX.system.K, v)),
    ("ring", "N", lambda v: graphs.ring(v)),
    ("random_digraph", "p", lambda v: graphs.random_digraph(4, v)),
    ("from_edges", "edge", lambda v: graphs.from_edges([v], 3)),
    ("lemma1.U", "N", lambda v: lemma1.U(v)),
    ("verify_lemma1", "trials", lambda v: oracles.verify_lemma1(S, trials=v)),
    ("verify_lemma1", "system", lambda v: oracles.verify_lemma1(v)),
    ("control_inputs", "x_delayed", lambda v: protocol.control_inputs(S, v)),
    ("hypotheses.report", "system", lambda v: hypotheses.report(v)),
    ("theorem1.blocks", "taubar", lambda v: theorem1.blocks(S, CERT, v, MU, "sound")),
    ("theorem1.blocks", "mu", lambda v: theorem1.blocks(S, CERT, 0.1, v, "sound")),
    ("theorem1.verify", "certificate", lambda v: theorem1.verify(S, {"P": v}, 0.1, MU)),
    ("lmi.check", "taubar", lambda v: lmi.check(S, v, MU, "sound")),
    ("lmi.check", "mu", lambda v: lmi.check(S, 0.1, v, "sound")),
    ("lmi.check", "variant", lambda v: lmi.check(S, 0.1, MU, v)),
    ("lmi.check", "structure", lambda v: lmi.check(S, 0.1, MU, "sound", v)),
    ("lmi.max_delay", "tol", lambda v: lmi.max_delay(S, MU, tol=v)),
    ("lmi.max_delay", "alpha_max", lambda v: lmi.max_delay(S, MU, alpha_max=v)),
    ("lmi.max_delay", "direction", lambda v: lmi.max_delay(S, MU, v)),
    ("lmi.region", "n_rays", lambda v: lmi.region(S, MU, n_rays=v)),
    ("lmi.region", "k1", lambda v: lmi.region(S, MU, v, 1, n_rays=2)),
    ("simulate", "x0", lambda v: simulation.simulate(S, [0.1] * 3, v, 1.0)),
    ("simulate", "t_end", lambda v: simulation.simulate(S, [0.1] * 3, X0, v)),
    ("simulate", "dt", lambda v: simulation.simulate(S, [0.1] * 3, X0, 1.0, dt=v)),
    ("simulate", "delays", lambda v: simulation.simulate(S, [v, 0.1, 0.1], X0, 1.0)),
    ("characteristic_roots", "delays", lambda v: roots.characteristic_roots(S, v)),
    ("characteristic_roots", "k", lambda v: roots.characteristic_roots(S, 0.1, v)),
    ("characteristic_roots", "system", lambda v: roots.characteristic_roots(v, 0.1)),
    ("delay_margin", "direction", lambda v: margins.delay_margin(S, v)),
    ("delay_margin", "alpha_max", lambda v: margins.delay_margin(S, [1, 2, 1], alpha_max=v)),
    ("stable_region", "tau1", lambda v: beyond_oracles.stable_region(S, 0, 1, v, [0.1])),
    ("stable_region", "k1", lambda v: beyond_oracles.stable_region(S, v, 1, [0.1], [0.1])),
    ("worst_in_box", "points", lambda v: beyond_oracles.worst_in_box(S, [0.1] * 3, v)),
    ("worst_in_box", "taubar", lambda v: beyond_oracles.worst_in_box(S, v)),
    ("jensen", "gamma", lambda v: inequalities.jensen(F, v)),
    ("jensen", "X", lambda v: inequalities.jensen(F, 1.0, v)),
    ("split_bound", "tau", lambda v: inequalities.split_bound(F, 0.1, 0.5, v)),
    ("random_function", "n", lambda v: inequalities.random_function(n=v)),
    ("delays.Constant", "delay", lambda v: ll.delays.Constant(v)),
    ("delays.Sinusoidal", "mean", lambda v: ll.delays.Sinusoidal(v, 0.1, 1.0)),
]

BAD = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, -1.0, -1e-300, 2.5, 1e308, 0.0, True,
                     "x", "", None, {}, [], (1, 2), object(), 1j, -7]),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=5),
    st.builds(lambda shape, x: np.full(shape, x),
              st.lists(st.integers(0, 4), min_size=0, max_size=3).map(tuple),
              st.sampled_from([math.nan, math.inf, -1.0, 0.5, 3.0])),
)


@settings(max_examples=cases(250), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(CALLS), BAD)
def test_every_public_function_answers_or_names_the_bad_argument(call, value):
    name, argument, run = call
    try:
        run(value)
    except ll.TooLarge:
        pass  # refused by its estimated cost, with how to go on: an answer
    except (ValueError, TypeError) as exc:
        text = str(exc).lower()
        assert argument.lower() in text, (name, argument, value, str(exc))
    except Exception as exc:
        pytest.fail(f"{name}({argument}={value!r}) raised {type(exc).__name__}: {exc}")
