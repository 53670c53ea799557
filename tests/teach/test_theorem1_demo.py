"""Lesson 04's demo driven from Python: the verdict follows the sliders as the maths says."""

import math
import threading

import numpy as np
import pytest

from lessonlib import examples, lmi, theorem1
from lessonlib.exact import spectrum
from lessonlib.teach import widgets
from lessonlib.verdict import STYLES


@pytest.fixture(scope="module")
def demo():
    return widgets.theorem1_demo(n_rays=4)


def reset(demo, **values):
    base = {"example": "repaired gain", "variant": "paper", "structure": "kron",
            "taubar1": 0.1, "taubar2": 0.1, "taubar3": 0.1, "mu1": 0.7, "mu2": 0.8, "mu3": 0.9,
            "slice": (0, 1)}
    demo.set(**(base | values))
    return demo


def test_a_certified_verdict_comes_with_a_negative_definite_M(demo, same_as_full_draw):
    reset(demo)
    assert demo.verdict and "certified" in demo.status_text
    res = demo.state["result"]
    assert res.feasible and res.margin > 0
    # the picture is the LMI of eq. (8) built from the certificate: check M < 0 here, with numpy
    shown = demo.artists["blocks"].data()
    M = shown["M"]
    assert np.linalg.eigvalsh(M).max() < 0
    B = theorem1.blocks(demo.system(), res.certificate, (0.1, 0.1, 0.1), (0.7, 0.8, 0.9), "paper")
    np.testing.assert_array_equal(M, B.M)
    assert shown["labels"] == [*theorem1.block_labels(3), "Gamma"]
    assert all(np.linalg.eigvalsh(X).min() > 0 for X in res.certificate.matrices().values())
    assert "verified with numpy" in demo.status_text and "P" in demo.details.value
    same_as_full_draw(demo)


def test_the_printed_lmi_is_never_a_plain_tick_and_the_sound_one_is(demo):
    reset(demo, variant="paper")
    v = demo.verdict
    assert v.holds is True and v.proven is False and demo.outcome == "unproven"
    assert v.status == "certified by the LMI as printed (proof has a gap)"
    assert demo.status_text.startswith("✔? certified by the LMI as printed (proof has a gap)")
    colour = STYLES["unproven"][0]
    assert colour in demo.status.value and colour != STYLES["yes"][0]
    assert demo.artists["region"].data()["kind"] == "unproven"
    assert demo.artists["region"].point.get_marker() == "D"  # a shape of its own
    demo.controls["variant"].value = "sound"
    assert demo.outcome == "yes" and demo.status_text.startswith("✔ certified: ")
    assert STYLES["yes"][0] in demo.status.value
    assert demo.artists["region"].point.get_marker() == "o"


def test_without_a_certificate_the_picture_is_the_block_structure(demo, same_as_full_draw):
    top = widgets.TAUBAR_MAX
    reset(demo, taubar1=top, taubar2=top, taubar3=top)
    assert demo.verdict.holds is False and "not certified" in demo.status_text
    assert demo.status_text.startswith("✘ not certified")
    M = demo.artists["blocks"].data()["M"]
    d = demo.system().n * (demo.system().N - 1)
    # P = Q = R = S = I: the z(t - taubar_1) diagonal block of Pi is -R_1 = -I (paper variant)
    np.testing.assert_array_equal(M[2 * d:3 * d, 2 * d:3 * d], -np.eye(d))
    assert demo.artists["region"].data()["certified"] is False
    same_as_full_draw(demo)


def test_a_certified_point_stays_certified_when_every_bound_shrinks(demo):
    # Gamma(alpha taubar) = alpha^2 Gamma(taubar) and xi' Gamma xi >= 0: a certificate at
    # taubar also works at alpha taubar, alpha < 1 (so the certified set is star-shaped)
    reset(demo, taubar1=0.22, taubar2=0.15, taubar3=0.05)
    assert demo.verdict
    for alpha in (0.75, 0.5, 0.1, 0.0):
        demo.set(taubar1=0.22 * alpha, taubar2=0.15 * alpha, taubar3=0.05 * alpha)
        assert demo.verdict, alpha


def test_a_larger_rate_bound_mu_can_only_lose_certification(demo):
    # mu_k enters Pi_{2k,2k} as + mu_k Q_k with Q_k > 0: raising mu never helps
    system = demo.system()
    fast, slow = lmi.max_delay(system, 0.0, tol=1e-3), lmi.max_delay(system, 0.99, tol=1e-3)
    assert slow < fast
    mid = (fast + slow) / 2
    reset(demo, taubar1=mid, taubar2=mid, taubar3=mid, mu1=0.0, mu2=0.0, mu3=0.0)
    assert demo.verdict
    demo.set(mu1=0.99, mu2=0.99, mu3=0.99)
    assert demo.verdict.holds is False


