"""Lesson 07's demo driven from code: regions computed once, each move a lookup and the roots."""

import itertools

import numpy as np
import pytest

import lessonlib as ll
from lessonlib.beyond import compare, hierarchy, roots
from lessonlib.teach import demos


@pytest.fixture(scope="module")
def demo():
    return demos.hierarchy_demo(n_rays=3, exact_rays=16)  # rays at 0, 45 and 90 degrees


def test_progress_is_printed_while_computing(capsys):
    demos.hierarchy_demo(orders={"kron": (0,)}, n_rays=2, tol=0.05, exact_rays=4)
    out = capsys.readouterr().out
    assert "the exact region on 4 rays and legendre N=0/kron on 2 rays" in out
    assert "done" in out.splitlines()[-1]


def test_the_regions_are_slice_regions_sound_and_nested(demo):
    system = ll.examples.repaired().system
    reg = demo.regions
    again = compare.slice_regions(system, 0.0, 0, 2, 3, [(hierarchy.Legendre(1), "kron")],
                                  demo.tol, 16)
    assert np.allclose(reg.exact_radii, again.exact_radii)
    assert np.allclose(np.array(reg.certified["legendre N=1/kron"].radii, float),
                       np.array(again.certified["legendre N=1/kron"].radii, float))
    for st, orders in demo.orders.items():
        names = [demo.names[st, N] for N in orders]
        for name in names:
            assert np.all(np.array(reg.certified[name].radii, float) <= reg.exact_radii)
        for low, high in itertools.pairwise(names):
            assert np.all(np.array(reg.certified[high].radii, float)
                          >= np.array(reg.certified[low].radii, float) - demo.tol)


def test_lesson_07s_point_full_certifies_kron_does_not_and_it_is_stable(demo):
    demo.set(structure="full", order=1, ray=0, scale=1.5)
    assert demo.verdict.holds and demo.verdict.evidence["exact"].status == "stable"
    assert demo.status_text.startswith("✔ certified: legendre N=1/full on the segment to τ = "
                                       "(1.5, 0, 0)")
    demo.set(structure="kron", order=1)
    assert demo.verdict.holds is False and "exact at the point: stable" in demo.status_text
    assert list(demo.controls["order"].options) == list(demo.orders["kron"])


def test_the_verdict_is_the_lookup_and_the_roots_at_the_point(demo):
    system = ll.examples.repaired().system
    demo.set(structure="full", order=0, ray=1)
    radius = float(demo.regions.certified["legendre N=0/full"].radii[1])
    point = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)
    for scale, holds in ((round(radius - 0.01, 2), True), (round(radius + 0.02, 2), False)):
        demo.set(scale=scale)
        assert demo.verdict.holds is holds and demo.verdict.evidence["radius"] == radius
        assert np.allclose(demo.state["point"], scale * point, rtol=1e-14, atol=0)
        assert demo.verdict.evidence["exact"] == roots.characteristic_roots(
            system, demo.state["point"], 4).verdict
    top = demo.controls["scale"].max
    demo.set(scale=top)  # far outside the exact region
    assert demo.verdict.holds is False and demo.verdict.evidence["exact"].status == "unstable"
    demo.set(scale=0.0)
    assert demo.verdict.holds and demo.last_error is None


def test_an_unknown_structure_is_refused():
    with pytest.raises(ValueError, match="unknown structure"):
        demos.hierarchy_demo(orders={"diagonal": (0,)})
