"""Lesson 05's demo driven without a browser: its answers must be the mathematics'."""

from __future__ import annotations

import numpy as np
import pytest

from lessonlib import delays, examples, lmi, simulation
from lessonlib.exact import spectrum
from lessonlib.examples import X0, delay_profile
from lessonlib.teach.example_demo import TAU_MAX, example_demo
from lessonlib.verdict import STYLES


@pytest.fixture(scope="module")
def demo():
    return example_demo()


def uniform(d, tau, **more):
    return d.set(tau1=tau, tau2=tau, tau3=tau, **more)


def test_default_is_the_repaired_example_with_the_papers_delays(demo, same_as_full_draw):
    uniform(demo, 0.0)  # reset, then the paper's simulation delays
    demo.set(example="repaired gain", kind="constant", **{f"tau{k + 1}": t for k, t in
                                                          enumerate(examples.SIM_DELAYS)})
    ex = examples.repaired()
    ref = simulation.simulate(ex.system, list(examples.SIM_DELAYS), np.array(X0), 20.0,
                              dt=simulation.DEMO_DT)
    drawn = demo.artists["states"].data()
    np.testing.assert_allclose(drawn["t"], ref.t)
    np.testing.assert_allclose(drawn["x"], ref.x)
    np.testing.assert_allclose(drawn["delays"], np.tile(examples.SIM_DELAYS, (ref.t.size, 1)))
    assert demo.verdict and demo.status_text.startswith("✔ simulation: converging")
    assert demo.state["abscissa"] == pytest.approx(
        spectrum.spectral_abscissa(ex.system, examples.SIM_DELAYS))
    assert "exact (constant τ): ✔ stable" in demo.status_text
    same_as_full_draw(demo)


def test_crossing_the_exact_limit_flips_the_simulation_verdict(demo):
    ex = examples.repaired()
    margin = float(spectrum.delay_margin(ex.system))  # one uniform constant delay
    assert 0 < margin < 0.8
    uniform(demo, round(0.85 * margin, 3), example="repaired gain", kind="constant",
            t_end=30.0)
    assert demo.state["verdict"].status == "converging" and demo.state["abscissa"] < 0
    before = demo.png()
    uniform(demo, round(1.2 * margin, 3))
    assert demo.state["verdict"].status == "diverging" and demo.state["abscissa"] > 0
    assert demo.verdict.holds is False and demo.status_text.startswith("✘ simulation: diverging")
    assert "exact (constant τ): ✘ unstable" in demo.status_text
    assert demo.png() != before


def test_theorem1_answer_is_lmi_check_at_the_sliders(demo):
    ex = examples.repaired()
    for variant, structure in (("sound", "kron"), ("paper", "full")):
        uniform(demo, 0.1, example="repaired gain", variant=variant, structure=structure)
        ref = lmi.check(ex.system, 0.1, ex.mu, variant, structure)
        assert demo.state["theorem1"].feasible == ref.feasible
        assert demo.state["theorem1"].margin == pytest.approx(ref.margin, rel=1e-6)
    uniform(demo, 0.6)
    assert not demo.state["theorem1"].feasible
    assert "Theorem 1 at τ̄ = τ: ✘ not certified" in demo.status_text


def test_the_printed_lmi_is_marked_unproven_in_the_status_line(demo):
    uniform(demo, 0.1, example="repaired gain", variant="paper", structure="kron",
            kind="constant")
    assert demo.state["theorem1"].feasible
    assert ("Theorem 1 at τ̄ = τ: ✔? certified by the LMI as printed (proof has a gap)"
            in demo.status_text)
    rows = demo.details.value
    assert "certified by the LMI as printed (proof has a gap)" in rows
    demo.set(variant="sound")
    assert "Theorem 1 at τ̄ = τ: ✔ certified ·" in demo.status_text


def test_the_picture_comes_before_the_slow_answers(demo, monkeypatch):
    # the trajectories are sent to the page before Theorem 1 and the exact roots are asked
    uniform(demo, 0.1, example="repaired gain", variant="sound", structure="kron",
            kind="constant")
    order = []
    demo.image.observe(lambda change: order.append("picture"), names="value")
    demo.status.observe(lambda change: order.append(change["new"]), names="value")
    real = demo._theorem1
    monkeypatch.setattr(demo, "_theorem1", lambda *a: order.append("theorem1") or real(*a))
    demo.controls["tau2"].value = 0.12
    assert order.index("picture") < order.index("theorem1")
    provisional = order[order.index("picture") + 1:order.index("theorem1")]
    assert any("… checking" in text for text in provisional)
    assert "checking" not in demo.status_text and demo.timings["picture"] <= \
        demo.timings["total"]


