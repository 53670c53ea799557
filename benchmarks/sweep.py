"""A bad-input and degenerate-argument sweep over lessonlib's public API (issue 12).

    nice python benchmarks/sweep.py [--timeout 60] [--only TEXT] [--verbose]

Each case calls one public function the way a new user might get it wrong (non-finite
numbers, wrong shapes and types, out-of-range values, an ``Example`` where a system is
expected, a problem far too large) or with a degenerate but meaningful argument whose
right answer is known. Each case runs in a forked child with a time limit and a memory
limit, and is classified as

* ``clear``: a ``ValueError``/``TypeError`` whose message names the argument (or, for a
  meaningful argument, the right answer; for a large problem, a refusal that names the
  option allowing it, or an answer within the time limit);
* ``obscure``: another exception, or a message that does not name the argument;
* ``silent wrong``: an answer where an error was due, or a wrong answer;
* ``hang``: no answer within the time limit (or the memory limit hit).

The counts are printed at the end. The cases call only arguments that exist on the code
the issue was filed against, so the same script measures before and after the fixes.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # forked children and BLAS threads
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np
from _child import CRASHED, TIMEOUT, in_child  # benchmarks/ is on sys.path when run
from lessonlib.exact import conservatism, crossings, regions, spectrum

import lessonlib as ll
from lessonlib import (
    dde,
    delays,
    examples,
    graphs,
    hypotheses,
    inequalities,
    lemma1,
    lmi,
    protocol,
    simulation,
    theorem1,
)
from lessonlib._format import num

MEMORY_LIMIT = 6 * 2**30  # bytes of address space per case (--memory-gb)
CATEGORIES = ("clear", "obscure", "silent wrong", "hang")


class UserBoom(Exception):
    """What the user's own callables raise in the cases: it must surface."""


def boom(*_args, **_kwargs):
    raise UserBoom("user-boom: the user's own function failed")


@dataclass
class Case:
    name: str
    run: Callable[[], object]
    kind: str  # "bad": must raise naming one of `names`; "good": check the answer; "size"
    names: tuple[str, ...] = ()
    check: Callable[[object], object] | None = None
    timeout: float | None = None
    refuse_ok: bool = False
    notes: list[str] = field(default_factory=list)


CASES: list[Case] = []


def bad(name: str, run: Callable[[], object], *names: str) -> None:
    """A call that must raise ValueError/TypeError naming one of ``names``."""
    CASES.append(Case(name, run, "bad", tuple(names)))


def good(name: str, run: Callable[[], object], check: Callable[[object], object],
         *names: str, timeout: float | None = None) -> None:
    """A meaningful call: the answer must pass ``check`` (or a clear refusal naming ``names``)."""
    CASES.append(Case(name, run, "good", tuple(names), check, timeout, refuse_ok=bool(names)))


def size(name: str, run: Callable[[], object], check: Callable[[object], object] | None = None,
         timeout: float | None = None, names: tuple[str, ...] = ()) -> None:
    """A large problem: an answer within the time limit, or a refusal naming its option.

    A hard limit (no option can lift it) counts as clear when its message says so.
    """
    CASES.append(Case(name, run, "size", ("allow_large", "no option lifts it", *names), check,
                      timeout, refuse_ok=True))


# ----------------------------------------------------------------------- fixtures
def rep():
    return examples.repaired()


def sys3():
    return examples.repaired().system


def paper_sys():
    return examples.paper().system


def cert3(structure="kron"):
    return lmi.check(sys3(), 0.1, rep().mu, "sound", structure).certificate


def x0():
    return np.array(examples.X0)


def verdict_status(v):
    return v.status


def certainly_stable(roots) -> bool:
    v = getattr(roots, "verdict", None)
    if v is not None and not callable(v):
        return v.holds is True
    return bool(roots.stable)


def ring(N, n=2):
    A = np.array([[0.0, 1.0], [-1.0, -1.0]]) if n == 2 else np.array([[-1.0]])
    B = np.eye(n)
    K = 0.3 * np.eye(n)
    return ll.MultiAgentSystem(A, B, K, graphs.ring(N))


def unstable_agents(n=1):
    """Unstable agents (A not Hurwitz) whose relative state converges."""
    if n == 1:
        return ll.MultiAgentSystem([[0.3]], [[1.0]], [[1.0]], graphs.undirected_path(3))
    A = np.array([[0.1, 1.0], [-1.0, 0.1]])
    return ll.MultiAgentSystem(A, np.eye(2), np.eye(2), graphs.undirected_path(3))


def same(reference: Callable[[], object]) -> Callable[[object], object]:
    """The answer must equal the answer of ``reference()`` (arrays, floats, verdicts)."""
    def check(value):
        ref = reference()
        try:
            if isinstance(ref, (float, int, np.floating)):
                return bool(float(value) == float(ref) or (math.isnan(ref) and math.isnan(value)))
            if isinstance(ref, np.ndarray):
                return bool(np.array_equal(np.asarray(value), ref))
            for attr in ("feasible", "status", "holds", "abscissa", "residual"):
                if hasattr(ref, attr):
                    a, b = getattr(value, attr), getattr(ref, attr)
                    if isinstance(a, float):
                        return a == b or abs(a - b) <= 1e-9 * max(1, abs(b))
                    return a == b
            return repr(value) == repr(ref)
        except Exception as exc:  # a different type of answer
            return f"cannot compare with the reference: {exc}"
    return check


