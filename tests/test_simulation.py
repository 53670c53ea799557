"""The method of steps against exact solutions, expm, Lemma 1, jitcdde and the examples."""

import inspect
import math

import numpy as np
import oracles
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as npoly
from property_budget import cases
from scipy.linalg import expm
from scipy.special import lambertw

from lessonlib import MultiAgentSystem, _guard, delays, examples, graphs, hypotheses, simulation
from lessonlib._guard import TooLarge, no_limits
from lessonlib.dde import LinearDDE
from lessonlib.simulation import DEMO_DT, consensus_verdict, simulate, simulate_dde

X0 = np.array([[1.0, 0.0], [-1.0, 2.0], [0.5, -1.0]])
SINES = [(0.2, 0.05, 0.5), (0.12, 0.04, 0.7), (0.12, 0.04, 0.9)]


@pytest.fixture(scope="module")
def repaired():
    return examples.repaired().system


def exact_unit_delay(t):
    """z' = -z(t - 1), z = 1 on [-1, 0], by the method of steps in exact polynomial form."""
    pieces, prev, value = [], np.array([1.0]), 1.0
    for _ in range(4):  # on [m, m+1], z(m + s) = value - int_0^s prev
        piece = -npoly.polyint(prev)
        piece[0] += value
        pieces.append(piece)
        value, prev = npoly.polyval(1.0, piece), piece
    m = np.minimum(np.floor(t).astype(int), 3)
    return np.array([npoly.polyval(s - k, pieces[k]) for s, k in zip(t, m, strict=True)])


def two_agents():
    """Agent 2 listens to agent 1, A = 0, B = K = 1: z = x1 - x2 obeys z' = -z(t - 1)."""
    return MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], [[0, 0], [1, 0]])


def rightmost_root(a, c, tau):
    """The rightmost root of s = a - c exp(-s tau) (z' = a z - c z(t - tau)): Lambert W_0."""
    return complex(a + lambertw(-c * tau * np.exp(-a * tau), 0) / tau)


@pytest.mark.parametrize("dt", [0.1, 0.03])
def test_unit_delay_matches_the_exact_piecewise_polynomial(dt):
    # z is a polynomial of degree m on [m - 1, m]. The breakpoints 1 and 2 (jumps of z'' and
    # z''') are on the grid; cubic-Hermite history and RK4 are exact for cubics, so the run is
    # exact to rounding on [0, 3], and on [0, 4] when dt divides 1 (3 is then on the grid).
    # At dt = 0.03 the untracked jump J = 1 of the 4th derivative at t = 3 costs O(J h^5).
    tr = simulate(two_agents(), [1.0], [[1.0], [0.0]], 4.0, dt=dt)
    assert tr.t[-1] == 4.0
    h = np.diff(tr.t).max()
    exact = exact_unit_delay(tr.t)
    early = tr.t <= 3.0
    np.testing.assert_allclose(tr.z[early, 0, 0], exact[early], rtol=0, atol=1e-13)
    tol = 1e-13 if dt == 0.1 else h**5
    np.testing.assert_allclose(tr.z[:, 0, 0], exact, rtol=0, atol=tol)
    np.testing.assert_allclose(tr.x[:, 0, 0], 1.0, rtol=0, atol=0)  # the leader never moves
    dde = simulate_dde(LinearDDE([[0.0]], [[[-1.0]]]), [1.0], [1.0], 4.0, dt=dt)
    np.testing.assert_allclose(dde.x[:, 0], exact_unit_delay(dde.t), rtol=0, atol=tol)


def test_history_on_an_exponential_solution():
    # x' = a x(t - 1) has the solution exp(lambda t) for lambda = W0(a) (lambda = a e^-lambda)
    a = -0.2
    lam = float(lambertw(a).real)
    tr = simulate_dde(LinearDDE([[0.0]], [[[a]]]), [1.0], [1.0], 5.0, dt=0.05,
                      history=lambda s: np.array([np.exp(lam * s)]))
    np.testing.assert_allclose(tr.x[:, 0], np.exp(lam * tr.t), rtol=1e-10, atol=0)


def observed_orders(system, profiles, t_end, steps=(0.04, 0.02, 0.01), ref_dt=0.0025,
                    history=None):
    """log2 of successive ratios of the max error on the grid against a fine reference."""
    ref = simulate(system, profiles, X0, t_end, dt=ref_dt, history=history)
    errs = []
    for h in steps:
        tr = simulate(system, profiles, X0, t_end, dt=h, history=history)
        errs.append(np.abs(tr.x - ref.at(tr.t)).max())
    return np.log2(np.array(errs[:-1]) / errs[1:])


