"""The lesson demos driven from Python.

Moving a control changes the verdict and the picture as the maths says.
"""

import numpy as np
import pytest

from lessonlib import inequalities, lemma1
from lessonlib.examples import A_PAPER, B_PAPER
from lessonlib.teach import widgets

SQRT5 = np.sqrt(5.0)


def sorted_c(z):
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((np.round(z.imag, 9), np.round(z.real, 9)))]


def node_labels(ax):
    return sorted(t.get_text() for t in ax.texts if t.get_text().isdigit())


# ------------------------------------------------------------------- graph demo
@pytest.fixture(scope="module")
def graph():
    return widgets.graph_demo()


def test_graph_demo_starts_on_the_paper_graph(graph):
    graph.set(family=widgets.PAPER_GRAPH)
    assert graph.verdict and "root(s) [1]" in graph.status_text
    assert "Assumption 1 as printed fails" in graph.status_text
    spec = graph.artists["spectrum"].data()["eig(L)"]
    np.testing.assert_allclose(sorted_c(spec), [0, (3 - SQRT5) / 2, (3 + SQRT5) / 2], atol=1e-12)
    assert node_labels(graph.artists["graph_axes"]) == ["1", "2", "3"]
    assert "k=3: (3, 2)" in graph.details.value and "equals L: yes" in graph.details.value


def test_adding_and_removing_edges(graph):
    graph.set(family=widgets.PAPER_GRAPH)
    # agent 1 listens to agent 3: every agent now reaches every other
    graph.set(listener=0, source=2)
    assert graph.controls["edge"].value is False
    graph.controls["edge"].value = True
    assert graph.verdict and graph.verdict.status == "strongly connected"
    L = np.array([[1, 0, -1], [-1, 2, -1], [0, -1, 1]], float)
    np.testing.assert_allclose(sorted_c(graph.artists["spectrum"].data()["eig(L)"]),
                               sorted_c(np.linalg.eigvals(L)), atol=1e-12)
    # take (1, 3) away again, then (2, 1): agent 1 is cut off and nobody reaches everybody
    graph.controls["edge"].value = False
    graph.set(listener=1, source=0)
    assert graph.controls["edge"].value is True
    graph.controls["edge"].value = False
    assert graph.verdict.holds is False and "no directed spanning tree" in graph.status_text
    spec = graph.artists["spectrum"].data()["eig(L)"]
    assert np.sum(np.abs(spec) < 1e-12) == 2  # a repeated zero eigenvalue
    # a new family forgets the edits
    graph.set(family="directed path", N=4)
    np.testing.assert_array_equal(graph.adjacency, np.diag(np.ones(3), -1))


@pytest.mark.parametrize("N", [3, 5, 8])
def test_ring_spectra_in_closed_form(graph, N):
    graph.set(family="directed ring", N=N)
    k = np.arange(N)
    np.testing.assert_allclose(sorted_c(graph.artists["spectrum"].data()["eig(L)"]),
                               sorted_c(1 - np.exp(2j * np.pi * k / N)), atol=1e-10)
    graph.set(family="undirected ring")
    np.testing.assert_allclose(np.sort(graph.artists["spectrum"].data()["eig(L)"].real),
                               np.sort(2 - 2 * np.cos(2 * np.pi * k / N)), atol=1e-10)
    assert node_labels(graph.artists["graph_axes"]) == sorted(str(i + 1) for i in range(N))


def test_extreme_graph_choices_show_a_message_and_recover(graph):
    graph.set(family="directed ring", N=4)
    graph.controls["N"].value = 1
    assert graph.outcome == "warning" and "ring needs" in graph.status_text
    assert node_labels(graph.artists["graph_axes"]) == ["1", "2", "3", "4"]  # last valid
    graph.controls["N"].value = 6
    assert graph.verdict and graph.adjacency.shape == (6, 6)
    graph.set(family="complete", N=widgets.MAX_AGENTS)
    assert graph.verdict and graph.adjacency.sum() == 12 * 11
    graph.set(family="star", N=1)
    assert graph.verdict.status == "one agent" and "nothing to agree on" in graph.status_text
    # a self-loop cannot be asked for from the browser (the box is disabled); from code it warns
    graph.set(family="star", N=4)
    graph.set(listener=2, source=2)
    assert graph.controls["edge"].disabled
    graph.controls["edge"].value = True
    assert graph.outcome == "warning" and "itself" in graph.status_text
    assert graph.controls["edge"].value is False
    graph.set(listener=0, source=1)
    graph.controls["edge"].value = True  # agent 1 listens to 2 in the star
    assert graph.verdict and "root(s) [1, 2]" in graph.status_text


# ------------------------------------------------------------------- modes demo
@pytest.fixture(scope="module")
def modes():
    return widgets.modes_demo()