# ------------------------------------------------------------------ 1. Example for a system
def _example_cases() -> None:
    mu = (0.7, 0.8, 0.9)
    calls = {
        "lemma1.verify_lemma1": (lambda s: lemma1.verify_lemma1(s).holds),
        "lemma1.mode_decomposition": (lambda s: lemma1.mode_decomposition(s).abscissae),
        "protocol.control_inputs": (lambda s: protocol.control_inputs(s, np.ones((3, 3, 2)))),
        "protocol.agent_derivatives": (
            lambda s: protocol.agent_derivatives(s, np.ones((3, 2)), np.ones((3, 3, 2)))),
        "hypotheses.report": (lambda s: [v.holds for v in hypotheses.report(s).values()]),
        "theorem1.xi_matrix": (lambda s: theorem1.xi_matrix(s)),
        "theorem1.model": (lambda s: sorted(theorem1.model(s).matrices)),
        "theorem1.blocks": (lambda s: theorem1.blocks(s, cert3(), [0.1] * 3, list(mu)).M),
        "lmi.check": (lambda s: lmi.check(s, 0.1, mu).feasible),
        "lmi.Theorem1": (lambda s: lmi.Theorem1(s, "sound").check(0.1, mu).feasible),
        "lmi.compiled": (lambda s: lmi.compiled(s).check(0.1, mu).feasible),
        "lmi.verify": (lambda s: lmi.verify(s, cert3(), 0.1, mu, "sound").passed),
        "lmi.validate_mu": (lambda s: lmi.validate_mu(s, 0.5)),
        "lmi.validate_taubar": (lambda s: lmi.validate_taubar(s, 0.5)),
        "lmi.max_delay": (lambda s: lmi.max_delay(s, mu, variant="sound", tol=0.05)),
        "lmi.max_delay_edge": (lambda s: lmi.max_delay_edge(s, mu, 0, variant="sound", tol=0.05)),
        "lmi.region": (lambda s: lmi.region(s, mu, n_rays=2, variant="sound", tol=0.05).radii),
        "simulation.simulate": (lambda s: simulation.simulate(s, [0.1] * 3, x0(), 2.0).x[-1]),
        "simulation.network_coupling": (lambda s: simulation.network_coupling(s).coef),
        "spectrum.characteristic_roots": (lambda s: spectrum.characteristic_roots(s, 0.1).roots),
        "spectrum.rightmost_roots": (lambda s: spectrum.rightmost_roots(s, 0.1)),
        "spectrum.spectral_abscissa": (lambda s: spectrum.spectral_abscissa(s, 0.1)),
        "spectrum.delay_margin": (lambda s: float(spectrum.delay_margin(s))),
        "spectrum.stable_region": (
            lambda s: spectrum.stable_region(s, [0, 0.1], [0, 0.1]).abscissa),
        "crossings.ray_crossings": (lambda s: crossings.ray_crossings(s)[1]),
        "crossings.uniform_delay_margin": (lambda s: float(crossings.uniform_delay_margin(s)[0])),
        "crossings.as_dde": (lambda s: crossings.as_dde(s).A0),
        "conservatism.compare": (lambda s: conservatism.compare(
            s, variants=("sound",), structures=("kron",), tol=0.05).rays[0].bounds),
        "conservatism.worst_in_box": (lambda s: conservatism.worst_in_box(s, [0.1] * 3).abscissa),
        "regions.slice_regions": (lambda s: regions.slice_regions(
            s, mu, n_rays=2, forms=[("sound", "kron")], tol=0.05).exact),
    }
    for name, call in calls.items():
        def check(value, call=call):
            ref = call(sys3())
            if isinstance(ref, np.ndarray):
                return bool(np.allclose(np.asarray(value), ref, equal_nan=True))
            if isinstance(ref, float):
                return value == ref or abs(value - ref) <= 1e-9
            return bool(value == ref)
        good(f"{name}(Example)", lambda call=call: call(rep()), check, ".system")


# ------------------------------------------------------------------------ 2. bad inputs
def _model_cases() -> None:
    A, B, K, adj = examples.A_PAPER, examples.B_PAPER, examples.K_PAPER, graphs.paper_graph()
    M = ll.MultiAgentSystem
    bad("MultiAgentSystem(A=NaN)", lambda: M([[np.nan, 0], [0, 1]], B, K, adj), "A")
    bad("MultiAgentSystem(A=inf)", lambda: M([[np.inf, 0], [0, 1]], B, K, adj), "A")
    bad("MultiAgentSystem(A non-square)", lambda: M(np.ones((2, 3)), B, K, adj), "A")
    bad("MultiAgentSystem(A='x')", lambda: M("x", B, K, adj), "A")
    bad("MultiAgentSystem(A=None)", lambda: M(None, B, K, adj), "A")
    bad("MultiAgentSystem(A 3-D)", lambda: M(np.ones((2, 2, 2)), B, K, adj), "A")
    bad("MultiAgentSystem(A 0x0)", lambda: M(np.zeros((0, 0)), B, K, adj), "A")
    bad("MultiAgentSystem(A complex)", lambda: M([[1j, 0], [0, 1]], B, K, adj), "A")
    bad("MultiAgentSystem(A ragged)", lambda: M([[1, 2], [3]], B, K, adj), "A")
    bad("MultiAgentSystem(B rows)", lambda: M(A, np.ones((3, 1)), K, adj), "B")
    bad("MultiAgentSystem(B=NaN)", lambda: M(A, [[np.nan], [0]], K, adj), "B")
    bad("MultiAgentSystem(K shape)", lambda: M(A, B, np.ones((2, 2)), adj), "K")
    bad("MultiAgentSystem(K='a')", lambda: M(A, B, "a", adj), "K")
    bad("MultiAgentSystem(adj negative)", lambda: M(A, B, K, -adj), "adjacency", "weight")
    bad("MultiAgentSystem(adj self-loop)", lambda: M(A, B, K, np.eye(3)), "self-loop")
    bad("MultiAgentSystem(adj non-square)", lambda: M(A, B, K, np.ones((2, 3))), "adjacency")
    bad("MultiAgentSystem(adj NaN)", lambda: M(A, B, K, np.full((3, 3), np.nan)), "adjacency")
    bad("MultiAgentSystem(adj 1-D)", lambda: M(A, B, K, np.ones(3)), "adjacency")
    bad("MultiAgentSystem(adj dict)", lambda: M(A, B, K, {"a": 1}), "adjacency")
    bad("MultiAgentSystem.replace(bad key)", lambda: sys3().replace(C=1), "replace")
    bad("LinearDDE(A0 non-square)", lambda: dde.LinearDDE(np.ones((2, 3)), np.ones((1, 2, 3))),
        "A0")
    bad("LinearDDE(Ak shape)", lambda: dde.LinearDDE(np.eye(2), np.ones((1, 3, 3))), "Ak")
    bad("LinearDDE(A0 NaN)", lambda: dde.LinearDDE([[np.nan]], [[[1.0]]]), "A0")
    bad("LinearDDE.rhs(shape)", lambda: dde.LinearDDE([[1.0]], [[[1.0]]]).rhs([1, 2], [[1]]), "x")


