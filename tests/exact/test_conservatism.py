"""Soundness of Theorem 1 against the exact constant-delay oracle (lessonlib.exact.conservatism).

Theorem 1 with mu = 0 certifies constant delays, so along any ray its bound can never exceed
the exact limit from the characteristic roots. A wider search is benchmarks/soundness.py.
"""

import math

import numpy as np
import pytest

from lessonlib import MultiAgentSystem, examples, graphs, lmi
from lessonlib.exact import conservatism, crossings, spectrum


def two_agents() -> MultiAgentSystem:
    """1 <-> 2 with unequal weights: r = 2 delays, so the S_12 terms of V4 are present."""
    adj = np.array([[0.0, 1.0], [0.6, 0.0]])
    return examples.repaired().system.replace(adjacency=adj)


def rays(r: int, seed: int, count: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = [rng.uniform(0.05, 1.0, r) for _ in range(count - 1)]
    d = np.full(r, 0.1)
    d[0] = 1.0  # one edge dominant: large taubar_k - taubar_j
    return [*out, d]


CASES = [("repaired", examples.repaired().system, rays(3, 1, 2)),
         ("two agents", two_agents(), rays(2, 2, 2))]


@pytest.mark.parametrize("variant", ["sound", "paper"])
@pytest.mark.parametrize(("name", "system", "directions"), CASES, ids=[c[0] for c in CASES])
def test_lmi_bound_never_exceeds_exact_limit(variant, name, system, directions):
    cmp = conservatism.compare(system, directions, mu=0.0, variants=[variant], tol=2e-3)
    for ray in cmp.rays:
        assert 0 < float(ray.exact) < math.inf
        for (v, s), b in ray.bounds.items():
            assert b <= float(ray.exact) * (1 + conservatism.EXCEED_RTOL), (v, s, ray)
            assert b > 0  # the comparison is not vacuous: something is certified
            # the LMI certifies the whole box [0, b d]: its corners must be stable too
            box = conservatism.worst_in_box(system, b * np.array(ray.direction))
            assert box.stable, (v, s, box)
    assert cmp.counterexamples == []


def test_single_edge_bound_below_single_delay_margin():
    # one edge: z' = A z - a BK z(t - tau), the single-delay system of the notes
    base = examples.repaired().system
    system = base.replace(adjacency=graphs.directed_path(2))
    exact = spectrum.delay_margin(system)
    cgn, _ = crossings.uniform_delay_margin(system)
    assert float(exact) == pytest.approx(float(cgn), rel=1e-9)
    for s in ("kron", "full"):
        b = lmi.max_delay(system, 0.0, None, "sound", s, tol=1e-3)
        assert 0 < b <= float(exact)


def test_comparison_record_renders_text_and_html():
    system = examples.repaired().system
    cmp = conservatism.compare(system, [None], variants=["sound"], structures=["kron"])
    ray = cmp.rays[0]
    assert ray.direction == (1.0, 1.0, 1.0)
    assert float(ray.exact) == pytest.approx(float(spectrum.delay_margin(system)))
    assert 0 < ray.ratio("sound", "kron") <= 1
    text = str(cmp)
    assert "sound/kron" in text and "no bound exceeds" in text
    html = cmp._repr_html_()
    assert html.startswith("<table>") and "sound/kron" in html


def test_compare_rejects_bad_input():
    system = examples.repaired().system
    with pytest.raises(ValueError, match="MultiAgentSystem"):
        conservatism.compare(system.relative_system)
    with pytest.raises(ValueError, match="empty"):
        conservatism.compare(system, [])
    with pytest.raises(ValueError, match="variant"):
        conservatism.compare(system, variants=["nope"])
    with pytest.raises(ValueError, match="direction"):
        conservatism.compare(system, [[1, -1, 1]])


def test_worst_in_box_finds_the_unstable_corner():
    # 1 <-> 2 single integrators: z' = -z(t - tau_1) - z(t - tau_2); with one delay 0 it is
    # stable for every delay, with both equal to a it is stable iff a < pi / 4
    system = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.undirected_path(2))
    a = 1.05 * math.pi / 4
    box = conservatism.worst_in_box(system, [a, a])
    assert box.tau == (a, a) and not box.stable
    assert conservatism.worst_in_box(system, [0.95 * math.pi / 4] * 2, points=3).stable
    assert conservatism.worst_in_box(system, [5.0, 0.0]).stable
    with pytest.raises(ValueError, match="points"):
        conservatism.worst_in_box(system, [a, a], points=1)


