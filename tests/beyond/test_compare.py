"""Soundness of the LMI forms against the exact constant-delay oracle (lessonlib.beyond.compare).

Theorem 1 with mu = 0 certifies constant delays, so along any ray its bound can never exceed
the exact limit from the characteristic roots; benchmarks/soundness.py searches wider.
"""

import math

import beyond_oracles
import numpy as np
import pytest

from lessonlib import MultiAgentSystem, examples, graphs, lmi
from lessonlib.beyond import compare, margins, roots


def two_agents() -> MultiAgentSystem:
    """1 <-> 2 with unequal weights: r = 2 delays, so the S_12 terms of V4 are present."""
    return examples.repaired().system.replace(adjacency=np.array([[0.0, 1.0], [0.6, 0.0]]))


def rays(r, seed, count):
    rng = np.random.default_rng(seed)
    d = np.full(r, 0.1)
    d[0] = 1.0  # one edge dominant: large taubar_k - taubar_j
    return [*(rng.uniform(0.05, 1.0, r) for _ in range(count - 1)), d]


CASES = [("repaired", examples.repaired().system, rays(3, 1, 2)),
         ("two agents", two_agents(), rays(2, 2, 2))]


@pytest.mark.parametrize("variant", ["sound", "paper"])
@pytest.mark.parametrize(("name", "system", "directions"), CASES, ids=[c[0] for c in CASES])
def test_lmi_bound_never_exceeds_exact_limit(variant, name, system, directions):
    table = compare.compare(system, directions, 0.0, [(variant, "kron"), (variant, "full")], 2e-3)
    for ray in table.rays:
        assert 0 < float(ray.exact) < math.inf and ray.exact.kind == "crosses"
        for form, b in ray.bounds.items():
            assert 0 < b <= float(ray.exact) * (1 + compare._EXCEED_RTOL), (form, ray)
            # the LMI certifies the whole box [0, b d]: its corners must be stable too
            box = beyond_oracles.worst_in_box(system, b * np.array(ray.direction))
            assert box.verdict.holds, (form, box)
    assert table.counterexamples == []


def test_single_edge_bound_below_the_single_delay_margin():
    system = examples.repaired().system.replace(adjacency=graphs.path(2))
    exact = margins.delay_margin(system)
    assert float(exact) == pytest.approx(float(margins.uniform_delay_margin(system)), rel=1e-9)
    for s in ("kron", "full"):
        assert 0 < lmi.max_delay(system, 0.0, None, "sound", s) <= float(exact)


def test_comparison_renders_text_and_html():
    table = compare.compare(examples.repaired(), forms=[("sound", "kron")])
    ray = table.rays[0]
    assert ray.direction == (1.0, 1.0, 1.0)
    assert float(ray.exact) == pytest.approx(float(margins.delay_margin(examples.repaired())))
    assert 0 < ray.bounds["sound/kron"] <= float(ray.exact)
    assert "sound/kron" in repr(table) and "none exceeds" in repr(table)
    assert table._repr_html_().startswith("<table>")


def test_compare_rejects_bad_input():
    system = examples.repaired().system
    with pytest.raises(ValueError, match="MultiAgentSystem"):
        compare.compare(system.relative_system)
    with pytest.raises(ValueError, match="empty"):
        compare.compare(system, [])
    with pytest.raises(ValueError, match="variant"):
        compare.compare(system, forms=[("nope", "kron")])
    with pytest.raises(ValueError, match="direction"):
        compare.compare(system, [[1, -1, 1]])
    for tol in (0.0, math.nan):  # a ZeroDivisionError, a float-to-int error
        with pytest.raises(ValueError, match="tol"):
            compare.compare(system, forms=[("sound", "kron")], tol=tol)


@pytest.mark.parametrize(("k1", "k2", "match"), [(0.5, 1, "k1"), (0, 3, "k2 must be <= 2"),
                                                 (0, 0, "k1 and k2"), (-1, 1, "k1")])
def test_slice_regions_names_a_bad_edge(k1, k2, match):  # an IndexError, a direction error
    with pytest.raises(ValueError, match=match):
        compare.slice_regions(examples.repaired(), 0.5, k1, k2, n_rays=2,
                              forms=[("sound", "kron")], tol=0.05, exact_rays=4)


