"""The method of steps against exact solutions, expm, Lemma 1, jitcdde and the examples."""

import numpy as np
import pytest
from numpy.polynomial import polynomial as npoly
from scipy.linalg import expm
from scipy.special import lambertw

from lessonlib import MultiAgentSystem, delays, examples, graphs, hypotheses
from lessonlib.dde import LinearDDE
from lessonlib.exact import spectrum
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
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    orders = observed_orders(repaired, profiles, 4.0)
    assert np.all(orders >= 3.5), orders


def test_breakpoints_are_what_keeps_the_error_small(repaired):
    # without them, every kink of the solution inside a step costs O(h^2) locally
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    ref = simulate(repaired, profiles, X0, 4.0, dt=0.0025)
    for h in (0.04, 0.02, 0.01):
        runs = [simulate(repaired, profiles, X0, 4.0, dt=h, track_breakpoints=track)
                for track in (True, False)]
        tracked, untracked = (np.abs(tr.x - ref.at(tr.t)).max() for tr in runs)
        assert untracked > 100 * tracked, (h, tracked, untracked)
    assert any("not tracked" in n for n in runs[1].notes)


def test_order_four_on_a_ring_with_a_different_sinusoid_per_edge(repaired):
    system = repaired.replace(adjacency=graphs.undirected_ring(8))
    profiles = [delays.Sinusoidal(0.1, 0.03, 0.5, phase=k) for k in range(system.r)]
    x0 = np.random.default_rng(0).normal(size=(8, 2))
    ref = simulate(system, profiles, x0, 1.0, dt=0.0005)
    errs = [np.abs(simulate(system, profiles, x0, 1.0, dt=h).x[-1] - ref.x[-1]).max()
            for h in (0.008, 0.004, 0.002)]
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert np.all(orders >= 3.5), orders


def test_order_four_with_random_piecewise_linear_delays(repaired):
    profiles = [delays.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=0.7, seed=k)
                for k in range(3)]
    orders = observed_orders(repaired, profiles, 4.0)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_sawtooth_delays(repaired):
    # tau jumps down at every drop: the drops and their arrivals are on the grid
    profiles = [delays.Sawtooth(0.1, 0.25, 0.7), delays.Sawtooth(0.05, 0.16, 0.8, offset=0.05),
                delays.Sawtooth(0.08, 0.16, 0.5)]
    orders = observed_orders(repaired, profiles, 4.0, steps=(0.02, 0.01, 0.005), ref_dt=0.001)
    assert np.all(orders >= 3.5), orders


def test_order_four_with_a_history_that_jumps_at_zero(repaired):
    def history(s):
        return np.array([[np.cos(3 * s), 1], [np.sin(s), 2 + s], [0.5, np.exp(s)]])

    tr = simulate(repaired, [0.25, 0.16, 0.16], X0, 1.0, history=history)
    assert any("jumps at t = 0" in n for n in tr.notes)
    orders = observed_orders(repaired, [0.25, 0.16, 0.16], 4.0, steps=(0.02, 0.01, 0.005),
                             ref_dt=0.001, history=history)
    assert np.all(orders >= 3.5), orders


@pytest.mark.parametrize("ring", [False, True])
def test_zero_delays_against_expm(repaired, ring):
    # three agents: zero-delay edges folded into one matrix; a 20-agent ring (state of
    # dimension 40): each step is solved by iteration instead
    system = repaired.replace(adjacency=graphs.undirected_ring(20)) if ring else repaired
    # dimension 40): each step is solved by iteration instead. RK4's error at h ||M|| ~ 0.04
    # is ~1e-11 here.
    x0 = np.random.default_rng(1).normal(size=(system.N, system.n))
    tr = simulate(system, [0.0] * system.r, x0, 1.0, dt=0.002)
    assert tr.t[-1] == 1.0
    M = system.global_system.delay_free_matrix
    exact = np.array([expm(M * s) @ x0.ravel() for s in tr.t[::50]])
    np.testing.assert_allclose(tr.x[::50].reshape(exact.shape), exact, rtol=0, atol=1e-9)