def test_the_printed_example_is_never_certified_and_the_verdict_says_why(demo):
    for variant in ("paper", "sound"):
        for tb in (0.0, 0.01, 0.1):
            reset(demo, example="paper (as printed)", variant=variant, taubar1=tb, taubar2=tb,
                  taubar3=tb)
            assert demo.verdict.holds is False
            assert "no consensus even without delay" in demo.status_text


def test_the_alternative_reading_needs_full_matrices(demo):
    # no common Lyapunov P exists for its modes, and I kron P needs one (checks docstring)
    reset(demo, example="alternative reading", taubar1=0.01, taubar2=0.01, taubar3=0.01)
    assert demo.verdict.holds is False and "no common Lyapunov P" in demo.status_text
    demo.set(structure="full")
    assert demo.verdict
    assert demo.state["result"].certificate.P.shape == (4, 4)


def test_a_new_example_resets_mu_to_its_printed_bounds(demo):
    reset(demo, mu1=0.1)
    demo.controls["example"].value = "alternative reading"
    assert [demo.controls[f"mu{k}"].value for k in (1, 2, 3)] == [0.7, 0.8, 0.9]


def test_extreme_slider_values_keep_the_demo_answering(demo):
    reset(demo)
    for name, value in [("mu1", widgets.MU_MAX), ("mu2", widgets.MU_MAX), ("taubar1", 0.0),
                        ("taubar2", 0.0), ("taubar3", 0.0), ("taubar1", widgets.TAUBAR_MAX),
                        ("taubar2", widgets.TAUBAR_MAX), ("structure", "full"),
                        ("variant", "sound"), ("taubar3", widgets.TAUBAR_MAX),
                        ("mu3", widgets.MU_MAX), ("example", "paper (as printed)"),
                        ("example", "alternative reading"), ("taubar1", 0.005),
                        ("structure", "kron"), ("variant", "paper")]:
        demo.controls[name].value = value
        assert demo.outcome in ("yes", "unproven", "no"), (name, value, demo.status_text)
        assert demo.last_error is None
    reset(demo, taubar1=0.0, taubar2=0.0, taubar3=0.0, mu1=widgets.MU_MAX)
    assert demo.verdict  # taubar = 0: Pi < 0 only, which the repaired gain meets
    demo.controls["taubar1"].value = 7.0  # beyond the slider: ipywidgets clamps it
    assert demo.controls["taubar1"].value == widgets.TAUBAR_MAX and demo.last_error is None


def test_the_taubar_sliders_span_about_twice_the_exact_limit():
    # everything of interest (the certified bounds, the exact uniform delay margin) lies
    # inside the sliders' range, and the range is not much larger than that
    ex = examples.repaired()
    margin = float(spectrum.delay_margin(ex.system))
    assert 1.8 <= widgets.TAUBAR_MAX / margin <= 2.5
    best = max(lmi.max_delay(ex.system, ex.mu, variant=v, structure=st, tol=5e-3)
               for v, st in theorem1.FORMS)
    assert best < margin < widgets.TAUBAR_MAX
    demo = widgets.theorem1_demo(precompile=False)
    assert all(demo.controls[f"taubar{k}"].max == widgets.TAUBAR_MAX for k in (1, 2, 3))
    assert demo.artists["region"].ax.get_xlim()[1] >= widgets.TAUBAR_MAX


def test_region_button_draws_the_slice_and_points_on_it_agree(demo):
    reset(demo, taubar3=0.0, slice=(0, 1))
    assert demo.artists["region"].data()["x"].size == 0  # nothing computed yet
    seen = []
    demo.status.observe(lambda change: seen.append(change["new"]), names="value")
    demo.compute_region()
    shown = " ".join(seen)
    assert [f"ray {i} of 4" in shown for i in range(1, 5)] == [True] * 4
    assert shown.index("ray 1 of 4") < shown.index("ray 4 of 4")
    assert "⏳" not in demo.status_text and not demo.region_button.disabled
    reg = demo.artists["region"].data()
    assert reg["x"].size == 4 and demo.verdict
    radius = np.hypot(reg["x"], reg["y"])
    assert np.all(radius > 0)
    for i in (1, 2):  # interior rays: just inside is certified, just outside is not
        for factor, holds in ((0.9, True), (1.1, False)):
            demo.set(taubar1=factor * reg["x"][i], taubar2=factor * reg["y"][i])
            assert demo.verdict.holds is holds, (i, factor)
            assert demo.artists["region"].data()["certified"] is holds
    cached = dict(demo._regions)
    demo.compute_region()
    assert demo._regions == cached  # the same slice is not computed twice
    demo.controls["mu1"].value = 0.5  # another mu: that region does not apply
    assert demo.artists["region"].data()["x"].size == 0