@pytest.mark.parametrize("argument", ["n_rays", "exact_rays"])
def test_slice_regions_refuses_an_absurd_ray_count_by_name(argument):
    with pytest.raises(ValueError, match=f"{argument} must be <= 1e"):
        compare.slice_regions(examples.repaired(), 0.5, **{argument: 1e308})


def test_worst_in_box_finds_the_unstable_corner_and_says_marginal_on_the_boundary():
    # 1 <-> 2 single integrators: z' = -z(t - tau_1) - z(t - tau_2); with one delay 0 it is
    # stable for every delay, with both equal to a it is stable iff a < pi / 4
    system = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.path(2, directed=False))
    a = 1.05 * math.pi / 4
    box = beyond_oracles.worst_in_box(system, [a, a])
    assert box.tau == (a, a) and box.verdict.holds is False
    assert beyond_oracles.worst_in_box(system, [0.95 * math.pi / 4] * 2, points=3).verdict.holds
    assert beyond_oracles.worst_in_box(system, [5.0, 0.0]).verdict.holds
    assert beyond_oracles.worst_in_box(system, [math.pi / 4] * 2).verdict.holds is None  # +-2i
    with pytest.raises(ValueError, match="points"):
        beyond_oracles.worst_in_box(system, [a, a], points=1)
    box = beyond_oracles.worst_in_box(examples.repaired(), [0.1, 0.1, 0.1])
    assert (box.verdict.status, box.points) == ("stable", 2)


def test_the_printed_lmi_certifies_a_box_that_holds_an_unstable_constant_delay():
    """The printed proof's V4 step (docs/errata.md E6) fails here; the sound variant does not."""
    system, d, corner = examples.v4_counterexample()
    assert graphs.is_strongly_connected(system.adjacency)
    alpha = 1.0125 * float(margins.delay_margin(system, corner))
    res = lmi.check(system, alpha * d, 0.0, "paper", "full")
    assert res.feasible and res.margin > 5e-7
    s = roots.characteristic_roots(system, alpha * corner, k=2).roots[0]
    assert s.real > 1e-3
    sv = np.linalg.svd(system.global_system.characteristic_matrix(s, alpha * corner),
                       compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]  # a root of the agents' own equation: no consensus
    assert not lmi.check(system, alpha * d, 0.0, "sound", "full").feasible


def test_slice_regions_certified_inside_the_exact_region():
    reg = compare.slice_regions(examples.repaired(), 0.0, 0, 2, n_rays=4,
                                forms=[("sound", "kron"), ("sound", "full")], tol=1e-2,
                                exact_rays=16)
    for name, region in reg.certified.items():
        radii = np.array(region.radii, dtype=float)
        assert np.all(radii > 0) and np.all(radii <= reg.exact_radii), name
        assert 0 < reg.area_ratio(name) < 1
    assert reg.area_ratio("sound/full") > reg.area_ratio("sound/kron")
    x, y = reg.exact
    assert len(x) == 16 and x[0] == pytest.approx(reg.exact_radii[0]) and abs(y[0]) < 1e-12
    # a point just inside the exact boundary is stable, just outside unstable
    for q in (3, 9):
        tau = np.array([x[q], 0.0, y[q]])
        assert roots.spectral_abscissa(examples.repaired(), 0.99 * tau) < 0
        assert roots.spectral_abscissa(examples.repaired(), 1.01 * tau) > 0


def test_a_table_lists_the_bounds_above_the_exact_limit_and_a_slice_its_area_ratio():
    ray = compare._Ray((1.0,), margins.DelayMargin(2.0, "crosses"), {"sound/kron": 3.0})
    assert compare._Comparison((ray,), (0.0,)).counterexamples == [((1.0,), "sound/kron")]
    q = np.linspace(0, np.pi / 2, 3)
    half = lmi._Region(0, 1, q, [0.5] * 3, "sound/kron")
    slices = compare._SliceRegions(0, 1, q, np.ones(3), (np.cos(q), np.sin(q)), {"s": half}, "")
    assert slices.area_ratio("s") == 0.25