def test_an_undecided_simulation_is_shown_as_undecided(demo, monkeypatch):
    from lessonlib import verdict

    uniform(demo, 0.1, example="repaired gain", kind="constant")
    undecided = verdict.Verdict("undecided", None, "simulate longer")
    real = simulation.simulate

    def short(*args, **kwargs):
        traj = real(*args, **kwargs)
        monkeypatch.setattr(type(traj), "verdict", lambda self, *a, **k: undecided)
        return traj

    monkeypatch.setattr(simulation, "simulate", short)
    demo.set(tau1=0.105)
    assert demo.verdict.holds is None and demo.outcome == "undecided"
    assert demo.status_text.startswith("? simulation: undecided")
    assert STYLES["undecided"][0] in demo.status.value
    monkeypatch.undo()
    demo.set(tau1=0.1)


def test_an_exact_oracle_that_cannot_decide_is_said_so(demo, monkeypatch):
    uniform(demo, 0.1, example="repaired gain", kind="constant")

    def fails(*args, **kwargs):
        raise RuntimeError("could not certify the rightmost roots")

    monkeypatch.setattr(spectrum, "characteristic_roots", fails)
    demo.set(tau1=0.107)
    assert "exact (constant τ): ? undecided" in demo.status_text
    assert demo.last_error is None


def test_printed_example_diverges_even_without_delay(demo):
    uniform(demo, 0.0, example="paper (as printed)", kind="constant", variant="sound",
            structure="kron")
    assert demo.state["verdict"].status == "diverging"
    assert not demo.state["theorem1"].feasible
    assert demo.state["abscissa"] > 0
    demo.set(example="repaired gain")


def test_time_varying_delays_report_whether_they_fit_theorem1s_bounds(demo):
    uniform(demo, 0.1, example="repaired gain", kind="time-varying", rate=0.5)
    assert demo.state["fits"].holds  # rate 0.5 <= mu = (0.7, 0.8, 0.9)
    tau = demo.artists["states"].data()["delays"]
    assert tau.max() == pytest.approx(0.1, abs=1e-3) and tau.min() == pytest.approx(0.05, abs=1e-3)
    demo.set(rate=0.85)  # above mu_1 = 0.7 and mu_2 = 0.8
    fits = demo.state["fits"]
    assert [bool(f) for f in fits.fits] == [False, False, True]
    assert "outside its bounds" in demo.status_text
    demo.set(kind="constant")


def test_delay_profile_bounds_are_exact():
    p = delay_profile(0.3, "time-varying", 0.6)
    assert isinstance(p, delays.Sinusoidal)
    assert p.taubar == pytest.approx(0.3) and p.rate_bound == pytest.approx(0.6)
    assert isinstance(delay_profile(0.3, "constant", 0.6), delays.Constant)
    with pytest.raises(ValueError, match="delay kind"):
        delay_profile(0.3, "random", 0.6)


@pytest.mark.parametrize("values", [
    dict(tau1=0.0, tau2=0.0, tau3=0.0),
    dict(tau1=TAU_MAX, tau2=TAU_MAX, tau3=TAU_MAX, kind="time-varying", rate=0.95),
    dict(tau1=TAU_MAX, tau2=0.0, tau3=TAU_MAX, t_end=40.0, structure="full"),
    dict(example="alternative reading", tau1=TAU_MAX, tau2=TAU_MAX, tau3=TAU_MAX, t_end=2.0),
    dict(example="paper (as printed)", tau1=TAU_MAX, tau2=TAU_MAX, tau3=TAU_MAX, t_end=40.0,
         variant="paper", structure="full"),
    dict(tau1=0.005, tau2=0.0, tau3=0.0, kind="time-varying", rate=0.0, t_end=2.0),
])
def test_extreme_slider_values_give_an_answer_not_an_error(demo, values):
    demo.set(**values)
    assert demo.outcome in ("yes", "no", "undecided"), demo.last_traceback
    assert demo.last_error is None and "checking" not in demo.status_text
    demo.set(example="repaired gain", kind="constant", variant="sound", structure="kron",
             t_end=20.0)


def test_an_error_in_a_callback_is_shown_and_the_demo_stays_usable(demo, monkeypatch):
    def broken(*args, **kwargs):
        raise ValueError("simulated failure")

    uniform(demo, 0.1, example="repaired gain")
    monkeypatch.setattr(simulation, "simulate", broken)
    demo.set(tau1=0.12)
    assert demo.outcome == "warning" and "simulated failure" in demo.status_text
    monkeypatch.undo()
    demo.set(tau1=0.11)
    assert demo.verdict


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="unknown example"):
        example_demo("no such example")
    with pytest.raises(ValueError, match="one delay per edge"):
        example_demo(tau=(0.1, 0.2))