def test_order_four_with_constant_delays(repaired):
    orders = observed_orders(repaired, list(examples.SIM_DELAYS), 4.0)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_sinusoidal_delays(repaired):
    orders = observed_orders(repaired, [delays.Sinusoidal(*p) for p in SINES], 4.0)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_random_piecewise_linear_delays(repaired):
    profiles = [oracles.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=0.7, seed=k)
                for k in range(3)]
    orders = observed_orders(repaired, profiles, 4.0)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_sawtooth_delays(repaired):
    # tau jumps down at every drop: the drops and their arrivals are on the grid
    profiles = [oracles.Sawtooth(0.1, 0.25, 0.7), oracles.Sawtooth(0.05, 0.16, 0.8, offset=0.05),
                oracles.Sawtooth(0.08, 0.16, 0.5)]
    orders = observed_orders(repaired, profiles, 4.0, steps=(0.02, 0.01, 0.005), ref_dt=0.001)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_a_history_that_jumps_at_zero(repaired):
    def history(s):
        return np.array([[np.cos(3 * s), 1], [np.sin(s), 2 + s], [0.5, np.exp(s)]])

    orders = observed_orders(repaired, [0.25, 0.16, 0.16], 4.0, steps=(0.02, 0.01, 0.005),
                             ref_dt=0.001, history=history)
    assert np.all(orders >= 3.5), orders


def test_order_four_on_a_ring_with_a_different_sinusoid_per_edge(repaired):
    system = repaired.replace(adjacency=graphs.ring(8, directed=False))
    profiles = [delays.Sinusoidal(0.1, 0.03, 0.5, phase=k) for k in range(system.r)]
    x0 = np.random.default_rng(0).normal(size=(8, 2))
    ref = simulate(system, profiles, x0, 1.0, dt=0.0005)
    errs = [np.abs(simulate(system, profiles, x0, 1.0, dt=h).x[-1] - ref.x[-1]).max()
            for h in (0.008, 0.004, 0.002)]
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert np.all(orders >= 3.5), orders


def test_without_the_breakpoints_the_order_drops(repaired, monkeypatch):
    # every kink of the solution inside a step costs O(h^2) locally: the same runs with the
    # breakpoints left off the grid are far less accurate, and converge at a lower order
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    ref = simulate(repaired, profiles, X0, 4.0, dt=0.0025)
    steps = (0.04, 0.02, 0.01)
    tracked = [np.abs((tr := simulate(repaired, profiles, X0, 4.0, dt=h)).x
                      - ref.at(tr.t)).max() for h in steps]
    monkeypatch.setattr(simulation, "_breakpoints", lambda *args: (np.zeros(0), False))
    untracked = [np.abs((tr := simulate(repaired, profiles, X0, 4.0, dt=h)).x
                        - ref.at(tr.t)).max() for h in steps]
    assert all(u > 100 * k for u, k in zip(untracked, tracked, strict=True)), (tracked, untracked)
    order = np.log2(untracked[0] / untracked[-1]) / 2  # over dt = 0.04 ... 0.01
    assert order < 3, order


@pytest.mark.parametrize("ring", [False, True])
def test_zero_delays_against_expm(repaired, ring):
    # three agents: zero-delay edges folded into one matrix; a 20-agent ring (state of
    # dimension 40): each step is solved by iteration instead. RK4's error at h ||M|| ~ 0.04
    # is ~1e-11 here.
    system = repaired.replace(adjacency=graphs.ring(20, directed=False)) if ring else repaired
    x0 = np.random.default_rng(1).normal(size=(system.N, system.n))
    tr = simulate(system, [0.0] * system.r, x0, 1.0, dt=0.002)
    assert tr.t[-1] == 1.0 and (tr.iterated > 0) == ring
    M = system.global_system.delay_free_matrix
    exact = np.array([expm(M * s) @ x0.ravel() for s in tr.t[::50]])
    np.testing.assert_allclose(tr.x[::50].reshape(exact.shape), exact, rtol=0, atol=1e-9)


