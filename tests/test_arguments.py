"""Argument rules shared by the whole maths layer (issue 12): one rule each, applied everywhere.

* An ``examples.Example`` is accepted wherever a ``MultiAgentSystem`` is taken (its
  ``.system`` is used); anything else is refused with a ``ValueError`` that names the
  argument and ``.system``.
* Counts and indices are integers: an integral float (``3.0``) is accepted, ``2.5``, a
  string or a bool is refused with the argument's name; indices are 0-based and never
  negative (``-1`` does not mean "the last one").
"""

import numpy as np
import pytest

import lessonlib as ll
from lessonlib import graphs, hypotheses, lemma1, lmi, protocol, simulation, theorem1
from lessonlib.exact import conservatism, crossings, regions, spectrum

MU = (0.7, 0.8, 0.9)


@pytest.fixture(scope="module")
def example():
    return ll.examples.repaired()


@pytest.fixture(scope="module")
def certificate(example):
    return lmi.check(example.system, 0.1, MU, "sound").certificate


CALLS = {
    "lemma1.verify_lemma1": lambda s, c: lemma1.verify_lemma1(s).holds,
    "lemma1.mode_decomposition": lambda s, c: lemma1.mode_decomposition(s).abscissae,
    "protocol.control_inputs": lambda s, c: protocol.control_inputs(s, np.ones((3, 3, 2))),
    "protocol.agent_derivatives": lambda s, c: protocol.agent_derivatives(
        s, np.ones((3, 2)), np.ones((3, 3, 2))),
    "hypotheses.report": lambda s, c: [v.holds for v in hypotheses.report(s).values()],
    "theorem1.xi_matrix": lambda s, c: theorem1.xi_matrix(s),
    "theorem1.model": lambda s, c: sorted(theorem1.model(s).matrices),
    "theorem1.blocks": lambda s, c: theorem1.blocks(s, c, [0.1] * 3, list(MU), "sound").M,
    "lmi.check": lambda s, c: lmi.check(s, 0.1, MU).feasible,
    "lmi.Theorem1": lambda s, c: lmi.Theorem1(s, "sound").check(0.1, MU).feasible,
    "lmi.compiled": lambda s, c: lmi.compiled(s).check(0.1, MU).feasible,
    "lmi.verify": lambda s, c: lmi.verify(s, c, 0.1, MU, "sound").passed,
    "lmi.validate_mu": lambda s, c: lmi.validate_mu(s, 0.5),
    "lmi.validate_taubar": lambda s, c: lmi.validate_taubar(s, 0.5),
    "lmi.max_delay": lambda s, c: float(lmi.max_delay(s, MU, variant="sound", tol=0.05)),
    "lmi.max_delay_edge": lambda s, c: float(lmi.max_delay_edge(s, MU, 0, variant="sound",
                                                                tol=0.05)),
    "lmi.region": lambda s, c: lmi.region(s, MU, n_rays=2, variant="sound", tol=0.05).radii,
    "simulation.simulate": lambda s, c: simulation.simulate(
        s, [0.1] * 3, np.array(ll.examples.X0), 1.0).x[-1],
    "simulation.network_coupling": lambda s, c: simulation.network_coupling(s).coef,
    "spectrum.characteristic_roots": lambda s, c: spectrum.characteristic_roots(s, 0.1).roots,
    "spectrum.rightmost_roots": lambda s, c: spectrum.rightmost_roots(s, 0.1),
    "spectrum.spectral_abscissa": lambda s, c: spectrum.spectral_abscissa(s, 0.1),
    "spectrum.delay_margin": lambda s, c: float(spectrum.delay_margin(s)),
    "spectrum.stable_region": lambda s, c: spectrum.stable_region(s, [0, 0.1], [0, 0.1]).abscissa,
    "crossings.ray_crossings": lambda s, c: crossings.ray_crossings(s)[1],
    "crossings.uniform_delay_margin": lambda s, c: float(crossings.uniform_delay_margin(s)[0]),
    "crossings.as_dde": lambda s, c: crossings.as_dde(s).A0,
    "conservatism.compare": lambda s, c: conservatism.compare(
        s, variants=("sound",), structures=("kron",), tol=0.05).rays[0].bounds,
    "conservatism.worst_in_box": lambda s, c: conservatism.worst_in_box(s, [0.1] * 3).abscissa,
    "regions.slice_regions": lambda s, c: regions.slice_regions(
        s, MU, n_rays=2, forms=[("sound", "kron")], tol=0.05).exact,
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_an_example_is_accepted_wherever_a_system_is(name, example, certificate):
    call = CALLS[name]
    got, want = call(example, certificate), call(example.system, certificate)
    np.testing.assert_equal(np.asarray(got, dtype=object), np.asarray(want, dtype=object))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_anything_else_is_refused_naming_the_argument(name, certificate):
    with pytest.raises(ValueError, match=r"system.*\.system|\.system.*system"):
        CALLS[name](object(), certificate)


def test_as_system_is_the_one_rule(example):
    assert ll.system.as_system(example) is example.system
    assert ll.system.as_system(example.system) is example.system
    with pytest.raises(ValueError, match=r"graph must be a lessonlib\.MultiAgentSystem"):
        ll.system.as_system(3, "graph")


# ------------------------------------------------------------------ integers and indices
FAMILIES = ["directed_path", "undirected_path", "directed_ring", "undirected_ring", "star",
            "complete", "random_digraph"]


@pytest.mark.parametrize("family", FAMILIES)
def test_an_integral_float_agent_count_is_accepted(family):
    f = getattr(graphs, family)
    np.testing.assert_array_equal(f(4.0), f(4))
    np.testing.assert_array_equal(f(np.int64(4)), f(4))


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("N", [2.5, "4", True, -1, np.nan])
def test_a_non_integer_agent_count_is_refused_by_name(family, N):
    with pytest.raises(ValueError, match="N"):
        getattr(graphs, family)(N)


@pytest.mark.parametrize("edge", [(1.5, 0), (1, 0.5), (True, 0), ("1", 0)])
def test_edge_endpoints_are_never_truncated(edge):
    with pytest.raises(ValueError, match="edge"):
        graphs.from_edges([edge], 3)


def test_from_edges_and_neighbours_accept_integral_floats():
    np.testing.assert_array_equal(graphs.from_edges([(1.0, 0.0)], 2.0),
                                  graphs.from_edges([(1, 0)], 2))
    with pytest.raises(ValueError, match="N"):
        graphs.from_edges([(1, 0)], 2.5)
    with pytest.raises(ValueError, match="edge"):
        graphs.from_neighbours({1: [0.5]}, 2)


@pytest.mark.parametrize("source", [-1, 3, 1.5, "0"])
def test_reachable_from_refuses_a_bad_source(source):
    with pytest.raises(ValueError, match="source"):
        graphs.reachable_from(graphs.paper_graph(), source)


@pytest.mark.parametrize("N", [0, -2, 2.5])
def test_lemma1_matrices_need_a_positive_integer_N(N):
    for f in (lemma1.U, lemma1.W):
        with pytest.raises(ValueError, match="N"):
            f(N)


@pytest.mark.parametrize("trials", [0, -1, 2.5])
def test_a_verification_needs_at_least_one_trial(example, trials):
    # with no trial at all nothing was compared: it must not report that the lemma holds
    with pytest.raises(ValueError, match="trials"):
        lemma1.verify_lemma1(example.system, trials=trials)


@pytest.mark.parametrize("k", [-1, 3, 1.5, "a"])
def test_an_edge_number_is_never_truncated_or_counted_from_the_end(example, k):
    with pytest.raises(ValueError, match="k"):
        lmi.max_delay_edge(example.system, MU, k)


@pytest.mark.parametrize(("k1", "k2"), [(0.5, 1), (-1, 1), (0, 0), (0, 3)])
def test_slice_indices_are_checked_everywhere(example, k1, k2):
    for call in (lambda: lmi.region(example.system, MU, k1, k2, n_rays=2),
                 lambda: regions.slice_regions(example.system, MU, k1, k2, n_rays=2),
                 lambda: spectrum.stable_region(example.system, [0.1], [0.1], k1, k2)):
        with pytest.raises(ValueError, match=r"k1|k2"):
            call()


@pytest.mark.parametrize("n_rays", [0, 1, -1, 2.5, "a"])
def test_ray_counts_are_integers_of_at_least_two(example, n_rays):
    with pytest.raises(ValueError, match="n_rays"):
        lmi.region(example.system, MU, n_rays=n_rays)
    with pytest.raises(ValueError, match="n_rays"):
        regions.slice_regions(example.system, MU, n_rays=n_rays)


@pytest.mark.parametrize(("k", "nodes"), [(0, None), (2.5, None), ("a", None), (1, 1),
                                          (1, 20.5)])
def test_root_counts_and_nodes_are_integers(example, k, nodes):
    with pytest.raises(ValueError, match=r"k|nodes"):
        spectrum.characteristic_roots(example.system, 0.1, k, nodes=nodes)


def test_theorem1_pairs_refuses_a_negative_count():
    with pytest.raises(ValueError, match="r"):
        theorem1.pairs(-1)


@pytest.mark.parametrize("kw, message", [
    ({"max_iter": float("inf")}, "max_iter must be an integer"),  # was int(inf): OverflowError
    ({"max_iter": 2.5}, "max_iter must be an integer"),  # was truncated to 2
    ({"max_iter": 0}, "max_iter must be >= 1"),
    ({"time_limit": "60"}, "time_limit must be a number"),
    ({"time_limit": 0.0}, "time_limit must be a number of seconds > 0"),
])
def test_the_engine_solver_limits_are_checked_by_name(example, kw, message):
    with pytest.raises(ValueError, match=message):
        lmi.Engine(example.system, **kw)


def test_an_infinite_time_limit_means_no_limit(example):
    assert lmi.Engine(example.system, time_limit=float("inf")).check(0.1, MU).feasible is True


@pytest.mark.parametrize("taubar", [1e160, 1e308])
def test_a_taubar_whose_square_overflows_is_refused_by_name(example, certificate, taubar):
    # found by an exploring Hypothesis run: blocks(taubar=1e308) warned "overflow in scalar
    # power" and returned a Gamma of inf; the LMI search itself answers "not certified"
    with pytest.raises(ValueError, match=r"taubar = .* is too large: Gamma .*eq. \(9\)"):
        theorem1.blocks(example.system, certificate, taubar, MU, "sound")
    with pytest.raises(ValueError, match="too large"):
        theorem1.verify(example.system, certificate, taubar, MU, "sound")
    assert lmi.check(example.system, taubar, MU, "sound").feasible is False