def _graph_cases() -> None:
    adj = graphs.paper_graph()
    bad("from_edges((1.5, 0))", lambda: graphs.from_edges([(1.5, 0)], 2), "edge", "label",
        "integer")
    bad("from_edges((1, 0.5))", lambda: graphs.from_edges([(1, 0.5)], 2), "edge", "label",
        "integer")
    bad("from_edges(negative label)", lambda: graphs.from_edges([(-1, 0)], 3), "label", "edge")
    bad("from_edges(N=0)", lambda: graphs.from_edges([], 0), "N")
    bad("from_edges(N='3')", lambda: graphs.from_edges([(1, 0)], "3"), "N")
    bad("from_edges(N=2.5)", lambda: graphs.from_edges([(1, 0)], 2.5), "N")
    good("from_edges(N=3.0)", lambda: graphs.from_edges([(1, 0)], 3.0),
         same(lambda: graphs.from_edges([(1, 0)], 3)), "N")
    bad("from_edges(weights length)", lambda: graphs.from_edges([(1, 0)], 2, [1, 2]), "weight")
    bad("from_edges(weights NaN)", lambda: graphs.from_edges([(1, 0)], 2, [np.nan]), "weight",
        "adjacency")
    bad("from_edges(weights negative)", lambda: graphs.from_edges([(1, 0)], 2, [-1]), "weight")
    bad("from_edges(triple)", lambda: graphs.from_edges([(1, 0, 2)], 3), "pair", "edge")
    bad("from_edges(edge 'ab')", lambda: graphs.from_edges(["ab"], 3), "edge", "pair", "label")
    bad("from_edges(duplicate)", lambda: graphs.from_edges([(1, 0), (1, 0)], 2), "twice")
    bad("from_neighbours(1.5)", lambda: graphs.from_neighbours({1: [0.5]}, 2), "label", "edge",
        "integer", "neighbour")
    for fam in ("directed_path", "undirected_path", "directed_ring", "undirected_ring", "star",
                "complete", "random_digraph"):
        f = getattr(graphs, fam)
        good(f"{fam}(N=4.0)", lambda f=f: f(4.0), same(lambda f=f: f(4)), "N")
        bad(f"{fam}(N=2.5)", lambda f=f: f(2.5), "N")
        bad(f"{fam}(N='4')", lambda f=f: f("4"), "N")
        bad(f"{fam}(N=-1)", lambda f=f: f(-1), "N")
    bad("random_digraph(p=1.5)", lambda: graphs.random_digraph(4, 1.5), "p")
    bad("random_digraph(p=NaN)", lambda: graphs.random_digraph(4, np.nan), "p")
    bad("reachable_from(source=-1)", lambda: graphs.reachable_from(adj, -1), "source", "agent")
    bad("reachable_from(source=3)", lambda: graphs.reachable_from(adj, 3), "source", "agent")
    bad("reachable_from(source=1.5)", lambda: graphs.reachable_from(adj, 1.5), "source", "agent")
    bad("laplacian(NaN)", lambda: graphs.laplacian(np.full((2, 2), np.nan)), "adjacency")
    bad("procedure1_edges('x')", lambda: graphs.procedure1_edges("x"), "adjacency")
    bad("edge_laplacians(3-D)", lambda: graphs.edge_laplacians(np.ones((2, 2, 2))), "adjacency")


def _lemma1_cases() -> None:
    s = sys3()
    for f in ("U", "W"):
        fn = getattr(lemma1, f)
        bad(f"lemma1.{f}(N=0)", lambda fn=fn: fn(0), "N")
        bad(f"lemma1.{f}(N=-2)", lambda fn=fn: fn(-2), "N")
        bad(f"lemma1.{f}(N=2.5)", lambda fn=fn: fn(2.5), "N")
    bad("to_relative(1-D)", lambda: lemma1.to_relative([1.0, 2.0]), "x")
    bad("to_relative('x')", lambda: lemma1.to_relative("ab"), "x")
    bad("from_relative(1-D)", lambda: lemma1.from_relative([1.0]), "z")
    bad("from_relative(x1 shape)", lambda: lemma1.from_relative(np.ones((2, 2)), [1, 2, 3]), "x1")
    bad("reduced_laplacians('x')", lambda: lemma1.reduced_laplacians("x"), "edge_laplacians",
        "laplacian")
    bad("verify_lemma1(trials=0)", lambda: lemma1.verify_lemma1(s, trials=0), "trials")
    bad("verify_lemma1(trials=-1)", lambda: lemma1.verify_lemma1(s, trials=-1), "trials")
    bad("verify_lemma1(trials=2.5)", lambda: lemma1.verify_lemma1(s, trials=2.5), "trials")
    bad("verify_lemma1(system=None)", lambda: lemma1.verify_lemma1(None), "system")
    bad("mode_decomposition(None)", lambda: lemma1.mode_decomposition(None), "system")


def _protocol_cases() -> None:
    s = sys3()
    bad("control_inputs(shape)", lambda: protocol.control_inputs(s, np.ones((3, 2))), "x_delayed")
    bad("control_inputs(NaN)", lambda: protocol.control_inputs(s, np.full((3, 3, 2), np.nan)),
        "x_delayed")
    bad("agent_derivatives(x shape)",
        lambda: protocol.agent_derivatives(s, np.ones(3), np.ones((3, 3, 2))), "x")
    bad("control_inputs(system=None)", lambda: protocol.control_inputs(None, np.ones((3, 3, 2))),
        "system")


def _hypotheses_cases() -> None:
    bad("report(None)", lambda: hypotheses.report(None), "system")
    bad("report('s')", lambda: hypotheses.report("s"), "system")
    bad("is_hurwitz('x')", lambda: hypotheses.is_hurwitz("x"), "M", "matrix")
    bad("is_hurwitz(non-square)", lambda: hypotheses.is_hurwitz(np.ones((2, 3))), "M", "square")
    bad("stabilizable(B rows)", lambda: hypotheses.stabilizable(np.eye(2), np.ones((3, 1))), "B")
    bad("common_lyapunov(BK shape)",
        lambda: hypotheses.common_lyapunov(np.eye(2), np.eye(3), [1.0]), "BK")
    # A Hurwitz, no spanning tree: consensus without delay (every x_i -> 0)
    hurwitz_forest = ll.MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))

    def forest_check(rep_):
        v = rep_["zero_delay_consensus"]
        text = getattr(v, "sentence", getattr(v, "detail", ""))
        if v.holds is not True:
            return "says no consensus without delay although every x_i -> 0 (A Hurwitz)"
        return "whatever K" not in text or "claims failure whatever K is"
    good("report(A Hurwitz, no spanning tree)", lambda: hypotheses.report(hurwitz_forest),
         forest_check)

    def pairing(rep_):
        s = paper_sys()
        modes = lemma1.mode_decomposition(s)
        v = rep_["zero_delay_consensus"]
        text = getattr(v, "sentence", getattr(v, "detail", ""))
        labels = [num(float(np.real(lam))) for lam in modes.laplacian_eigenvalues]
        for i, lab in enumerate(labels):
            start = text.find(lab)
            if start < 0:
                return f"lambda {lab} missing from {text!r}"
            rest = text[start + len(lab):]
            stops = [rest.find(o) for o in labels if o != lab and rest.find(o) >= 0]
            segment = rest[:min(stops)] if stops else rest
            if num(float(modes.abscissae[i])) not in segment:
                return f"lambda = {lab} is not followed by its own max Re: {text!r}"
        return True
    good("report: each lambda with its own eigenvalues", lambda: hypotheses.report(paper_sys()),
         pairing)
    good("num(-7.45e-9) keeps its sign", lambda: num(-7.45e-9), lambda s: s.startswith("-"))
    good("num(3e-9) is not 0", lambda: num(3e-9), lambda s: s != "0")


