"""Floquet multipliers of periodic delays and the falsifier (lessonlib.beyond.floquet).

Checked against closed forms (Lambert W for x' = a x + b x(t - tau)), the exact roots of
constant delays (multipliers e^{s T}), growth measured by the method of steps over many
periods, and the classical 3/2 limit of x' = -x(t - tau(t)) (Myshkis 1949, Yorke 1970).
"""

import math

import numpy as np
import pytest
import scipy.special

from lessonlib import delays, examples
from lessonlib.beyond import floquet as fq
from lessonlib.beyond import margins, roots
from lessonlib.dde import LinearDDE
from lessonlib.simulation import simulate, simulate_dde

NEGATIVE_FEEDBACK = LinearDDE([[0.0]], [[[-1.0]]])  # x' = -x(t - tau(t))


def growth_per_period(x_at_periods: np.ndarray) -> float:
    """The last ratio of norms at t = j T: the dominant multiplier's modulus once it leads."""
    norms = np.linalg.norm(x_at_periods.reshape(len(x_at_periods), -1), axis=1)
    return float(norms[-1] / norms[-2])


@pytest.mark.parametrize(("a", "b", "tau", "T"), [(0.0, -1.0, 1.0, 2.0), (0.3, -1.2, 0.8, 0.5),
                                                  (-1.0, 0.5, 2.0, 3.0)])
def test_constant_delay_multipliers_are_exp_sT_of_the_lambert_w_roots(a, b, tau, T):
    # s = a + W(b tau e^{-a tau}) / tau solves s = a + b e^{-s tau}
    s = a + complex(scipy.special.lambertw(b * tau * math.exp(-a * tau))) / tau
    f = fq.floquet(LinearDDE([[a]], [[[b]]]), [tau], T)
    assert f.converged and abs(f.rho - abs(np.exp(s * T))) < 1e-8
    assert f.stable is (s.real < 0)


@pytest.mark.parametrize(("tau", "T"), [([0.2, 0.3, 0.1], 1.0), ([0.3, 0.3, 0.3], 0.7),
                                        ([0.35, 0.2, 0.05], 0.1)])
def test_constant_delay_multipliers_match_the_exact_roots_of_the_network(tau, T):
    system = examples.repaired().system
    f = fq.floquet(system, tau, T)
    s = roots.rightmost_roots(system, tau, k=4)
    exact = np.sort(np.abs(np.exp(s * T)))[::-1]
    assert f.converged
    np.testing.assert_allclose(np.abs(f.values[:3]), exact[:3], rtol=0, atol=1e-8)


@pytest.mark.parametrize(("profile", "b"), [
    (delays.PiecewiseLinear([0.0, 1.0], [0.2, 1.1], [1.1, 0.9], 2.0), -1.3),  # kinks, a drop
    (delays.PiecewiseLinear([0.0, 1.4], [0.0, 1.3], [1.3, 1.5], 2.0), -1.3),  # to zero: grows
    (delays.Sinusoidal(0.9, 0.4, 0.25), -0.3),                               # smooth, tau' < 1
])
def test_the_multiplier_of_a_periodic_delay_is_the_growth_the_method_of_steps_measures(
        profile, b):
    # b chosen so the dominant multiplier is real (a complex pair makes |x(jT)| oscillate)
    T = 4.0 if isinstance(profile, delays.Sinusoidal) else 2.0
    dde = LinearDDE([[0.2]], [[[b]]])
    f = fq.floquet(dde, [profile], T)
    run = simulate_dde(dde, [profile], [1.0], 12 * T, history=lambda t: [1.0])
    assert f.converged and abs(f.values[0].imag) < 1e-9
    assert growth_per_period(run.at(np.arange(13) * T)) == pytest.approx(f.rho, rel=1e-3)


