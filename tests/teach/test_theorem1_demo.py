"""Lesson 04's demo as a student sees it: after every move, the verdict lmi.check gives.

Each test moves the demo's controls one at a time, as a student does in the page, and reads
what the page shows: the status line's words, mark and colour, the picture (its PNG bytes,
the sliders' point in the region plot, the matrix M) and its alt text. The expected answer
is computed apart from the demo, by :class:`lessonlib.lmi.Theorem1` on the examples built
afresh from :mod:`lessonlib.examples` (never the demo's own compiled LMIs), so a demo that
read a slider into the wrong edge, kept a stale form or example, or worded a verdict wrong
fails here.
"""

import html
import threading

import numpy as np
import pytest

from lessonlib import examples, lmi, theorem1
from lessonlib.exact import spectrum
from lessonlib.teach import plotting, widgets
from lessonlib.teach._engines import solver_status
from lessonlib.teach.demo import PROBLEMS
from lessonlib.verdict import STYLES

BUILD = {"paper (as printed)": examples.paper, "alternative reading": examples.paper_alternative,
         "repaired gain": examples.repaired}
PRINTED = "certified by the LMI as printed (proof has a gap)"
PROBLEM_COLOURS = {kind: style[0] for kind, style in PROBLEMS.items()}
_REFERENCE: dict[tuple, lmi.Theorem1] = {}
_SYSTEMS = {name: build().system for name, build in BUILD.items()}  # not the demo's objects


def reference(demo, **limits) -> lmi.LMIResult:
    """Theorem 1 at the demo's controls, checked apart from the demo (its own compiled LMI)."""
    v = demo.values()
    system = _SYSTEMS[v["example"]]
    key = (v["example"], v["variant"], v["structure"], tuple(sorted(limits.items())))
    if key not in _REFERENCE:
        _REFERENCE[key] = lmi.Theorem1(system, v["variant"], v["structure"], **limits)
    taubar = [v[f"taubar{k + 1}"] for k in range(system.r)]
    mu = [v[f"mu{k + 1}"] for k in range(system.r)]
    return _REFERENCE[key].check(taubar, mu)


def expected_words(res: lmi.LMIResult) -> tuple[str, str]:
    """The status words and the kind the page must show for the check ``res``."""
    if res.feasible:
        if res.variant == "paper":
            return PRINTED, "unproven"
        return "certified", "yes"
    if not res.decided:
        return f"unknown (solver stopped: {solver_status(res)})", "undecided"
    return "not certified", "no"


def assert_shows(demo, res: lmi.LMIResult) -> None:
    """Assert that the page shows the answer of ``res`` (words, mark, colour, picture)."""
    words, kind = expected_words(res)
    v = demo.verdict
    assert demo.last_error is None, demo.last_traceback
    assert (v.status, v.kind) == (words, kind), demo.status_text
    assert v.holds is (True if res.feasible else None if not res.decided else False)
    mark, colour = STYLES[kind][1], STYLES[kind][0]
    assert demo.status_text.startswith(f"{mark} {words}")
    assert html.escape(words) in demo.status.value and colour in demo.status.value
    form = f"Theorem 1 ({widgets._FORM_NAMES[res.variant]}, {res.structure})"
    assert form in demo.status_text
    assert "τ̄ = (" + ", ".join(f"{t:.3g}" for t in res.taubar) + ")" in demo.status_text
    shown = demo.state["result"]
    assert shown.taubar == res.taubar and shown.mu == res.mu
    if res.decided:
        assert shown.margin == pytest.approx(res.margin, rel=1e-4, abs=1e-7)
    # the picture: the sliders' point, drawn in the shape and colour of the verdict
    k1, k2 = demo.values()["slice"]
    region = demo.artists["region"]
    assert region.data()["point"] == pytest.approx((res.taubar[k1], res.taubar[k2]))
    assert region.data()["kind"] == kind
    assert region.point.get_marker() == plotting.RegionPlot.STYLE[kind][1]
    assert plotting.RegionPlot.STYLE[kind][2] in demo.alt_text
    # the matrix M: negative definite with the certificate; else the block structure of I's
    M = demo.artists["blocks"].data()["M"]
    system = _SYSTEMS[demo.values()["example"]]
    if res.feasible:
        if min(res.taubar) > 0:  # taubar_k = 0 zeroes Gamma's blocks: M is then singular
            assert np.linalg.eigvalsh(M).max() < 0
        assert "P" in demo.details.value
    else:
        unit = widgets._unit_certificate(system, res.structure)
        B = theorem1.blocks(system, unit, res.taubar, res.mu, res.variant)
        np.testing.assert_array_equal(M, B.M)


