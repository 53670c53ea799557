"""The lessons' demos driven in plain Python: verdicts from lessonlib, pictures, extremes."""

import io

import numpy as np
import pytest
from PIL import Image

import lessonlib as ll
from lessonlib.teach import demos


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


@pytest.fixture(scope="module")
def theorem1():
    return demos.theorem1_demo()


# ------------------------------------------------------------------ graph_demo (lesson 01)
def test_cutting_the_directed_ring_leaves_a_tree_rooted_at_agent_1():
    d = demos.graph_demo("directed ring", N=4)
    assert d.verdict.status == "strongly connected" and d.controls["edge"].value is True
    d.set(listener=1, source=4)
    assert d.controls["edge"].value is True  # the box shows that 1 listens to 4
    before, alt = d.png, d.alt_text
    d.set(edge=False)
    assert ll.graphs.roots(d.adjacency) == [0]
    assert not ll.graphs.is_strongly_connected(d.adjacency)
    assert d.verdict.status == "directed spanning tree" and d.verdict.evidence["roots"] == [1]
    assert d.png != before and "edge 1: 4 → 1" in alt and "4 → 1" not in d.alt_text
    assert "L_1: edge (2, 1)" in d.details.value


def test_graph_demo_family_and_N_rebuild_and_an_edge_can_be_added():
    d = demos.graph_demo()
    assert d.controls["N"].disabled and d.verdict.status == "directed spanning tree"
    d.set(family="undirected path", N=5)
    assert d.adjacency.shape == (5, 5) and list(d.controls["listener"].options) == [1, 2, 3, 4, 5]
    assert d.verdict.status == "strongly connected"
    d.set(family="directed path", N=4, listener=1, source=4, edge=True)
    assert d.adjacency[0, 3] == 1 and d.verdict.status == "strongly connected"


def test_graph_demo_a_self_loop_is_a_message_and_the_next_move_works():
    d = demos.graph_demo()
    d.set(listener=2, source=2)
    assert d.controls["edge"].disabled
    d.controls["edge"].value = True
    assert d.status_text.startswith("⚠ warning: agent 2 cannot listen to itself")
    assert d.controls["edge"].value is False
    d.set(source=1, edge=False)
    assert d.verdict.status == "no directed spanning tree" and d.verdict.holds is False


@pytest.mark.parametrize("family", list(demos._FAMILIES))
def test_graph_demo_extreme_N_of_every_family(family):
    d = demos.graph_demo(family)
    for N in (demos._MAX_AGENTS, 2):
        d.set(N=N)
        assert d.verdict.holds is not None, d.status_text
        assert d.alt_text.startswith(f"Left: directed graph of {len(d.adjacency)} agents")


# ------------------------------------------------------------------ modes_demo (lesson 02)
def test_modes_printed_gain_fails_repaired_gain_works():
    d = demos.modes_demo()
    assert d.verdict.holds is False and not ll.lemma1.modes(ll.examples.paper()).hurwitz
    d.set(example="repaired gain")
    assert d.verdict.holds is True
    K = ll.examples.repaired().system.K.ravel()
    assert d.values()["K11"] == pytest.approx(K[0]) and d.values()["K12"] == pytest.approx(K[1])
    modes = ll.lemma1.modes(ll.examples.repaired().system)
    assert d.verdict.evidence["abscissae"] == pytest.approx(modes.abscissae.tolist())


def test_modes_demo_gain_sliders_at_their_extremes():
    d = demos.modes_demo("repaired gain")
    for name in ("K11", "K12"):
        for end in (d.controls[name].min, d.controls[name].max):
            d.set(**{name: end})
            assert d.verdict.holds in (True, False), d.status_text
    d.set(graph="random digraph", K11=-6.0, K12=6.0)
    assert "zero-delay modes" in d.alt_text


# ---------------------------------------------------------- inequality_demo (lesson 03)
def test_on_an_affine_z_lemma_2_is_an_equality_and_lemma_3_only_at_the_ends():
    d = demos.inequality_demo(family="affine", h1=0.0, h2=1.0, tau=0.0)
    b = d.bars
    assert np.isclose(b["integral side"], b["Lemma 2"], rtol=1e-9)
    assert np.isclose(b["integral side"], b["Lemma 3"], rtol=1e-9)
    d.set(tau=0.5)
    b = d.bars
    assert np.isclose(b["integral side"], b["Lemma 2"]) and b["Lemma 3"] > b["Lemma 2"] + 1e-6
    assert b["Lemma 3 printed (+Y)"] >= b["Lemma 3"] and d.verdict.holds


def test_inequality_demo_bad_interval_is_a_message_and_extremes_work():
    d = demos.inequality_demo()
    d.set(h1=2.0)
    assert d.status_text.startswith("⚠ warning: Lemma 3 needs h1 < h2")
    d.set(h1=0.0, h2=3.0, tau=3.0)
    assert d.verdict.holds
    for family in ll.inequalities._FAMILIES:
        d.set(family=family, seed=20)
        assert d.verdict.holds, d.status_text
    assert d.alt_text.startswith("Left: the two components of constant (seed 20)")


