"""Lemmas 2 and 3 against closed forms, an independent quadrature, and many random functions."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from property_budget import cases
from scipy.integrate import quad

from lessonlib import inequalities as iq

FAMILIES = list(iq._FAMILIES)


# ------------------------------------------------------------------ the functions
@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_has_the_right_derivative(family):
    f = iq.random_function(family, n=3, seed=11)
    s = np.linspace(-3.0, 0.5, 15)
    h = 1e-5
    fd = (f(s + h) - f(s - h)) / (2 * h)
    np.testing.assert_allclose(f.derivative(s), fd, atol=1e-7 * max(1.0, np.abs(fd).max()))
    assert f(0.3).shape == (3,) and f(s).shape == (15, 3)


def test_from_callables_matches_a_vectorised_function():
    g = iq.from_callables(lambda s: [np.sin(s), s**2], lambda s: [np.cos(s), 2 * s])
    s = np.linspace(-1, 0, 5)
    np.testing.assert_allclose(g(s), np.column_stack([np.sin(s), s**2]))
    scalar = iq.from_callables(lambda s: np.exp(s), lambda s: np.exp(s))
    assert scalar.n == 1 and scalar(0.0).shape == (1,)


def test_quadrature_agrees_with_scipy_quad():
    f = iq.random_function("damped oscillation", 2, seed=5)
    X = iq.random_spd(2, seed=3)
    value, error = iq._quadratic_integral(f, -2.3, -0.4, X)
    ref, _err = quad(lambda s: f.derivative(s) @ X @ f.derivative(s), -2.3, -0.4,
                    epsabs=1e-13, epsrel=1e-13)
    assert abs(value - ref) <= 1e-11 * abs(ref)
    assert error <= 1e-12 * abs(ref)


# ---------------------------------------------------------------- closed forms
@pytest.mark.parametrize("gamma", [0.1, 1.0, 2.5])
def test_jensen_on_the_unit_circle(gamma):
    # z = (sin s, cos s): |zdot| = 1, so lhs = -gamma^2, rhs = -|z(0) - z(-gamma)|^2
    circle = iq.from_callables(lambda s: [np.sin(s), np.cos(s)],
                               lambda s: [np.cos(s), -np.sin(s)])
    b = iq.jensen(circle, gamma)
    assert b.lhs == pytest.approx(-gamma**2, rel=1e-13)
    assert b.rhs == pytest.approx(-4 * np.sin(gamma / 2) ** 2, rel=1e-12)
    assert b.holds and b.gap > 0


def test_jensen_on_a_parabola():
    # z = s^2 on [-gamma, 0]: lhs = -gamma * int 4 s^2 = -4 gamma^4 / 3, rhs = -gamma^4
    gamma = 1.7
    par = iq.from_callables(lambda s: s**2, lambda s: 2 * s)
    b = iq.jensen(par, gamma)
    assert b.lhs == pytest.approx(-4 * gamma**4 / 3, rel=1e-13)
    assert b.rhs == pytest.approx(-(gamma**4), rel=1e-13)
    assert b.gap == pytest.approx(gamma**4 / 3, rel=1e-12)


@given(st.integers(1, 4), st.integers(0, 10_000), st.floats(0.05, 3.0))
@settings(max_examples=cases(40), deadline=None)
def test_jensen_is_an_equality_for_affine_functions(n, seed, gamma):
    f = iq.random_function("affine", n, seed)
    b = iq.jensen(f, gamma, iq.random_spd(n, seed), t=0.7)
    assert abs(b.gap) <= 1e-12 * max(1.0, abs(b.lhs))


@given(st.integers(1, 4), st.integers(0, 10_000), st.floats(0.0, 2.0), st.floats(0.05, 2.0),
       st.floats(0.0, 1.0))
@settings(max_examples=cases(60), deadline=None)
def test_split_gap_of_an_affine_function_in_closed_form(n, seed, h1, width, frac):
    # zdot = v: gap = (h2-h1)^2 v'Yv - (tau-h1)^2 v'Yv - (h2-tau)^2 v'Yv = 2 (tau-h1)(h2-tau) v'Yv
    h2 = h1 + width
    tau = h1 + frac * width
    rng = np.random.default_rng(seed)
    c, v = rng.standard_normal((2, n))
    Y = iq.random_spd(n, seed)
    b = iq.split_bound(iq.affine_function(c, v), h1, h2, tau, Y, t=-0.3)
    expected = 2 * (tau - h1) * (h2 - tau) * (v @ Y @ v)
    assert b.gap == pytest.approx(expected, rel=1e-9, abs=1e-11 * max(1.0, abs(b.lhs)))


@pytest.mark.parametrize("end", ["h1", "h2"])
def test_split_bound_is_tight_at_either_end_for_affine_z(end):
    f = iq.random_function("affine", 3, seed=2)
    h1, h2 = 0.2, 1.4
    b = iq.split_bound(f, h1, h2, h1 if end == "h1" else h2, iq.random_spd(3, 2))
    assert abs(b.gap) <= 1e-12 * abs(b.lhs)


def test_near_equality_gap_shrinks_linearly_as_tau_reaches_h1():
    f = iq.random_function("affine", 2, seed=4)
    v = f.derivative(0.0)
    h1, h2 = 0.0, 1.0
    for eps in (1e-1, 1e-3, 1e-6):
        b = iq.split_bound(f, h1, h2, h1 + eps, None)
        assert b.gap / eps == pytest.approx(2 * (h2 - h1 - eps) * (v @ v), rel=1e-6)


# --------------------------------------------------------- the inequalities hold
@given(st.sampled_from(FAMILIES), st.integers(1, 4), st.integers(0, 100_000),
       st.floats(0.0, 2.0), st.floats(0.01, 3.0), st.floats(0.0, 1.0), st.floats(-5, 5))
@settings(max_examples=cases(150), deadline=None)
def test_lemmas_2_and_3_hold_on_random_functions(family, n, seed, h1, width, frac, t):
    f = iq.random_function(family, n, seed)
    Y = iq.random_spd(n, seed + 1, condition=100.0)
    h2 = h1 + width
    tau = h1 + frac * width
    assert iq.jensen(f, width, Y, t).holds
    correct = iq.split_bound(f, h1, h2, tau, Y, t)
    assert correct.holds, correct
    # the printed +Y statement adds 2 z(t-h2)' Y z(t-h2) >= 0 to the right side: still true
    printed = iq.split_bound(f, h1, h2, tau, Y, t, printed=True)
    zh2 = f(t - h2)
    assert printed.rhs - correct.rhs == pytest.approx(2 * zh2 @ Y @ zh2, rel=1e-9, abs=1e-9)
    assert printed.holds


def test_neither_lemma_is_uniformly_tighter():
    # on [t-h2, t-h1] Jensen gives -(a+b)'Y(a+b) = Lemma 3's -a'Ya - b'Yb - 2a'Yb
    tighter = {"jensen": 0, "split": 0}
    for seed in range(40):
        f = iq.random_function("trigonometric", 2, seed)
        Y = iq.random_spd(2, seed)
        h1, h2, tau = 0.0, 2.0, 0.9
        j = iq.jensen(f, h2 - h1, Y, t=-h1)
        s3 = iq.split_bound(f, h1, h2, tau, Y)
        a = f(-h1) - f(-tau)
        b = f(-tau) - f(-h2)
        assert j.rhs == pytest.approx(s3.rhs - 2 * a @ Y @ b, rel=1e-10, abs=1e-12)
        tighter["jensen" if j.rhs < s3.rhs else "split"] += 1
    assert tighter["jensen"] > 0 and tighter["split"] > 0


# ------------------------------------------------------------------ the matrices
def test_split_matrix_is_negative_semidefinite_and_the_printed_one_is_not():
    Y = iq.random_spd(2, seed=9)
    M = iq.split_matrix(Y)
    assert np.linalg.eigvalsh(M).max() <= 1e-12
    ones = np.kron(np.ones(3), [1.0, -2.0])  # z constant: both sides vanish
    assert abs(ones @ M @ ones) < 1e-12
    P = iq.split_matrix(Y, printed=True)
    assert np.linalg.eigvalsh(P).max() > 0
    # its z(t - h2) diagonal block is +Y: positive on e = (0, 0, u) for every u != 0
    u = np.array([0.3, -1.2])
    e = np.concatenate([np.zeros(4), u])
    assert e @ P @ e == pytest.approx(u @ Y @ u)
    np.testing.assert_array_equal(P - M, np.kron(np.diag([0, 0, 2.0]), Y))


def test_jensen_rhs_is_the_quadratic_form_of_the_difference():
    X = iq.random_spd(3, seed=1)
    f = iq.random_function("trigonometric", n=3, seed=4)
    d = f(0.7) - f(-0.3)
    assert iq.jensen(f, 1.0, X, t=0.7).rhs == pytest.approx(-(d @ X @ d))


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"h1": 1.0, "h2": 1.0, "tau": 1.0}, "h1 < h2"),
        ({"h1": 0.0, "h2": 1.0, "tau": 1.5}, "outside"),
        ({"h1": 0.0, "h2": np.inf, "tau": 0.5}, "finite"),
        ({"h1": 0.0, "h2": 1.0, "tau": 0.5, "Y": [[1.0, 2.0], [2.0, 1.0]]}, "positive definite"),
        ({"h1": 0.0, "h2": 1.0, "tau": 0.5, "Y": [[1.0, 0.5], [0.0, 1.0]]}, "symmetric"),
        ({"h1": 0.0, "h2": 1.0, "tau": 0.5, "Y": np.eye(3)}, "n x n = 2 x 2"),
        ({"h1": "a", "h2": 1.0, "tau": 0.5}, "real number"),
    ],
)
def test_split_bound_rejects_bad_input(kwargs, match):
    f = iq.random_function("trigonometric", 2, 0)
    with pytest.raises(ValueError, match=match):
        iq.split_bound(f, **kwargs)


def test_other_bad_input():
    f = iq.random_function("polynomial", 2, 0)
    with pytest.raises(ValueError, match="gamma must be > 0"):
        iq.jensen(f, 0.0)
    for call in (lambda: iq.jensen(3.0), lambda: iq.split_bound(3.0, 0.0, 1.0, 0.5)):
        with pytest.raises(ValueError, match=r"f must be a VectorFunction.*got float"):
            call()  # AttributeError: 'float' object has no attribute 'n' before
    with pytest.raises(ValueError, match="unknown function family"):
        iq.random_function("wavelet")
    with pytest.raises(ValueError, match="n must be >= 1; got 0"):
        iq.random_function("affine", n=0)
    for bad_n in (math.inf, math.nan, 2.5):  # inf once raised OverflowError (found by Hypothesis)
        with pytest.raises(ValueError, match="n must be an integer"):
            iq.random_function("affine", n=bad_n)
        with pytest.raises(ValueError, match="n must be an integer"):
            iq.random_spd(bad_n)
    bad = iq.VectorFunction("bad", lambda s: np.zeros((len(s), 3)), lambda s: np.zeros(len(s)), 2)
    with pytest.raises(ValueError, match=r"shape \(len\(s\), n\)"):
        iq.jensen(bad, 1.0)
    nan = iq.VectorFunction("nan", lambda s: np.full((len(s), 1), np.nan),
                            lambda s: np.zeros((len(s), 1)), 1)
    with pytest.raises(ValueError, match="NaN"):
        iq.jensen(nan, 1.0)
    with pytest.raises(ValueError, match="same length"):
        iq.affine_function([1.0, 2.0], [1.0])


def test_an_equality_case_holds_despite_the_rounding_of_the_quadratic_form():
    # found by an exploring Hypothesis run: affine z, tau = h1 (Lemma 3 is then an equality)
    # and Y of condition 100; the form's terms are ~5e4 against a value of 0.52, so rounding
    # put lhs 1.3e-12 above rhs, beyond the old allowance of 1e-12 relative to the sides
    f = iq.random_function("affine", 2, 2)
    Y = iq.random_spd(2, 3, condition=100.0)
    h1 = 0.0625
    b = iq.split_bound(f, h1, h1 + 0.03125, h1, Y, 2.977232581722224)
    assert b.terms > 1e4 * abs(b.rhs)
    assert abs(b.gap) < 4 * b.samples.size * np.finfo(float).eps * b.terms
    assert b.holds
    # the allowance is the form's rounding, not a wider relative tolerance: a violation of
    # 1e-9 (far below 1e-12 of the terms' size, far above their rounding) is still caught
    worse = iq.Bound(b.lemma, b.rhs + 1e-9, b.rhs, b.quadrature_error, b.samples, b.terms)
    assert not worse.holds
