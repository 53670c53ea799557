"""Lesson 04: the functional evaluated on functions, and the checks of its exercises."""

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import dblquad

from lessonlib import delays, examples, inequalities, lmi
from lessonlib.teach.exercises import functional as lk
from lessonlib.teach.exercises import lesson04

SYSTEM = examples.repaired().system
MU = np.array(examples.repaired().mu)


def score(v):
    return v.evidence["score"]


@pytest.mark.parametrize("structure, seed", [("kron", 0), ("kron", 1), ("full", 2)])
def test_the_printed_derivatives_match_a_finite_difference(structure, seed):
    cert = lk.random_certificate(SYSTEM, seed=seed, structure=structure)
    taubar = np.array([0.1, 0.25, 0.15])          # taubar_1 < taubar_2: V_4 in either order
    taus = examples.delay_profiles(taubar, "time-varying", MU)
    z = inequalities.random_function("damped oscillation", n=4, seed=seed)
    V = lk.Functional.of(SYSTEM, cert, taubar)
    for t in (0.7, 1.9):
        value = V.value(z, taus, t)
        assert min(value.as_tuple()) >= 0
        assert np.allclose(V.derivative(z, taus, t).as_tuple(), V.formulas(z, taus, t).as_tuple(),
                           rtol=1e-7, atol=1e-9)


def test_V3_as_a_single_weighted_integral_equals_the_double_integral():
    cert = lk.random_certificate(SYSTEM, seed=3)
    taubar = np.array([0.3, 0.2, 0.1])
    z = inequalities.random_function("trigonometric", n=4, seed=3)
    V = lk.Functional.of(SYSTEM, cert, taubar)
    t, k = 1.2, 0
    R = V.R[k]

    def integrand(s, theta):
        zd = z.derivative(s)
        return zd @ R @ zd

    double, _ = dblquad(integrand, -taubar[k], 0.0, lambda th: t + th, lambda th: t,
                        epsabs=1e-12, epsrel=1e-12)
    single = taubar[k] * lk.integral(z, t - taubar[k], t, R, weight=lambda s: s - t + taubar[k])
    assert np.isclose(taubar[k] * double, single, rtol=1e-10)


@pytest.mark.parametrize("seed", range(4))
def test_eq_20_minus_V_dot_is_the_sum_of_the_gaps_and_sound_steps_hold(seed):
    cert = lk.random_certificate(SYSTEM, seed=seed)
    taubar = np.array([0.2, 0.1, 0.15])
    taus = examples.delay_profiles(taubar, "time-varying", MU)
    z = inequalities.random_function(("trigonometric", "polynomial")[seed % 2], n=4, seed=seed)
    for variant in ("sound", "paper"):
        chain = lk.along_solution(SYSTEM, cert, taubar, MU, z, taus, 1.0, variant)
        assert np.isclose(chain.slack, sum(s.gap for s in chain.steps), rtol=1e-9, atol=1e-9)
    sound = lk.along_solution(SYSTEM, cert, taubar, MU, z, taus, 1.0, "sound")
    assert all(s.holds for s in sound.steps) and sound.slack >= 0


def test_the_printed_V4_replacement_fails_on_a_history_that_moves_between_the_delays():
    cert = lk.random_certificate(SYSTEM, seed=0)
    V = lk.Functional.of(SYSTEM, cert, [0.3, 0.1, 0.2])
    taus = [delays.Constant(v) for v in (0.08, 0.02, 0.05)]
    z = lk.step_history(4, at=0.95, width=0.01, seed=1)
    printed = lk.steps(V, z, taus, MU, 1.0, "paper")
    replaced = [s for s in printed if s.equation == "(17)" and "S_" in s.what]
    assert not replaced[0].holds and abs(replaced[0].left) < 1e-3 < -replaced[0].right
    assert all(s.holds for s in lk.steps(V, z, taus, MU, 1.0, "sound"))
    with pytest.raises(ValueError, match="width"):
        lk.step_history(4, 0.0, 0.0)


def test_derivative_of_V2():
    right = lesson04.check_derivative_of_V2(
        lambda z, zd, rate, Q: z @ Q @ z - (1 - rate) * zd @ Q @ zd)
    assert right.status == "correct"
    no_chain = lesson04.check_derivative_of_V2(lambda z, zd, rate, Q: z @ Q @ z - zd @ Q @ zd)
    assert score(no_chain) == 1 and "chain rule" in no_chain.sentence
    sign = lesson04.check_derivative_of_V2(
        lambda z, zd, rate, Q: z @ Q @ z - (1 + rate) * zd @ Q @ zd)
    assert score(sign) == 0 and "Leibniz" in sign.sentence
    assert "raised" in lesson04.check_derivative_of_V2(lambda *a: a[5]).sentence


def test_jensen_on_V4():
    assert lesson04.check_jensen_on_V4(lambda zf, zn, S: -(zn - zf) @ S @ (zn - zf)).holds
    assert lesson04.check_jensen_on_V4(lambda zf, zn, S: -(zf @ S @ zf) - (zn @ S @ zn)
                                       + 2 * zf @ S @ zn).holds      # expanded: equivalent
    weak = lesson04.check_jensen_on_V4(lambda zf, zn, S: -0.5 * (zn - zf) @ S @ (zn - zf))
    assert score(weak) == 1 and "weaker" in weak.sentence
    wrong = lesson04.check_jensen_on_V4(lambda zf, zn, S: -2 * (zn - zf) @ S @ (zn - zf))
    assert score(wrong) == 0 and "not an upper bound" in wrong.sentence


def test_schur_complement():
    assert lesson04.check_schur_complement(lambda P, x, G: P + x.T @ G @ x).holds
    assert "sign" in lesson04.check_schur_complement(lambda P, x, G: P - x.T @ G @ x).sentence
    inverse = lesson04.check_schur_complement(lambda P, x, G: P + x.T @ np.linalg.inv(G) @ x)
    assert "both Gammas" in inverse.sentence
    assert "shape" in lesson04.check_schur_complement(lambda P, x, G: x).sentence


def test_common_lyapunov():
    X = scipy.linalg.solve_continuous_are(SYSTEM.A, SYSTEM.B, np.eye(2), np.eye(1))
    assert lesson04.check_common_lyapunov(SYSTEM, X).status == "correct"
    assert score(lesson04.check_common_lyapunov(SYSTEM, np.eye(2))) == 0
    assert "symmetric" in lesson04.check_common_lyapunov(SYSTEM, [[1, 2], [0, 1]]).sentence
    alt = examples.paper_alternative().system          # stable modes, no common P: at most 1
    assert score(lesson04.check_common_lyapunov(alt, X)) <= 1
    with pytest.raises(ValueError, match="unstable mode"):
        lesson04.check_common_lyapunov(examples.paper().system, np.eye(2))


def test_largest_uniform_bound_for_constant_delays():
    zero = np.zeros(3)
    best = lmi.max_delay(SYSTEM, zero, variant="sound", tol=1e-4)
    assert lesson04.check_largest_uniform_bound(SYSTEM, zero, best).status == "correct"
    close = lesson04.check_largest_uniform_bound(SYSTEM, zero, 0.9 * best)
    assert score(close) == 1 and "a little higher" in close.sentence
    assert score(lesson04.check_largest_uniform_bound(SYSTEM, zero, 0.5 * best)) == 0
    assert "go lower" in lesson04.check_largest_uniform_bound(SYSTEM, zero, 2 * best).sentence
    assert "not negative" in lesson04.check_largest_uniform_bound(SYSTEM, zero, -1).sentence