def test_relative_states_follow_lemma_1(repaired):
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    tr = simulate(repaired, profiles, X0, 6.0, dt=0.01)
    mean, amp, freq = SINES[1]
    np.testing.assert_allclose(tr.delays[:, 1], mean + amp * np.sin(2 * np.pi * freq * tr.t))
    assert tr.delays.shape == (tr.t.size, 3)
    Ux = np.einsum("ab,tbn->tan", repaired.U, tr.x)
    np.testing.assert_allclose(tr.z, Ux, rtol=0, atol=1e-14)
    # independent: simulate the relative-state system (eq. z_dynamics) directly
    z0 = (repaired.U @ X0).ravel()
    direct = simulate_dde(repaired.relative_system, profiles, z0, 6.0, dt=0.01)
    ts = np.linspace(0.0, 6.0, 61)
    Ux_dense = np.einsum("ab,tbn->tan", repaired.U, tr.at(ts)).reshape(61, -1)
    np.testing.assert_allclose(Ux_dense, direct.at(ts), rtol=0, atol=1e-8)
    err = np.sqrt((tr.z ** 2).sum(axis=2)).max(axis=1)
    np.testing.assert_allclose(tr.consensus_error, err)


def test_network_form_matches_the_global_dde_on_a_weighted_digraph():
    # simulate() writes each edge's term into one agent; system.global_system is built
    # independently from the edge Laplacians L_k (eq. global_state_dyn_wdelay)
    rng = np.random.default_rng(4)
    adj = graphs.random_digraph(5, 0.5, seed=4) * rng.uniform(0.5, 2.0, (5, 5))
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
        xj, _, _ = J.simulate(repaired, [J.sinusoid(*p) for p in SINES], X0, ts,
                              max_delay=0.26)
    except J.Unavailable as exc:
        pytest.skip(str(exc))
    tr = simulate(repaired, [delays.Sinusoidal(*p) for p in SINES], X0, 10.0)
    np.testing.assert_allclose(tr.at(ts), xj, rtol=0, atol=1e-6)


@pytest.mark.parametrize("example", examples.all_examples(), ids=lambda e: e.name)
def test_demo_step_meets_its_documented_accuracy(example):
    profiles = [delays.Sinusoidal(*p) for p in SINES]
    fine = simulate(example.system, profiles, X0, 20.0, dt=1e-3)
    tr = simulate(example.system, profiles, X0, 20.0, dt=DEMO_DT)
    common = tr.t <= fine.t[-1]  # the printed example diverges and stops at the size cap
    scale = max(1.0, np.abs(fine.x).max())
    assert np.abs(tr.x[common] - fine.at(tr.t[common])).max() <= 1e-6 * scale


def test_repaired_example_converges_at_small_delays(repaired):
    profiles = [delays.Sinusoidal(0.05, 0.02, 0.3), 0.04, delays.Sawtooth(0.0, 0.05, 0.5)]
    v = simulate(repaired, profiles, X0, 30.0).verdict()
    assert v.status == "converging", v
    assert v.evidence["rate"] < 0 and v.holds is True


def test_printed_example_diverges_without_delay_and_stops_at_the_cap():
    system = examples.paper().system
    assert not hypotheses.report(system)["zero_delay_consensus"].holds
    tr = simulate(system, [0.0, 0.0, 0.0], X0, 40.0, size_cap=1e8)
    assert tr.stopped and tr.t[-1] < 40.0
    # the cap acts on the consensus error, the quantity the verdict is about
    assert tr.consensus_error[-1] > 1e8 >= tr.consensus_error[-2] and np.all(np.isfinite(tr.x))
    assert any("size cap" in note for note in tr.notes)
    v = tr.verdict()
    assert v.status == "diverging" and v.holds is False, v
    # the rate is the rightmost eigenvalue of the delay-free closed loop: 2.118 (docs/errata.md E2)
    rightmost = np.linalg.eigvals(system.global_system.delay_free_matrix).real.max()
    assert v.evidence["rate"] == pytest.approx(rightmost, rel=0.05)


def test_a_step_longer_than_the_delay_is_shortened_or_iterated(repaired):
    ref = simulate(repaired, [0.05, 0.02, 0.03], X0, 2.0, dt=0.002)
    short = simulate(repaired, [0.05, 0.02, 0.03], X0, 2.0, dt=0.05)
    assert short.dt == 0.02 and any("shortened" in n for n in short.notes)
    it = simulate(repaired, [0.05, 0.001, 0.03], X0, 2.0, dt=0.02)
    assert it.iterated_steps > 0 and any("iteration" in n for n in it.notes)
    ref_it = simulate(repaired, [0.05, 0.001, 0.03], X0, 2.0, dt=0.001)
    np.testing.assert_allclose(short.x[-1], ref.x[-1], atol=1e-6)
    np.testing.assert_allclose(it.x[-1], ref_it.x[-1], atol=1e-6)


