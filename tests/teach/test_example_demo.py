"""Lesson 05's demo driven from code: its three answers are lessonlib's, at every extreme."""

import html
import io

import numpy as np
import pytest
from PIL import Image

import lessonlib as ll
from lessonlib.beyond import margins, roots
from lessonlib.teach import demos


@pytest.fixture(scope="module")
def demo():
    return demos.example_demo()


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def test_it_opens_on_figure_1_and_its_answers_are_the_librarys(demo):
    demo.set(example="repaired gain", kind="constant", tau1=0.25, tau2=0.16, tau3=0.16)
    ex = ll.examples.repaired()
    run = ll.simulation.simulate(ex, ex.sim_delays, ll.examples.X0, demos._T_END,
                                 ll.simulation.DEMO_DT)
    a = demo.answers
    assert a["simulation"] == run.verdict() and np.array_equal(demo.trajectory.x, run.x)
    assert a["Theorem 1"].status == ll.lmi.check(ex, ex.sim_delays, ex.mu).answer
    assert a["exact"] == roots.characteristic_roots(ex, ex.sim_delays, 2).verdict
    assert demo.status_text.startswith("✔ simulation: converging: rate -0.93 per s")
    assert ("Theorem 1 (τ̄ = τ): ✘ not certified, the delays fit its bounds · exact "
            "(constant τ): ✔ stable, rightmost root -0.831+0.364j") in demo.status_text
    demo.set(structure="full")  # the full matrices certify these delays
    assert demo.answers["Theorem 1"].status == "certified"
    assert "3 agents" in demo.alt_text and "constant at 0.25, 0.16, 0.16" in demo.alt_text
    demo.set(structure="kron")


def test_crossing_the_exact_uniform_margin_flips_simulation_and_exact(demo):
    ex = ll.examples.repaired()
    margin = float(margins.uniform_delay_margin(ex))
    assert abs(margin - 0.369) < 1e-3
    demo.set(example="repaired gain", kind="constant")
    below, above = np.floor(100 * margin) / 100, np.ceil(100 * margin) / 100
    demo.set(tau1=below, tau2=below, tau3=below)
    assert demo.answers["exact"].status == "stable"
    demo.set(tau1=above, tau2=above, tau3=above)
    assert demo.answers["exact"].status == "unstable"
    # the simulation decides once the error changes by a factor 2 over its last 10 s
    demo.set(tau1=0.3, tau2=0.3, tau3=0.3)
    assert [v.holds for v in demo.answers.values()] == [True, False, True]
    demo.set(tau1=0.45, tau2=0.45, tau3=0.45)
    assert demo.answers["simulation"].status == "diverging"
    assert demo.answers["exact"].status == "unstable" and demo.verdict.holds is False
    assert demo.verdict.evidence["simulation"].evidence["rate"] > 0.3


def test_time_varying_delays_faster_than_mu_do_not_fit_theorem_1(demo):
    demo.set(example="repaired gain", kind="constant", tau1=0.1, tau2=0.1, tau3=0.1)
    assert demo.controls["rate"].disabled and demo.answers["Theorem 1"].status == "certified"
    demo.set(kind="time-varying", rate=0.5)
    assert not demo.controls["rate"].disabled and demo.state["fits"].holds
    assert np.ptp(demo.trajectory.delays[:, 0]) > 0.04  # between 0.05 and 0.1
    demo.set(rate=0.75)  # above mu_1 = 0.7
    fit = demo.state["fits"]
    assert fit.edges == (False, True, True) and "do not fit its bounds" in demo.status_text
    assert "edge 1: sup tau' = 0.75 > mu = 0.7" in html.unescape(demo.details.value)
    demo.set(kind="constant")


@pytest.mark.parametrize("example", list(demos._EXAMPLES))
def test_extreme_values_give_verdicts_not_exceptions(demo, example):
    for values in ({"tau1": 0.0, "tau2": 0.0, "tau3": 0.0, "kind": "constant"},
                   {"tau1": 1.0, "tau2": 1.0, "tau3": 1.0, "kind": "time-varying",
                    "rate": 0.99},
                   {"tau1": 0.0, "tau2": 1.0, "tau3": 0.01, "rate": 0.0}):
        demo.set(example=example, **values)
        assert demo.last_error is None, demo.last_traceback
        assert demo.verdict.subject == "simulation" and "exact (constant τ)" in demo.status_text
    demo.set(kind="constant", tau1=0.25, tau2=0.16, tau3=0.16)


def test_a_failure_is_a_message_and_the_next_move_works(demo, monkeypatch):
    demo.set(example="repaired gain")
    monkeypatch.setattr(ll.simulation, "simulate", lambda *a: ll._guard.check("a run", 1e9))
    demo.set(tau1=0.2)
    assert demo.status_text.startswith("⚠ warning: a run is estimated at 1e+09 s")
    monkeypatch.undo()
    demo.set(tau1=0.21)
    assert demo.last_error is None and demo.verdict.holds


def test_a_quick_redraw_matches_a_full_draw(demo):
    demo.set(example="repaired gain", kind="time-varying", tau1=0.25)
    demo.set(tau1=0.24)
    assert not demo.timings["full draw"]  # the limits stayed: only the data were redrawn
    quick = pixels(demo.png)
    demo._background = None
    demo.refresh()
    assert not (np.abs(quick - pixels(demo.png)).max(axis=2) > 0).any()
    demo.set(kind="constant")