def test_a_network_under_sinusoidal_delays_decays_as_its_multiplier_says():
    ex, T, n = examples.repaired(), 2.0, 30
    profiles = [delays.Sinusoidal(0.35, 0.05, 1.0), 0.1, delays.Sinusoidal(0.3, 0.1, 0.5, 1.0)]
    f = fq.floquet(ex.system, profiles, T)
    run = simulate(ex, profiles, examples.X0, n * T)
    size = np.linalg.norm(run.z.reshape(len(run.t), -1), axis=1)
    envelope = [size[(run.t >= j * T) & (run.t < (j + 1) * T)].max() for j in range(n)]
    rate = np.polyfit(np.arange(n // 3, n) * T, np.log(envelope[n // 3:]), 1)[0]
    assert f.converged and f.stable           # the dominant pair rotates: fit the envelope
    assert rate == pytest.approx(f.growth_rate, rel=1e-2)


def test_piecewise_linear_arrival_is_exact_and_agrees_with_the_generic_search():
    tau = delays.PiecewiseLinear([0.0, 1.4], [0.0, 1.3], [1.3, 1.5], 1.8)
    b = np.linspace(-1.0, 10.0, 500)
    xi = tau.arrival(b)
    assert np.all(xi - tau(xi) >= b - 1e-12)                       # reached ...
    assert np.all(xi - 1e-9 - tau.left(xi - 1e-9) < b + 1e-12)      # ... not before
    np.testing.assert_allclose(xi, delays.Profile.arrival(tau, b), atol=1e-9)
    assert tau(9.0) == 0.0 and tau.left(9.0) == 1.5                 # a drop at 5 T, to rounding


def test_piecewise_linear_bounds_and_refusals():
    up = delays.PiecewiseLinear([0.0, 1.0], [0.1, 0.5], [0.1, 0.5], 2.0)   # jumps up at t = 1
    assert up.rate_bound == math.inf and up.taubar == 0.5 and up.tau_min == 0.1
    with pytest.raises(ValueError, match="knots must rise"):
        delays.PiecewiseLinear([0.5], [0.1], [0.2], 1.0)
    with pytest.raises(ValueError, match=">= 0"):
        delays.PiecewiseLinear([0.0], [-0.1], [0.2], 1.0)
    with pytest.raises(ValueError, match="period > 0"):
        delays.PiecewiseLinear([0.0], [0.1], [0.2], 0.0)


def test_floquet_refuses_delays_that_are_not_periodic_and_a_bad_period():
    with pytest.raises(ValueError, match=r"delays\[0\].*not 0.7-periodic"):
        fq.floquet(NEGATIVE_FEEDBACK, [delays.Sinusoidal(1.0, 0.5, 1.0)], 0.7)
    with pytest.raises(ValueError, match="period must be > 0"):
        fq.floquet(NEGATIVE_FEEDBACK, [1.0], -1.0)
    with pytest.raises(ValueError, match="one delay per edge"):
        fq.floquet(examples.repaired(), [0.1], 1.0)


def test_the_falsifier_finds_growth_just_above_three_halves_and_none_below():
    found = fq.destabilize(NEGATIVE_FEEDBACK, [1.52])     # every constant delay is stable here
    assert roots.spectral_abscissa(NEGATIVE_FEEDBACK, [1.52]) < 0
    assert found.found and found.how == "periodic" and found.evidence.stable is False
    assert found.delays[0].taubar <= 1.52 + 1e-12 and found.delays[0].rate_bound < 1
    T = found.evidence.period                              # the evidence: it grows when simulated
    run = simulate_dde(NEGATIVE_FEEDBACK, found.delays, [1.0], 30 * T, history=lambda t: [1.0])
    assert growth_per_period(run.at(np.arange(31) * T)) == pytest.approx(found.rho, rel=1e-3)
    assert not fq.destabilize(NEGATIVE_FEEDBACK, [1.45]).found


def test_the_falsified_delay_of_negative_feedback_is_three_halves():
    alpha = fq.falsified_delay(NEGATIVE_FEEDBACK, rtol=0.002)
    assert 1.5 <= alpha < 1.505 < math.pi / 2


def test_a_rate_bound_is_respected_and_mu_zero_leaves_the_corners():
    found = fq.destabilize(NEGATIVE_FEEDBACK, [1.55], mu=0.5)
    assert all(p.rate_bound <= 0.5 + 1e-12 for p in found.delays)
    only = fq.destabilize(NEGATIVE_FEEDBACK, [1.55], mu=0.0)
    assert only.how == "constant" and not only.found                # pi / 2 > 1.55
    assert fq.destabilize(NEGATIVE_FEEDBACK, [1.6], mu=0.0).found     # past pi / 2
    with pytest.raises(ValueError, match="mu"):
        fq.destabilize(NEGATIVE_FEEDBACK, [1.0], mu=1.0)
    with pytest.raises(ValueError, match="direction"):
        fq.falsified_delay(NEGATIVE_FEEDBACK, direction=[0.0])


def test_with_mu_zero_only_constant_delays_are_admissible_so_the_margin_bounds_it():
    ex = examples.repaired()
    exact = float(margins.delay_margin(ex.system, np.ones(3)))
    alpha = fq.falsified_delay(ex, 0.0, rtol=0.01, lower=0.3)
    assert exact * 0.99 <= alpha <= exact          # never above the constant-delay margin
    with pytest.raises(ValueError, match="lower must be in"):
        fq.falsified_delay(ex, 0.0, lower=1.0)


def test_many_knots_per_period_stay_within_the_cost_guard_and_converge():
    # the alternative reading's search ends at a period of H / 2 cut into 27 pieces by the
    # delays' kinks: 2,000 unknowns, ARPACK on one LU instead of a dense eigenproblem
    ex = examples.paper_alternative()
    found = fq.destabilize(ex, np.full(3, 0.16), ex.mu)
    assert found.how == "periodic" and found.evidence.converged
    assert found.evidence.period >= 0.16 / 2 - 1e-12
