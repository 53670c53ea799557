"""The checks of lessons 05-07: a right answer scores full, every wrong one 0 (or the stated part).

The battery of tests/teach/test_exercises_build.py (zero, None, a constant, a sign flip, a
factor 2, a transpose, a nudged value, the library function the answer should replace) on
every check of lessons 05, 06 and 07. The right answers are computed here from the values
the checks compute (or independently: Lambert W, Gauss-Legendre, the count of unknowns),
never typed in, so that the lessons' data may change. docs/grading.md states the policy:
points less one per item for a set (06.1), one point for another root (05.1), else 0.
"""

import numpy as np
import numpy.polynomial.legendre as npleg
import pytest
from scipy.special import lambertw

import lessonlib as ll
from lessonlib import lmi
from lessonlib.beyond import hierarchy, margins, roots
from lessonlib.teach.exercises import _template, lesson05, lesson06, lesson07


def score(v):
    return v.evidence["score"]


def nudged(x, tol):
    """Values just outside a relative tolerance, on both sides (a shown value nudged)."""
    return [x * (1 + 3 * tol), x * (1 - 3 * tol)]


def value_battery(x, tol):
    """The wrong values every value check is held to: they all score 0."""
    return {"zero": 0.0, "one": 1.0, "sign flip": -x, "factor 2": 2 * x, "half": x / 2,
            **{f"nudged {i}": v for i, v in enumerate(nudged(x, tol))}}


def assert_zero_for(check, wrongs):
    for name, answer in wrongs.items():
        v = check(answer)
        assert score(v) == 0, (check.__name__, name, answer, v.sentence)
        assert v.evidence["answer"] is None


def assert_unanswered_and_unreadable(check):
    assert check(None).sentence.startswith("no answer yet")
    assert score(check("nonsense")) == 0 and score(check(float("nan"))) == 0


# ------------------------------------------------------------------------ lesson 05
def rightmost_root(branch=0):
    a, b, tau = lesson05.A, lesson05.B, lesson05.TAU
    return complex(a + lambertw(b * tau * np.exp(-a * tau), branch) / tau)


def test_05_1_rightmost_root():
    s = rightmost_root()
    check = lesson05.check_rightmost_root
    assert check(s).status == "correct" and check(s.conjugate()).status == "correct"
    assert_unanswered_and_unreadable(check)
    wrongs = value_battery(s, 1e-6) | {"real part": s.real, "imaginary part": s.imag * 1j,
                                       "transpose (swap re, im)": complex(s.imag, s.real)}
    assert_zero_for(check, wrongs)
    # the documented part: another root of the characteristic equation (the lesson says so)
    other = rightmost_root(1 + (rightmost_root(-1) == rightmost_root().conjugate()))
    assert abs(other - s) > 1e-3 and abs(other - s.conjugate()) > 1e-3
    assert score(check(other)) == 1


def test_05_2_scalar_delay_margin():
    exact = np.pi / (2 * 2.5)
    check = lesson05.check_scalar_delay_margin
    assert check(exact).status == "correct"
    assert_unanswered_and_unreadable(check)
    assert_zero_for(check, value_battery(exact, 1e-4) | {"b = 1": np.pi / 2, "1/b": 1 / 2.5})


def hermite(u, x0, x1, d0, d1, h):  # lesson 05's solution
    return ((1 + 2 * u) * (1 - u) ** 2 * x0 + u ** 2 * (3 - 2 * u) * x1
            + h * (u * (1 - u) ** 2 * d0 - u ** 2 * (1 - u) * d1))


def function_battery(right, nudge=1e-3):
    """The wrong functions every function check is held to: they all score 0."""
    first = lesson_cases[right][0]
    return {
        "zero": lambda *a: 0,
        "None": lambda *a: None,
        "raises": lambda *a: 1 / 0,
        "constant": lambda *a: 1.0,
        "right on the first case only": lambda *a: right(*first),
        "sign flip": lambda *a: -np.asarray(right(*a), dtype=float),
        "factor 2": lambda *a: 2 * np.asarray(right(*a), dtype=float),
        "transpose": lambda *a: np.swapaxes(np.atleast_2d(np.asarray(right(*a), float)), -1, -2),
        "nudged": lambda *a: np.asarray(right(*a), dtype=float) * (1 + nudge),
        "a string": lambda *a: "42",
    }


lesson_cases = {}


def assert_function_battery(check, right, cases, library=None, nudge=1e-3):
    lesson_cases[right] = cases
    assert check(right).status == "correct"
    for name, answer in function_battery(right, nudge).items():
        v = check(answer)
        assert score(v) == 0, (check.__name__, name, v.sentence)
        assert v.evidence["answer"] is None
    if library is not None:
        v = check(library)
        assert score(v) == 0 and "which this exercise asks you to write" in v.sentence
    assert check(None).sentence.startswith("no answer yet")
    assert "function" in check(3.0).sentence


