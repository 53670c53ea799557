"""Lesson 07's demo: its regions are the engine's, its verdict the lookup plus the exact oracle."""

import time

import numpy as np
import pytest

from lessonlib import examples, lmi
from lessonlib.exact import spectrum
from lessonlib.teach import hierarchy_demo
from lessonlib.verdict import STYLES


@pytest.fixture(scope="module")
def demo():
    lines = []
    built = hierarchy_demo.hierarchy_demo(n_rays=3, orders={"kron": (0, 1), "full": (0,)},
                                          progress=lines.append)
    built.progress_lines = lines
    return built


def test_the_regions_are_the_engines_bounds_and_lie_inside_the_exact_region(demo):
    assert demo.progress_lines == [f"certified regions of every order: ray {i} of 3"
                                   for i in (1, 2, 3)]
    s = examples.repaired().system
    reg = demo.regions
    for (variant, structure, order), radii in reg.certified.items():
        assert np.all(radii <= reg.exact)
        for i, theta in enumerate(reg.angles):
            d = np.array([np.cos(theta), 0.0, np.sin(theta)])
            assert radii[i] == lmi.max_delay(s, 0.0, d, variant, structure, demo.tol,
                                             order=order)
    assert np.all(reg.certified["legendre", "kron", 1] >= reg.certified["legendre", "kron", 0]
                  - demo.tol)


def test_a_move_is_a_lookup_and_an_exact_root(demo, same_as_full_draw):
    s = examples.repaired().system
    demo.set(structure="kron", order=1, ray=1, scale=0.05)
    assert demo.verdict.holds and demo.outcome == "yes"
    assert demo.status_text.startswith("✔ certified: order 1 (I ⊗ X, as printed) certifies")
    assert "looked up" in demo.status_text and STYLES["yes"][0] in demo.status.value
    assert demo.state["ray"] == 1 and demo.state["alpha"] == 0.05
    start = time.perf_counter()
    before = bytes(demo.image.value)
    demo.set(scale=1.0)
    assert time.perf_counter() - start < 0.5  # 0.2 s on a quiet machine; allow for load
    assert demo.verdict.holds is False and demo.status_text.startswith("✘ not certified: ")
    assert bytes(demo.image.value) != before and demo.point.get_marker() == "X"
    same_as_full_draw(demo)
    state = demo.state
    assert state["abscissa"] == pytest.approx(spectrum.spectral_abscissa(s, state["point"]))
    assert ("stable" if state["abscissa"] < 0 else "unstable") in demo.status_text
    radius = demo.regions.certified["legendre", "kron", 1][1]
    demo.set(scale=round(radius + demo.tol / 2, 4))
    assert demo.state["answer"] == "within the search tolerance"
    assert demo.verdict.holds is None and demo.status_text.startswith(
        "? within the search tolerance: order 1")
    assert demo.point.get_marker() == "s" and "brown square" in demo.alt_text
    assert "certified" in demo.alt_text and "τ̄1" in demo.alt_text
    demo.set(structure="full", order=0)  # a new title: a full draw, still the right picture
    same_as_full_draw(demo)


def test_the_order_slider_follows_the_structure(demo):
    demo.set(structure="full")
    assert demo.controls["order"].max == 0 and demo.state["order"] == 0
    demo.set(structure="kron")
    assert demo.controls["order"].max == 1
    with pytest.raises(ValueError, match="orders must map"):
        hierarchy_demo.hierarchy_demo(orders={"dense": (0,)}, progress=None)
