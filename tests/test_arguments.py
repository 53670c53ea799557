"""Argument rules shared by the whole maths layer: one rule each, applied everywhere.

* An ``examples.Example`` is accepted wherever a ``MultiAgentSystem`` is taken (its
  ``.system`` is used); anything else is refused with a ``ValueError`` naming it.
* Counts and indices are integers: an integral float (``3.0``) is accepted, ``2.5``, a string
  or a bool is refused with the argument's name; indices are 0-based and never negative.
"""

import beyond_oracles
import numpy as np
import oracles
import pytest

import lessonlib as ll
from lessonlib import graphs, hypotheses, lemma1, lmi, protocol, simulation, theorem1
from lessonlib.beyond import compare, hierarchy, margins, roots

MU = (0.7, 0.8, 0.9)
#: certificates of Wirtinger(0) and Legendre(1) for the repaired example at taubar = 0.1
LEGENDRE = [lmi.check(ll.examples.repaired(), 0.1, 0.0, form).certificate
            for form in (hierarchy.Wirtinger(0), hierarchy.Legendre(1))]


@pytest.fixture(scope="module")
def example():
    return ll.examples.repaired()


@pytest.fixture(scope="module")
def certificate(example):
    return lmi.check(example.system, 0.1, MU).certificate


CALLS = {
    "oracles.verify_lemma1": lambda s, c: oracles.verify_lemma1(s).holds,
    "lemma1.modes": lambda s, c: lemma1.modes(s).abscissae,
    "protocol.control_inputs": lambda s, c: protocol.control_inputs(s, np.ones((3, 3, 2))),
    "oracles.agent_derivatives": lambda s, c: oracles.agent_derivatives(
        s, np.ones((3, 2)), np.ones((3, 3, 2))),
    "hypotheses.report": lambda s, c: [v.holds for v in hypotheses.report(s).values()],
    "theorem1.model": lambda s, c: sorted(theorem1.model(s).variables),
    "theorem1.blocks": lambda s, c: theorem1.blocks(s, c, 0.1, MU).schur,
    "theorem1.verify": lambda s, c: theorem1.verify(s, c, 0.1, MU).passed,
    "lmi.check": lambda s, c: lmi.check(s, 0.1, MU).feasible,
    "lmi.Engine": lambda s, c: lmi.Engine(s).check(0.1, MU).feasible,
    "lmi.compiled": lambda s, c: lmi.compiled(s).check(0.1, MU).feasible,
    "lmi.max_delay": lambda s, c: float(lmi.max_delay(s, MU, tol=0.05)),
    "lmi.region": lambda s, c: lmi.region(s, MU, n_rays=2, tol=0.05).radii,
    "simulation.simulate": lambda s, c: simulation.simulate(
        s, [0.1] * 3, np.array(ll.examples.X0), 1.0).x[-1],
    "roots.characteristic_roots": lambda s, c: roots.characteristic_roots(s, 0.1).roots,
    "roots.rightmost_roots": lambda s, c: roots.rightmost_roots(s, 0.1),
    "roots.spectral_abscissa": lambda s, c: roots.spectral_abscissa(s, 0.1),
    "margins.delay_margin": lambda s, c: float(margins.delay_margin(s)),
    "margins.uniform_delay_margin": lambda s, c: float(margins.uniform_delay_margin(s)),
    "beyond_oracles.stable_region": lambda s, c: beyond_oracles.stable_region(s, 0, 1, [0, 0.1],
                                                                [0, 0.1]).abscissa,
    "compare.compare": lambda s, c: compare.compare(s, forms=[("sound", "kron")],
                                                    tol=0.05).rays[0].bounds,
    "beyond_oracles.worst_in_box": lambda s, c: beyond_oracles.worst_in_box(s, [0.1] * 3).abscissa,
    "Wirtinger.sizes": lambda s, c: hierarchy.Wirtinger(1).sizes(s, "kron"),
    "Legendre.sizes": lambda s, c: hierarchy.Legendre(1).sizes(s, "full"),
    "Wirtinger.verify": lambda s, c: hierarchy.Wirtinger(0).verify(s, LEGENDRE[0], 0.1, 0.0).passed,
    "Legendre.verify": lambda s, c: hierarchy.Legendre(1).verify(s, LEGENDRE[1], 0.1).passed,
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_an_example_is_accepted_wherever_a_system_is(name, example, certificate):
    got, want = CALLS[name](example, certificate), CALLS[name](example.system, certificate)
    np.testing.assert_equal(np.asarray(got, dtype=object), np.asarray(want, dtype=object))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_anything_else_is_refused_naming_the_argument(name, certificate):
    with pytest.raises(ValueError, match=r"system|MultiAgentSystem"):
        CALLS[name](object(), certificate)


FAMILIES = ["path", "ring", "star", "complete", "random_digraph"]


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


@pytest.mark.parametrize("edge", [(1.5, 0), (1, 0.5), (True, 0), ("1", 0), (1, 0, 2), 3])
def test_edge_endpoints_are_never_truncated(edge):
    with pytest.raises(ValueError, match="edge"):
        graphs.from_edges([edge], 3)


@pytest.mark.parametrize("N", [0, -2, 2.5])
def test_lemma1_matrices_need_a_positive_integer_N(N):
    for f in (lemma1.U, lemma1.W):
        with pytest.raises(ValueError, match="N"):
            f(N)


@pytest.mark.parametrize("trials", [0, -1, 2.5])
def test_a_verification_needs_at_least_one_trial(example, trials):
    with pytest.raises(ValueError, match="trials"):
        oracles.verify_lemma1(example.system, trials=trials)


def test_a_verification_of_a_billion_trials_is_refused_by_its_cost(example):  # it ran for hours
    with pytest.raises(ll.TooLarge, match="1000000000 trials of Lemma 1 is estimated at"):
        oracles.verify_lemma1(example.system, trials=1e9)


@pytest.mark.parametrize(("k1", "k2"), [(0.5, 1), (-1, 1), (0, 0), (0, 3)])
def test_slice_indices_are_checked(example, k1, k2):
    with pytest.raises(ValueError, match=r"k1|k2"):
        lmi.region(example.system, MU, k1, k2, n_rays=2)


@pytest.mark.parametrize("n_rays", [0, 1, -1, 2.5, "a", 1e308, 10**400])
def test_ray_counts_are_integers_of_at_least_two(example, n_rays):
    with pytest.raises(ValueError, match="n_rays"):
        lmi.region(example.system, MU, n_rays=n_rays)
    with pytest.raises(ValueError, match="n_rays"):
        compare.slice_regions(example.system, MU, n_rays=n_rays)


@pytest.mark.parametrize("k", [0, 2.5, "a", 1e308])
def test_root_counts_are_positive_integers(example, k):
    with pytest.raises(ValueError, match="k"):
        roots.characteristic_roots(example.system, 0.1, k)


@pytest.mark.parametrize("taubar", [1e160, 1e308])
def test_a_taubar_whose_square_overflows_is_refused_by_name(example, certificate, taubar):
    with pytest.raises(ValueError, match=r"taubar = .* is too large: Gamma \(eq. \(9\)\)"):
        theorem1.blocks(example.system, certificate, taubar, MU)
    assert lmi.check(example.system, taubar, MU).feasible is False
