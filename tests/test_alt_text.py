"""Accessibility of the figures and demos: alt text from the data, labels, marks, contrast.

Every figure says what it shows (``DescribedFigure.alt_text``; a demo's ``alt_text`` after
every move, also in its static snapshot), every control has a description a screen reader
announces, a verdict carries a mark and words, and our colours meet WCAG AA contrast. The
numbers in each alt text are checked against values computed here independently (a
reachability search for the roots, the closed-form spectrum of a directed ring, the
trajectory's own samples). The browser side (the ARIA names that ScreenReaderLabels sets in
a page) is checked with axe-core in tests/test_site.py.
"""

from __future__ import annotations

import base64
import html
import re
from types import SimpleNamespace

import numpy as np
import pytest

import lessonlib as ll
from lessonlib._format import cnums
from lessonlib.teach import plotting
from lessonlib.teach.demo import PROBLEMS, ScreenReaderLabels, problem, status_html
from lessonlib.verdict import STYLES, Verdict

DEMOS = {"graph": ll.teach.widgets.graph_demo, "modes": ll.teach.widgets.modes_demo,
         "inequality": ll.teach.widgets.inequality_demo, "theorem1": ll.teach.widgets.theorem1_demo,
         "example": ll.teach.widgets.example_demo}


def _contrast(colour: str, background: str = "#ffffff") -> float:
    """WCAG 2 contrast ratio of two #rrggbb colours."""
    def luminance(c: str) -> float:
        rgb = [int(c[i:i + 2], 16) / 255 for i in (1, 3, 5)]
        lin = [v / 12.92 if v <= 0.03928 else ((v + 0.055) / 1.055) ** 2.4 for v in rgb]
        return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]

    hi, lo = sorted([luminance(colour), luminance(background)], reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def _roots(adj: np.ndarray) -> list[int]:
    """Agents from which every agent can be reached along edges j -> i (a_ij > 0): by search."""
    N = adj.shape[0]
    out = []
    for start in range(N):
        seen, todo = {start}, [start]
        while todo:
            j = todo.pop()
            for i in range(N):
                if adj[i, j] > 0 and i not in seen:
                    seen.add(i)
                    todo.append(i)
        if len(seen) == N:
            out.append(start)
    return out


@pytest.mark.parametrize("adjacency", [
    ll.graphs.paper_graph(),
    ll.graphs.FAMILIES["directed ring"](5),
    ll.graphs.FAMILIES["directed path"](4),
    np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 2], [0, 0, 1, 0]], dtype=float),
], ids=["paper", "ring5", "path4", "two-pairs"])
def test_graph_alt_text_lists_every_arrow_and_the_roots(adjacency):
    text = plotting.describe_graph(adjacency)
    N = adjacency.shape[0]
    nonzero = [(i, j) for i in range(N) for j in range(N) if adjacency[i, j] != 0]
    assert text.startswith(f"directed graph of {N} agents and {len(nonzero)} edges")
    arrows = re.findall(r"edge (\d+): (\d+) → (\d+)", text)
    assert [int(k) for k, _, _ in arrows] == list(range(1, len(nonzero) + 1))
    assert {(int(i) - 1, int(j) - 1) for _, j, i in arrows} == set(nonzero)  # j -> i drawn
    assert ("weight 2" in text) == bool((adjacency == 2).any())
    roots = _roots(adjacency)
    if roots:
        assert text.endswith("roots (darker): " + ", ".join(str(r + 1) for r in roots))
    else:
        assert "no root" in text


def test_a_described_figure_shows_its_alt_text_in_html_and_its_png():
    fig = plotting.new_figure(2.0, 1.5)
    fig.subplots().plot([0, 1], [1, 0])
    fig.alt_text = 'a line from (0, 1) to (1, 0) & a "quote"'
    bundle = fig._repr_mimebundle_()
    assert set(bundle) == {"text/html", "image/png", "text/plain"}
    alt = re.search(r"alt='([^']*)'", bundle["text/html"]).group(1)
    assert html.unescape(alt) == fig.alt_text
    src = re.search(r"src='data:image/png;base64,([^']+)'", bundle["text/html"]).group(1)
    assert src == bundle["image/png"]
    assert base64.b64decode(src)[:8] == b"\x89PNG\r\n\x1a\n"


def test_draw_graph_on_its_own_figure_describes_it():
    import matplotlib.pyplot as plt

    ax = plotting.draw_graph(ll.graphs.paper_graph())
    try:
        assert isinstance(ax.figure, plotting.DescribedFigure)
        assert ax.figure.alt_text == plotting.describe_graph(ll.graphs.paper_graph())
    finally:
        plt.close(ax.figure)


def _spread(x: np.ndarray, row: int) -> float:
    """Largest difference between two agents in one state component at sample ``row``."""
    return max(float(np.max(x[row, :, c]) - np.min(x[row, :, c])) for c in range(x.shape[2]))


def test_figure1_alt_text_is_made_from_the_trajectory():
    ex = ll.examples.repaired()
    x0 = np.array(ll.examples.X0)
    traj = ll.simulation.simulate(ex.system, [ll.delays.Constant(t) for t in ex.sim_delays],
                                  x0, 10.0)
    fig = plotting.figure1(traj, "my title")
    text = fig.alt_text
    assert text.startswith("my title: trajectories of 3 agents for t from 0 to 10")
    assert "(2 states)" in text and "3 delays τ_k(t), constant at 0.25, 0.16, 0.16" in text
    assert f"goes from {_spread(traj.x, 0):.3g} at the start to {_spread(traj.x, -1):.3g}" \
        in text
    assert text.endswith(f"the simulation's verdict is {traj.verdict().status}")