def drawn(demo) -> tuple:
    """What the picture shows, as data: M, the point and its kind, the axes' labels."""
    region = demo.artists["region"]
    return (demo.artists["blocks"].data()["M"].tobytes(), region.data()["point"],
            region.data()["kind"], region.ax.get_xlabel(), region.ax.get_ylabel())


@pytest.fixture(scope="module")
def demo():
    return widgets.theorem1_demo(n_rays=4, precompile=False)


def reset(demo, **values):
    base = {"example": "repaired gain", "variant": "paper", "structure": "kron",
            "taubar1": 0.1, "taubar2": 0.1, "taubar3": 0.1, "mu1": 0.7, "mu2": 0.8, "mu3": 0.9,
            "slice": (0, 1)}
    demo.set(**(base | values))
    return demo


# A student's session: one control at a time, across the certified boundary and back
# (Theorem 1's uniform limits for the repaired gain at mu = (0.7, 0.8, 0.9): 0.250 as
# printed, 0.180 repaired, with I kron X), per edge, every form, every example.
SESSION = [("taubar1", 0.3), ("taubar2", 0.3), ("taubar3", 0.25), ("taubar3", 0.05),
           ("taubar2", 0.05), ("variant", "sound"), ("taubar1", 0.15), ("taubar2", 0.15),
           ("taubar3", 0.15), ("slice", (1, 2)), ("mu2", 0.0), ("taubar2", 0.3),
           ("structure", "full"), ("variant", "paper"), ("taubar1", 0.0),
           ("example", "alternative reading"), ("structure", "kron"), ("taubar2", 0.02),
           ("example", "paper (as printed)"), ("example", "repaired gain")]


def test_every_move_shows_the_answer_of_lmi_check_and_a_new_picture(demo, same_as_full_draw):
    reset(demo)
    assert_shows(demo, reference(demo))
    seen = set()
    for name, value in SESSION:
        before, drew = bytes(demo.image.value), drawn(demo)
        demo.controls[name].value = value
        res = reference(demo)
        assert_shows(demo, res)
        seen.add(expected_words(res)[1])
        if drawn(demo) != drew:  # something else is drawn: the page gets another picture
            assert bytes(demo.image.value) != before, f"the picture did not change at {name}"
        same_as_full_draw(demo)  # and what a move redrew is what a full draw shows
    assert seen == {"yes", "unproven", "no"}  # the session crosses every boundary


def test_a_move_to_one_edge_changes_that_edge_only(demo):
    # the printed LMI is not symmetric in the edges: (0.3, 0.05, 0.05) and (0.05, 0.05, 0.3)
    # have different margins; a slider read into the wrong edge would show the other one
    answers = []
    for tb in [(0.3, 0.05, 0.05), (0.05, 0.3, 0.05), (0.05, 0.05, 0.3)]:
        reset(demo, taubar1=tb[0], taubar2=tb[1], taubar3=tb[2])
        res = reference(demo)
        assert_shows(demo, res)
        assert demo.state["taubar"].tolist() == list(tb)
        answers.append(res.margin)
    assert len({round(m, 6) for m in answers}) == 3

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
    # wherever the LMI as printed certifies (both structures, uniform and per-edge bounds),
    # every place that shows the answer says so with its own words, mark, colour and shape
    shown = 0
    for structure in ("kron", "full"):
        for tb in [(0.1, 0.1, 0.1), (0.2, 0.05, 0.0), (0.24, 0.24, 0.24)]:
            reset(demo, structure=structure, taubar1=tb[0], taubar2=tb[1], taubar3=tb[2])
            res = reference(demo)
            assert_shows(demo, res)  # a yes of lmi.check, as "certified by the LMI as printed"
            if not res.feasible:
                continue
            shown += 1
            v = demo.verdict
            assert v.holds is True and v.proven is False and demo.outcome == "unproven"
            assert demo.status_text.startswith(f"✔? {PRINTED}: ")
            assert "not a proof of consensus" in demo.status_text
            assert STYLES["unproven"][0] in demo.status.value
            assert STYLES["yes"][0] not in demo.status.value
            assert f"✔? {PRINTED}" in demo.details.value  # the table's answer row
            assert f"✔? {PRINTED}" in html.unescape(demo.snapshot_html())  # a static export
            assert demo.artists["region"].point.get_marker() == "D"  # a shape of its own
            assert "✔ certified" not in demo.status_text + repr(demo)
    assert shown >= 4
    demo.controls["variant"].value = "sound"  # the repaired LMI: a proven, plain tick
    assert_shows(demo, reference(demo))
    assert demo.outcome == "yes" and demo.status_text.startswith("✔ certified: ")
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