def test_richardson_error_estimate_matches_the_actual_error(repaired):
    tr = simulate(repaired, list(examples.SIM_DELAYS), X0, 2.0, dt=0.05)
    fine = simulate(repaired, list(examples.SIM_DELAYS), X0, 2.0, dt=0.001)
    actual = np.abs(tr.x - fine.at(tr.t)).max()
    assert tr.estimate_error() == pytest.approx(actual, rel=0.05)


def test_a_delay_that_jumps_up_is_refused(repaired):
    # t - tau(t) would run backwards: tau' = +inf at the jump (estimated by sampling)
    with pytest.raises(ValueError, match="estimated by sampling"):
        simulate(repaired, [lambda t: 0.1 if t < 1 else 0.2, 0.16, 0.16], X0, 3.0)
    tr = simulate(repaired, [lambda t: 0.2 if t < 1 else 0.1, 0.16, 0.16], X0, 3.0)
    assert any("sampled" in n for n in tr.notes) and tr.t[-1] == 3.0


def test_verdict_on_known_curves():
    t = np.linspace(0, 10, 501)
    assert consensus_verdict(t, np.exp(-t)).status == "converging"
    v = consensus_verdict(t, np.exp(0.5 * t) * (1.5 + np.sin(40 * t)))
    assert v.status == "diverging" and v.evidence["rate"] == pytest.approx(0.5, rel=0.1)
    assert consensus_verdict(t, 1 + 0.01 * np.sin(t)).status == "undecided"


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"delays": [0.1, 0.1]}, "one delay per edge"),
    ({"delays": [0.1, -0.1, 0.1]}, "must be >= 0"),
    ({"delays": [0.1, delays.Sinusoidal(0.5, 0.4, 0.5), 0.1]}, "reaches 1"),
    ({"delays": [0.1, lambda s: 0.1 + s, 0.1]}, "reaches 1"),
    ({"x0": np.zeros((2, 2))}, r"shape \(3, 2\)"),
    ({"x0": [[np.nan, 0], [0, 0], [0, 0]]}, "finite"),
    ({"t_end": 0.0}, "t_end"),
    ({"t_end": np.inf}, "t_end"),
    ({"dt": -0.1}, "dt"),
    ({"history": lambda s: np.zeros(3)}, r"shape \(3, 2\)"),
])
def test_bad_input_names_the_problem(repaired, kwargs, match):
    args = {"delays": [0.1, 0.1, 0.1], "x0": X0, "t_end": 1.0} | kwargs
    with pytest.raises(ValueError, match=match):
        simulate(repaired, **args)


# ------------------------------------------- the verdict with unstable agents (issue 12)
def unstable_agents(a=0.3, gain=1.0, graph=None):
    """Agents x' = a x + u (a > 0: each agent alone diverges), protocol gain ``gain``."""
    return MultiAgentSystem([[a]], [[1.0]], [[gain]], graphs.undirected_path(3) if graph is None
                            else graph)


X0_SCALAR = np.array([[1.0], [-0.5], [2.0]])


@pytest.mark.parametrize("t_end", [60.0, 100.0, 250.0])
def test_unstable_agents_whose_relative_state_converges_are_converging(t_end):
    # A = 0.3 > 0: the common motion grows like exp(0.3 t) while z decays like exp(-0.78 t)
    # (the exact spectral abscissa of the relative system). The computed x_1 - x_(i+1) has a
    # rounding floor of about eps |x(t)|; judged against the initial error that floor looked
    # like growth ("diverging"), and the size cap on |x| stopped the run (also "diverging").
    system = unstable_agents()
    exact = spectrum.spectral_abscissa(system, 0.1)
    assert exact < -0.5
    tr = simulate(system, [0.1] * system.r, X0_SCALAR, t_end)
    assert tr.t[-1] == t_end or not any("size cap" in n for n in tr.notes)
    v = tr.verdict()
    assert v.status == "converging" and v.holds is True, v
    assert v.evidence["rate"] == pytest.approx(exact, rel=0.1)