def _theorem1_cases() -> None:
    s, mu = sys3(), (0.7, 0.8, 0.9)
    good("blocks(scalar taubar, mu)", lambda: theorem1.blocks(s, cert3(), 0.1, 0.5).M,
         same(lambda: theorem1.blocks(s, cert3(), [0.1] * 3, [0.5] * 3).M), "taubar", "mu")
    bad("blocks(taubar length)", lambda: theorem1.blocks(s, cert3(), [0.1, 0.1], mu), "taubar")
    bad("blocks(taubar NaN)", lambda: theorem1.blocks(s, cert3(), [np.nan] * 3, mu), "taubar")
    bad("blocks(mu 'a')", lambda: theorem1.blocks(s, cert3(), [0.1] * 3, "a"), "mu")
    bad("blocks(variant)", lambda: theorem1.blocks(s, cert3(), [0.1] * 3, mu, "x"), "variant")
    bad("blocks(certificate None)", lambda: theorem1.blocks(s, None, [0.1] * 3, mu),
        "certificate")
    bad("model(variant)", lambda: theorem1.model(s, "x"), "variant")
    bad("model(structure)", lambda: theorem1.model(s, "paper", "x"), "structure")
    bad("xi_matrix(None)", lambda: theorem1.xi_matrix(None), "system")
    bad("pairs(-1)", lambda: theorem1.pairs(-1), "r")


def _lmi_cases() -> None:
    s, mu = sys3(), (0.7, 0.8, 0.9)
    bad("check(taubar NaN)", lambda: lmi.check(s, np.nan, mu), "taubar")
    bad("check(taubar inf)", lambda: lmi.check(s, np.inf, mu), "taubar")
    bad("check(taubar -1)", lambda: lmi.check(s, -1.0, mu), "taubar")
    bad("check(taubar length)", lambda: lmi.check(s, [0.1, 0.1], mu), "taubar")
    bad("check(taubar 'a')", lambda: lmi.check(s, "a", mu), "taubar")
    bad("check(taubar None)", lambda: lmi.check(s, None, mu), "taubar")
    bad("check(mu 1)", lambda: lmi.check(s, 0.1, 1.0), "mu")
    bad("check(mu -0.1)", lambda: lmi.check(s, 0.1, -0.1), "mu")
    bad("check(mu NaN)", lambda: lmi.check(s, 0.1, np.nan), "mu")
    bad("check(mu 2-D)", lambda: lmi.check(s, 0.1, np.ones((3, 3)) * 0.5), "mu")
    bad("check(variant)", lambda: lmi.check(s, 0.1, mu, "papr"), "variant")
    bad("check(structure)", lambda: lmi.check(s, 0.1, mu, "paper", "kronn"), "structure")
    bad("check(system None)", lambda: lmi.check(None, 0.1, mu), "system")
    bad("check(N = 1)", lambda: lmi.check(ll.MultiAgentSystem([[1.0]], [[1.0]], [[1.0]],
                                                              [[0.0]]), 0.1, 0.5), "agent")
    good("check(taubar 1e-170) like taubar 0", lambda: lmi.check(s, 1e-170, mu, "sound").feasible,
         lambda f: f == lmi.check(s, 0.0, mu, "sound").feasible)
    good("check(taubar 1e-200) like taubar 0", lambda: lmi.check(s, 1e-200, mu).feasible,
         lambda f: f == lmi.check(s, 0.0, mu).feasible)
    good("check(taubar 1e5) not certified", lambda: lmi.check(s, 1e5, mu, "sound"),
         lambda r: r.feasible is False)
    bad("max_delay(tol 0)", lambda: lmi.max_delay(s, mu, tol=0.0), "tol")
    bad("max_delay(tol NaN)", lambda: lmi.max_delay(s, mu, tol=np.nan), "tol")
    bad("max_delay(alpha_max 0)", lambda: lmi.max_delay(s, mu, alpha_max=0.0), "alpha_max")
    bad("max_delay(alpha_max -1)", lambda: lmi.max_delay(s, mu, alpha_max=-1.0), "alpha_max")
    bad("max_delay(alpha_max NaN)", lambda: lmi.max_delay(s, mu, alpha_max=np.nan), "alpha_max")
    exact = float(spectrum.delay_margin(sys3()))
    good("max_delay(alpha_max certified)", lambda: lmi.max_delay(s, mu, variant="sound",
                                                                 alpha_max=1e-3),
         lambda a: (math.isfinite(a) and a <= exact) or f"returned {a} (exact limit {exact})")
    bad("max_delay(direction zeros)", lambda: lmi.max_delay(s, mu, [0, 0, 0]), "direction")
    bad("max_delay(direction NaN)", lambda: lmi.max_delay(s, mu, [np.nan, 1, 1]), "direction")
    bad("max_delay(direction negative)", lambda: lmi.max_delay(s, mu, [-1, 1, 1]), "direction")
    bad("max_delay(direction length)", lambda: lmi.max_delay(s, mu, [1, 1]), "direction")
    bad("max_delay_edge(k=-1)", lambda: lmi.max_delay_edge(s, mu, -1), "k", "edge")
    bad("max_delay_edge(k=3)", lambda: lmi.max_delay_edge(s, mu, 3), "k", "edge")
    bad("max_delay_edge(k=1.5)", lambda: lmi.max_delay_edge(s, mu, 1.5), "k", "edge")
    bad("max_delay_edge(k='a')", lambda: lmi.max_delay_edge(s, mu, "a"), "k", "edge")
    bad("max_delay_edge(grid=0)", lambda: lmi.max_delay_edge(s, mu, 0, grid=0), "grid")
    bad("max_delay_edge(variant)", lambda: lmi.max_delay_edge(s, mu, 0, variant="x"), "variant")
    good("max_delay_edge(alpha_max certified)",
         lambda: lmi.max_delay_edge(s, mu, 0, variant="sound", alpha_max=1e-3),
         lambda a: math.isfinite(a) or f"returned {a}")
    bad("region(k1 = k2)", lambda: lmi.region(s, mu, 0, 0), "k1", "k2", "edge")
    bad("region(k1=0.5)", lambda: lmi.region(s, mu, 0.5, 1, n_rays=2), "k1", "edge")
    bad("region(k1=-1)", lambda: lmi.region(s, mu, -1, 1, n_rays=2), "k1", "edge")
    bad("region(n_rays=0)", lambda: lmi.region(s, mu, n_rays=0), "n_rays")
    bad("region(n_rays=-1)", lambda: lmi.region(s, mu, n_rays=-1), "n_rays")
    bad("region(n_rays=2.5)", lambda: lmi.region(s, mu, n_rays=2.5), "n_rays")
    bad("region(tol=0)", lambda: lmi.region(s, mu, n_rays=2, tol=0.0), "tol")
    bad("region(alpha_max=-1)", lambda: lmi.region(s, mu, n_rays=2, alpha_max=-1.0), "alpha_max")

    def nonsym():
        c = cert3()
        P = c.P.copy()
        P[0, 1] += 0.5
        return theorem1.Certificate(P, c.Q, c.R, c.S, c.structure)

    def nan_cert():
        c = cert3()
        return theorem1.Certificate(np.full_like(c.P, np.nan), c.Q, c.R, c.S, c.structure)

    def short_cert():
        c = cert3()
        return theorem1.Certificate(c.P, c.Q[:2], c.R, c.S, c.structure)

    def shape_cert():
        c = cert3()
        return theorem1.Certificate(np.eye(3), c.Q, c.R, c.S, c.structure)

    def tiny_asym_cert():
        c = cert3()
        P = c.P.copy()
        P[0, 1] += 1e-12 * np.abs(P).max()  # asymmetry at rounding level is fine
        return theorem1.Certificate(P, c.Q, c.R, c.S, c.structure)

    bad("verify(non-symmetric P)", lambda: lmi.verify(s, nonsym(), 0.1, mu, "sound"),
        "symmetric")
    bad("verify(NaN certificate)", lambda: lmi.verify(s, nan_cert(), 0.1, mu, "sound"),
        "finite", "NaN", "certificate")
    bad("verify(missing Q)", lambda: lmi.verify(s, short_cert(), 0.1, mu, "sound"), "Q",
        "certificate")
    bad("verify(P wrong shape)", lambda: lmi.verify(s, shape_cert(), 0.1, mu, "sound"), "P",
        "shape", "certificate")
    bad("verify(certificate None)", lambda: lmi.verify(s, None, 0.1, mu), "certificate")
    good("verify(rounding-level asymmetry)",
         lambda: lmi.verify(s, tiny_asym_cert(), 0.1, mu, "sound").passed, lambda p: p is True)
    good("Theorem1(max_iter=1): unknown", lambda: lmi.Theorem1(s, "sound", max_iter=1).check(
        0.1, mu), lambda r: (not r.feasible and not r.decided
                             and r.verdict.holds is None) or r.verdict.status)


