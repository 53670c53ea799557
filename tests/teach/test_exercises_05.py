"""Lesson 05's checks against closed forms (Lambert W, Hayes) and the exact margins."""

import numpy as np
import pytest
from scipy.special import lambertw

from lessonlib import examples, lmi
from lessonlib.exact import spectrum
from lessonlib.teach.exercises import lesson05


def score(v):
    return v.evidence["score"]


@pytest.mark.parametrize("a, b, tau", [(-0.5, -2.0, 0.8), (0.0, -1.0, 1.0), (0.3, -1.5, 0.4)])
def test_rightmost_root_by_lambert_w(a, b, tau):
    w0 = a + lambertw(b * tau * np.exp(-a * tau), 0) / tau
    assert lesson05.check_rightmost_root(a, b, tau, w0).status == "correct"
    assert lesson05.check_rightmost_root(a, b, tau, np.conj(w0)).holds
    other = a + lambertw(b * tau * np.exp(-a * tau), 1) / tau
    v = lesson05.check_rightmost_root(a, b, tau, other)
    assert score(v) == 1 and "branch" in v.sentence
    assert score(lesson05.check_rightmost_root(a, b, tau, 1 + 1j)) == 0


def test_scalar_delay_margin_is_hayes_scaled():
    assert lesson05.check_scalar_delay_margin(2.5, np.pi / 5).status == "correct"
    assert "b = 1" in lesson05.check_scalar_delay_margin(2.5, np.pi / 2).sentence
    assert "too long" in lesson05.check_scalar_delay_margin(2.5, 0.7).sentence
    with pytest.raises(ValueError, match="positive"):
        lesson05.check_scalar_delay_margin(-1.0, 1.0)


def test_growth_time():
    alt = examples.paper_alternative()
    root = spectrum.rightmost_roots(alt.system, alt.sim_delays, k=1)[0]
    assert lesson05.check_growth_time(alt.system, alt.sim_delays, 10.0,
                                      np.log(10) / root.real).holds
    period = lesson05.check_growth_time(alt.system, alt.sim_delays, 10.0,
                                        np.log(10) / abs(root.imag))
    assert score(period) == 0 and "period" in period.sentence
    efold = lesson05.check_growth_time(alt.system, alt.sim_delays, 10.0, 1 / root.real)
    assert "factor e" in efold.sentence
    with pytest.raises(ValueError, match="stable"):
        lesson05.check_growth_time(examples.repaired().system, alt.sim_delays, 10.0, 1.0)


def test_exact_margin_along_a_ray():
    s = examples.repaired().system
    d = [1.0, 1.0, 0.0]
    m = float(spectrum.delay_margin(s, d))
    assert lesson05.check_exact_margin(s, d, 0.995 * m).status == "correct"
    assert score(lesson05.check_exact_margin(s, d, 0.95 * m)) == 1
    assert score(lesson05.check_exact_margin(s, d, 0.7 * m)) == 0
    assert "go lower" in lesson05.check_exact_margin(s, d, 1.05 * m).sentence
    assert "None" in lesson05.check_exact_margin(s, d, None).sentence


def test_stable_but_not_certified():
    ex = examples.repaired()
    bound = lmi.max_delay(ex.system, ex.mu, variant="sound", structure="full", tol=1e-3)
    exact = float(spectrum.delay_margin(ex.system))
    assert bound < exact
    assert lesson05.check_stable_but_not_certified(ex.system, [(bound + exact) / 2] * 3, ex.mu)
    certified = lesson05.check_stable_but_not_certified(ex.system, [0.05] * 3, ex.mu)
    assert not certified and "certifies" in certified.sentence
    unstable = lesson05.check_stable_but_not_certified(ex.system, [1.05 * exact] * 3, ex.mu)
    assert not unstable and "not stable" in unstable.sentence
    assert "shape" in lesson05.check_stable_but_not_certified(ex.system, [0.3] * 2, ex.mu).sentence


def test_an_answer_exactly_at_the_margin_is_marginal_not_stable():
    # at the exact margin a root sits on the imaginary axis: "stable there" is not decidable
    s = examples.repaired().system
    m = float(spectrum.delay_margin(s))
    at = lesson05.check_exact_margin(s, [1.0, 1.0, 1.0], m)
    assert not at and "marginal" in at.sentence and "lower" in at.sentence
    ex = examples.repaired()
    on = lesson05.check_stable_but_not_certified(ex.system, [m] * 3, ex.mu)
    assert not on and "marginal" in on.sentence