def plotted_modes(demo):
    data = demo.artists["modes"].data()
    return {k: v for k, v in data.items() if k.startswith("λ")}, data["eig(I⊗A − L̄⊗BK)"]


def test_modes_of_the_three_examples(modes):
    modes.set(example="paper (as printed)", graph=widgets.PAPER_GRAPH)
    assert modes.verdict.holds is False and "no consensus even without delay" in modes.status_text
    per_mode, whole = plotted_modes(modes)
    lams = [(3 - SQRT5) / 2, (3 + SQRT5) / 2]
    K = np.array([[-2.0, -0.5]])
    for (label, ev), lam in zip(sorted(per_mode.items()), lams, strict=True):
        expected = np.linalg.eigvals(A_PAPER - lam * B_PAPER @ K)
        np.testing.assert_allclose(sorted_c(ev), sorted_c(expected), atol=1e-12)
        assert f"{lam:.3g}" in label
    np.testing.assert_allclose(sorted_c(whole), sorted_c(np.concatenate(list(per_mode.values()))),
                               atol=1e-9)
    assert "<table>" in modes.details.value
    modes.controls["example"].value = "alternative reading"
    assert modes.verdict and "no common Lyapunov P" in modes.status_text
    assert [modes.controls[g].value for g in ("K11", "K12")] == [2.0, 0.5]  # -K, printed sign
    modes.controls["example"].value = "repaired gain"
    assert modes.verdict and "a common Lyapunov P exists" in modes.status_text


def test_the_gain_sliders_flip_the_verdict_at_the_closed_form_boundary(modes):
    # B = [1, 0]^T: A - lambda B K has trace -1 - lambda k1 and det -lambda (k1 + k2), so
    # consensus without delay iff k1 > -1/lambda_max = -2/(3 + sqrt 5) and k1 + k2 < 0
    modes.set(example="repaired gain", graph=widgets.PAPER_GRAPH)
    edge = -2 / (3 + SQRT5)
    for k1, k2, ok in [(edge + 0.02, -1.0, True), (edge - 0.02, -1.0, False),
                       (1.0, -1.05, True), (1.0, -0.95, False), (0.0, -0.5, True)]:
        modes.set(K11=round(k1, 2), K12=round(k2, 2))
        assert bool(modes.verdict) == ok, (k1, k2, modes.status_text)
        per_mode, _ = plotted_modes(modes)
        absc = max(ev.real.max() for ev in per_mode.values())
        assert (absc < 0) == ok


def test_modes_on_other_graphs(modes):
    modes.set(example="repaired gain", graph="undirected ring", N=5)
    lam = 2 - 2 * np.cos(2 * np.pi * np.arange(1, 5) / 5)
    per_mode, _ = plotted_modes(modes)
    assert len(per_mode) == 4
    K = np.array([[modes.controls["K11"].value, modes.controls["K12"].value]])
    expected = np.concatenate([np.linalg.eigvals(A_PAPER - lm * B_PAPER @ K) for lm in lam])
    got = np.concatenate(list(per_mode.values()))
    np.testing.assert_allclose(sorted_c(got), sorted_c(expected), atol=1e-9)
    assert not modes.controls["N"].disabled
    modes.set(graph=widgets.PAPER_GRAPH)
    assert modes.controls["N"].disabled and len(plotted_modes(modes)[0]) == 2


def test_an_error_inside_the_modes_callback_is_shown_and_recovered(modes, monkeypatch):
    modes.set(example="repaired gain", graph=widgets.PAPER_GRAPH)

    def broken(system):
        raise RuntimeError("simulated failure")

    modes.set(K11=1.0, K12=-2.0)
    assert modes.verdict
    monkeypatch.setattr(lemma1, "mode_decomposition", broken)
    modes.controls["K11"].value = 1.5
    assert modes.outcome == "error" and "simulated failure" in modes.status_text
    monkeypatch.undo()
    modes.controls["K11"].value = 1.2  # k1 + k2 < 0 and k1 > -0.382: consensus
    assert modes.verdict and modes.last_error is None


# ------------------------------------------------------------------ inequality demo
@pytest.fixture(scope="module")
def ineq():
    return widgets.inequality_demo()


def test_inequality_demo_bars_are_the_computed_sides(ineq):
    ineq.set(family="trigonometric", seed=3, h1=0.2, h2=1.4, tau=0.9)
    f = inequalities.random_function("trigonometric", 2, 3)
    Y = inequalities.random_spd(2, 3)
    l3 = inequalities.split_bound(f, 0.2, 1.4, 0.9, Y)
    l2 = inequalities.jensen(f, 1.2, Y, t=-0.2)
    pr = inequalities.split_bound(f, 0.2, 1.4, 0.9, Y, printed=True)
    bars = list(ineq.artists["bars"].data().values())
    assert bars == pytest.approx([l3.lhs, l2.rhs, l3.rhs, pr.rhs])
    assert ineq.verdict
    curve = ineq.artists["curve"].data()
    assert curve["t−τ"] == pytest.approx(-0.9) and curve["t−h2"] == pytest.approx(-1.4)
    np.testing.assert_allclose(curve["z_1"], f(curve["s"])[:, 0])