def test_relative_states_follow_lemma_1(repaired):
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    tr = simulate(repaired, profiles, X0, 6.0, dt=0.01)
    mean, amp, freq = SINES[1]
    np.testing.assert_allclose(tr.delays[:, 1], mean + amp * np.sin(2 * np.pi * freq * tr.t))
    assert tr.delays.shape == (tr.t.size, 3)
    Ux = np.einsum("ab,tbn->tan", repaired.U, tr.x)  # eq. (23): z = (U kron I) x
    np.testing.assert_allclose(tr.z, Ux, rtol=0, atol=1e-14)
    # independent: simulate the relative-state system, eq. (7), on its own
    z0 = (repaired.U @ X0).ravel()
    direct = simulate_dde(repaired.relative_system, profiles, z0, 6.0, dt=0.01)
    ts = np.linspace(0.0, 6.0, 61)
    Ux_dense = np.einsum("ab,tbn->tan", repaired.U, tr.at(ts)).reshape(61, -1)
    np.testing.assert_allclose(Ux_dense, direct.at(ts), rtol=0, atol=1e-8)
    err = np.sqrt((tr.z ** 2).sum(axis=2)).max(axis=1)
    np.testing.assert_allclose(tr.consensus_error, err)


def test_network_form_matches_the_global_dde_on_a_weighted_digraph():
    # simulate() writes each edge's term into one agent's block; system.global_system is
    # built independently from the edge Laplacians L_k (eq. (6))
    rng = np.random.default_rng(4)
    adj = graphs.random_digraph(5, 0.5, seed=4) * rng.uniform(0.5, 2.0, (5, 5))
    adj[0, 3] = 1.3  # agent 1 listens too: its edges reach every relative state
    system = MultiAgentSystem([[0.0, 1.0], [-1.0, -0.5]], [[0.0], [1.0]], [[0.4, 0.6]], adj)
    profiles = [delays.Sinusoidal(0.1 + 0.02 * k, 0.03, 0.3 + 0.1 * k, phase=k)
                for k in range(system.r)]
    x0 = rng.normal(size=(5, 2))
    net = simulate(system, profiles, x0, 3.0, dt=0.005)
    glob = simulate_dde(system.global_system, profiles, x0.ravel(), 3.0, dt=0.005)
    ts = np.linspace(0.0, 3.0, 31)
    np.testing.assert_allclose(net.at(ts).reshape(31, -1), glob.at(ts), rtol=0, atol=1e-9)


def test_jitcdde_oracle_time_varying_delays(repaired):
    import jitcdde_oracle as J

    ok, why = J.available()
    if not ok:
        pytest.skip(why)
    ts = np.linspace(0.0, 10.0, 41)
    try:
        xj, _, _ = J.simulate(repaired, [J.sinusoid(*p) for p in SINES], X0, ts, max_delay=0.26)
    except J.Unavailable as exc:
        pytest.skip(str(exc))
    tr = simulate(repaired, [delays.Sinusoidal(*p) for p in SINES], X0, 10.0)
    np.testing.assert_allclose(tr.at(ts), xj, rtol=0, atol=1e-6)


@pytest.mark.parametrize("example", examples.all_examples(), ids=lambda e: e.name)
def test_demo_step_meets_its_documented_accuracy(example):
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    fine = simulate(example.system, profiles, X0, 20.0, dt=1e-3)
    tr = simulate(example.system, profiles, X0, 20.0, dt=DEMO_DT)
    scale = max(1.0, np.abs(fine.x).max())
    assert np.abs(tr.x - fine.at(tr.t)).max() <= 1e-6 * scale


def test_the_default_step_meets_its_documented_accuracy(repaired):
    for profiles in (list(examples.SIM_DELAYS), [delays.Sinusoidal(*p) for p in SINES]):
        tr = simulate(repaired, profiles, X0, 20.0)
        fine = simulate(repaired, profiles, X0, 20.0, dt=tr.dt / 4)
        assert np.abs(tr.x - fine.at(tr.t)).max() <= 1e-6 * max(1.0, np.abs(fine.x).max())