def test_regions_alt_text_reads_the_radii_on_the_axes():
    regions = SimpleNamespace(k1=1, k2=2, angles=np.linspace(0, np.pi / 2, 5),
                              exact=np.array([0.9, 1, 1, 1, np.inf]),
                              certified={("paper", "kron"): np.array([0.3, 0, 0, 0, 0.25]),
                                         ("sound", "full"): np.array([0.2, 0, 0, 0, 0.125])})
    text = plotting.describe_regions(regions)
    assert "delay bounds τ̄2 and τ̄3" in text
    assert "reaches 0.9 on the τ̄2 axis and beyond the search on the τ̄3 axis" in text
    assert "paper/kron (dashed line): 0.3 and 0.25" in text
    assert "sound/full (solid line): 0.2 and 0.125" in text
    with pytest.raises(ValueError, match="rays along both axes"):
        plotting.describe_regions(SimpleNamespace(**{**vars(regions),
                                                     "angles": np.linspace(0.1, 1.2, 5)}))


def test_graph_demo_alt_text_follows_the_controls():
    demo = ll.teach.widgets.graph_demo()
    demo.set(family="directed ring", N=4)
    text = demo.alt_text
    assert text.startswith("Left: directed graph of 4 agents and 4 edges")
    # a directed ring's Laplacian has the eigenvalues 1 - exp(2 pi i k / N): 0, 1 ± 1j, 2
    expected = 1 - np.exp(2j * np.pi * np.arange(4) / 4)
    assert f"eig(L): {cnums(expected, 3)}" in text
    assert cnums(expected, 3) == "2, 1 ± 1j, 0"
    assert demo.screen_reader.image_alt == text


def test_example_demo_alt_text_says_what_the_trajectories_do():
    demo = ll.teach.widgets.example_demo(t_end=10.0)
    plot = demo.artists["states"].data()
    start = demo.alt_text
    assert f"goes from {_spread(plot['x'], 0):.3g}" in start
    assert start.endswith(f"the simulation's verdict is {demo.state['verdict'].status}.")
    demo.set(tau2=0.7, tau3=0.7)  # far past the exact limit: the agents fly apart
    plot = demo.artists["states"].data()
    assert demo.state["verdict"].status == "diverging"
    assert demo.alt_text != start and "verdict is diverging" in demo.alt_text
    assert f"to {_spread(plot['x'], -1):.3g} at the end" in demo.alt_text
    assert demo.screen_reader.image_alt == demo.alt_text


def test_theorem1_demo_alt_text_has_both_panels_and_the_point():
    demo = ll.teach.widgets.theorem1_demo(precompile=False)
    assert demo.alt_text.startswith("Left: M of eq. (8)")
    assert ("the sliders' point (0.1, 0.1) is certified only by the LMI as printed, whose "
            "proof has a gap (purple diamond)") in demo.alt_text
    demo.controls["variant"].value = "sound"
    assert "the sliders' point (0.1, 0.1) is certified (green dot)" in demo.alt_text
    demo.set(taubar1=0.7)
    assert demo.verdict.holds is False
    assert "the sliders' point (0.7, 0.1) is not certified (red cross)" in demo.alt_text
    assert demo.artists["region"].point.get_marker() == "X"  # a shape, not colour alone


@pytest.mark.parametrize("name", DEMOS)
def test_demo_snapshot_image_has_the_alt_text_and_controls_have_labels(name):
    demo = DEMOS[name]()
    assert demo.alt_text and demo.alt_text != demo.title
    snap = demo.snapshot_html()
    alt = re.search(r"<img [^>]*alt='([^']*)'", snap).group(1)
    assert html.unescape(alt) == demo.alt_text
    for control_name, control in demo.controls.items():
        assert control.description.strip(), f"{name}: control {control_name} has no label"
    # the invisible helper and the class names its script looks for
    assert demo.screen_reader in demo.widget.children
    assert "lessonlib-demo-widget" in demo.widget._dom_classes
    assert "lessonlib-status" in demo.status._dom_classes
    for needed in (".lessonlib-demo-widget", ".lessonlib-status", "image_alt",
                   "[role=\"slider\"]", ".widget-label", "img.widget-image"):
        assert needed in ScreenReaderLabels._esm
    assert demo.screen_reader.layout.display == "none"
    # our colours in the snapshot meet WCAG AA (4.5:1) on white
    for colour in re.findall(r"color:(#[0-9a-fA-F]{6})", snap):
        assert _contrast(colour) >= 4.5, f"{colour} on white: {_contrast(colour):.2f}"


_STATUS_LINES = {"yes": Verdict("certified", True), "unproven": Verdict("certified", True,
                                                                      proven=False),
                 "no": Verdict("certified", False), "undecided": Verdict("certified", None),
                 **{kind: problem(kind, "certified") for kind in PROBLEMS}}


@pytest.mark.parametrize("kind", _STATUS_LINES)
def test_a_status_line_never_relies_on_colour_alone(kind):
    colour, mark = {**STYLES, **{k: v[:2] for k, v in PROBLEMS.items()}}[kind]
    assert _contrast(colour) >= 4.5, f"{kind}: {colour} on white is {_contrast(colour):.2f}"
    text = html.unescape(re.sub(r"<[^>]+>", "", status_html(_STATUS_LINES[kind])))
    assert mark.strip() and text.startswith(mark) and text.endswith("certified")
    marks = [m for _, m in STYLES.values()] + [m for _, m, _ in PROBLEMS.values()]
    assert marks.count(mark) == 1  # each kind has a mark of its own
