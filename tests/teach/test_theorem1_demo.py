"""Lesson 04's demo driven from Python: the verdict follows the sliders as the maths says."""

import numpy as np
import pytest

from lessonlib import lmi, theorem1
from lessonlib.teach import widgets


@pytest.fixture(scope="module")
def demo():
    return widgets.theorem1_demo(n_rays=4)


def reset(demo, **values):
    base = {"example": "repaired gain", "variant": "paper", "structure": "kron",
            "taubar1": 0.1, "taubar2": 0.1, "taubar3": 0.1, "mu1": 0.7, "mu2": 0.8, "mu3": 0.9,
            "slice": (0, 1)}
    demo.set(**(base | values))
    return demo


def test_a_certified_verdict_comes_with_a_negative_definite_M(demo):
    reset(demo)
    assert demo.verdict.level == "ok" and "certified" in demo.verdict.text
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
    assert "verified with numpy" in demo.verdict.text and "P" in demo.details.value


def test_without_a_certificate_the_picture_is_the_block_structure(demo):
    reset(demo, taubar1=3.0, taubar2=3.0, taubar3=3.0)
    assert demo.verdict.level == "fail" and "not certified" in demo.verdict.text
    M = demo.artists["blocks"].data()["M"]
    d = demo.system().n * (demo.system().N - 1)
    # P = Q = R = S = I: the z(t - taubar_1) diagonal block of Pi is -R_1 = -I (paper variant)
    np.testing.assert_array_equal(M[2 * d:3 * d, 2 * d:3 * d], -np.eye(d))
    assert demo.artists["region"].data()["certified"] is False


def test_a_certified_point_stays_certified_when_every_bound_shrinks(demo):
    # Gamma(alpha taubar) = alpha^2 Gamma(taubar) and xi' Gamma xi >= 0: a certificate at
    # taubar also works at alpha taubar, alpha < 1 (so the certified set is star-shaped)
    reset(demo, taubar1=0.22, taubar2=0.15, taubar3=0.05)
    assert demo.verdict.level == "ok"
    for alpha in (0.75, 0.5, 0.1, 0.0):
        demo.set(taubar1=0.22 * alpha, taubar2=0.15 * alpha, taubar3=0.05 * alpha)
        assert demo.verdict.level == "ok", alpha


def test_a_larger_rate_bound_mu_can_only_lose_certification(demo):
    # mu_k enters Pi_{2k,2k} as + mu_k Q_k with Q_k > 0: raising mu never helps
    system = demo.system()
    fast, slow = lmi.max_delay(system, 0.0, tol=1e-3), lmi.max_delay(system, 0.99, tol=1e-3)
    assert slow < fast
    mid = (fast + slow) / 2
    reset(demo, taubar1=mid, taubar2=mid, taubar3=mid, mu1=0.0, mu2=0.0, mu3=0.0)
    assert demo.verdict.level == "ok"
    demo.set(mu1=0.99, mu2=0.99, mu3=0.99)
    assert demo.verdict.level == "fail"


def test_the_printed_example_is_never_certified_and_the_verdict_says_why(demo):
    for variant in ("paper", "sound"):
        for tb in (0.0, 0.01, 0.1):
            reset(demo, example="paper (as printed)", variant=variant, taubar1=tb, taubar2=tb,
                  taubar3=tb)
            assert demo.verdict.level == "fail"
            assert "no consensus even without delay" in demo.verdict.text


def test_the_alternative_reading_needs_full_matrices(demo):
    # no common Lyapunov P exists for its modes, and I kron P needs one (checks docstring)
    reset(demo, example="alternative reading", taubar1=0.01, taubar2=0.01, taubar3=0.01)
    assert demo.verdict.level == "fail" and "no common Lyapunov P" in demo.verdict.text
    demo.set(structure="full")
    assert demo.verdict.level == "ok"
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
                        ("variant", "sound")]:
        demo.controls[name].value = value
        assert demo.verdict.level in ("ok", "fail"), (name, value, demo.verdict)
        assert demo.last_error is None
    reset(demo, taubar1=0.0, taubar2=0.0, taubar3=0.0, mu1=widgets.MU_MAX)
    assert demo.verdict.level == "ok"  # taubar = 0: Pi < 0 only, which the repaired gain meets


def test_region_button_draws_the_slice_and_points_on_it_agree(demo):
    reset(demo, taubar3=0.0, slice=(0, 1))
    assert demo.artists["region"].data()["x"].size == 0  # nothing computed yet
    demo.compute_region()
    reg = demo.artists["region"].data()
    assert reg["x"].size == 4 and demo.verdict.level == "ok"
    radius = np.hypot(reg["x"], reg["y"])
    assert np.all(radius > 0)
    for i in (1, 2):  # interior rays: just inside is certified, just outside is not
        for factor, level in ((0.9, "ok"), (1.1, "fail")):
            demo.set(taubar1=factor * reg["x"][i], taubar2=factor * reg["y"][i])
            assert demo.verdict.level == level, (i, factor)
            assert demo.artists["region"].data()["certified"] is (level == "ok")
    cached = dict(demo._regions)
    demo.compute_region()
    assert demo._regions == cached  # the same slice is not computed twice
    demo.controls["mu1"].value = 0.5  # another mu: that region does not apply
    assert demo.artists["region"].data()["x"].size == 0


def test_errors_in_callbacks_are_shown_and_the_demo_recovers(demo, monkeypatch):
    reset(demo)

    def broken(*args, **kwargs):
        raise RuntimeError("solver exploded")

    monkeypatch.setattr(widgets.lessonlib_lmi, "compiled", broken)
    demo.controls["taubar1"].value = 0.12
    assert demo.verdict.level == "error" and "solver exploded" in demo.verdict.text
    monkeypatch.setattr(widgets.lessonlib_lmi, "region", lambda *a, **k: (_ for _ in ()).throw(
        ValueError("no region here")))
    demo.compute_region()
    assert demo.verdict.level == "warning" and "no region here" in demo.verdict.text
    monkeypatch.undo()
    demo.controls["taubar1"].value = 0.11
    assert demo.verdict.level == "ok"


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="unknown example"):
        widgets.theorem1_demo(example="nope")
    with pytest.raises(ValueError, match="variant"):
        widgets.theorem1_demo(variant="printed")
    with pytest.raises(ValueError, match="one value per edge"):
        widgets.theorem1_demo(taubar=[0.1, 0.2])
    with pytest.raises(ValueError, match="rays"):
        widgets.theorem1_demo(n_rays=1)


def test_a_stopped_solver_is_shown_as_unknown_not_as_not_certified(monkeypatch):
    from lessonlib import lmi
    from lessonlib.teach import widgets

    real = lmi.Theorem1.check

    def stopped(self, taubar, mu):
        res = real(self, taubar, mu)
        return lmi.LMIResult(False, False, float("nan"), None, "unknown: the solver stopped "
                             "with status MaxTime (it hit its limit)", res.taubar, res.mu,
                             res.variant, res.structure, 0.0, 0.0, solver="MaxTime")

    monkeypatch.setattr(lmi.Theorem1, "check", stopped)
    demo = widgets.theorem1_demo()
    assert demo.verdict.level == "warning"
    assert "unknown (solver stopped: MaxTime)" in demo.verdict.text
    assert "not certified" not in demo.verdict.text