def test_05_3_hermite():
    cases = lesson05._hermite_cases()
    assert_function_battery(lesson05.check_hermite, hermite, cases)
    straight = lesson05.check_hermite(lambda u, x0, x1, d0, d1, h: (1 - u) * x0 + u * x1)
    assert score(straight) == 0 and "slopes are missing" in straight.sentence


def alternative_root():
    ex = ll.examples.paper_alternative()
    return roots.rightmost_roots(ex, ex.sim_delays, k=1)[0]


def test_05_4_growth_time():
    root = alternative_root()
    right = np.log(10.0) / root.real
    check = lesson05.check_growth_time
    assert check(right).status == "correct"
    assert_unanswered_and_unreadable(check)
    assert_zero_for(check, value_battery(right, 0.02) | {
        "imaginary part": np.log(10.0) / abs(root.imag), "factor e": 1 / root.real,
        "the period": 2 * np.pi / abs(root.imag)})


def test_05_5_exact_margin():
    exact = float(margins.delay_margin(ll.examples.repaired(), lesson05._RAY))
    uniform = float(margins.delay_margin(ll.examples.repaired()))
    assert abs(exact - uniform) > 0.1 * exact  # the recognised mistake is a different value
    check = lesson05.check_exact_margin
    assert check(0.995 * exact).status == "correct"  # the lesson's answer, just inside
    assert_unanswered_and_unreadable(check)
    assert_zero_for(check, value_battery(exact, 0.02) | {"one uniform delay": uniform})


def test_05_6_stable_but_not_certified():
    ex = ll.examples.repaired()
    bound = lmi.max_delay(ex, ex.mu, variant="sound", structure="full")
    limit = float(margins.delay_margin(ex))
    assert bound < limit
    check = lesson05.check_stable_but_not_certified
    assert check(np.full(3, bound + 0.5 * (limit - bound))).status == "correct"
    assert check(None).sentence.startswith("no answer yet")
    beyond = np.full(3, limit * 1.03)
    assert roots.spectral_abscissa(ex, beyond) > 0  # unstable: no theorem certifies it
    wrongs = {"zero": np.zeros(3), "the placeholder's example": [0.1] * 3,
              "just inside the bound": np.full(3, 0.99 * bound), "beyond the margin": beyond,
              "factor 2": np.full(3, 2 * (bound + 0.5 * (limit - bound))),
              "sign flip": -np.full(3, bound + 0.5 * (limit - bound)),
              "wrong shape": np.full(4, bound + 0.5 * (limit - bound)), "a number": 0.5}
    assert_zero_for(check, wrongs)


# ------------------------------------------------------------------------ lesson 06
def test_06_1_forms_certifying_the_box():
    system = ll.examples.v4_counterexample()[0]
    taubar = lesson06.box()[0]
    truth = {f for f in ll.theorem1.FORMS if lmi.check(system, taubar, 0.0, *f).feasible}
    check = lesson06.check_forms_certifying
    assert check(sorted(truth)).status == "correct"
    assert check(None).sentence.startswith("no answer yet")
    every = set(ll.theorem1.FORMS)
    answers = {"none": set(), "all": every, "the others": every - truth,
               **{f"only {f}": {f} for f in every}, **{f"all but {f}": every - {f} for f in every}}
    for name, given in answers.items():
        expected = max(0, 2 - len(given ^ truth))  # a point less per item too many or missing
        v = check(sorted(given))
        assert score(v) == expected, (name, sorted(given), sorted(truth), v.sentence)
    for unreadable in ("paper", [("paper", "dense")], [1, 2, 3], 3.0):
        assert score(check(unreadable)) == 0


def test_06_2_structure_gain():
    ex = ll.examples.repaired()
    kron, full = (lmi.max_delay(ex, ex.mu, structure=s, tol=2e-4) for s in ("kron", "full"))
    check = lesson06.check_structure_gain
    assert check(full / kron).status == "correct"
    assert_unanswered_and_unreadable(check)
    wrongs = value_battery(full / kron, 0.02) | {"kron / full": kron / full,
                                                 "the difference": full - kron}
    assert_zero_for(check, wrongs)