EXTREMES = [("mu1", widgets.MU_MAX), ("mu2", widgets.MU_MAX), ("taubar1", 0.0),
            ("taubar2", 0.0), ("taubar3", 0.0), ("mu3", 0.0), ("taubar1", widgets.TAUBAR_MAX),
            ("taubar2", widgets.TAUBAR_MAX), ("structure", "full"), ("variant", "sound"),
            ("taubar3", widgets.TAUBAR_MAX), ("mu3", widgets.MU_MAX),
            ("example", "paper (as printed)"), ("taubar1", 0.0), ("taubar2", 0.0),
            ("taubar3", 0.0), ("example", "alternative reading"), ("taubar1", 0.005),
            ("structure", "kron"), ("variant", "paper")]


def test_extreme_slider_values_give_the_answer_with_its_reason(demo, same_as_full_draw):
    # the ends of every slider: the answer of lmi.check, in words with the bounds and why
    reset(demo)
    for name, value in EXTREMES:
        demo.controls[name].value = value
        res = reference(demo)
        assert_shows(demo, res)
        words = expected_words(res)[0]
        sentence = demo.status_text.split(words, 1)[1]
        assert len(sentence) > 20, (name, value, demo.status_text)  # the bounds, and why
        if not res.feasible:
            assert demo._why_not(demo.state) in demo.status_text
    same_as_full_draw(demo)
    # taubar = 0: the LMI is Pi < 0, which the repaired gain meets even at mu = 0.99
    reset(demo, taubar1=0.0, taubar2=0.0, taubar3=0.0, mu1=widgets.MU_MAX)
    assert_shows(demo, reference(demo))
    assert demo.verdict.holds is True
    demo.controls["taubar1"].value = 7.0  # beyond the slider: ipywidgets clamps it
    assert demo.controls["taubar1"].value == widgets.TAUBAR_MAX
    assert_shows(demo, reference(demo))
    demo.controls["mu2"].set_state({"value": 1.5})  # the same from the page
    assert demo.controls["mu2"].value == widgets.MU_MAX
    assert_shows(demo, reference(demo))


def test_numerical_trouble_gives_a_warning_and_the_demo_stays_usable(demo, monkeypatch):
    reset(demo)
    picture, answer = bytes(demo.image.value), demo.verdict
    engine = demo._engines.get(demo.system(), "paper", "kron")

    def overflow(taubar, mu):
        raise FloatingPointError("overflow encountered in matmul")

    monkeypatch.setattr(engine, "check", overflow)
    demo.controls["taubar1"].value = 0.2
    assert demo.outcome == "warning" and demo.verdict.holds is None
    assert demo.status_text.startswith("⚠ warning: numerical trouble at these values "
                                       "(FloatingPointError: overflow encountered in matmul)")
    assert "the picture still shows the last valid choice" in demo.status_text
    assert PROBLEM_COLOURS["warning"] in demo.status.value
    assert bytes(demo.image.value) == picture and demo.state["result"].taubar[0] == 0.1
    assert answer.status not in demo.status_text
    monkeypatch.undo()
    demo.controls["taubar2"].value = 0.2  # the next move answers again, both bounds moved
    res = reference(demo)
    assert res.taubar[:2] == (0.2, 0.2)
    assert_shows(demo, res)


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


@pytest.mark.parametrize("limit, value, word", [("max_iter", 2, "MaxIterations"),
                                                ("time_limit", 1e-6, "MaxTime")])
def test_a_stopped_solver_is_shown_as_unknown_not_as_not_certified(demo, limit, value, word,
                                                                   same_as_full_draw):
    # Clarabel really stopped by its limit (not a mocked result): neither yes nor no
    reset(demo)
    engine = demo._engines.get(demo.system(), "paper", "kron")
    setattr(engine, limit, value)
    try:
        demo.controls["taubar1"].value = 0.12
        res = reference(demo, **{limit: value})
        assert not res.decided and solver_status(res) == word
        assert_shows(demo, res)
        assert demo.verdict.holds is None and demo.outcome == "undecided"
        assert demo.status_text.startswith(f"? unknown (solver stopped: {word})")
        assert "not certified" not in demo.status_text
        assert "nothing is decided either way" in demo.status_text
        assert demo.artists["region"].point.get_marker() == "s"
        same_as_full_draw(demo)
    finally:
        setattr(engine, limit, {"max_iter": 200, "time_limit": 60.0}[limit])
    demo.controls["taubar1"].value = 0.1
    assert_shows(demo, reference(demo))
    assert demo.outcome == "unproven"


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