def _delay_cases() -> None:
    bad("Constant(NaN)", lambda: delays.Constant(np.nan), "delay")
    bad("Constant(-1)", lambda: delays.Constant(-1.0), "delay")
    bad("Constant('a')", lambda: delays.Constant("a"), "delay")
    bad("Sinusoidal(negative)", lambda: delays.Sinusoidal(0.1, 0.2, 1.0), "negative", "mean")
    bad("Sinusoidal(frequency -1)", lambda: delays.Sinusoidal(0.3, 0.1, -1.0), "frequency")
    bad("Sawtooth(high < low)", lambda: delays.Sawtooth(0.2, 0.1, 1.0), "high")
    bad("Sawtooth(rate 0)", lambda: delays.Sawtooth(0.1, 0.2, 0.0), "rate")
    bad("RandomPiecewiseLinear(max_rate -1)",
        lambda: delays.RandomPiecewiseLinear(0.0, 1.0, -1.0), "max_rate")
    bad("RandomPiecewiseLinear(segment 0)",
        lambda: delays.RandomPiecewiseLinear(0.0, 1.0, 0.5, segment=0.0), "segment")
    bad("Sampled(raising callable)", lambda: delays.Sampled(boom, 10.0), "user-boom")
    bad("Sampled(negative callable)", lambda: delays.Sampled(lambda t: -1.0 + 0 * t, 10.0),
        "negative")
    bad("Sampled(NaN callable)", lambda: delays.Sampled(lambda t: np.nan + 0 * t, 10.0),
        "finite")
    bad("Sampled(t_end NaN)", lambda: delays.Sampled(lambda t: 0.1, np.nan), "t_end")
    bad("Sampled(samples 2)", lambda: delays.Sampled(lambda t: 0.1, 1.0, samples=2), "samples")
    bad("Sampled(not callable)", lambda: delays.Sampled(3, 1.0), "callable")
    bad("as_profile('abc')", lambda: delays.as_profile("abc"), "delay")
    bad("as_profile(callable, no t_end)", lambda: delays.as_profile(lambda t: 0.1), "t_end")
    bad("as_profile(True)", lambda: delays.as_profile(True), "delay")
    bad("as_profiles(length)", lambda: delays.as_profiles([0.1, 0.2], 3), "delays")
    bad("as_profiles(scalar)", lambda: delays.as_profiles(0.1, 3), "delays")
    bad("fits(taubar NaN)", lambda: delays.fits([0.1] * 3, [np.nan] * 3, [0.5] * 3), "taubar")
    bad("fits(lengths)", lambda: delays.fits([0.1] * 3, [0.1] * 2, [0.5] * 3), "taubar", "mu")
    bad("Constant.fits(mu NaN)", lambda: delays.Constant(0.1).fits(0.2, np.nan), "mu")
    bad("delay_profile(kind)", lambda: examples.delay_profile(0.1, "x", 0.1), "kind")
    bad("delay_profile(tau NaN)", lambda: examples.delay_profile(np.nan, "constant", 0.1),
        "tau", "delay")
    bad("delay_profiles(rates length)",
        lambda: examples.delay_profiles([0.1, 0.1, 0.1], "time-varying", [0.1, 0.2]), "rates")