def test_unstable_oscillators_whose_relative_state_converges_are_converging():
    system = MultiAgentSystem([[0.1, 1.0], [-1.0, 0.1]], np.eye(2), np.eye(2),
                              graphs.undirected_path(3))
    assert spectrum.spectral_abscissa(system, 0.05) < -0.5
    v = simulate(system, [0.05] * system.r, X0, 150.0).verdict()
    assert v.status == "converging", v


def test_a_relative_state_growing_slower_than_the_agents_is_diverging():
    # a = 1, gain 0.5 on the path: the modes are 1 - 0.5 lambda, lambda = 1, 3, so z grows
    # (rate near 0.5) while x grows faster (rate 1): e / |x| -> 0, yet z diverges
    system = unstable_agents(a=1.0, gain=0.5)
    exact = spectrum.spectral_abscissa(system, 0.05)
    assert 0.2 < exact < 0.9
    v = simulate(system, [0.05] * system.r, X0_SCALAR, 60.0).verdict()
    assert v.status == "diverging" and v.holds is False, v
    assert v.evidence["rate"] == pytest.approx(exact, rel=0.1)


def test_an_overflowing_run_is_never_converging(repaired):
    system = examples.paper().system  # diverges at rate 2.118 without delay
    tr = simulate(system, [0.0, 0.0, 0.0], X0, 1000.0, size_cap=1e308)
    assert tr.stopped and np.all(np.isfinite(tr.x)) and np.all(np.isfinite(tr.consensus_error))
    v = tr.verdict()
    assert v.status == "diverging", v


def test_the_verdict_on_an_infinite_or_nan_error():
    t = np.linspace(0, 10, 101)
    v = consensus_verdict(t, np.where(t < 9, np.exp(t), np.inf))
    assert v.status == "diverging" and v.holds is False and "inf" in v.sentence
    v = consensus_verdict(t, np.where(t < 9, np.exp(-t), np.nan))
    assert v.status == "undecided" and v.holds is None and "NaN" in v.sentence


def test_a_run_stopped_while_the_error_decays_is_not_diverging():
    t = np.linspace(0, 10, 101)
    v = consensus_verdict(t, np.exp(-t), stopped=True)
    assert v.status == "undecided" and v.holds is None


def test_the_verdict_is_the_one_result_type():
    from lessonlib.verdict import Verdict

    t = np.linspace(0, 10, 101)
    for e, holds in ((np.exp(-t), True), (np.exp(t), False), (1 + 0.01 * np.sin(t), None)):
        v = consensus_verdict(t, e)
        assert isinstance(v, Verdict) and v.holds is holds and "rate" in v.evidence


# ----------------------------------------------------------- cost limits (issue 12)
def test_a_very_long_run_is_refused_with_its_estimate_and_the_option(repaired):
    with pytest.raises(ValueError, match=r"simulate: .*steps.*estimated.*allow_large=True"):
        simulate(repaired, [0.1] * 3, X0, 1e5)


def test_the_estimate_is_made_before_any_work(repaired, monkeypatch):
    from lessonlib._steps import method_of_steps

    def fail(*args, **kwargs):
        raise AssertionError("integrated before the estimate")

    monkeypatch.setattr(method_of_steps, "integrate", fail)
    with pytest.raises(ValueError, match="allow_large"):
        simulate(repaired, [0.1] * 3, X0, 1e5)


def test_an_allowed_run_reports_its_progress(repaired):
    seen = []
    tr = simulate(repaired, [0.1] * 3, X0, 200.0, progress=lambda f, text: seen.append(f))
    assert tr.t[-1] == 200.0 and seen and seen[-1] == 1.0
    assert all(0 < f <= 1 for f in seen) and seen == sorted(seen)


def test_the_simulation_cost_estimate_is_within_a_factor_of_a_few(repaired):
    import time

    from lessonlib import simulation

    cost = simulation.simulation_cost(repaired, [0.1] * 3, 200.0)
    start = time.perf_counter()
    simulate(repaired, [0.1] * 3, X0, 200.0)
    took = time.perf_counter() - start
    assert cost.seconds / 5 < took < 5 * cost.seconds, (cost, took)