def test_repaired_example_converges_and_the_printed_one_diverges():
    for ex, status in ((examples.repaired(), "converging"), (examples.paper(), "diverging")):
        v = simulate(ex, ex.sim_delays, examples.X0, 20.0, dt=DEMO_DT).verdict()
        assert v.status == status and v.holds is (status == "converging"), v
    printed = examples.paper().system
    assert not hypotheses.report(printed)["zero_delay_consensus"].holds
    v = simulate(printed, [0.0] * 3, X0, 20.0).verdict()
    # the rate is the rightmost eigenvalue of the delay-free closed loop, 2.118 (errata E2)
    rightmost = np.linalg.eigvals(printed.global_system.delay_free_matrix).real.max()
    assert v.status == "diverging" and v.evidence["rate"] == pytest.approx(rightmost, rel=0.05)


def test_repaired_example_converges_at_small_delays(repaired):
    profiles = [delays.Sinusoidal(0.05, 0.02, 0.3), 0.04, oracles.Sawtooth(0.0, 0.05, 0.5)]
    tr = simulate(repaired, profiles, X0, 30.0)
    assert tr.iterated > 0 and any("reaches 0" in n for n in tr.notes)
    v = tr.verdict()
    assert v.status == "converging" and v.evidence["rate"] < 0, v


def test_a_step_longer_than_the_delay_is_shortened_or_iterated(repaired):
    ref = simulate(repaired, [0.05, 0.02, 0.03], X0, 2.0, dt=0.002)
    short = simulate(repaired, [0.05, 0.02, 0.03], X0, 2.0, dt=0.05)
    assert short.dt == 0.02 and any("shortened" in n for n in short.notes)
    it = simulate(repaired, [0.05, 0.001, 0.03], X0, 2.0, dt=0.02)
    assert it.iterated > 0 and any("iteration" in n for n in it.notes)
    ref_it = simulate(repaired, [0.05, 0.001, 0.03], X0, 2.0, dt=0.001)
    np.testing.assert_allclose(short.x[-1], ref.x[-1], atol=1e-6)
    np.testing.assert_allclose(it.x[-1], ref_it.x[-1], atol=1e-6)


def test_richardson_error_estimate_matches_the_actual_error(repaired):
    tr = simulate(repaired, list(examples.SIM_DELAYS), X0, 2.0, dt=0.05)
    fine = simulate(repaired, list(examples.SIM_DELAYS), X0, 2.0, dt=0.001)
    actual = np.abs(tr.x - fine.at(tr.t)).max()
    assert tr.estimate_error() == pytest.approx(actual, rel=0.05)


def test_the_stepping_is_one_readable_function():
    # lesson 05 shows it with inspect.getsource: one function, short, no loop per edge
    source = inspect.getsource(simulation.method_of_steps)
    body = source.split('"""')[2]
    code = [line for line in body.splitlines() if line.strip() and not line.strip().startswith("#")]
    assert 25 <= len(code) <= 45, len(code)
    assert "for k" not in body and "edges" not in body


# ---------------------------------------------------------------------------- the verdict
def test_a_slowly_oscillating_decay_is_not_read_as_growth():
    # the reported case: unstable agents (a = 1.1256) that reach consensus, with a slow
    # oscillation. The rightmost roots of the relative system are -0.0357 +- 0.313j (Lambert
    # W), yet the verdict read "diverging at rate 0.175" from a short window (the relative
    # state was lost in the rounding of the agents' growing states after 22 s)
    a, b, k, w, tau = 1.1256, 0.4403, 1.4080, 1.8829, 0.8411
    s = rightmost_root(a, w * b * k, tau)
    assert s.real == pytest.approx(-0.0357, abs=5e-4) and abs(s.imag) == pytest.approx(0.313,
                                                                                        abs=2e-3)
    system = MultiAgentSystem([[a]], [[b]], [[k]], [[0, 0], [w, 0]])
    tr = simulate(system, [tau], [[1.0459], [-1.3292]], 400.0)
    assert not tr.stopped
    v = tr.verdict()
    assert v.status == "converging" and v.holds is True, v
    assert v.evidence["rate"] == pytest.approx(s.real, rel=0.1)


@settings(max_examples=cases(25), deadline=None)
@given(a=st.floats(0.05, 1.0), sigma=st.floats(0.02, 0.3), grows=st.booleans(),
       omega=st.floats(0.1, 1.0), w=st.floats(0.5, 2.0), b=st.floats(0.3, 2.0))
