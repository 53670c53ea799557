"""Figures: images with alt text made from the data, readable text, the delays zoomed in."""

import base64
import html
import re
from types import SimpleNamespace

import matplotlib.text
import numpy as np
import pytest

import lessonlib as ll
from lessonlib.teach import demos, plotting
from lessonlib.teach.demo import _PROBLEMS
from lessonlib.verdict import _STYLES


def contrast(colour: str) -> float:
    """WCAG 2 contrast ratio of a #rrggbb colour on white."""
    rgb = [int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    lin = [v / 12.92 if v <= 0.03928 else ((v + 0.055) / 1.055) ** 2.4 for v in rgb]
    return 1.05 / (0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2] + 0.05)


def smallest_text_px(fig) -> float:
    texts = [t for t in fig.findobj(matplotlib.text.Text) if t.get_visible() and t.get_text()]
    return min(t.get_fontsize() for t in texts) * plotting._DPI / 72


def run(delays, profiles=None, t_end=20.0, grow=False):
    """A trajectory-like object: three agents, two states, decaying (or growing)."""
    t = np.linspace(0, t_end, 1001)
    rate = 0.5 if grow else -0.5
    x = np.exp(rate * t)[:, None, None] * np.array([[1, -1], [-2, 0.5], [0.5, 2]])[None]
    return SimpleNamespace(t=t, x=x, delays=np.column_stack([d(t) for d in delays]),
                           profiles=profiles, verdict=lambda: SimpleNamespace(status="converging"))


def roots_by_search(adj):
    N, out = len(adj), []
    for start in range(N):
        seen, todo = {start}, [start]
        while todo:
            j = todo.pop()
            for i in range(N):
                if adj[i, j] > 0 and i not in seen:
                    seen.add(i)
                    todo.append(i)
        out += [start] if len(seen) == N else []
    return out


@pytest.mark.parametrize("adjacency", [ll.graphs.paper_graph(), ll.graphs.ring(5),
                                       ll.graphs.path(4), ll.graphs.from_edges(
                                           [(0, 1), (1, 0), (2, 3), (3, 2)], 4, [1, 1, 2, 1])])
def test_graph_figure_labels_every_arrow_with_k_and_says_the_roots(adjacency):
    fig = plotting.graph_figure(adjacency)
    edges = ll.graphs.procedure1_edges(adjacency)
    labels = sorted(t.get_text() for t in fig.axes[0].texts if t.get_text().startswith("k="))
    assert len(labels) == len(edges)
    arrows = re.findall(r"edge (\d+): (\d+) → (\d+)", fig.alt_text)
    assert [(int(i) - 1, int(j) - 1) for _, j, i in arrows] == edges  # drawn j -> i, in order
    roots = roots_by_search(adjacency)
    assert fig.alt_text.endswith("roots (darker): " + ", ".join(str(r + 1) for r in roots)
                                 if roots else "no agent reaches all")
    assert smallest_text_px(fig) >= 10


def test_a_graph_figure_of_an_example_draws_its_system_graph():
    ex = ll.examples.repaired()
    assert plotting.graph_figure(ex).alt_text == plotting.graph_figure(ex.system).alt_text
    assert plotting.describe_graph(ex) == plotting.describe_graph(ex.system.adjacency)


def test_a_lone_certified_region_is_refused_not_drawn_without_the_exact_one():
    region = ll.lmi._Region(0, 1, np.linspace(0, np.pi / 2, 3), [0.3, 0.25, 0.2], "sound/kron")
    with pytest.raises(ValueError, match=r"regions needs 'exact'.*got _Region"):
        plotting.regions_figure(region)


def test_a_figure_shows_as_an_image_with_its_alt_text():
    fig = plotting.graph_figure(ll.graphs.paper_graph())
    data, meta = fig._repr_mimebundle_()
    alt = re.search(r"alt='([^']*)'", data["text/html"]).group(1)
    assert html.unescape(alt) == fig.alt_text
    png = base64.b64decode(data["image/png"])
    assert png[:4] == b"\x89PNG" and meta["image/png"]["width"] == round(4.2 * plotting._DPI)