# ------------------------------------------------------------ theorem1_demo (lesson 04)
def test_theorem1_demo_opens_on_the_sound_form_and_labels_the_printed_one(theorem1):
    d = theorem1
    assert d.values()["variant"] == "sound" and d.verdict.proven
    assert d.status_text.startswith("✔ certified")
    d.set(variant="paper")
    assert d.status_text.startswith("✔? certified by the LMI as printed (unproven)")
    d.set(variant="sound")


def test_theorem1_verdict_is_lmi_check_and_flips_at_the_uniform_bound(theorem1):
    ex = ll.examples.repaired()
    a = float(ll.lmi.max_delay(ex, ex.mu))
    for bound, holds in ((a - 0.005, True), (a + 0.005, False)):
        theorem1.set(taubar1=bound, taubar2=bound, taubar3=bound)
        expected = ll.lmi.check(ex, bound, ex.mu).verdict
        assert theorem1.verdict.holds is holds and theorem1.verdict.status == expected.status
    theorem1.set(taubar1=0.1, taubar2=0.1, taubar3=0.1)


def test_theorem1_demo_extremes_give_a_verdict_and_the_next_move_works(theorem1):
    d = theorem1
    d.set(taubar1=1.0, taubar2=1.0, taubar3=1.0, mu1=0.99, mu2=0.99, mu3=0.99)
    assert d.verdict.holds in (False, None) and "not certified" in d.alt_text
    d.set(taubar1=0.0, taubar2=0.0, taubar3=0.0, mu1=0.0, mu2=0.0, mu3=0.0)
    assert d.verdict.holds
    d.set(example="paper (as printed)", structure="full")
    assert d.verdict.holds is False and "no certificate" in d.alt_text
    d.set(example="repaired gain", structure="kron", taubar1=0.1, taubar2=0.1, taubar3=0.1,
          mu1=0.7, mu2=0.8, mu3=0.9)
    assert d.verdict.holds


def test_theorem1_certified_region_is_drawn_from_lmi_region(theorem1):
    d = theorem1
    d.compute_region()
    region = d.state["region"]
    ex = ll.examples.repaired()
    again = ll.lmi.region(ex, ex.mu, 0, 1, n_rays=d.n_rays, tol=5e-3, others=[0.1] * 3,
                          alpha_max=2.0)
    assert np.allclose(np.array(region.radii, float), np.array(again.radii, float), atol=6e-3)
    assert "the certified region of sound/kron reaches" in d.alt_text
    assert d.state["region"] is region


# --------------------------------------------------------------------- every demo
@pytest.mark.parametrize("factory, control, value", [
    (demos.graph_demo, "edge", True), (demos.modes_demo, "K11", -1.95),
    (demos.inequality_demo, "tau", 0.55), (demos.theorem1_demo, "mu1", 0.72),
    (demos.theorem1_demo, "slice", (0, 2)), (demos.inequality_demo, "family", "polynomial")])
def test_a_quick_redraw_matches_a_full_draw(factory, control, value):
    d = factory()
    d.set(listener=2, source=3) if control == "edge" else None
    d.set(**{control: value})
    quick = pixels(d.png)
    d._background = None
    d.refresh()
    assert d.timings["full draw"]
    differ = np.abs(quick - pixels(d.png)).max(axis=2) > 0
    assert not differ.any(), f"{int(differ.sum())} pixels differ from a full draw"


def test_an_exception_in_a_demo_callback_is_shown_and_the_demo_stays_usable(monkeypatch):
    d = demos.modes_demo()
    monkeypatch.setattr(ll.lemma1, "modes", lambda system: 1 / 0)
    d.set(K11=-1.0)
    assert d.status_text.startswith("⚠ warning: division by zero")
    monkeypatch.setattr(ll.lemma1, "modes", lambda system: None)
    d.set(K11=-1.5)
    assert d.status_text.startswith("⛔ internal error: AttributeError")
    monkeypatch.undo()
    d.set(K11=-2.0)
    assert d.verdict.holds is False and d.last_error is None


@pytest.mark.parametrize("example", list(demos._EXAMPLES))
def test_theorem1_demo_every_example_form_and_slice_answers(theorem1, example):
    for variant in ("sound", "paper"):
        for structure in ("kron", "full"):
            for cut in ((0, 1), (0, 2), (1, 2)):
                theorem1.set(example=example, variant=variant, structure=structure, slice=cut)
                assert theorem1.verdict.kind in ("yes", "unproven", "no", "undecided")
                if theorem1.verdict.holds:  # a yes of the LMI as printed is never a plain tick
                    assert theorem1.verdict.proven == (variant == "sound")
                assert theorem1.state["result"].form == f"{variant}/{structure}"
    theorem1.set(example="repaired gain", variant="sound", structure="kron", slice=(0, 1))