def test_the_verdict_has_the_sign_of_the_rightmost_root(a, sigma, grows, omega, w, b):
    # scalar two-agent systems with unstable agents (a > 0) whose relative state
    # z' = a z - c z(t - tau) has its rightmost roots at sigma +- i omega (slow oscillations,
    # periods 6 to 60 s): pick tau and c so that s solves s = a - c exp(-s tau), keep it if
    # Lambert W_0 says it is the rightmost, and run long enough for 3 / |sigma| and 6 periods
    s = complex(sigma if grows else -sigma, omega)
    assume(a > s.real + 0.01)
    tau = math.atan2(omega, a - s.real) / omega  # makes c = (a - s) exp(s tau) real, > 0
    c = ((a - s) * np.exp(s * tau)).real
    root = rightmost_root(a, c, tau)
    assume(abs(root - s) < 1e-6 * abs(s))
    t_end = max(3 / sigma, 12 * math.pi / omega)
    assume(a * t_end < 300)  # the agents' own states stay far below the size cap
    system = MultiAgentSystem([[a]], [[b]], [[c / (w * b)]], [[0, 0], [w, 0]])
    v = simulate(system, [tau], [[1.0], [-0.5]], t_end).verdict()
    assert v.status == ("diverging" if grows else "converging"), (root, tau, c, t_end, v)


def lambert_abscissa(system, tau):
    """The spectral abscissa of eq. (7) with one delay tau on every edge and scalar agents:
    z' = a z - Lbar z(t - tau) splits into z' = a z - lambda_i b k z(t - tau)."""
    lam = np.linalg.eigvals(system.reduced_laplacian)
    a, bk = float(system.A[0, 0]), float(system.BK[0, 0])
    return max(rightmost_root(a, li * bk, tau).real for li in lam.real)


@pytest.mark.parametrize("t_end", [60.0, 250.0])
def test_unstable_agents_whose_relative_state_converges_are_converging(t_end):
    # A = 0.3 > 0: the common motion grows like exp(0.3 t) while z decays (spectral abscissa
    # -0.78): the verdict is about the relative state
    system = MultiAgentSystem([[0.3]], [[1.0]], [[1.0]], graphs.path(3, directed=False))
    exact = lambert_abscissa(system, 0.1)
    assert exact < -0.5
    tr = simulate(system, [0.1] * system.r, [[1.0], [-0.5], [2.0]], t_end)
    assert not tr.stopped and (t_end < 200 or np.abs(tr.x).max() > 1e20)
    v = tr.verdict()
    assert v.status == "converging" and v.holds is True, v
    assert v.evidence["rate"] == pytest.approx(exact, rel=0.1)


def test_a_relative_state_growing_slower_than_the_agents_is_diverging():
    # a = 1, gain 0.5 on the path: z grows (rate near 0.5) while x grows faster (rate 1)
    system = MultiAgentSystem([[1.0]], [[1.0]], [[0.5]], graphs.path(3, directed=False))
    exact = lambert_abscissa(system, 0.05)
    assert 0.2 < exact < 0.9
    v = simulate(system, [0.05] * system.r, [[1.0], [-0.5], [2.0]], 60.0).verdict()
    assert v.status == "diverging" and v.holds is False, v
    assert v.evidence["rate"] == pytest.approx(exact, rel=0.1)


def test_runs_that_overflow_or_pass_the_cap_are_never_converging():
    printed = examples.paper().system  # diverges at rate 2.118 without delay
    tr = simulate(printed, [0.0, 0.0, 0.0], X0, 1000.0)
    assert tr.stopped and tr.t[-1] < 300 and np.all(np.isfinite(tr.x))
    assert tr.verdict().status == "diverging"
    # agents that agree but grow (a = 0.5) pass the cap at t ~ 920: not converging either
    system = MultiAgentSystem([[0.5]], [[1.0]], [[1.0]], graphs.path(3, directed=False))
    tr = simulate(system, [0.1] * system.r, [[1.0], [-0.5], [2.0]], 1200.0)
    assert tr.stopped and tr.stop_reason == "size cap" and any("passed" in n for n in tr.notes)
    assert tr.verdict().status == "undecided"


