"""The one LMI engine (lessonlib.lmi.Engine) for every form: the fast path against cvxpy's own
solve, DPP, verification independent of the solver, and one result type."""

import numpy as np
import pytest

from lessonlib import examples, lmi
from lessonlib._conic import LMIModel

# Every form on the 3-agent example, except Wirtinger order 1 with full matrices (8 corner
# LMIs of side 52, about a minute and a half per solve on two cores): it shares every line of
# the engine with the kron one, which is here.
FORMS = ([(v, s, None) for v in ("paper", "sound") for s in ("kron", "full")]
         + [("wirtinger", s, 0) for s in ("kron", "full")] + [("wirtinger", "kron", 1)]
         + [("legendre", s, N) for N in (0, 1) for s in ("kron", "full")]
         + [("legendre", "kron", 2)])
IDS = [lmi.form_name(*f) for f in FORMS]


def bounds_for(variant):
    """A certified point of each form: Theorem 1 with the paper's mu, the others mu = 0."""
    ex = examples.repaired()
    mu = np.array(ex.mu) if variant in ("paper", "sound", "wirtinger") else np.zeros(3)
    return ex.system, np.array([0.12, 0.08, 0.1]), mu


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")  # cvxpy's word; we verify
@pytest.mark.parametrize("variant, structure, order", FORMS, ids=IDS)
def test_fast_path_equals_cvxpy_solving_the_same_model(variant, structure, order):
    """The compiled path (apply_parameters, Clarabel, unpack_results) and cvxpy's own
    problem.solve() give the same optimal margin for the same model and bounds."""
    s, taubar, mu = bounds_for(variant)
    engine = lmi.Engine(s, variant, structure, order)
    ours = engine.check(taubar, mu)
    assert ours.decided and ours.feasible
    model = engine.model
    for name, value in model.values(taubar, mu).items():
        model.parameters[name].value = value
    model.problem.solve(solver="CLARABEL")
    assert ours.margin == pytest.approx(float(model.margin.value), rel=1e-5, abs=1e-10)
    # and the matrices cvxpy found pass the same independent numpy check
    found = {name: np.array(X.value) for name, X in model.matrices.items()}
    assert model.verify(found, taubar, mu).passed


SEQUENCE = [f for f in FORMS if f != ("wirtinger", "kron", 1)]  # 4 corners: slow, same code


@pytest.mark.parametrize("variant, structure, order", SEQUENCE,
                         ids=[lmi.form_name(*f) for f in SEQUENCE])
def test_one_engine_answers_a_sequence_of_bounds_as_fresh_engines_do(variant, structure, order):
    """The compiled data are evaluated anew for every check: after zero weights (taubar = 0,
    where entries are dropped from the pattern) and nonzero ones, an engine that has answered
    other bounds gives, bit for bit, what a fresh engine gives at the same bounds (the same
    data reach the same deterministic solver)."""
    s, _, mu = bounds_for(variant)
    engine = lmi.Engine(s, variant, structure, order)
    sequence = ([0.0, 0.0, 0.0], [0.1, 0.1, 0.1], [0.0, 0.0, 0.0], [0.12, 0.0, 0.05])
    answers = [engine.check(taubar, mu) for taubar in sequence]
    for taubar, ours in zip(sequence, answers, strict=True):
        fresh = lmi.Engine(s, variant, structure, order).check(taubar, mu)
        assert ours.margin == fresh.margin
        assert ours.feasible == fresh.feasible


@pytest.mark.parametrize("variant, structure, order", FORMS, ids=IDS)
def test_every_form_is_one_model_type_dpp_and_verified_independently(variant, structure, order):
    s, taubar, mu = bounds_for(variant)
    model = lmi.form_model(s, variant, structure, order)
    assert isinstance(model, LMIModel) and model.problem.is_dpp()
    res = lmi.check(s, taubar, mu, variant, structure, order=order)
    assert isinstance(res, lmi.LMIResult) and res.feasible and res.order == lmi.check_form(
        variant, structure, order)
    assert res.verdict.holds and res.verdict.proven == (variant != "paper")
    assert res.verdict.evidence["form"] == res.form == lmi.form_name(variant, structure,
                                                                      res.order)
    assert lmi.verify(s, res.certificate, taubar, mu, variant).passed
    mats = res.certificate.matrices()
    # the verification is the form's own numpy assembly: tampering with one matrix is caught
    for tampered in (dict(mats, P=-mats["P"]), dict(mats, R1=30 * mats["R1"])):
        assert not model.verify(tampered, taubar, mu).passed
    assert not model.verify(mats, 20 * taubar, mu).passed


def test_the_lessons_name_is_the_engine():
    ex = examples.repaired()
    assert lmi.Theorem1 is lmi.Engine
    engine = lmi.Theorem1(ex.system, "sound", "full")
    assert engine.order is None and engine.form == "sound/full"
    assert lmi.compiled(ex.system, "legendre", "kron").order == 2  # the default order
    assert lmi.compiled(ex.system, "wirtinger", "kron").order == 1