def test_06_3_unstable_in_box():
    system = ll.examples.v4_counterexample()[0]
    taubar, shown = lesson06.box()
    check = lesson06.check_unstable_in_box
    right = taubar * np.array([1.0, 1.0, 0.5, 1.0])  # the lesson's answer
    assert roots.spectral_abscissa(system, right) > 0
    assert check(right).status == "correct"
    assert check(None).sentence.startswith("no answer yet")
    assert roots.spectral_abscissa(system, np.zeros(4)) <= 0
    assert roots.spectral_abscissa(system, taubar) <= 0
    wrongs = {"zero": np.zeros(4), "the corner taubar": taubar, "factor 2": 2 * right,
              "sign flip": -right, "wrong shape": right[:3], "a number": 0.5,
              "the transpose": right[::-1] if np.any(right[::-1] > taubar) else 2 * taubar}
    for i, point in enumerate(shown):
        assert roots.spectral_abscissa(system, point) > 0  # shown unstable: not a new one
        wrongs[f"shown point {i}"] = point
        wrongs[f"shown point {i}, nudged"] = np.minimum(point + 1e-4 * taubar.max(), taubar)
    assert_zero_for(check, wrongs)


# ------------------------------------------------------------------------ lesson 07
def bessel_bounds(derivative, h, N):  # lesson 07's solution, by Gauss-Legendre
    s, weights = npleg.leggauss(64)
    u, w = (s - 1) * h / 2, weights * h / 2
    values = derivative(u)
    omega = [w @ (npleg.legval(s, np.eye(N + 1)[j]) * values) for j in range(N + 1)]
    return np.cumsum([(2 * j + 1) * om ** 2 / h for j, om in enumerate(omega)])


def test_07_1_bessel_legendre_bounds():
    assert_function_battery(lesson07.check_bessel_legendre_bounds, bessel_bounds,
                            lesson07._bound_cases(),
                            library=lambda dx, h, N: hierarchy.bessel_legendre_bounds(dx, h, N)[1])
    terms = lesson07.check_bessel_legendre_bounds(
        lambda dx, h, N: np.diff(bessel_bounds(dx, h, N), prepend=0.0))
    assert score(terms) == 0 and "not the term of order j alone" in terms.sentence


def unknowns(N, r, d):  # lesson 07's solution
    side = (1 + r * N) * d
    return side * (side + 1) // 2 + 2 * r * d * (d + 1) // 2


def test_07_2_unknowns():
    cases = lesson07._size_cases()
    assert len({unknowns(*c) for c in cases}) > 4  # a constant is right on few cases
    assert_function_battery(lesson07.check_unknowns, unknowns, cases,
                            library=lambda N, r, d: lesson07._unknowns(N, r, d))
    for wrong in (lambda N, r, d: ((1 + r * N) * d) ** 2 + 2 * r * d * d,
                  lambda N, r, d: unknowns(N, r, d) + 1, lambda N, r, d: unknowns(N, r, d) - 1):
        assert score(lesson07.check_unknowns(wrong)) == 0


def test_07_3_mode_margin():
    cases = lesson07._margin_cases()
    table = {id(case[0]): float(lesson07._reference(*case)) for case in cases}

    def margin(A, B, K, lam):  # the margins the check computes, looked up by case
        return table[id(A)]

    assert_function_battery(lesson07.check_mode_margin, margin, cases,
                            library=lambda A, B, K, lam: float(lesson07._reference(A, B, K, lam)))
    omega = {id(c[0]): lesson07._reference(*c).omega for c in cases}
    for wrong in (lambda A, B, K, lam: margin(A, B, K, lam) * omega[id(A)],
                  lambda A, B, K, lam: np.degrees(margin(A, B, K, lam))):
        assert score(lesson07.check_mode_margin(wrong)) == 0


def test_07_4_multiplier():
    cases = lesson07._multiplier_cases()
    table = {id(c[1]): lesson07._multiplier(*c) for c in cases}

    def rho(a, tau, T):  # the multipliers the check computes, looked up by case
        return table[id(tau)]

    assert_function_battery(lesson07.check_multiplier, rho, cases, nudge=0.03,  # 1 % allowed
                            library=lambda a, tau, T: lesson07._multiplier(a, tau, T))
    for wrong in (lambda a, tau, T: np.log(rho(a, tau, T)) / T,     # the growth rate
                  lambda a, tau, T: rho(a, tau, T) ** (1 / T),       # per unit time
                  lambda a, tau, T: 0.7):                            # a guess in the middle
        assert score(lesson07.check_multiplier(wrong)) == 0

    def frozen(a, tau, T):  # the delay frozen at its bound: e^(sT), s = W(-a taubar) / taubar
        return abs(np.exp(T * complex(lambertw(-a * tau.taubar)) / tau.taubar))

    assert score(lesson07.check_multiplier(frozen)) == 0


@pytest.mark.parametrize("number", sorted(n for n in _template.REGISTRY
                                          if n[:2] in ("05", "06", "07")))
def test_every_check_of_lessons_05_to_07_is_in_the_battery(number):
    check = _template.REGISTRY[number]
    tested = {"05.1", "05.2", "05.3", "05.4", "05.5", "05.6", "06.1", "06.2", "06.3",
              "07.1", "07.2", "07.3", "07.4"}
    assert number in tested, f"{number} ({check.title}) has no battery here"