def test_the_region_button_computes_in_the_background_and_the_sliders_answer(demo,
                                                                             monkeypatch):
    # the button runs the region in a thread: a slider move is answered while it runs
    reset(demo, taubar3=0.0, slice=(0, 2))
    release, started = threading.Event(), threading.Event()
    real = widgets.lessonlib_lmi.region

    def slow(*args, progress=None, **kwargs):
        started.set()
        assert release.wait(20), "the test did not release the region"
        return real(*args, progress=progress, **kwargs)

    monkeypatch.setattr(widgets.lessonlib_lmi, "region", slow)
    demo.region_button.click()
    assert started.wait(20) and demo.job_running and demo.region_button.disabled
    demo.controls["taubar1"].value = 0.13  # answered now, not after the region
    assert demo.state["taubar"][0] == pytest.approx(0.13) and demo.verdict
    assert "certified region: starting" in demo.status_text
    release.set()
    assert demo.wait(60)
    assert not demo.region_button.disabled and "⏳" not in demo.status_text
    demo.controls["taubar1"].value = 0.1  # the slice's region was kept for these settings
    assert demo.artists["region"].data()["x"].size == 4


def test_a_stopped_solver_is_shown_as_unknown_not_as_not_certified(monkeypatch):
    real = lmi.Theorem1.check

    def stopped(self, taubar, mu):
        res = real(self, taubar, mu)
        return lmi.LMIResult(False, False, math.nan, None, "unknown: the solver stopped "
                             "with status MaxTime (it hit its limit)", res.taubar, res.mu,
                             res.variant, res.structure, 0.0, 0.0)

    monkeypatch.setattr(lmi.Theorem1, "check", stopped)
    demo = widgets.theorem1_demo(precompile=False)
    assert demo.verdict.holds is None and demo.outcome == "undecided"
    assert demo.status_text.startswith("? unknown (solver stopped: MaxTime)")
    assert "not certified" not in demo.status_text
    assert STYLES["undecided"][0] in demo.status.value
    assert demo.artists["region"].data()["kind"] == "undecided"


def test_errors_in_callbacks_are_shown_and_the_demo_recovers(demo, monkeypatch):
    reset(demo)

    def broken(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(demo._engines, "get", broken)
    demo.controls["taubar1"].value = 0.12
    assert demo.outcome == "error" and "solver exploded" in demo.status_text
    monkeypatch.setattr(widgets.lessonlib_lmi, "region", lambda *a, **k: (_ for _ in ()).throw(
        ValueError("no region here")))
    demo.compute_region()
    assert demo.outcome == "warning" and "certified region: no region here" in demo.status_text
    monkeypatch.undo()
    demo.controls["taubar1"].value = 0.11
    assert demo.verdict


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="unknown example"):
        widgets.theorem1_demo(example="nope")
    with pytest.raises(ValueError, match="variant"):
        widgets.theorem1_demo(variant="printed")
    with pytest.raises(ValueError, match="one value per edge"):
        widgets.theorem1_demo(taubar=[0.1, 0.2])
    with pytest.raises(ValueError, match="rays"):
        widgets.theorem1_demo(n_rays=1)


def test_other_forms_are_compiled_while_idle_after_a_move_in_the_page():
    import time

    demo = widgets.theorem1_demo()
    demo.idle_seconds = 0.05
    system = demo.system()
    forms = [("sound", "kron"), ("paper", "full"), ("sound", "full")]
    demo.controls["taubar1"].value = 0.12  # from code (a notebook, a grader): nothing ahead
    time.sleep(0.5)
    assert not any(demo._engines.ready(system, *form) for form in forms)
    demo.controls["taubar1"].set_state({"value": 0.13})  # as a message from the page
    assert demo.state["taubar"][0] == pytest.approx(0.13)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not all(demo._engines.ready(system, *f)
                                                   for f in forms):
        time.sleep(0.05)
    assert all(demo._engines.ready(system, *form) for form in forms)
    before = demo.timings
    demo.controls["structure"].value = "full"  # compiled already: no compile in this move
    assert "compiling" not in demo.busy.value and demo.timings is not before
    assert demo.verdict


def test_precompile_true_compiles_ahead_at_once_and_false_never():
    import time

    eager = widgets.theorem1_demo(precompile=True)
    system = eager.system()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not eager._engines.ready(system, "sound", "full"):
        time.sleep(0.05)
    assert eager._engines.ready(system, "sound", "full")
    never = widgets.theorem1_demo(precompile=False)
    never.idle_seconds = 0.01
    never.controls["taubar1"].set_state({"value": 0.13})
    time.sleep(0.3)
    assert not never._engines.ready(never.system(), "sound", "kron")