def test_moving_tau_to_an_end_makes_the_affine_case_an_equality(ineq):
    ineq.set(family="affine", seed=1, h1=0.0, h2=1.0, tau=0.5)
    assert "equality" in ineq.status_text and "Lemma 2" in ineq.status_text
    assert "Lemma 3 (split bound)" not in ineq.status_text.split("equality")[1]
    gap_mid = ineq.state["lemma3"].gap
    v = inequalities.random_function("affine", 2, 1).derivative(0.0)
    Y = inequalities.random_spd(2, 1)
    assert gap_mid == pytest.approx(2 * 0.5 * 0.5 * v @ Y @ v)
    ineq.controls["tau"].value = 0.0
    assert "Lemma 3 (split bound)" in ineq.status_text  # tight at tau = h1


def test_tau_stays_inside_h1_h2_and_an_empty_interval_warns(ineq):
    ineq.set(family="polynomial", seed=0, h1=0.0, h2=1.0, tau=0.3)
    ineq.controls["h1"].value = 0.6
    assert ineq.controls["tau"].min == pytest.approx(0.6) and ineq.controls["tau"].value >= 0.6
    assert ineq.verdict
    ineq.controls["h1"].value = 1.5
    assert ineq.outcome == "warning" and "h1 < h2" in ineq.status_text
    ineq.controls["h2"].value = 2.5
    assert ineq.verdict
    assert 1.5 <= ineq.controls["tau"].value <= 2.5


def test_every_demo_has_a_static_snapshot():
    for demo in (widgets.graph_demo(), widgets.modes_demo("repaired gain"),
                 widgets.inequality_demo()):
        html = demo.snapshot_html()
        assert "data:image/png;base64," in html and demo.verdict.status in html
        assert demo.image.width and demo.image.height


def test_factories_reject_unknown_names():
    with pytest.raises(ValueError, match="unknown graph"):
        widgets.graph_demo("petersen")
    with pytest.raises(ValueError, match="unknown example"):
        widgets.modes_demo("mine")
    with pytest.raises(ValueError, match="unknown family"):
        widgets.inequality_demo("wavelet")


# ------------------------------------------------------------- pictures and extremes
def test_small_moves_redraw_only_the_moving_artists_and_stay_exact(same_as_full_draw):
    modes = widgets.modes_demo("repaired gain")
    modes.set(K11=1.0, K12=-2.0)
    ineq = widgets.inequality_demo()
    for demo, control, values in [(modes, "K11", [1.05, 1.1, 1.05, 1.1]),
                                  (ineq, "tau", [0.45, 0.5, 0.55])]:
        demo.controls[control].value = 1.1 if control == "K11" else values[0]
        full = demo.picture.full_draws
        for v in values[1:]:
            demo.controls[control].value = v
            same_as_full_draw(demo)
        assert demo.picture.full_draws == full, (control, "a small move relaid the axes")
        assert demo.picture.quick_draws >= len(values) - 1


def test_graph_demo_pictures_are_exact_after_edits(graph, same_as_full_draw):
    graph.set(family=widgets.PAPER_GRAPH)
    graph.set(listener=0, source=2)
    graph.controls["edge"].value = True
    same_as_full_draw(graph)
    graph.controls["edge"].value = False
    same_as_full_draw(graph)


@pytest.mark.parametrize("values", [
    {"K11": -15.0, "K12": 15.0}, {"K11": 15.0, "K12": -15.0}, {"K11": 0.0, "K12": 0.0},
    {"graph": "complete", "N": widgets.MAX_AGENTS, "K11": 15.0},
    {"graph": "directed path", "N": 2},
])
def test_modes_demo_never_dies_on_extreme_gains(values):
    modes = widgets.modes_demo("repaired gain")
    modes.set(**values)
    assert modes.outcome in ("yes", "no"), modes.status_text
    assert modes.last_error is None


@pytest.mark.parametrize("values", [
    {"h1": 0.0, "h2": 3.0, "tau": 3.0}, {"h1": 2.0, "h2": 2.05, "tau": 2.0},
    {"h1": 0.0, "h2": 0.05, "tau": 0.05, "seed": 99},
    {"family": "constant", "h1": 0.0, "h2": 3.0, "tau": 1.5},
])
def test_inequality_demo_never_dies_on_extreme_intervals(values):
    ineq = widgets.inequality_demo()
    ineq.set(**values)
    assert ineq.outcome == "yes", ineq.status_text
