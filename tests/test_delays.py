"""Delay profiles: their bounds against dense sampling, arrivals against a generic solver."""

import numpy as np
import pytest

from lessonlib import delays, examples, simulation
from lessonlib.delays import DelayProfile

T = np.linspace(0.0, 30.0, 300_001)
PROFILES = [
    delays.Constant(0.3),
    delays.Sinusoidal(0.2, 0.05, 0.7, phase=0.4),
    delays.Sawtooth(0.05, 0.25, 0.6, offset=0.1),
    delays.RandomPiecewiseLinear(0.1, 0.3, 0.5, segment=0.7, seed=3, horizon=40.0),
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
    b = np.linspace(-0.2, 20.0, 157)
    xi = p.arrival(b)
    generic = DelayProfile.arrival(p, b)
    np.testing.assert_allclose(xi, generic, atol=1e-9)
    assert np.all(xi - np.asarray(p(xi)) >= b - 1e-12)


def test_sawtooth_kinks_are_its_drops():
    p = delays.Sawtooth(0.0, 0.2, 0.5, offset=0.1)  # period 0.4, drops at 0.3, 0.7, ...
    times, orders = p.kinks(0.0, 1.5)
    np.testing.assert_allclose(times, [0.3, 0.7, 1.1, 1.5])
    assert set(orders) == {0}
    assert p(0.3) == 0.0 and p.left(0.3) == pytest.approx(0.2)


def test_random_profile_is_seeded_and_within_bounds():
    a = delays.RandomPiecewiseLinear(0.1, 0.3, 0.5, seed=7)
    b = delays.RandomPiecewiseLinear(0.1, 0.3, 0.5, seed=7)
    np.testing.assert_array_equal(a(T), b(T))
    assert 0.1 <= a.tau_min <= a.taubar <= 0.3 and a.rate_bound <= 0.5


def test_callables_get_estimated_bounds_and_say_so():
    exact = delays.Sinusoidal(0.2, 0.05, 0.5)
    est = delays.as_profile(lambda t: 0.2 + 0.05 * np.sin(np.pi * t), t_end=10.0)
    assert est.estimated
    assert est.taubar == pytest.approx(exact.taubar, abs=1e-6)
    assert est.rate_bound == pytest.approx(exact.rate_bound, rel=1e-3)
    assert "estimated" in est.fits(0.3, 0.5).reason
    scalar_only = delays.as_profile(lambda t: 0.1 if t < 1 else 0.2, t_end=2.0)
    assert scalar_only.taubar == 0.2


def test_fits_refuses_profiles_outside_theorem_1_bounds():
    p = delays.Sinusoidal(0.2, 0.05, 0.5)  # taubar 0.25, rate 0.157
    assert p.fits(0.25, 0.2)
    assert not p.fits(0.24, 0.2) and "exceeds taubar" in p.fits(0.24, 0.2).reason
    assert not p.fits(0.3, 0.1) and "exceeds mu" in p.fits(0.3, 0.1).reason
    assert not p.fits(0.3, 1.0)
    report = delays.fits([0.1, p, 0.2], [0.29, 0.18, 0.18], [0.7, 0.8, 0.9])
    assert not report and [f.holds for f in report.fits] == [True, False, False]
    assert "taubar_k" in str(report) and "<table" in report._repr_html_()


@pytest.mark.parametrize(("make", "match"), [
    (lambda: delays.Constant(-0.1), ">= 0"),
    (lambda: delays.Sinusoidal(0.1, 0.2, 1.0), "negative"),
    (lambda: delays.Sawtooth(0.2, 0.1, 0.5), "high > low"),
    (lambda: delays.as_profile("soon"), "number, a DelayProfile or a callable"),
    (lambda: delays.as_profile(lambda t: t), "needs t_end"),
    (lambda: delays.as_profiles([0.1, 0.2], 3), "r = 3"),
])
def test_bad_profiles_name_the_problem(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_generic_arrival_solves_the_equation():
    # a regression: Newton converging from below used to return the bracket's upper end
    b = np.linspace(-0.1, 20.0, 50)
    for phase in range(60):
        p = delays.Sinusoidal(0.1, 0.03, 0.5, phase=phase)
        xi = p.arrival(b)
        np.testing.assert_allclose(xi - np.asarray(p(xi)), b, rtol=0, atol=1e-13)
        xi0 = p.arrival(0.0)  # the first arrival of t = 0 (the first breakpoint)
        np.testing.assert_allclose(xi0 - np.asarray(p(xi0)), 0.0, rtol=0, atol=1e-14)


# ----------------------------------------------------------------- issue 12
class Boom(Exception):
    pass


def test_a_delay_callable_that_raises_surfaces_the_users_exception():
    def tau(t):
        raise Boom("the user's own delay failed")

    with pytest.raises(ValueError, match="the user's own delay failed") as info:
        delays.Sampled(tau, 10.0)
    assert isinstance(info.value.__cause__, Boom)
    with pytest.raises(ValueError, match=r"delay of edge k = 1.*the user's own delay failed"):
        simulation.simulate(examples.repaired().system, [tau, 0.1, 0.1],
                            np.array(examples.X0), 1.0)


def test_delay_profiles_names_a_wrong_number_of_rates():
    with pytest.raises(ValueError, match="rates"):
        examples.delay_profiles([0.1, 0.1, 0.1], "time-varying", [0.1, 0.2])
    with pytest.raises(ValueError, match="taus"):
        examples.delay_profiles([[0.1]], "constant", 0.1)