def test_the_verdict_on_known_curves():
    t = np.linspace(0, 10, 501)
    assert consensus_verdict(t, np.exp(-t)).status == "converging"
    v = consensus_verdict(t, np.exp(0.5 * t) * (1.5 + np.sin(40 * t)))
    assert v.status == "diverging" and v.evidence["rate"] == pytest.approx(0.5, rel=0.1)
    assert consensus_verdict(t, 1 + 0.01 * np.sin(t)).status == "undecided"
    assert consensus_verdict(t, np.zeros_like(t)).status == "converging"
    with pytest.raises(ValueError, match="error must be finite"):
        consensus_verdict(t, np.where(t < 9, np.exp(t), np.inf))
    assert consensus_verdict(t, np.exp(-t), stopped="size cap").status == "undecided"
    # a quarter period of a slow oscillation looks like growth; the whole run shows it is not
    slow = np.linspace(0, 60, 3001)
    e = np.exp(-0.03 * slow) * np.abs(np.cos(0.16 * slow))
    assert consensus_verdict(slow, e).status == "undecided"


# ----------------------------------------------------------------------- the cost guard
def test_a_very_long_run_is_refused_with_its_estimate(repaired):
    with pytest.raises(TooLarge, match=r"simulate \(.*steps.*estimated.*no_limits"):
        simulate(repaired, [0.1] * 3, X0, 1e6)


def test_the_estimate_is_made_before_any_work(repaired, monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("stepped before the estimate")

    monkeypatch.setattr(simulation, "method_of_steps", fail)
    monkeypatch.setattr(simulation, "_breakpoints", fail)
    with pytest.raises(TooLarge):
        simulate(repaired, [0.1] * 3, X0, 1e6)


def test_no_limits_lifts_the_guard(repaired, monkeypatch):
    monkeypatch.setattr(_guard, "LIMIT_SECONDS", 1e-3)
    with pytest.raises(TooLarge):
        simulate(repaired, [0.1] * 3, X0, 5.0)
    with no_limits():
        assert simulate(repaired, [0.1] * 3, X0, 5.0).t[-1] == 5.0


# ---------------------------------------------------------------------------- bad inputs
class Boom(Exception):
    pass


class Raising(delays.Constant):
    def __call__(self, t):
        raise Boom("the user's own delay failed")


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"delays": [0.1, 0.1]}, "one delay per edge"),
    ({"delays": 0.1}, "one delay per edge"),
    ({"delays": [0.1, -0.1, 0.1]}, "must be >= 0"),
    ({"delays": [0.1, delays.Sinusoidal(0.5, 0.4, 0.5), 0.1]}, r"edge k = 2.*tau'\(t\) < 1"),
    ({"delays": [0.1, lambda s: 0.1, 0.1]}, "plain callable"),
    ({"delays": [0.1, np.nan, 0.1]}, "finite"),
    ({"x0": np.zeros((2, 2))}, r"x0 must have shape \(3, 2\)"),
    ({"x0": [[np.nan, 0], [0, 0], [0, 0]]}, "x0 must be finite"),
    ({"t_end": 0.0}, "t_end"),
    ({"t_end": np.inf}, "t_end"),
    ({"dt": -0.1}, "dt"),
    ({"dt": 0.0}, "dt"),
    ({"history": lambda s: np.zeros(3)}, r"history.*shape \(3, 2\)"),
    ({"history": lambda s: np.full((3, 2), np.nan)}, "history.*finite"),
    ({"history": "soon"}, "history must be a callable"),
])
def test_bad_input_names_the_problem(repaired, kwargs, match):
    args = {"delays": [0.1, 0.1, 0.1], "x0": X0, "t_end": 1.0} | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(repaired, **args)


def test_a_delay_or_history_that_raises_surfaces_the_users_exception(repaired):
    with pytest.raises(ValueError, match=r"delays\[0\].*the user's own delay failed") as info:
        simulate(repaired, [Raising(0.1), 0.1, 0.1], X0, 1.0)
    assert isinstance(info.value.__cause__, Boom)

    def history(s):
        raise Boom("no past")

    with pytest.raises(ValueError, match=r"history.*no past") as info:
        simulate(repaired, [0.1] * 3, X0, 1.0, history=history)
    assert isinstance(info.value.__cause__, Boom)


def test_simulate_and_simulate_dde_refuse_each_others_equations(repaired):
    with pytest.raises(ValueError, match=r"MultiAgentSystem.*got LinearDDE"):
        simulate(repaired.global_system, [0.1] * 3, X0, 1.0)
    with pytest.raises(ValueError, match="LinearDDE"):
        simulate_dde(repaired, [0.1] * 3, X0, 1.0)
    with pytest.raises(ValueError, match=r"times must lie in \[0, 1\]"):
        simulate(repaired, [0.1] * 3, X0, 1.0).at(1.5)