def test_worst_in_box_says_marginal_at_the_boundary():
    # the corner (pi/4, pi/4) is exactly on the stability boundary: a root at +-2i
    system = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.undirected_path(2))
    box = conservatism.worst_in_box(system, [math.pi / 4] * 2)
    assert box.verdict.status == spectrum.MARGINAL and box.verdict.holds is None
    assert not box.stable
    assert conservatism.worst_in_box(system, [1.05 * math.pi / 4] * 2).verdict.holds is False
    assert conservatism.worst_in_box(system, [0.95 * math.pi / 4] * 2).verdict.holds is True


# ------------------------------------------------ a counterexample to variant="paper"
def test_paper_variant_certifies_a_box_containing_an_unstable_constant_delay():
    """The printed proof's V4 step (docs/errata.md E6) fails here; the sound variant does not.

    With full (N-1)n x (N-1)n matrices, the LMI as printed is feasible (checked in numpy by
    lmi.check) at taubar = alpha d, so it claims consensus for every delay with
    0 <= tau_k(t) <= taubar_k. But the constant delay tau = taubar with tau_3 = 0 gives a
    characteristic root with Re s > 0. The sound variant certifies no such taubar.
    """
    system, d, corner = examples.v4_counterexample()
    assert graphs.is_strongly_connected(system.adjacency)
    corner_margin = float(spectrum.delay_margin(system, corner))
    alpha = 1.0125 * corner_margin  # between the corner's exact limit and the paper bound
    taubar = alpha * d
    res = lmi.check(system, taubar, 0.0, "paper", "full")
    assert res.feasible and res.margin > 5e-7
    tau = alpha * corner
    roots = spectrum.characteristic_roots(system, tau, k=2).roots
    s = roots[0]
    assert s.real > 1e-3
    sv = np.linalg.svd(system.global_system.characteristic_matrix(s, tau), compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]  # a root of the agents' own equation: no consensus
    assert not lmi.check(system, taubar, 0.0, "sound", "full").feasible
    # not an artefact of a zero delay: tau_3 = taubar_3 / 10 > 0 is unstable too
    tau = taubar.copy()
    tau[2] /= 10
    assert spectrum.spectral_abscissa(system, tau) > 1e-3


def test_lmi_certified_region_lies_inside_the_exact_stable_region():
    # the overlay of the lessons: lmi.region's boundary points (taubar_1, taubar_2, others 0)
    system = examples.repaired().system
    reg = lmi.region(system, 0.0, 0, 1, n_rays=4, variant="sound", structure="kron", tol=2e-3)
    assert np.all(reg.radii > 0)
    for x, y in zip(reg.x, reg.y, strict=True):
        exact = spectrum.stable_region(system, [x], [y], reg.k1, reg.k2, reg.others)
        assert exact.stable.all(), (x, y, exact.abscissa)


# ----------------------------------------------------------- cost limits (issue 12)
def test_a_box_with_too_many_points_is_refused_with_its_estimate():
    s = examples.repaired().system
    with pytest.raises(ValueError, match=r"worst_in_box: 64,000 grid points.*allow_large=True"):
        conservatism.worst_in_box(s, [0.2] * 3, 40)


def test_a_large_comparison_is_refused_with_its_estimate():
    s = MultiAgentSystem(-np.eye(2) + np.diag([1.0], 1), np.eye(2), 0.3 * np.eye(2),
                         graphs.directed_ring(8))
    with pytest.raises(ValueError, match=r"compare: .*allow_large=True"):
        conservatism.compare(s, mu=0.5)


def test_an_allowed_box_reports_its_progress():
    system = MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], graphs.undirected_path(2))
    seen = []
    box = conservatism.worst_in_box(system, [0.5, 0.5], 3, progress=lambda f, t: seen.append(f))
    assert box.stable and seen and seen == sorted(seen)