def _simulation_cases() -> None:
    s = sys3()
    sim = simulation.simulate
    bad("simulate(x0 shape)", lambda: sim(s, [0.1] * 3, np.ones((2, 2)), 1.0), "x0")
    bad("simulate(x0 NaN)", lambda: sim(s, [0.1] * 3, np.full((3, 2), np.nan), 1.0), "x0")
    bad("simulate(t_end 0)", lambda: sim(s, [0.1] * 3, x0(), 0.0), "t_end")
    bad("simulate(t_end NaN)", lambda: sim(s, [0.1] * 3, x0(), np.nan), "t_end")
    bad("simulate(t_end inf)", lambda: sim(s, [0.1] * 3, x0(), np.inf), "t_end")
    bad("simulate(dt 0)", lambda: sim(s, [0.1] * 3, x0(), 1.0, dt=0.0), "dt")
    bad("simulate(dt NaN)", lambda: sim(s, [0.1] * 3, x0(), 1.0, dt=np.nan), "dt")
    bad("simulate(delays length)", lambda: sim(s, [0.1] * 2, x0(), 1.0), "delays", "delay")
    bad("simulate(delay NaN)", lambda: sim(s, [np.nan, 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay -1)", lambda: sim(s, [-1.0, 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay 'a')", lambda: sim(s, ["a", 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay raising)", lambda: sim(s, [boom, 0.1, 0.1], x0(), 1.0), "user-boom")
    bad("simulate(history not callable)", lambda: sim(s, [0.1] * 3, x0(), 1.0, history=3),
        "history")
    bad("simulate(history raising)", lambda: sim(s, [0.1] * 3, x0(), 1.0, history=boom),
        "history", "user-boom")
    bad("simulate(history shape)", lambda: sim(s, [0.1] * 3, x0(), 1.0,
                                               history=lambda t: np.ones(2)), "history")
    bad("simulate(size_cap -1)", lambda: sim(s, [0.1] * 3, x0(), 1.0, size_cap=-1.0), "size_cap")
    bad("simulate(system None)", lambda: sim(None, [0.1] * 3, x0(), 1.0), "system")
    bad("simulate_dde(dde None)", lambda: simulation.simulate_dde(None, [0.1], [1.0], 1.0), "dde")
    bad("consensus_verdict(shapes)", lambda: simulation.consensus_verdict([0, 1, 2], [1, 2]),
        "t", "error")
    bad("Trajectory.at(outside)", lambda: sim(s, [0.1] * 3, x0(), 1.0).at(2.0), "times")

    def converging_like_exact(system, taus):
        def check(traj):
            a = spectrum.spectral_abscissa(system, taus)
            want = "converging" if a < 0 else "diverging"
            got = traj.verdict().status
            return got == want or f"verdict {got!r}, exact spectral abscissa {a:.3g}"
        return check

    ua = unstable_agents(1)
    good("simulate(unstable agents, z converges, t=60)",
         lambda: sim(ua, [0.1] * ua.r, np.array([[1.0], [-0.5], [2.0]]), 60.0),
         converging_like_exact(ua, 0.1))
    good("simulate(unstable agents, z converges, t=100: past the |x| cap)",
         lambda: sim(ua, [0.1] * ua.r, np.array([[1.0], [-0.5], [2.0]]), 100.0),
         converging_like_exact(ua, 0.1))
    ua2 = unstable_agents(2)
    good("simulate(unstable oscillators, z converges)",
         lambda: sim(ua2, [0.05] * ua2.r, np.array([[1.0, 0], [0, 1], [-1, 0.5]]), 80.0),
         converging_like_exact(ua2, 0.05))
    good("simulate(overflow: size_cap 1e308)",
         lambda: sim(paper_sys(), [0.0] * 3, x0(), 1000.0, size_cap=1e308),
         lambda tr: tr.verdict().status != "converging" or "overflow called converging")
    t = np.linspace(0, 10, 101)
    good("consensus_verdict(error overflows to inf)",
         lambda: simulation.consensus_verdict(t, np.where(t < 9, np.exp(t), np.inf)),
         lambda v: v.status != "converging" or "inf called converging")
    good("consensus_verdict(NaN error)",
         lambda: simulation.consensus_verdict(t, np.where(t < 9, np.exp(t), np.nan)),
         lambda v: v.status != "converging" or "NaN called converging")
    good("consensus_verdict(stopped, decaying)",
         lambda: simulation.consensus_verdict(t, np.exp(-t), stopped=True),
         lambda v: v.status != "diverging" or "a decaying error called diverging")
    good("simulate(delays 1e3, t_end 5)", lambda: sim(s, [1e3] * 3, x0(), 5.0),
         lambda tr: bool(np.all(np.isfinite(tr.x))) and tr.t[-1] == 5.0, "delay")
    good("simulate(delays 1e5, t_end 5)", lambda: sim(s, [1e5] * 3, x0(), 5.0),
         lambda tr: bool(np.all(np.isfinite(tr.x))) and tr.t[-1] == 5.0, "delay")
    size("simulate(t_end 1e5)", lambda: sim(s, [0.1] * 3, x0(), 1e5),
         lambda tr: tr.t[-1] == 1e5)
    size("simulate(N = 300 ring, t_end 50)", lambda: sim(ring(300), [0.1] * 300,
                                                         np.ones((300, 2)), 50.0))
    size("Trajectory.estimate_error (t_end 2e4)",
         lambda: sim(s, [0.1] * 3, x0(), 2e4).estimate_error())


def _exact_cases() -> None:
    s = sys3()
    cr = spectrum.characteristic_roots
    bad("characteristic_roots(delay NaN)", lambda: cr(s, np.nan), "delay")
    bad("characteristic_roots(delay -1)", lambda: cr(s, -1.0), "delay")
    bad("characteristic_roots(delays length)", lambda: cr(s, [0.1, 0.1]), "delay")
    bad("characteristic_roots(k=0)", lambda: cr(s, 0.1, 0), "k")
    bad("characteristic_roots(k=2.5)", lambda: cr(s, 0.1, 2.5), "k")
    bad("characteristic_roots(k='a')", lambda: cr(s, 0.1, "a"), "k")
    bad("characteristic_roots(nodes=1)", lambda: cr(s, 0.1, nodes=1), "nodes")
    bad("characteristic_roots(nodes=20.5)", lambda: cr(s, 0.1, nodes=20.5), "nodes")
    bad("characteristic_roots(system None)", lambda: cr(None, 0.1), "system", "MultiAgentSystem")
    bad("characteristic_roots(N = 1)", lambda: cr(ll.MultiAgentSystem([[1.0]], [[1.0]], [[1.0]],
                                                                      [[0.0]]), []), "agent")
    good("characteristic_roots(delays 1e3)", lambda: cr(s, 1e3), lambda r: bool(
        np.all(np.isfinite(r.roots))), "delay")
    good("characteristic_roots(delays 1e5)", lambda: cr(s, 1e5), lambda r: bool(
        np.all(np.isfinite(r.roots))), "delay")
    good("spectral_abscissa(delays 1e4)", lambda: spectrum.spectral_abscissa(s, 1e4),
         lambda a: math.isfinite(a), "delay")
    # on the imaginary axis: never "stable"
    at_margin = dde.LinearDDE([[0.0]], [[[-1.0]]])
    good("characteristic_roots(x' = -x(t - pi/2)): not stable",
         lambda: cr(at_margin, math.pi / 2), lambda r: not certainly_stable(r) or
         f"called stable, abscissa {r.abscissa:.3g}")
    rng = np.random.default_rng(1)
    T = rng.standard_normal((2, 2))
    osc = T @ np.array([[0.0, 1.0], [-1.0, 0.0]]) @ np.linalg.inv(T)
    good("characteristic_roots(undamped oscillator)",
         lambda: cr(dde.LinearDDE(osc, np.zeros((1, 2, 2))), 0.3),
         lambda r: not certainly_stable(r) or f"called stable, abscissa {r.abscissa:.3g}")
    good("characteristic_roots(oscillator with a null delayed term)",
         lambda: cr(dde.LinearDDE(osc, 1e-300 * np.ones((1, 2, 2))), 0.3),
         lambda r: not certainly_stable(r) or f"called stable, abscissa {r.abscissa:.3g}")
    margin = float(crossings.uniform_delay_margin(s)[0])
    good("characteristic_roots(repaired at its exact uniform margin)",
         lambda: cr(s, margin), lambda r: not certainly_stable(r) or
         f"called stable, abscissa {r.abscissa:.3g}")
    bad("delay_margin(direction zeros)", lambda: spectrum.delay_margin(s, [0, 0, 0]), "direction")
    bad("delay_margin(direction NaN)", lambda: spectrum.delay_margin(s, [np.nan, 1, 1]),
        "direction")
    bad("delay_margin(alpha_max -1)", lambda: spectrum.delay_margin(s, alpha_max=-1.0),
        "alpha_max")
    bad("delay_margin(alpha_max inf)", lambda: spectrum.delay_margin(s, alpha_max=np.inf),
        "alpha_max")
    good("delay_margin(uniform) = per-mode route",
         lambda: float(spectrum.delay_margin(s)),
         lambda a: abs(a - margin) <= 1e-9 * margin or f"{a!r} vs {margin!r}")
    bad("stable_region(tau1 NaN)", lambda: spectrum.stable_region(s, [np.nan], [0.1]), "tau1")
    bad("stable_region(tau1 empty)", lambda: spectrum.stable_region(s, [], [0.1]), "tau1")
    bad("stable_region(tau2 negative)", lambda: spectrum.stable_region(s, [0.1], [-0.1]), "tau2")
    bad("stable_region(k1=-1)", lambda: spectrum.stable_region(s, [0.1], [0.1], -1, 1), "k1")
    bad("stable_region(k1=0.5)", lambda: spectrum.stable_region(s, [0.1], [0.1], 0.5, 1), "k1")
    bad("stable_region(base length)",
        lambda: spectrum.stable_region(s, [0.1], [0.1], base=[0.1, 0.1]), "base", "delay")
    bad("ray_crossings(alpha_max -1)", lambda: crossings.ray_crossings(s, alpha_max=-1.0),
        "alpha_max")
    bad("ray_crossings(alpha_max NaN)", lambda: crossings.ray_crossings(s, alpha_max=np.nan),
        "alpha_max")
    delay_indep = dde.LinearDDE([[-2.0]], [[[0.5]], [[0.5]]])
    size("ray_crossings(alpha_max inf, incommensurate, no crossing)",
         lambda: crossings.ray_crossings(delay_indep, [1.0, math.sqrt(2)], math.inf),
         names=("alpha_max",))
    good("uniform_delay_margin(N = 1)", lambda: crossings.uniform_delay_margin(
        ll.MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], [[0.0]])), lambda m: True, "agent",
        "N = 1", "system")
    bad("single_delay_crossings(shapes)",
        lambda: crossings.single_delay_crossings(np.eye(2), np.eye(3)), "A0", "A1")
    bad("single_delay_crossings(NaN)",
        lambda: crossings.single_delay_crossings([[np.nan]], [[1.0]]), "A0", "A1")
    bad("as_dde(None)", lambda: crossings.as_dde(None), "system", "MultiAgentSystem")
    bad("compare(directions empty)", lambda: conservatism.compare(s, []), "direction")
    bad("compare(mu 1.5)", lambda: conservatism.compare(s, mu=1.5), "mu")
    bad("compare(tol 0)", lambda: conservatism.compare(s, tol=0.0, variants=("sound",),
                                                       structures=("kron",)), "tol")
    bad("compare(variants)", lambda: conservatism.compare(s, variants=("x",)), "variant")
    bad("worst_in_box(points 1)", lambda: conservatism.worst_in_box(s, [0.1] * 3, 1), "points")
    bad("worst_in_box(points 2.5)", lambda: conservatism.worst_in_box(s, [0.1] * 3, 2.5),
        "points")
    bad("worst_in_box(taubar NaN)", lambda: conservatism.worst_in_box(s, [np.nan] * 3), "taubar",
        "delay")
    bad("worst_in_box(system None)", lambda: conservatism.worst_in_box(None, [0.1] * 3), "system")
    bad("slice_regions(n_rays 1)", lambda: regions.slice_regions(s, 0.5, n_rays=1), "n_rays")
    bad("slice_regions(k1 = k2)", lambda: regions.slice_regions(s, 0.5, 0, 0), "k1", "k2")
    bad("slice_regions(k1 0.5)", lambda: regions.slice_regions(s, 0.5, 0.5, 1, n_rays=2,
                                                               forms=[("sound", "kron")],
                                                               tol=0.05), "k1")
    bad("slice_regions(forms)", lambda: regions.slice_regions(s, 0.5, forms=[("x", "kron")]),
        "variant")
    bad("slice_regions(n_rays 'a')", lambda: regions.slice_regions(s, 0.5, n_rays="a"), "n_rays")


def _inequality_cases() -> None:
    f = inequalities.random_function("trigonometric", 2)
    bad("random_function(family)", lambda: inequalities.random_function("xx"), "family")
    bad("random_function(n=0)", lambda: inequalities.random_function(n=0), "n")
    bad("random_function(n=2.5)", lambda: inequalities.random_function(n=2.5), "n")
    bad("random_function(n='a')", lambda: inequalities.random_function(n="a"), "n")
    bad("affine_function(c NaN)", lambda: inequalities.affine_function([np.nan], [1.0]), "c")
    bad("affine_function(lengths)", lambda: inequalities.affine_function([1.0], [1.0, 2.0]),
        "c", "v")
    bad("jensen(gamma 0)", lambda: inequalities.jensen(f, 0.0), "gamma")
    bad("jensen(gamma NaN)", lambda: inequalities.jensen(f, np.nan), "gamma")
    bad("jensen(X not SPD)", lambda: inequalities.jensen(f, 1.0, -np.eye(2)), "X")
    bad("jensen(X shape)", lambda: inequalities.jensen(f, 1.0, np.eye(3)), "X")
    bad("jensen(X non-symmetric)", lambda: inequalities.jensen(f, 1.0, [[1, 1], [0, 1]]), "X")
    bad("jensen(t NaN)", lambda: inequalities.jensen(f, 1.0, None, np.nan), "t")
    bad("split_bound(h1 > h2)", lambda: inequalities.split_bound(f, 1.0, 0.5, 0.7), "h1", "h2")
    bad("split_bound(tau outside)", lambda: inequalities.split_bound(f, 0.1, 0.5, 0.7), "tau")
    bad("split_bound(h1 NaN)", lambda: inequalities.split_bound(f, np.nan, 0.5, 0.3), "h1")
    bad("quadratic_integral(a NaN)", lambda: inequalities.quadratic_integral(f, np.nan, 1.0),
        "interval", "a")
    bad("random_spd(n=0)", lambda: inequalities.random_spd(0), "n")
    bad("random_spd(condition NaN)", lambda: inequalities.random_spd(2, condition=np.nan),
        "condition")
    bad("jensen_matrix(X not SPD)", lambda: inequalities.jensen_matrix(-np.eye(2)), "X")
    bad("split_matrix(Y NaN)", lambda: inequalities.split_matrix([[np.nan]]), "Y")
    bad("from_callables(z raising)", lambda: inequalities.from_callables(boom, boom),
        "user-boom", "z")


def _size_cases() -> None:
    mu = 0.5
    size("characteristic_roots(ring N = 200)",
         lambda: spectrum.characteristic_roots(ring(200), 0.1, 1))
    size("delay_margin(ring N = 200)", lambda: float(spectrum.delay_margin(ring(200))))
    size("delay_margin(ring N = 200, non-uniform ray)",
         lambda: float(spectrum.delay_margin(ring(200), np.linspace(1, 2, 200))))
    size("lmi.check(ring N = 30)", lambda: lmi.check(ring(30), 0.1, mu).feasible)
    size("lmi.check(ring N = 200)", lambda: lmi.check(ring(200), 0.1, mu).feasible)
    size("lmi.max_delay(ring N = 12)", lambda: lmi.max_delay(ring(12), mu, variant="sound"))
    size("hypotheses.report(ring N = 400)", lambda: hypotheses.report(ring(400)))
    size("worst_in_box(points = 10)", lambda: conservatism.worst_in_box(sys3(), [0.2] * 3, 10))
    size("worst_in_box(points = 40)", lambda: conservatism.worst_in_box(sys3(), [0.2] * 3, 40))
    size("stable_region(200 x 200 grid)",
         lambda: spectrum.stable_region(sys3(), np.linspace(0, 0.5, 200),
                                        np.linspace(0, 0.5, 200)))
    size("compare(ring N = 15, every form)", lambda: conservatism.compare(ring(15), mu=mu))
    size("slice_regions(n_rays = 64)", lambda: regions.slice_regions(sys3(), mu, n_rays=64))
    size("lmi.region(n_rays = 200)", lambda: lmi.region(sys3(), mu, n_rays=200, variant="sound"))
    size("verify_lemma1(complete N = 60)",
         lambda: lemma1.verify_lemma1(ll.MultiAgentSystem(
             [[-1.0]], [[1.0]], [[1.0]], graphs.complete(60))).holds)


def build() -> list[Case]:
    for make in (_example_cases, _model_cases, _graph_cases, _lemma1_cases, _protocol_cases,
                 _hypotheses_cases, _theorem1_cases, _lmi_cases, _delay_cases,
                 _simulation_cases, _exact_cases, _inequality_cases, _size_cases):
        make()
    return CASES


# -------------------------------------------------------------------------- running
def _chain(exc: BaseException) -> list[BaseException]:
    out, seen = [], set()
    while exc is not None and id(exc) not in seen:
        out.append(exc)
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return out


def _names_in(exc: BaseException, names: tuple[str, ...]) -> bool:
    text = " ".join(str(e) for e in _chain(exc)).lower()
    if any(isinstance(e, UserBoom) for e in _chain(exc)) and "user-boom" in names:
        return True
    return any(n.lower() in text for n in names)


def classify(case: Case) -> tuple[str, str]:
    """Run one case here (in the child) and classify it."""
    try:
        value = case.run()
    except (ValueError, TypeError) as exc:
        msg = f"{type(exc).__name__}: {exc}"
        if case.kind == "bad":
            return ("clear" if _names_in(exc, case.names) else "obscure"), msg
        if case.refuse_ok and _names_in(exc, case.names):
            return "clear", "refused: " + msg
        return "obscure", msg
    except MemoryError:
        return "hang", "MemoryError (the memory limit was hit)"
    except UserBoom as exc:
        if case.kind == "bad" and "user-boom" in case.names:
            return "clear", f"the user's exception surfaced: {exc}"
        return "obscure", f"UserBoom: {exc}"
    except Exception as exc:
        if case.kind == "bad" and "user-boom" in case.names and _names_in(exc, case.names):
            return "clear", f"{type(exc).__name__}: {exc}"
        tb = traceback.extract_tb(exc.__traceback__)[-1]
        return "obscure", (f"{type(exc).__name__}: {exc} (at {os.path.basename(tb.filename)}:"
                           f"{tb.lineno})")
    if case.kind == "bad":
        return "silent wrong", f"returned {_short(value)}"
    if case.check is None:
        return "clear", f"answered: {_short(value)}"
    try:
        ok = case.check(value)
    except Exception as exc:
        return "silent wrong", f"the answer failed its check: {type(exc).__name__}: {exc}"
    if isinstance(ok, str):
        return "silent wrong", ok
    if bool(ok):
        return "clear", f"right answer: {_short(value)}"
    return "silent wrong", f"wrong answer: {_short(value)}"


def _short(value: object, width: int = 90) -> str:
    text = repr(value).replace("\n", " ")
    return text if len(text) <= width else text[:width - 3] + "..."


def run_case(case: Case, timeout: float) -> tuple[str, str, float]:
    start = time.perf_counter()

    def work() -> tuple[str, str]:
        try:
            return classify(case)
        except BaseException as exc:
            return "obscure", f"{type(exc).__name__}: {exc}"

    out = in_child(work, timeout, MEMORY_LIMIT)
    if out == TIMEOUT:
        return "hang", f"no answer within {timeout:g} s", time.perf_counter() - start
    if out == CRASHED:
        return "hang", "the child died (memory limit?)", time.perf_counter() - start
    cat, msg = out
    return cat, msg, time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per case")
    parser.add_argument("--only", default="", help="run only cases whose name contains this")
    parser.add_argument("--verbose", action="store_true", help="print every case")
    parser.add_argument("--memory-gb", type=float, default=6.0,
                        help="address-space limit per case (virtual memory, not RSS)")
    args = parser.parse_args()
    global MEMORY_LIMIT
    MEMORY_LIMIT = int(args.memory_gb * 2**30)
    cases = [c for c in build() if args.only.lower() in c.name.lower()]
    counts = dict.fromkeys(CATEGORIES, 0)
    lines = []
    for case in cases:
        cat, msg, took = run_case(case, case.timeout or args.timeout)
        counts[cat] += 1
        line = f"{cat:12s} {took:6.1f}s  {case.name}: {msg}"
        lines.append((cat, line))
        if args.verbose or cat != "clear":
            print(line, flush=True)
    print(f"\n{len(cases)} cases: " + ", ".join(f"{counts[c]} {c}" for c in CATEGORIES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
