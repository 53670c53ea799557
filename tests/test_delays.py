"""Delay profiles: their bounds against dense sampling, arrivals against a generic solver."""

import numpy as np
import oracles
import pytest

from lessonlib import delays, examples
from lessonlib._guard import TooLarge
from lessonlib.delays import Profile

T = np.linspace(0.0, 30.0, 300_001)
PROFILES = [
    delays.Constant(0.3),
    delays.Sinusoidal(0.2, 0.05, 0.7, phase=0.4),
    oracles.Sawtooth(0.05, 0.25, 0.6, offset=0.1),
    oracles.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=0.7, seed=3, horizon=40.0),
]


@pytest.mark.parametrize("p", PROFILES, ids=repr)
def test_bounds_are_those_of_the_sampled_profile(p):
    v = np.asarray(p(T))
    slopes = np.diff(v) / np.diff(T)
    gap = p.rate_bound * (T[1] - T[0]) + 1e-9  # a supremum is approached within a sample
    assert v.max() <= p.taubar + 1e-12 and v.max() >= p.taubar - gap
    assert v.min() >= p.tau_min - 1e-12 and v.min() <= p.tau_min + gap
    rising = slopes[slopes > -1.0]  # the sawtooth's drops are not rates
    assert rising.max() <= p.rate_bound + 1e-9 and rising.max() >= p.rate_bound - 1e-4
    d = np.asarray(p.derivative(T[1:-1:97]))
    fd = (np.asarray(p(T[1:-1:97] + 1e-7)) - np.asarray(p(T[1:-1:97]))) / 1e-7
    ok = np.abs(fd) < 1.0  # away from drops
    np.testing.assert_allclose(d[ok], fd[ok], atol=1e-5)


@pytest.mark.parametrize("p", PROFILES[1:], ids=repr)
def test_closed_form_arrivals_match_the_generic_solver(p):
    b = np.linspace(0.0, 20.0, 157)
    xi = p.arrival(b)
    np.testing.assert_allclose(xi, Profile.arrival(p, b), atol=1e-9)
    assert np.all(xi - np.asarray(p(xi)) >= b - 1e-12)
    # and it is the first such time: just before it, t - tau(t) has not reached b yet
    assert np.all(xi - 1e-6 - np.asarray(p(xi - 1e-6)) < b)


def test_generic_arrival_solves_the_equation():
    # a regression: Newton converging from below used to return the bracket's upper end
    b = np.linspace(0.0, 20.0, 50)
    for phase in range(60):
        p = delays.Sinusoidal(0.1, 0.03, 0.5, phase=phase)
        xi = p.arrival(b)
        np.testing.assert_allclose(xi - np.asarray(p(xi)), b, rtol=0, atol=1e-13)


def test_sawtooth_kinks_are_its_drops():
    p = oracles.Sawtooth(0.0, 0.2, 0.5, offset=0.1)  # period 0.4, drops at 0.3, 0.7, ...
    times, orders = p.kinks(1.6)
    np.testing.assert_allclose(times, [0.3, 0.7, 1.1, 1.5])
    assert set(orders) == {0}
    assert p(0.3) == 0.0 and p.left(0.3) == pytest.approx(0.2) and p.left(0.2) == p(0.2)


def test_the_oracle_profiles_examples():
    tau = oracles.Sawtooth(low=0.1, high=0.25, rate=0.5)
    assert (tau.period, tau.taubar, tau.rate_bound, round(tau(0.15), 6), tau.left(0.3),
            tau(0.3)) == (0.3, 0.25, 0.5, 0.175, 0.25, 0.1)
    assert [round(float(t), 6) for t in tau.kinks(1.0)[0]] == [0.3, 0.6, 0.9]
    tau = oracles.RandomPiecewiseLinear(low=0.1, high=0.3, max_rate=0.5, segment=0.7, seed=0)
    assert 0.1 <= tau.tau_min <= tau.taubar <= 0.3 and tau.rate_bound <= 0.5
    assert tau.knots[0][:2].tolist() == [0.0, 0.7]


def test_random_profile_is_seeded_and_its_kinks_are_its_knots():
    a = oracles.RandomPiecewiseLinear(0.1, 0.3, 0.5, seed=7)
    b = oracles.RandomPiecewiseLinear(0.1, 0.3, 0.5, seed=7)
    np.testing.assert_array_equal(a(T), b(T))
    assert 0.1 <= a.tau_min <= a.taubar <= 0.3 and a.rate_bound <= 0.5
    times, orders = a.kinks(5.0)
    assert set(times) <= {1.0, 2.0, 3.0, 4.0} and set(orders) == {1}
    assert a(200.0) == a.knots[1][-1] and a.derivative(200.0) == 0.0  # constant after horizon


def test_a_random_profile_with_too_many_segments_is_refused_by_size():
    # 1e8 segments: refused by the cost guard before any work, with the numbers
    with pytest.raises(TooLarge, match=r"1e\+08 segments.*no_limits"):
        oracles.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=1e-2, horizon=1e6)


def test_fits_checks_theorem_1s_hypotheses():
    p = delays.Sinusoidal(0.2, 0.05, 0.5)  # taubar 0.25, rate 0.157
    assert delays.fits([p], 0.25, 0.2).holds
    assert "> taubar" in delays.fits([p], 0.24, 0.2).reasons[0]
    assert "> mu" in delays.fits([p], 0.3, 0.1).reasons[0]
    assert "not < 1" in delays.fits([p], 0.3, 1.0).reasons[0]
    report = delays.fits([0.1, p, 0.2], [0.29, 0.18, 0.18], [0.7, 0.8, 0.9])
    assert not report and report.edges == (True, False, False)
    assert "taubar_k" in str(report) and "<table" in report._repr_html_()
    assert delays.fits(examples.delay_profiles([0.2] * 3, "time-varying", 0.5), 0.2, 0.5)


@pytest.mark.parametrize(("make", "match"), [
    (lambda: delays.Constant(-0.1), ">= 0"),
    (lambda: delays.Constant("a"), "number"),
    (lambda: delays.Sinusoidal(0.1, 0.2, 1.0), "negative"),
    (lambda: delays.Sinusoidal(0.3, 0.1, -1.0), "frequency"),
    (lambda: oracles.Sawtooth(0.2, 0.1, 0.5), "low < high"),
    (lambda: oracles.RandomPiecewiseLinear(0.3, 0.1, 0.5), "low <= high"),
    (lambda: delays.fits([0.1, 0.2], [0.2] * 3, 0.5), "one value per edge"),
    (lambda: delays.fits([0.1], [np.nan], 0.5), "taubar must be finite"),
    (lambda: delays.fits([lambda t: 0.1], 0.2, 0.5), "plain callable"),
    (lambda: delays.fits(["soon"], 0.2, 0.5), r"delays\[0\]"),
])
def test_bad_profiles_name_the_problem(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_delay_profiles_names_a_wrong_number_of_rates():
    with pytest.raises(ValueError, match="rates"):
        examples.delay_profiles([0.1, 0.1, 0.1], "time-varying", [0.1, 0.2])
    with pytest.raises(ValueError, match="taus"):
        examples.delay_profiles([[0.1]], "constant", 0.1)


def test_an_example_delay_varies_in_its_bounds_or_is_constant():
    p = examples.delay_profiles([0.2, 0.2], "time-varying", 0.5)[0]
    assert (round(p.tau_min, 6), round(p.taubar, 6), round(p.rate_bound, 6)) == (0.1, 0.2, 0.5)
    c = examples.delay_profiles([0.2], "constant", 0.5)[0]
    assert c == delays.Constant(0.2)