def test_figure1_zooms_the_delays_to_one_period_and_draws_the_bounds():
    profiles = ll.examples.delay_profiles([0.29, 0.18, 0.18], "time-varying", [0.7, 0.8, 0.9])
    fig = plotting.figure1(run(profiles, profiles), "varying")
    delays = fig.axes[-1]
    window = delays.get_xlim()[1]
    periods = [1 / p.frequency for p in profiles]
    assert max(periods) <= window <= 2 * max(periods) < 20  # a period of each, not 20 s
    bounds = sorted(round(float(line.get_ydata()[0]), 6) for line in delays.lines
                    if line.get_linestyle() == "--")
    assert bounds == [0.18, 0.18, 0.29]
    legend = " ".join(t.get_text() for t in delays.get_legend().get_texts())
    assert "|rate| ≤ 0.7" in legend and "|rate| ≤ 0.9" in legend
    assert fig.alt_text.startswith("varying: trajectories of 3 agents for t from 0 to 20")
    assert "over the first" in fig.alt_text and smallest_text_px(fig) >= 10


def test_figure1_constant_delays_and_a_diverging_run_stay_readable():
    constant = [lambda t, v=v: np.full_like(t, v) for v in (0.25, 0.16, 0.16)]
    fig = plotting.figure1(run(constant, grow=True), "")
    assert "constant at 0.25, 0.16, 0.16" in fig.alt_text
    assert fig.axes[0].get_yscale() == "symlog"
    texts = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert texts == ["τ1 = 0.25, constant", "τ2 = 0.16, constant", "τ3 = 0.16, constant"]


def test_figure1_of_a_system_asks_for_a_trajectory():  # AttributeError: no attribute 'x'
    with pytest.raises(ValueError, match=r"each run must be a trajectory.*MultiAgentSystem"):
        plotting.figure1(ll.examples.repaired().system)


def test_trajectories_figure_has_one_row_per_run():
    profiles = ll.examples.delay_profiles([0.2, 0.1, 0.1], "time-varying", [0.5] * 3)
    fig = plotting.trajectories_figure([run(profiles), run(profiles)], ["LQR", "designed"])
    assert fig.alt_text.startswith("Row 1: LQR: trajectories") and "Row 2: designed" in fig.alt_text
    with pytest.raises(ValueError, match="one title per run"):
        plotting.trajectories_figure([run(profiles)], [])


def test_regions_figure_reads_every_kind_of_boundary():
    q = np.linspace(0, np.pi / 2, 91)
    region = ll.lmi._Region(0, 2, np.linspace(0, np.pi / 2, 4), [0.3, 0.25, 0.25, 0.2],
                           "sound/kron")
    regions = {"k1": 0, "k2": 2, "method": "traced crossing curves", "exact": (
        0.6 * np.cos(q), 0.5 * np.sin(q)), "certified": {"sound/kron": region,
                                                          ("paper", "full"): (0.4 * np.cos(q),
                                                                              0.35 * np.sin(q))}}
    fig = plotting.regions_figure(regions, "slice")
    text = fig.alt_text
    assert "delay bounds τ̄1 and τ̄3" in text and "grey; traced crossing curves" in text
    assert "reaches 0.6 on the τ̄1 axis and 0.5 on the τ̄3 axis" in text
    assert "sound/kron (solid line): 0.3 and 0.2" in text
    assert "paper/full (dashed line): 0.4 and 0.35" in text
    assert any("traced crossing curves" in t.get_text() for t in fig.texts)
    assert smallest_text_px(fig) >= 10
    shared = SimpleNamespace(angles=q, exact=np.r_[np.full(90, 0.5), np.inf],
                             certified={"a": np.full(91, 0.2)})
    assert "beyond the search on the τ̄2 axis" in plotting.regions_figure(shared).alt_text


def test_block_matrix_has_a_colour_bar_and_block_labels():
    d = demos.theorem1_demo()
    fig = d.figure
    assert len(fig.axes) == 3  # the matrix, the slice, the colour bar
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert labels == ll.theorem1.block_labels(3)
    assert smallest_text_px(fig) >= 10


@pytest.mark.parametrize("factory", [demos.graph_demo, demos.modes_demo, demos.inequality_demo])
def test_every_demo_picture_has_alt_text_labels_and_readable_text(factory):
    d = factory()
    assert d.alt_text and d.alt_text != d.title and d.image.tooltip == d.alt_text
    assert d._names.alt == d.alt_text and d._names in d.widget.children  # alt, slider names
    for needed in ("[role=\"slider\"]", "aria-label", ".widget-label", "img.widget-image"):
        assert needed in d._names._esm
    assert all(c.description.strip() for c in d.controls.values())
    assert smallest_text_px(d.figure) >= 10
    assert "aria-live='polite'" in d.status.value
    for colour in re.findall(r"color:(#[0-9a-fA-F]{6})", d.snapshot_html()):
        assert contrast(colour) >= 4.5, colour


def test_status_colours_meet_wcag_aa():
    for colour in [c for c, _ in _STYLES.values()] + [c for c, _, _ in _PROBLEMS.values()]:
        assert contrast(colour) >= 4.5, colour
