"""A bad-input and degenerate-argument sweep over lessonlib's public API (issue 12).

    nice python benchmarks/sweep.py [--timeout 60] [--only REGEX] [--verbose]

Each case calls one public function the way a new user might get it wrong (non-finite
numbers, wrong shapes and types, out-of-range values, an ``Example`` where a system is
expected, a problem far too large, an exercise answer that is not what was asked) or with a
degenerate but meaningful argument whose right answer is known. Each case runs in a forked
child with a time limit and a memory limit, and is classified as

* ``clear``: a ``ValueError``/``TypeError`` whose message names the argument (or, for a
  meaningful argument, the right answer; for a large problem an answer within the time
  limit, or :class:`lessonlib.TooLarge` giving the estimate and ``with
  lessonlib.no_limits():``);
* ``obscure``: another exception, or a message that does not name the argument;
* ``silent wrong``: an answer where an error was due, or a wrong answer;
* ``hang``: no answer within the time limit (60 s; 180 s for a large problem, three times
  what the guard accepts), the memory limit hit (6 GB resident), or the process aborted.

The counts are printed at the end, and every case not clear with what happened. Only public
names are called (none starting with ``_``); the cases of the reliability issue are kept:
an unstable ray never gets an infinite margin, ``lmi.max_delay(..., tol=1e-300)`` refuses,
``Wirtinger(1)`` at ``r = 12`` refuses by size before building anything, ``delay_gain`` on a
ring of 50 refuses, ``oracles.RandomPiecewiseLinear(horizon=1e6, segment=1e-2)`` refuses,
and no exercise check ever raises, whatever the answer.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import re
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # forked children and BLAS threads
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # beyond_oracles

import beyond_oracles as box_oracles
import numpy as np
import oracles  # tests/oracles.py: the delay profiles only tests use
import scipy.special
from _child import CRASHED, MEMORY, TIMEOUT, in_child  # benchmarks/ is on sys.path when run

import lessonlib as ll
from lessonlib import (
    delays,
    exact,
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
from lessonlib.beyond import compare, design, enclosure, floquet, hierarchy, margins, roots
from lessonlib.dde import LinearDDE
from lessonlib.teach import demos, exercises, plotting, report

MEMORY_LIMIT = 6 * 2**30  # resident bytes per case (--memory-gb)
CATEGORIES = ("clear", "obscure", "silent wrong", "hang")
# DelayMargin.kind, as its docstring lists them
CROSSES, TOUCHES, NEVER, CAPPED, UNSTABLE = (
    "crosses", "touches", "stable for every delay", "no crossing below alpha_max",
    "unstable without delay")
KINDS = (CROSSES, TOUCHES, NEVER, CAPPED, UNSTABLE)
Wirtinger, Legendre = hierarchy.Wirtinger, hierarchy.Legendre


class UserBoom(Exception):
    """What the user's own callables raise in the cases: it must surface."""


def boom(*_args, **_kwargs):
    raise UserBoom("user-boom: the user's own function failed")


@dataclass
class Case:
    name: str
    run: Callable[[], object]
    kind: str  # "bad": must raise naming one of `names`; "good": check the answer; "size";
    #            "refuse": must refuse (TooLarge, or an error naming `names`) within `within` s
    names: tuple[str, ...] = ()
    check: Callable[[object], object] | None = None
    timeout: float | None = None
    refuse_ok: bool = False
    errors: tuple[type[BaseException], ...] = (ValueError, TypeError)
    within: float = math.inf
    notes: list[str] = field(default_factory=list)


CASES: list[Case] = []


def bad(name: str, run: Callable[[], object], *names: str,
        errors: tuple[type[BaseException], ...] = (ValueError, TypeError)) -> None:
    """A call that must raise ValueError/TypeError naming one of ``names``."""
    CASES.append(Case(name, run, "bad", tuple(names), errors=errors))


def good(name: str, run: Callable[[], object], check: Callable[[object], object],
         *names: str, timeout: float | None = None) -> None:
    """A meaningful call: the answer must pass ``check`` (or a clear refusal naming ``names``)."""
    CASES.append(Case(name, run, "good", tuple(names), check, timeout, refuse_ok=bool(names)))


def size(name: str, run: Callable[[], object], check: Callable[[object], object] | None = None,
         timeout: float | None = None, names: tuple[str, ...] = ()) -> None:
    """A large problem: an answer within the time limit, or a clear refusal (TooLarge)."""
    CASES.append(Case(name, run, "size", names, check, timeout, refuse_ok=True))


def refuse(name: str, run: Callable[[], object], *names: str, within: float = 10.0) -> None:
    """A call that must be refused (TooLarge, or an error naming ``names``) within seconds."""
    CASES.append(Case(name, run, "refuse", tuple(names), within=within))


# ----------------------------------------------------------------------- fixtures
MU = (0.7, 0.8, 0.9)


def rep():
    return examples.repaired()


def sys3():
    return examples.repaired().system


def paper_sys():
    return examples.paper().system


def cert3(structure="kron"):
    return lmi.check(sys3(), 0.1, MU, "sound", structure).certificate


def x0():
    return np.array(examples.X0)


def ring(N, n=2):
    A = np.array([[0.0, 1.0], [-1.0, -1.0]]) if n == 2 else np.array([[-1.0]])
    return ll.MultiAgentSystem(A, np.eye(n), 0.3 * np.eye(n), graphs.ring(N))


def unstable_agents(n=1):
    """Unstable agents (A not Hurwitz) whose relative state converges."""
    if n == 1:
        return ll.MultiAgentSystem([[0.3]], [[1.0]], [[1.0]], graphs.path(3, directed=False))
    A = np.array([[0.1, 1.0], [-1.0, 0.1]])
    return ll.MultiAgentSystem(A, np.eye(2), np.eye(2), graphs.path(3, directed=False))


def single_agent():
    return ll.MultiAgentSystem([[1.0]], [[1.0]], [[1.0]], [[0.0]])


def certainly_stable(res) -> bool:
    return res.verdict.holds is True


def is_refusal(exc: BaseException) -> bool:
    """A refusal by size: TooLarge giving the estimate and how to go on."""
    text = str(exc)
    return isinstance(exc, ll.TooLarge) and "estimated at" in text and "no_limits" in text


def same(reference: Callable[[], object]) -> Callable[[object], object]:
    """The answer must equal the answer of ``reference()`` (arrays, floats, verdicts)."""
    def check(value):
        ref = reference()
        try:
            if isinstance(ref, (float, int, np.floating)):
                return bool(float(value) == float(ref) or (math.isnan(ref) and math.isnan(value)))
            if isinstance(ref, np.ndarray):
                return bool(np.array_equal(np.asarray(value), ref))
            for attr in ("feasible", "status", "holds", "abscissa"):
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
    calls = {
        "oracles.verify_lemma1": (lambda s: oracles.verify_lemma1(s).holds),
        "lemma1.modes": (lambda s: lemma1.modes(s).abscissae),
        "protocol.control_inputs": (lambda s: protocol.control_inputs(s, np.ones((3, 3, 2)))),
        "oracles.agent_derivatives": (
            lambda s: oracles.agent_derivatives(s, np.ones((3, 2)), np.ones((3, 3, 2)))),
        "hypotheses.report": (lambda s: [v.holds for v in hypotheses.report(s).values()]),
        "theorem1.model": (lambda s: sorted(theorem1.model(s).variables)),
        "theorem1.checked": (lambda s: theorem1.checked(s, "sound", "kron").r),
        "theorem1.blocks": (lambda s: theorem1.blocks(s, cert3(), 0.1, MU).compact),
        "theorem1.verify": (lambda s: theorem1.verify(s, cert3(), 0.1, MU).passed),
        "lmi.check": (lambda s: lmi.check(s, 0.1, MU).feasible),
        "lmi.check(Wirtinger(0))": (lambda s: lmi.check(s, 0.1, 0.2, Wirtinger(0)).feasible),
        "lmi.check(Legendre(1))": (lambda s: lmi.check(s, 0.1, 0.0, Legendre(1)).feasible),
        "lmi.Engine": (lambda s: lmi.Engine(s).check(0.1, MU).feasible),
        "lmi.compiled": (lambda s: lmi.compiled(s).check(0.1, MU).feasible),
        "lmi.max_delay": (lambda s: float(lmi.max_delay(s, MU, tol=0.05))),
        "lmi.region": (lambda s: [float(a) for a in lmi.region(s, MU, n_rays=2, tol=0.05).radii]),
        "hierarchy.climb": (lambda s: float(hierarchy.climb(s, Legendre(1), tol=0.05))),
        "Legendre.verify": (lambda s: Legendre(1).verify(
            s, lmi.check(sys3(), 0.1, 0.0, Legendre(1)).certificate, 0.1).passed),
        "Wirtinger.sizes": (lambda s: Wirtinger(1).sizes(s, "kron")),
        "simulation.simulate": (lambda s: simulation.simulate(s, [0.1] * 3, x0(), 2.0).x[-1]),
        "roots.characteristic_roots": (lambda s: roots.characteristic_roots(s, 0.1).roots),
        "roots.rightmost_roots": (lambda s: roots.rightmost_roots(s, 0.1)),
        "roots.spectral_abscissa": (lambda s: roots.spectral_abscissa(s, 0.1)),
        "margins.delay_margin": (lambda s: float(margins.delay_margin(s))),
        "margins.delay_margin(ray)": (lambda s: float(margins.delay_margin(s, [1, 0.5, 0.2]))),
        "margins.uniform_delay_margin": (lambda s: float(margins.uniform_delay_margin(s))),
        "box_oracles.stable_region": (
            lambda s: box_oracles.stable_region(s, 0, 1, [0, 0.1], [0, 0.1]).abscissa),
        "compare.compare": (lambda s: compare.compare(
            s, forms=[("sound", "kron")], tol=0.05).rays[0].bounds),
        "box_oracles.worst_in_box": (lambda s: box_oracles.worst_in_box(s, [0.1] * 3).abscissa),
        "compare.slice_regions": (lambda s: compare.slice_regions(
            s, MU, n_rays=2, forms=[("sound", "kron")], tol=0.05, exact_rays=4).exact_radii),
        "plotting.graph_figure": (lambda s: plotting.graph_figure(s).alt_text),
        "plotting.describe_graph": (lambda s: plotting.describe_graph(s)),
        "demos.hierarchy_demo": (lambda s: demos.hierarchy_demo(
            s, orders={"kron": (0,)}, n_rays=2, tol=0.05, exact_rays=4).regions.exact_radii),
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
        bad(f"{name}(object())", lambda call=call: call(object()), "system",
            "MultiAgentSystem", "adjacency")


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
    bad("MultiAgentSystem(A 1e400)", lambda: M([[10**400, 0], [0, 1]], B, K, adj), "A")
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
    bad("MultiAgentSystem(adj 0x0)", lambda: M(A, B, K, np.zeros((0, 0))), "adjacency")
    bad("MultiAgentSystem.replace(bad key)", lambda: sys3().replace(C=1), "replace")
    bad("MultiAgentSystem.replace(K NaN)", lambda: sys3().replace(K=[[np.nan, 0]]), "K")

    def write_entry():
        s = sys3()
        s.A[0, 0] = 5.0
        return s.A[0, 0]

    def set_attribute():
        s = sys3()
        s.N = 4
        return s.N

    bad("system.A[0, 0] = 5 (immutable)", write_entry, "read-only", errors=(ValueError,))
    bad("system.N = 4 (immutable)", set_attribute, "immutable", "replace",
        errors=(AttributeError,))
    bad("LinearDDE(A0 non-square)", lambda: LinearDDE(np.ones((2, 3)), np.ones((1, 2, 3))),
        "A0")
    bad("LinearDDE(Ak shape)", lambda: LinearDDE(np.eye(2), np.ones((1, 3, 3))), "Ak")
    bad("LinearDDE(A0 NaN)", lambda: LinearDDE([[np.nan]], [[[1.0]]]), "A0")
    bad("LinearDDE(Ak 'x')", lambda: LinearDDE([[1.0]], "x"), "Ak")
    bad("LinearDDE.rhs(shape)", lambda: LinearDDE([[1.0]], [[[1.0]]]).rhs([1, 2], [[1]]), "x")
    good("LinearDDE(Ak one 2-D matrix) is one delay", lambda: LinearDDE([[0.0]], [[-1.0]]).r,
         lambda r: r == 1)


def _graph_cases() -> None:
    adj = graphs.paper_graph()
    bad("from_edges((1.5, 0))", lambda: graphs.from_edges([(1.5, 0)], 2), "edge", "label")
    bad("from_edges((1, 0.5))", lambda: graphs.from_edges([(1, 0.5)], 2), "edge", "label")
    bad("from_edges((True, 0))", lambda: graphs.from_edges([(True, 0)], 2), "edge", "label")
    bad("from_edges(negative label)", lambda: graphs.from_edges([(-1, 0)], 3), "label", "edge")
    bad("from_edges(label 0, one_based)",
        lambda: graphs.from_edges([(1, 0)], 3, one_based=True), "edge", "label")
    bad("from_edges(N=0)", lambda: graphs.from_edges([], 0), "N")
    bad("from_edges(N='3')", lambda: graphs.from_edges([(1, 0)], "3"), "N")
    bad("from_edges(N=2.5)", lambda: graphs.from_edges([(1, 0)], 2.5), "N")
    good("from_edges(N=3.0)", lambda: graphs.from_edges([(1, 0)], 3.0),
         same(lambda: graphs.from_edges([(1, 0)], 3)), "N")
    good("from_edges([]) with N", lambda: graphs.from_edges([], 2),
         lambda a: a.shape == (2, 2) and not a.any())
    good("from_edges([]) without N: one agent", lambda: graphs.from_edges([]),
         lambda a: a.shape == (1, 1), "N", "edge")
    bad("from_edges(weights length)", lambda: graphs.from_edges([(1, 0)], 2, [1, 2]), "weight")
    bad("from_edges(weights NaN)", lambda: graphs.from_edges([(1, 0)], 2, [np.nan]), "weight")
    bad("from_edges(weights negative)", lambda: graphs.from_edges([(1, 0)], 2, [-1]), "weight")
    bad("from_edges(weight 0)", lambda: graphs.from_edges([(1, 0)], 2, [0.0]), "weight")
    bad("from_edges(triple)", lambda: graphs.from_edges([(1, 0, 2)], 3), "pair", "edge")
    bad("from_edges(edge 'ab')", lambda: graphs.from_edges(["ab"], 3), "edge", "pair", "label")
    bad("from_edges(edges None)", lambda: graphs.from_edges(None, 3), "edges")
    bad("from_edges(duplicate)", lambda: graphs.from_edges([(1, 0), (1, 0)], 2), "twice")
    bad("from_edges(self-loop)", lambda: graphs.from_edges([(1, 1)], 2), "self-loop")
    for fam in ("path", "ring", "star", "complete", "random_digraph"):
        f = getattr(graphs, fam)
        good(f"{fam}(N=4.0)", lambda f=f: f(4.0), same(lambda f=f: f(4)), "N")
        for N in (2.5, "4", -1, True, np.nan, 0):
            bad(f"{fam}(N={N!r})", lambda f=f, N=N: f(N), "N")
        size(f"{fam}(N=1e5)", lambda f=f: f(1e5), names=("N",))
    for fam in ("path", "ring", "star"):
        f = getattr(graphs, fam)
        good(f"{fam}(4, directed=False) symmetric", lambda f=f: f(4, directed=False),
             lambda a: bool(np.array_equal(a, a.T) and a.any()))
    bad("ring(N=1)", lambda: graphs.ring(1), "N")
    good("path(N=1): one agent, no edge", lambda: graphs.path(1), lambda a: a.shape == (1, 1))
    bad("random_digraph(p=1.5)", lambda: graphs.random_digraph(4, 1.5), "p")
    bad("random_digraph(p=NaN)", lambda: graphs.random_digraph(4, np.nan), "p")
    bad("random_digraph(p='a')", lambda: graphs.random_digraph(4, "a"), "p")
    bad("random_digraph(seed='a')", lambda: graphs.random_digraph(4, seed="a"), "seed")
    bad("random_digraph(weights negative)",
        lambda: graphs.random_digraph(4, weights=(-2.0, -1.0)), "weight")
    bad("random_digraph(weights NaN)",
        lambda: graphs.random_digraph(4, weights=(np.nan, 1.0)), "weight")
    good("random_digraph(seed None) has a tree", lambda: graphs.random_digraph(5, seed=None),
         lambda a: graphs.has_spanning_tree(a))
    good("random_digraph(p=1) complete", lambda: graphs.random_digraph(4, 1.0, seed=3),
         lambda a: bool(np.array_equal(a > 0, graphs.complete(4) > 0)))
    for f in ("laplacian", "procedure1_edges", "edge_laplacians", "laplacian_spectrum",
              "roots", "has_spanning_tree", "is_strongly_connected", "validate_adjacency"):
        fn = getattr(graphs, f)
        bad(f"{f}(NaN)", lambda fn=fn: fn(np.full((2, 2), np.nan)), "adjacency")
        bad(f"{f}('x')", lambda fn=fn: fn("x"), "adjacency")
        bad(f"{f}(3-D)", lambda fn=fn: fn(np.ones((2, 2, 2))), "adjacency")
    good("roots(no edges) = []", lambda: graphs.roots(np.zeros((3, 3))), lambda r: r == [])
    good("roots(one agent) = [0]", lambda: graphs.roots(np.zeros((1, 1))), lambda r: r == [0])
    good("has_spanning_tree(paper)", lambda: graphs.has_spanning_tree(adj), lambda t: t is True)
    good("is_strongly_connected(paper) is False",
         lambda: graphs.is_strongly_connected(adj), lambda t: t is False)
    good("laplacian_spectrum(weights 1e-300)",
         lambda: graphs.laplacian_spectrum(1e-300 * graphs.complete(3)),
         lambda ev: bool(np.all(np.isfinite(ev))))


def _lemma1_cases() -> None:
    s = sys3()
    for f in ("U", "W"):
        fn = getattr(lemma1, f)
        for N in (0, -2, 2.5, "3", None):
            bad(f"lemma1.{f}(N={N!r})", lambda fn=fn, N=N: fn(N), "N")
        good(f"lemma1.{f}(N=1) empty", lambda fn=fn: fn(1), lambda M: 0 in M.shape)
    bad("to_relative(1-D)", lambda: lemma1.to_relative([1.0, 2.0]), "x")
    bad("to_relative('x')", lambda: lemma1.to_relative("ab"), "x")
    bad("to_relative(NaN)", lambda: lemma1.to_relative(np.full((3, 2), np.nan)), "x")
    good("to_relative(one agent) empty", lambda: lemma1.to_relative(np.ones((1, 2))),
         lambda z: z.shape == (0, 2))
    bad("reduced_laplacians('x')", lambda: lemma1.reduced_laplacians("x"), "laplacians")
    bad("reduced_laplacians(non-square)", lambda: lemma1.reduced_laplacians(np.ones((2, 3))),
        "laplacians")
    for trials in (0, -1, 2.5, "a"):
        bad(f"verify_lemma1(trials={trials!r})",
            lambda trials=trials: oracles.verify_lemma1(s, trials=trials), "trials")
    bad("verify_lemma1(seed='a')", lambda: oracles.verify_lemma1(s, seed="a"), "seed")
    bad("verify_lemma1(system=None)", lambda: oracles.verify_lemma1(None), "system")
    bad("modes(None)", lambda: lemma1.modes(None), "system")
    size("verify_lemma1(trials=1e9)", lambda: oracles.verify_lemma1(s, trials=1e9).holds,
         names=("trials",))
    good("modes(one agent) empty", lambda: lemma1.modes(single_agent()),
         lambda m: m.abscissae.size == 0 and m.hurwitz)


def _protocol_cases() -> None:
    s = sys3()
    bad("control_inputs(shape)", lambda: protocol.control_inputs(s, np.ones((3, 2))), "x_delayed")
    bad("control_inputs(NaN)", lambda: protocol.control_inputs(s, np.full((3, 3, 2), np.nan)),
        "x_delayed")
    bad("agent_derivatives(x shape)",
        lambda: oracles.agent_derivatives(s, np.ones(3), np.ones((3, 3, 2))), "x")
    bad("agent_derivatives(x NaN)",
        lambda: oracles.agent_derivatives(s, np.full((3, 2), np.nan), np.ones((3, 3, 2))), "x")
    bad("control_inputs(system=None)", lambda: protocol.control_inputs(None, np.ones((3, 3, 2))),
        "system")
    good("control_inputs(printed_sign) = -lessonlib's",
         lambda: protocol.control_inputs(s, np.arange(18.0).reshape(3, 3, 2), printed_sign=True),
         lambda u: bool(np.array_equal(u, -protocol.control_inputs(
             sys3(), np.arange(18.0).reshape(3, 3, 2)))))


def _hypotheses_cases() -> None:
    bad("report(None)", lambda: hypotheses.report(None), "system")
    bad("report('s')", lambda: hypotheses.report("s"), "system")
    bad("is_hurwitz('x')", lambda: hypotheses.is_hurwitz("x"), "M")
    bad("is_hurwitz(non-square)", lambda: hypotheses.is_hurwitz(np.ones((2, 3))), "M", "square")
    bad("is_hurwitz(NaN)", lambda: hypotheses.is_hurwitz([[np.nan]]), "M")
    good("is_hurwitz(complex Hurwitz)", lambda: hypotheses.is_hurwitz([[-1 + 5j]])[0],
         lambda ok: ok is True)
    good("is_hurwitz(eigenvalue -1e-12 of a unit matrix) is False",
         lambda: hypotheses.is_hurwitz([[-1e-12]])[0], lambda ok: ok is False)
    bad("stabilizable(B rows)", lambda: hypotheses.stabilizable(np.eye(2), np.ones((3, 1))), "B")
    bad("stabilizable(A NaN)", lambda: hypotheses.stabilizable([[np.nan]], [[1.0]]), "A")
    bad("common_lyapunov(BK shape)",
        lambda: hypotheses.common_lyapunov(np.eye(2), np.eye(3), [1.0]), "BK")
    bad("common_lyapunov(lambdas 'a')",
        lambda: hypotheses.common_lyapunov(-np.eye(2), np.eye(2), "a"), "lambda")
    bad("common_lyapunov(lambdas NaN)",
        lambda: hypotheses.common_lyapunov(-np.eye(2), np.eye(2), [np.nan]), "lambda")
    # A Hurwitz, no spanning tree: consensus without delay (every x_i -> 0)
    hurwitz_forest = ll.MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))

    def forest_check(rep_):
        v = rep_["zero_delay_consensus"]
        if v.holds is not True:
            return "says no consensus without delay although every x_i -> 0 (A Hurwitz)"
        return "whatever K" not in v.sentence or "claims failure whatever K is"
    good("report(A Hurwitz, no spanning tree)", lambda: hypotheses.report(hurwitz_forest),
         forest_check)

    def pairing(rep_):
        modes = lemma1.modes(paper_sys())
        text = rep_["zero_delay_consensus"].sentence
        found = re.findall(r"lambda = ([-+0-9.e]+): max Re eig\(A - lambda BK\) = ([-+0-9.e]+)",
                           text)
        if len(found) != modes.abscissae.size:
            return f"{len(found)} (lambda, max Re) pairs in {text!r}"
        for lam, absc in found:
            i = int(np.argmin(np.abs(modes.laplacian_eigenvalues - float(lam))))
            if abs(float(absc) - modes.abscissae[i]) > 1e-3 * max(1, abs(modes.abscissae[i])):
                return f"lambda = {lam} is not followed by its own max Re: {text!r}"
        return True
    good("report: each lambda with its own eigenvalues", lambda: hypotheses.report(paper_sys()),
         pairing)
    good("report(one agent)", lambda: hypotheses.report(single_agent()),
         lambda r: r["zero_delay_consensus"].holds is True)


def _theorem1_cases() -> None:
    s = sys3()
    good("blocks(scalar taubar, mu)", lambda: theorem1.blocks(s, cert3(), 0.1, 0.5).compact,
         same(lambda: theorem1.blocks(s, cert3(), [0.1] * 3, [0.5] * 3).compact), "taubar", "mu")
    bad("blocks(taubar length)", lambda: theorem1.blocks(s, cert3(), [0.1, 0.1], MU), "taubar")
    bad("blocks(taubar NaN)", lambda: theorem1.blocks(s, cert3(), [np.nan] * 3, MU), "taubar")
    bad("blocks(taubar 1e200)", lambda: theorem1.blocks(s, cert3(), 1e200, MU), "taubar")
    bad("blocks(mu 'a')", lambda: theorem1.blocks(s, cert3(), [0.1] * 3, "a"), "mu")
    bad("blocks(mu 1)", lambda: theorem1.blocks(s, cert3(), [0.1] * 3, 1.0), "mu")
    bad("blocks(variant 'x')", lambda: theorem1.blocks(s, cert3(), [0.1] * 3, MU, "x"),
        "variant")
    bad("verify(variant 'x')", lambda: theorem1.verify(s, cert3(), 0.1, MU, "x"), "variant")
    bad("blocks(certificate None)", lambda: theorem1.blocks(s, None, [0.1] * 3, MU),
        "certificate", "matrices")
    bad("blocks(certificate kron and full)", lambda: theorem1.blocks(
        s, cert3() | {"P": np.eye(4)}, 0.1, MU), "structure", "kron", "mix")
    bad("model(variant)", lambda: theorem1.model(s, "x"), "variant")
    bad("model(structure)", lambda: theorem1.model(s, "paper", "x"), "structure")
    bad("model(system None)", lambda: theorem1.model(None), "system")
    bad("checked(N = 1)", lambda: theorem1.checked(single_agent(), "sound", "kron"), "agent")
    bad("model(no edges)", lambda: theorem1.model(
        ll.MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))), "edge")
    bad("pairs(-1)", lambda: theorem1.pairs(-1), "r")
    bad("pairs(2.5)", lambda: theorem1.pairs(2.5), "r")
    bad("block_labels(-1)", lambda: theorem1.block_labels(-1), "r")

    def nonsym():
        c = cert3()
        P = c["P"].copy()
        P[0, 1] += 0.5
        return c | {"P": P}

    def tiny_asym():
        c = cert3()
        P = c["P"].copy()
        P[0, 1] += 1e-12 * np.abs(P).max()  # asymmetry at rounding level is fine
        return c | {"P": P}

    bad("verify(non-symmetric P)", lambda: theorem1.verify(s, nonsym(), 0.1, MU), "symmetric")
    bad("verify(NaN certificate)", lambda: theorem1.verify(
        s, cert3() | {"P": np.full((2, 2), np.nan)}, 0.1, MU), "finite", "NaN", "certificate")
    bad("verify(missing Q1)", lambda: theorem1.verify(
        s, {k: v for k, v in cert3().items() if k != "Q1"}, 0.1, MU), "Q1", "certificate")
    bad("verify(P wrong shape)", lambda: theorem1.verify(s, cert3() | {"P": np.eye(3)}, 0.1,
                                                         MU), "P", "shape", "certificate")
    bad("verify(P 'x')", lambda: theorem1.verify(s, cert3() | {"P": "x"}, 0.1, MU), "P",
        "certificate")
    bad("verify(certificate None)", lambda: theorem1.verify(s, None, 0.1, MU), "certificate",
        "matrices")
    good("verify(rounding-level asymmetry)", lambda: theorem1.verify(s, tiny_asym(), 0.1,
                                                                     MU).passed,
         lambda p: p is True)
    good("verify(full certificate)", lambda: theorem1.verify(s, cert3("full"), 0.1, MU).passed,
         lambda p: p is True)


def _lmi_cases() -> None:
    s = sys3()
    for taubar in (np.nan, np.inf, -1.0, [0.1, 0.1], "a", None, [[0.1] * 3]):
        bad(f"check(taubar {taubar!r})", lambda taubar=taubar: lmi.check(s, taubar, MU),
            "taubar")
    for mu in (1.0, -0.1, np.nan, np.ones((3, 3)) * 0.5, "a", None):
        bad(f"check(mu {mu!r})".replace("\n", ""), lambda mu=mu: lmi.check(s, 0.1, mu), "mu")
    bad("check(variant 'papr')", lambda: lmi.check(s, 0.1, MU, "papr"), "variant")
    bad("check(variant 3)", lambda: lmi.check(s, 0.1, MU, 3), "variant")
    bad("check(structure 'kronn')", lambda: lmi.check(s, 0.1, MU, "paper", "kronn"),
        "structure")
    bad("check(system None)", lambda: lmi.check(None, 0.1, MU), "system")
    bad("check(N = 1)", lambda: lmi.check(single_agent(), 0.1, 0.5), "agent")
    bad("check(Legendre, mu 0.5)", lambda: lmi.check(s, 0.1, 0.5, Legendre(1)), "mu")
    bad("Engine(variant 'x')", lambda: lmi.Engine(s, "x"), "variant")
    bad("Engine.check(taubar NaN)", lambda: lmi.Engine(s).check(np.nan, MU), "taubar")
    bad("as_form('x')", lambda: lmi.as_form("x"), "variant")
    bad("as_form(3)", lambda: lmi.as_form(3), "variant", "form")
    bad("Wirtinger(2)", lambda: Wirtinger(2), "order")
    bad("Wirtinger(-1)", lambda: Wirtinger(-1), "order")
    bad("Wirtinger(1.5)", lambda: Wirtinger(1.5), "order")
    bad("Legendre(13)", lambda: Legendre(13), "order")
    bad("Legendre('a')", lambda: Legendre("a"), "order")
    bad("Legendre(certify 'x')", lambda: Legendre(1, "x"), "certify")
    good("check(taubar 1e-170) like taubar 0", lambda: lmi.check(s, 1e-170, MU, "sound").feasible,
         lambda f: f == lmi.check(s, 0.0, MU, "sound").feasible)
    good("check(taubar 1e-200) like taubar 0", lambda: lmi.check(s, 1e-200, MU).feasible,
         lambda f: f == lmi.check(s, 0.0, MU).feasible)
    good("check(taubar 1e5) not certified", lambda: lmi.check(s, 1e5, MU, "sound"),
         lambda r: r.feasible is False)
    good("check(taubar 1e300) not certified", lambda: lmi.check(s, 1e300, MU),
         lambda r: r.feasible is False)
    good("check(paper, printed gain) not certified", lambda: lmi.check(paper_sys(), 0.0, MU),
         lambda r: r.feasible is False)
    good("check(paper variant) says unproven", lambda: lmi.check(s, 0.1, MU, "paper").verdict,
         lambda v: v.proven is False or v.status)
    good("check(Wirtinger(0), mu 0.2)", lambda: lmi.check(s, 0.1, 0.2, Wirtinger(0)).feasible,
         lambda f: f is True)

    def stopped():
        lmi._SOLVER_OPTIONS["max_iter"] = 1  # in the child only
        return lmi.check(s, 0.1, MU)
    good("check(solver stopped after 1 iteration): unknown", stopped,
         lambda r: (not r.feasible and not r.decided and r.verdict.holds is None
                    and r.answer == "unknown") or r.verdict.status)
    for tol in (0.0, np.nan, -1.0, "a"):
        bad(f"max_delay(tol {tol!r})", lambda tol=tol: lmi.max_delay(s, MU, tol=tol), "tol")
    refuse("max_delay(tol 1e-300) refuses", lambda: lmi.max_delay(s, MU, tol=1e-300), "tol",
           within=5)
    for am in (0.0, -1.0, np.nan, np.inf):
        bad(f"max_delay(alpha_max {am!r})", lambda am=am: lmi.max_delay(s, MU, alpha_max=am),
            "alpha_max")
    exact = float(margins.delay_margin(sys3()))
    good("max_delay(alpha_max certified) capped", lambda: lmi.max_delay(
        s, MU, variant="sound", alpha_max=1e-3), lambda a: (a == 1e-3 and a.capped) or
         f"returned {a!r} (exact limit {exact})")
    good("max_delay(mu 0) <= exact", lambda: lmi.max_delay(s, 0.0, tol=1e-3),
         lambda a: float(a) <= exact or f"{a!r} above the exact limit {exact}")
    good("max_delay(Legendre(1), mu 0) <= exact", lambda: lmi.max_delay(
        s, 0.0, variant=Legendre(1), tol=1e-3), lambda a: float(a) <= exact or
         f"{a!r} above the exact limit {exact}")
    good("max_delay(paper gain) = 0", lambda: lmi.max_delay(paper_sys(), MU),
         lambda a: float(a) == 0.0)
    for d in ([0, 0, 0], [np.nan, 1, 1], [-1, 1, 1], [1, 1], "abc"):
        bad(f"max_delay(direction {d!r})", lambda d=d: lmi.max_delay(s, MU, d), "direction")
    good("max_delay(direction 1e-300 scale)", lambda: lmi.max_delay(s, MU, [1e-300] * 3),
         lambda a: a.capped or f"returned {a!r}")
    bad("region(k1 = k2)", lambda: lmi.region(s, MU, 0, 0), "k1", "k2", "edge")
    bad("region(k1=0.5)", lambda: lmi.region(s, MU, 0.5, 1, n_rays=2), "k1")
    bad("region(k1=-1)", lambda: lmi.region(s, MU, -1, 1, n_rays=2), "k1")
    bad("region(k2=3)", lambda: lmi.region(s, MU, 0, 3, n_rays=2), "k2")
    for n in (0, 1, -1, 2.5, "a"):
        bad(f"region(n_rays={n!r})", lambda n=n: lmi.region(s, MU, n_rays=n), "n_rays")
    size("region(n_rays=1e308)", lambda: lmi.region(s, MU, n_rays=1e308), names=("n_rays",))
    bad("region(tol=0)", lambda: lmi.region(s, MU, n_rays=2, tol=0.0), "tol")
    bad("region(alpha_max=-1)", lambda: lmi.region(s, MU, n_rays=2, alpha_max=-1.0), "alpha_max")
    bad("region(others length)", lambda: lmi.region(s, MU, n_rays=2, others=[0.1]), "others")
    bad("region(others negative)", lambda: lmi.region(s, MU, n_rays=2, others=[0, 0, -1.0]),
        "others")
    bad("region(others NaN)", lambda: lmi.region(s, MU, n_rays=2, others=[0, 0, np.nan]),
        "others")
    good("region(others beyond the certified)", lambda: lmi.region(
        s, MU, 0, 1, n_rays=2, tol=0.05, others=[0, 0, 5.0]).radii,
         lambda r: all(float(a) == 0 for a in r) or f"radii {r!r} with tau_3 = 5 uncertified")
    bad("climb(Wirtinger)", lambda: hierarchy.climb(s, Wirtinger(1)), "form", "Legendre")
    bad("climb(tol 0)", lambda: hierarchy.climb(s, Legendre(1), tol=0.0), "tol")
    bad("climb(direction zeros)", lambda: hierarchy.climb(s, Legendre(1), [0, 0, 0]),
        "direction")
    good("climb(Legendre(2)) certified", lambda: hierarchy.climb(s, Legendre(2), tol=1e-2),
         lambda a: bool(lmi.check(sys3(), float(a), 0.0, Legendre(2))) and float(a) <= exact)
    bl = hierarchy.bessel_legendre_bounds
    bad("bessel_legendre_bounds(derivative raising)", lambda: bl(boom, 1.0, 2), "user-boom")
    bad("bessel_legendre_bounds(h 0)", lambda: bl(lambda u: u, 0.0, 2), "h")
    bad("bessel_legendre_bounds(h NaN)", lambda: bl(lambda u: u, np.nan, 2), "h")
    bad("bessel_legendre_bounds(N -1)", lambda: bl(lambda u: u, 1.0, -1), "N")
    bad("bessel_legendre_bounds(nodes 0)", lambda: bl(lambda u: u, 1.0, 2, 0), "nodes")
    bad("bessel_legendre_bounds(derivative scalar)", lambda: bl(lambda u: 1.0, 1.0, 2),
        "derivative")
    bad("bessel_legendre_bounds(derivative NaN)", lambda: bl(lambda u: np.nan * u, 1.0, 2),
        "derivative", "finite", "NaN")
    bad("bessel_legendre_bounds(derivative not callable)", lambda: bl(3.0, 1.0, 2),
        "derivative", "callable")
    good("bessel_legendre_bounds: bounds increase to the integral",
         lambda: bl(lambda u: np.sin(3 * u), 1.0, 4),
         lambda out: bool(np.all(np.diff(out[1]) >= -1e-15) and out[1][-1] <= out[0] + 1e-12))


def _delay_cases() -> None:
    for v in (np.nan, -1.0, "a", None, np.inf):
        bad(f"Constant({v!r})", lambda v=v: delays.Constant(v), "delay")
    bad("Sinusoidal(negative)", lambda: delays.Sinusoidal(0.1, 0.2, 1.0), "negative", "mean")
    bad("Sinusoidal(frequency -1)", lambda: delays.Sinusoidal(0.3, 0.1, -1.0), "frequency")
    bad("Sinusoidal(phase NaN)", lambda: delays.Sinusoidal(0.3, 0.1, 1.0, np.nan), "phase")
    bad("Sawtooth(high < low)", lambda: oracles.Sawtooth(0.2, 0.1, 1.0), "high")
    bad("Sawtooth(rate 0)", lambda: oracles.Sawtooth(0.1, 0.2, 0.0), "rate")
    bad("Sawtooth(offset inf)", lambda: oracles.Sawtooth(0.1, 0.2, 0.5, np.inf), "offset")
    bad("RandomPiecewiseLinear(max_rate -1)",
        lambda: oracles.RandomPiecewiseLinear(0.0, 1.0, -1.0), "max_rate")
    bad("RandomPiecewiseLinear(segment 0)",
        lambda: oracles.RandomPiecewiseLinear(0.0, 1.0, 0.5, segment=0.0), "segment")
    bad("RandomPiecewiseLinear(horizon 0)",
        lambda: oracles.RandomPiecewiseLinear(0.0, 1.0, 0.5, horizon=0.0), "horizon")
    bad("RandomPiecewiseLinear(low > high)",
        lambda: oracles.RandomPiecewiseLinear(1.0, 0.5, 0.5), "low", "high")
    bad("RandomPiecewiseLinear(seed 'a')",
        lambda: oracles.RandomPiecewiseLinear(0.1, 0.5, 0.5, seed="a"), "seed")
    refuse("RandomPiecewiseLinear(horizon 1e6, segment 1e-2) refuses",
           lambda: oracles.RandomPiecewiseLinear(0.1, 0.2, 0.5, segment=1e-2, horizon=1e6),
           within=2)
    good("no_limits() lifts the guard, and it is back after the block", _lifted_then_refused,
         lambda out: out == "lifted, then refused again" or out)
    good("Sinusoidal.arrival inverts t - tau(t)",
         lambda: (lambda p: p.arrival([1.0, 5.0]) - p(p.arrival([1.0, 5.0])))(
             delays.Sinusoidal(0.2, 0.05, 0.5)),
         lambda v: bool(np.allclose(v, [1.0, 5.0], atol=1e-12)))
    good("Sawtooth.kinks in (0, t_end)", lambda: oracles.Sawtooth(0.1, 0.25, 0.5).kinks(1.0)[0],
         lambda t: bool(np.allclose(t, [0.3, 0.6, 0.9])))
    bad("fits(taubar NaN)", lambda: delays.fits([0.1] * 3, [np.nan] * 3, [0.5] * 3), "taubar")
    bad("fits(lengths)", lambda: delays.fits([0.1] * 3, [0.1] * 2, [0.5] * 3), "taubar")
    bad("fits(mu NaN)", lambda: delays.fits([0.1] * 3, 0.2, np.nan), "mu")
    bad("fits(delays 0.1)", lambda: delays.fits(0.1, 0.2, 0.5), "delays")
    bad("fits(a plain callable)", lambda: delays.fits([lambda t: 0.1] * 3, 0.2, 0.5),
        "callable", "delays")
    good("fits(ndarray delays) like a list", lambda: delays.fits(np.array([0.1, 0.2, 0.3]),
                                                                 0.25, 0.5).edges,
         lambda e: e == (True, True, False))
    good("fits(mu 1) says why", lambda: delays.fits([0.1] * 3, 0.2, 1.0),
         lambda f: (not f.holds and "mu" in f.reasons[0]) or f.reasons)
    dp = examples.delay_profiles  # public: examples._delay_profile takes checked numbers
    bad("delay_profiles(kind)", lambda: dp(0.1, "x", 0.1), "kind")
    bad("delay_profiles(tau NaN)", lambda: dp(np.nan, "constant", 0.1), "tau", "delay")
    bad("delay_profiles(rate NaN)", lambda: dp(0.1, "time-varying", np.nan), "rate")
    bad("delay_profiles(rates length)",
        lambda: examples.delay_profiles([0.1, 0.1, 0.1], "time-varying", [0.1, 0.2]), "rates")
    bad("delay_profiles(taus 2-D)",
        lambda: examples.delay_profiles([[0.1, 0.1]], "constant", 0.1), "taus")


class LaterBoom(delays.Profile):
    """A user's profile that fails once the simulation starts stepping (t > 0)."""

    taubar = tau_min = 0.1
    rate_bound = 0.0

    def __call__(self, t):
        if np.any(np.asarray(t) > 0):
            raise UserBoom("user-boom: past the guard")
        return 0.1 if np.ndim(t) == 0 else np.full(np.shape(t), 0.1)

    def derivative(self, t):
        return 0.0 if np.ndim(t) == 0 else np.zeros(np.shape(t))


def _lifted_then_refused():
    """A long simulation: inside no_limits() it starts (and meets the user's error)."""
    def long_run():
        simulation.simulate(sys3(), [LaterBoom(), 0.1, 0.1], x0(), 1e9)

    with ll.no_limits():
        try:
            long_run()
        except UserBoom:
            pass
        except ll.TooLarge as exc:
            return f"refused inside no_limits(): {exc}"
    try:
        long_run()
    except ll.TooLarge as exc:
        return "lifted, then refused again" if is_refusal(exc) else f"unclear: {exc}"
    return "the limits were not restored after the with block"


class RaisingProfile(delays.Profile):
    """A user's profile whose tau(t) raises."""

    taubar = tau_min = 0.1
    rate_bound = 0.0

    def __call__(self, t):
        raise UserBoom("user-boom: the user's profile failed")

    derivative = __call__


def _simulation_cases() -> None:
    s = sys3()
    sim = simulation.simulate
    bad("simulate(x0 shape)", lambda: sim(s, [0.1] * 3, np.ones((2, 2)), 1.0), "x0")
    bad("simulate(x0 NaN)", lambda: sim(s, [0.1] * 3, np.full((3, 2), np.nan), 1.0), "x0")
    for t_end in (0.0, np.nan, np.inf, -1.0, "a"):
        bad(f"simulate(t_end {t_end!r})", lambda t_end=t_end: sim(s, [0.1] * 3, x0(), t_end),
            "t_end")
    for dt in (0.0, np.nan, -0.1, "a"):
        bad(f"simulate(dt {dt!r})", lambda dt=dt: sim(s, [0.1] * 3, x0(), 1.0, dt=dt), "dt")
    size("simulate(dt 1e-300)", lambda: sim(s, [0.1] * 3, x0(), 1.0, dt=1e-300))
    bad("simulate(delays length)", lambda: sim(s, [0.1] * 2, x0(), 1.0), "delays", "delay")
    bad("simulate(delays scalar)", lambda: sim(s, 0.1, x0(), 1.0), "delays", "delay")
    bad("simulate(delay NaN)", lambda: sim(s, [np.nan, 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay -1)", lambda: sim(s, [-1.0, 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay 'a')", lambda: sim(s, ["a", 0.1, 0.1], x0(), 1.0), "delay")
    bad("simulate(delay plain callable)", lambda: sim(s, [boom, 0.1, 0.1], x0(), 1.0),
        "callable", "delay")
    bad("simulate(profile raising)", lambda: sim(s, [RaisingProfile(), 0.1, 0.1], x0(), 1.0),
        "user-boom")
    bad("simulate(rate >= 1)", lambda: sim(s, [oracles.Sawtooth(0.1, 0.3, 1.0), 0.1, 0.1], x0(),
                                           1.0), "delay", "tau'")
    bad("simulate(history not callable)", lambda: sim(s, [0.1] * 3, x0(), 1.0, history=3),
        "history")
    bad("simulate(history raising)", lambda: sim(s, [0.1] * 3, x0(), 1.0, history=boom),
        "history", "user-boom")
    bad("simulate(history shape)", lambda: sim(s, [0.1] * 3, x0(), 1.0,
                                               history=lambda t: np.ones(2)), "history")
    bad("simulate(history NaN)", lambda: sim(s, [0.1] * 3, x0(), 1.0,
                                             history=lambda t: np.full((3, 2), np.nan)), "history")
    bad("simulate(system None)", lambda: sim(None, [0.1] * 3, x0(), 1.0), "system")
    bad("simulate_dde(dde None)", lambda: simulation.simulate_dde(None, [0.1], [1.0], 1.0), "dde")
    bad("simulate_dde(system for dde)", lambda: simulation.simulate_dde(s, [0.1] * 3, [1.0], 1.0),
        "dde", "LinearDDE")
    bad("simulate_dde(x0 shape)", lambda: simulation.simulate_dde(
        LinearDDE([[0.0]], [[[-1.0]]]), [1.0], [1.0, 2.0], 1.0), "x0")
    good("simulate_dde(x' = -x(t - 1)): x(2) = -1/2", lambda: simulation.simulate_dde(
        LinearDDE([[0.0]], [[[-1.0]]]), [1.0], [1.0], 3.0, dt=0.1).at(2.0)[0],
         lambda v: abs(v + 0.5) < 1e-10 or f"x(2) = {v!r}")
    bad("consensus_verdict(shapes)", lambda: simulation.consensus_verdict([0, 1, 2], [1, 2]),
        "t", "error")
    bad("consensus_verdict(t decreasing)",
        lambda: simulation.consensus_verdict([2, 1, 0], [1, 1, 1]), "t")
    bad("Trajectory.at(outside)", lambda: sim(s, [0.1] * 3, x0(), 1.0).at(2.0), "times")
    bad("Trajectory.at(NaN)", lambda: sim(s, [0.1] * 3, x0(), 1.0).at(np.nan), "times")

    def converging_like_exact(system, taus):
        def check(traj):
            a = roots.spectral_abscissa(system, taus)
            want = "converging" if a < 0 else "diverging"
            got = traj.verdict().status
            return got == want or f"verdict {got!r}, exact spectral abscissa {a:.3g}"
        return check

    ua = unstable_agents(1)
    good("simulate(unstable agents, z converges, t=60)",
         lambda: sim(ua, [0.1] * ua.r, np.array([[1.0], [-0.5], [2.0]]), 60.0),
         converging_like_exact(ua, 0.1))
    good("simulate(unstable agents, z converges, t=400: past the |x| cap)",
         lambda: sim(ua, [0.1] * ua.r, np.array([[1.0], [-0.5], [2.0]]), 400.0),
         converging_like_exact(ua, 0.1))
    ua2 = unstable_agents(2)
    good("simulate(unstable oscillators, z converges)",
         lambda: sim(ua2, [0.05] * ua2.r, np.array([[1.0, 0], [0, 1], [-1, 0.5]]), 80.0),
         converging_like_exact(ua2, 0.05))
    good("simulate(repaired, Figure 1 delays) converging",
         lambda: sim(s, examples.SIM_DELAYS, x0(), 20.0), converging_like_exact(s, 0.16))
    good("simulate(repaired beyond its margin) diverging",
         lambda: sim(s, [0.5] * 3, x0(), 60.0), converging_like_exact(s, 0.5))
    good("simulate(overflow: printed gain, t_end 1000)",
         lambda: sim(paper_sys(), [0.0] * 3, x0(), 1000.0),
         lambda tr: tr.verdict().status != "converging" or "overflow called converging")
    good("simulate(x0 in consensus) converging", lambda: sim(s, [0.1] * 3, np.ones((3, 2)), 5.0),
         lambda tr: tr.verdict().status == "converging" or tr.verdict().sentence)
    t = np.linspace(0, 10, 101)
    good("consensus_verdict(error overflows to inf)",
         lambda: simulation.consensus_verdict(t, np.where(t < 9, np.exp(t), np.inf)),
         lambda v: v.status != "converging" or "inf called converging", "error")
    good("consensus_verdict(NaN error)",
         lambda: simulation.consensus_verdict(t, np.where(t < 9, np.exp(t), np.nan)),
         lambda v: v.status != "converging" or "NaN called converging", "error")
    good("consensus_verdict(stopped, decaying)",
         lambda: simulation.consensus_verdict(t, np.exp(-t), stopped="size cap"),
         lambda v: v.status not in ("diverging", "converging") or f"called {v.status}")
    good("consensus_verdict(all zero)", lambda: simulation.consensus_verdict(t, 0 * t),
         lambda v: v.status == "converging")
    good("simulate(delays 1e3, t_end 5)", lambda: sim(s, [1e3] * 3, x0(), 5.0),
         lambda tr: bool(np.all(np.isfinite(tr.x))) and tr.t[-1] == 5.0)
    good("simulate(delays 1e5, t_end 5)", lambda: sim(s, [1e5] * 3, x0(), 5.0),
         lambda tr: bool(np.all(np.isfinite(tr.x))) and tr.t[-1] == 5.0)
    good("simulate(delays 1e-300)", lambda: sim(s, [1e-300] * 3, x0(), 2.0),
         lambda tr: bool(np.allclose(tr.x[-1], sim(sys3(), [0.0] * 3, x0(), 2.0).x[-1],
                                     rtol=1e-6, atol=1e-9)) or "differs from zero delays")
    size("simulate(t_end 1e5)", lambda: sim(s, [0.1] * 3, x0(), 1e5), lambda tr: tr.t[-1] == 1e5)
    size("simulate(t_end 1e9)", lambda: sim(s, [0.1] * 3, x0(), 1e9))
    size("simulate(N = 300 ring, t_end 50)", lambda: sim(ring(300), [0.1] * 300,
                                                         np.ones((300, 2)), 50.0))
    size("Trajectory.estimate_error (t_end 2e4)",
         lambda: sim(s, [0.1] * 3, x0(), 2e4).estimate_error())


def _roots_cases() -> None:
    s = sys3()
    cr = roots.characteristic_roots
    for tau in (np.nan, -1.0, [0.1, 0.1], "a", None):
        bad(f"characteristic_roots(delays {tau!r})", lambda tau=tau: cr(s, tau), "delays")
    for k in (0, 2.5, "a", -1):
        bad(f"characteristic_roots(k={k!r})", lambda k=k: cr(s, 0.1, k), "k")
    size("characteristic_roots(k=1e308)", lambda: cr(s, 0.1, 1e308), names=("k",))
    bad("characteristic_roots(system None)", lambda: cr(None, 0.1), "system")
    bad("characteristic_roots(N = 1)", lambda: cr(single_agent(), []), "agent", "N = 1")
    good("characteristic_roots(no edges) = eig(A)", lambda: cr(ll.MultiAgentSystem(
        [[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3))), []).abscissa,
        lambda a: abs(a + 1.0) <= 1e-9, "edge")
    bad("spectral_abscissa(delays NaN)", lambda: roots.spectral_abscissa(s, np.nan), "delays")
    good("characteristic_roots(delays 1e3)", lambda: cr(s, 1e3),
         lambda r: bool(np.all(np.isfinite(r.roots))) and r.verdict.holds is False)
    size("characteristic_roots(delays 1e5)", lambda: cr(s, 1e5),
         lambda r: bool(np.all(np.isfinite(r.roots))) and r.verdict.holds is False)
    good("spectral_abscissa(delays 1e4)", lambda: roots.spectral_abscissa(s, 1e4),
         lambda a: math.isfinite(a) and a > 0, "delay")
    good("characteristic_roots(delays 0) = eigenvalues", lambda: cr(s, 0.0, 4).roots,
         lambda r: bool(np.allclose(np.sort_complex(r), np.sort_complex(
             np.linalg.eigvals(sys3().delay_free_matrix)))))
    good("characteristic_roots(delays 1e-300) like 0", lambda: cr(s, 1e-300).abscissa,
         lambda a: abs(a - cr(sys3(), 0.0).abscissa) <= 1e-9)
    at_margin = LinearDDE([[0.0]], [[[-1.0]]])
    good("characteristic_roots(x' = -x(t - pi/2)): not stable",
         lambda: cr(at_margin, math.pi / 2), lambda r: not certainly_stable(r) or
         f"called stable, abscissa {r.abscissa:.3g}")
    good("characteristic_roots(x' = -x(t - 1/e)): double root -e",
         lambda: cr(at_margin, 1 / math.e, 2),
         lambda r: any(m == 2 and abs(v + math.e) < 1e-6 for v, m, _ in r.multiple))
    rng = np.random.default_rng(1)
    T = rng.standard_normal((2, 2))
    osc = T @ np.array([[0.0, 1.0], [-1.0, 0.0]]) @ np.linalg.inv(T)
    good("characteristic_roots(undamped oscillator)",
         lambda: cr(LinearDDE(osc, np.zeros((1, 2, 2))), 0.3),
         lambda r: not certainly_stable(r) or f"called stable, abscissa {r.abscissa:.3g}")
    good("characteristic_roots(oscillator with a null delayed term)",
         lambda: cr(LinearDDE(osc, 1e-300 * np.ones((1, 2, 2))), 0.3),
         lambda r: not certainly_stable(r) or f"called stable, abscissa {r.abscissa:.3g}")
    good("characteristic_roots(root at s = 0 for every delay)",
         lambda: cr(LinearDDE([[1.0]], [[[-1.0]]]), 0.7),
         lambda r: not certainly_stable(r) or f"called stable, abscissa {r.abscissa:.3g}")
    margin = float(margins.uniform_delay_margin(s))
    good("characteristic_roots(repaired at its exact uniform margin): not stable",
         lambda: cr(s, margin), lambda r: not certainly_stable(r) or
         f"called stable, abscissa {r.abscissa:.3g}")


def _margin_consistent(system, direction=None, **kw):
    """The margin's kind is one of five and agrees with the roots on its ray."""
    def check(m):
        d = np.ones(system.r) if direction is None else np.asarray(direction, dtype=float)
        a = float(m)
        if not isinstance(m, margins.DelayMargin) or m.kind not in KINDS:
            return f"not a DelayMargin of a known kind: {m!r}"
        absc0 = float(np.linalg.eigvals(system.delay_free_matrix).real.max())
        if d.size == 0:  # no edge, no delay: z' = (I kron A) z
            want = (math.inf, NEVER) if absc0 < 0 else (0.0, UNSTABLE)
            return (a, m.kind) == want or f"{m!r} with no delay and abscissa {absc0:.3g}"
        if m.kind == UNSTABLE:
            return (a == 0 and absc0 >= -1e-9) or f"{m!r} but abscissa {absc0:.3g} at 0"
        if absc0 >= 0:
            return f"unstable at zero delay (abscissa {absc0:.3g}) but {m!r}"
        if math.isinf(a):
            if m.kind != NEVER:
                return f"infinite but of kind {m.kind!r}"
            far = [roots.spectral_abscissa(system, t * d) for t in (2.0, 20.0)]
            return max(far) < 0 or f"{m!r} but abscissae {far} at alpha = 2, 20"
        if not 0 < a < math.inf:
            return f"{m!r}"
        before = roots.spectral_abscissa(system, 0.99 * a * d)
        if before >= 0:
            return f"{m!r} but abscissa {before:.3g} just before"
        if m.kind == CROSSES:
            after = roots.spectral_abscissa(system, 1.01 * a * d)
            return after > 0 or f"{m!r} but abscissa {after:.3g} just past"
        return True
    return check


def _margin_cases() -> None:
    s = sys3()
    dm = margins.delay_margin
    for d in ([0, 0, 0], [np.nan, 1, 1], [-1, 1, 1], [1, 1], "abc"):
        bad(f"delay_margin(direction {d!r})", lambda d=d: dm(s, d), "direction")
    for am in (-1.0, np.inf, np.nan, 0.0, "a"):
        bad(f"delay_margin(alpha_max {am!r})", lambda am=am: dm(s, [1, 0.5, 0.2], alpha_max=am),
            "alpha_max")
    bad("delay_margin(method 'x')", lambda: dm(s, method="x"), "method")
    bad("delay_margin(method 'modes', non-uniform)", lambda: dm(s, [1, 0.5, 0.2],
                                                                method="modes"), "method")
    bad("delay_margin(system None)", lambda: dm(None), "system")
    bad("uniform_delay_margin(N = 1)", lambda: margins.uniform_delay_margin(single_agent()),
        "agent", "N = 1")
    margin = float(margins.uniform_delay_margin(s))
    good("delay_margin(uniform) = per-mode route = sweep",
         lambda: (float(dm(s)), float(dm(s, method="sweep"))),
         lambda a: all(abs(x - margin) <= 1e-9 * margin for x in a) or f"{a!r} vs {margin!r}")
    good("delay_margin(2 d) = delay_margin(d) / 2", lambda: float(dm(s, [2, 1, 0.4])),
         lambda a: abs(a - float(dm(sys3(), [1, 0.5, 0.2])) / 2) <= 1e-8 * a or f"{a!r}")
    good("DelayMargin is a float with a kind", lambda: dm(s),
         lambda m: isinstance(m, float) and m.kind in KINDS and repr(m).startswith("Delay"))
    # an unstable ray must never get an infinite margin; every margin agrees with the roots
    p = paper_sys()
    osc = np.array([[0.0, 1.0], [-1.0, 0.0]])
    forest = ll.MultiAgentSystem([[0.2]], [[1.0]], [[1.0]], np.zeros((3, 3)))
    hurwitz_forest = ll.MultiAgentSystem([[-1.0]], [[1.0]], [[1.0]], np.zeros((3, 3)))
    two = LinearDDE([[-2.0]], [[[0.5]], [[0.5]]])
    rays = [
        ("repaired", s, None), ("repaired", s, [1, 0.5, 0.2]), ("repaired", s, [1, 0, 0]),
        ("repaired", s, [0, 0, 1]), ("repaired", s, [1, 1e-9, 1]),
        ("printed gain (unstable)", p, None), ("printed gain (unstable)", p, [1, 0.5, 0.2]),
        ("alternative reading", examples.paper_alternative().system, None),
        ("unstable agents", unstable_agents(1), None),
        ("unstable agents", unstable_agents(1), [1, 0.3, 0.7, 0.1]),
        ("unstable oscillators", unstable_agents(2), None),
        ("ring 4", ring(4), None), ("ring 4", ring(4), [1, 0.2, 0.5, 0.9]),
        ("x' = -x(t - tau)", LinearDDE([[0.0]], [[[-1.0]]]), None),
        ("x' = 0.5 x - 0.1 x(t - tau) (unstable)", LinearDDE([[0.5]], [[[-0.1]]]), None),
        ("x' = x - x(t - tau) (root at 0)", LinearDDE([[1.0]], [[[-1.0]]]), None),
        ("undamped oscillator, null delayed term", LinearDDE(osc, 1e-300 * np.ones((1, 2, 2))),
         None),
        ("x' = -2x + 0.5x(t - tau)", LinearDDE([[-2.0]], [[[0.5]]]), None),
        ("x' = -2x + 0.5x(t - t1) + 0.5x(t - t2)", two, [1.0, math.sqrt(2)]),
        ("x' = -2x + 0.5x(t - t1) + 0.5x(t - t2)", two, [1.0, 0.5]),
    ]
    for label, system, d in rays:
        what = "uniform" if d is None else f"d = {np.round(d, 3).tolist()}"
        good(f"delay_margin({label}, {what}) agrees with the roots",
             lambda system=system, d=d: dm(system, d), _margin_consistent(system, d))
        if d is None:
            good(f"uniform_delay_margin({label}) agrees with the roots",
                 lambda system=system: margins.uniform_delay_margin(system),
                 _margin_consistent(system, None))
    for label, system in (("unstable agents", forest), ("Hurwitz agents", hurwitz_forest)):
        good(f"uniform_delay_margin(no edges, {label}) agrees with the roots",
             lambda system=system: margins.uniform_delay_margin(system),
             _margin_consistent(system, np.zeros(0)))
        good(f"delay_margin(no edges, {label})", lambda system=system: dm(system),
             _margin_consistent(system, np.zeros(0)), "edge")
    rng = np.random.default_rng(7)
    for seed in range(6):
        system = random_system(rng, int(rng.integers(2, 4)))
        d = rng.uniform(0.1, 1.0, system.r)
        good(f"delay_margin(random system {seed}, random ray) agrees with the roots",
             lambda system=system, d=d: dm(system, d), _margin_consistent(system, d),
             timeout=120)
    good("delay_margin(incommensurate, alpha_max 5): capped or crosses",
         lambda: dm(two, [1.0, math.sqrt(2)], alpha_max=5.0),
         lambda m: (m.kind in (CAPPED, NEVER) and (m.kind != CAPPED or
                                                                   float(m) <= 5.0 + 1e-9))
         or repr(m))
    st = box_oracles.stable_region
    bad("stable_region(tau1 NaN)", lambda: st(s, 0, 1, [np.nan], [0.1]), "tau1")
    bad("stable_region(tau1 empty)", lambda: st(s, 0, 1, [], [0.1]), "tau1")
    bad("stable_region(tau2 negative)", lambda: st(s, 0, 1, [0.1], [-0.1]), "tau2")
    bad("stable_region(tau1 2-D)", lambda: st(s, 0, 1, [[0.1, 0.2]], [0.1]), "tau1")
    bad("stable_region(k1=-1)", lambda: st(s, -1, 1, [0.1], [0.1]), "k1")
    bad("stable_region(k1=0.5)", lambda: st(s, 0.5, 1, [0.1], [0.1]), "k1")
    bad("stable_region(k1 = k2)", lambda: st(s, 1, 1, [0.1], [0.1]), "k1", "k2")
    bad("stable_region(others length)", lambda: st(s, 0, 1, [0.1], [0.1], [0.1, 0.1]), "others")
    bad("stable_region(others NaN)", lambda: st(s, 0, 1, [0.1], [0.1], np.nan), "others")
    good("stable_region(one point) = characteristic_roots",
         lambda: st(s, 0, 2, [0.2], [0.3], 0.1).abscissa[0, 0],
         lambda a: abs(a - roots.spectral_abscissa(sys3(), [0.2, 0.1, 0.3])) <= 1e-9)


def random_system(rng, N):
    """Random 2-state agents on a random weighted graph, consensus without delay."""
    while True:
        adj = graphs.random_digraph(N, p=0.5, seed=int(rng.integers(1 << 30)))
        adj = adj * rng.uniform(0.3, 2.0, adj.shape)
        s = ll.MultiAgentSystem(rng.normal(size=(2, 2)), rng.normal(size=(2, 1)),
                                2 * rng.normal(size=(1, 2)), adj)
        if np.linalg.eigvals(s.delay_free_matrix).real.max() < -0.05:
            return s


def _compare_cases() -> None:
    s = sys3()
    bad("compare(directions empty)", lambda: compare.compare(s, []), "direction")
    bad("compare(direction zeros)", lambda: compare.compare(s, [[0, 0, 0]], tol=0.05,
                                                            forms=[("sound", "kron")]),
        "direction")
    bad("compare(mu 1.5)", lambda: compare.compare(s, mu=1.5), "mu")
    bad("compare(tol 0)", lambda: compare.compare(s, tol=0.0, forms=[("sound", "kron")]), "tol")
    bad("compare(tol NaN)", lambda: compare.compare(s, tol=np.nan, forms=[("sound", "kron")]),
        "tol")
    bad("compare(forms variant 'x')", lambda: compare.compare(s, forms=[("x", "kron")]),
        "variant")
    bad("compare(forms structure 'x')", lambda: compare.compare(s, forms=[("sound", "x")]),
        "structure")
    bad("compare(forms ('sound',))", lambda: compare.compare(s, forms=[("sound",)]), "form")
    bad("compare(forms 'sound')", lambda: compare.compare(s, forms="sound"), "form")
    bad("compare(system None)", lambda: compare.compare(None), "system")
    good("compare(Wirtinger(0), Legendre(1)): no counterexample", lambda: compare.compare(
        s, forms=[(Wirtinger(0), "kron"), (Legendre(1), "kron")], tol=1e-2),
        lambda c: c.counterexamples == [] or c.counterexamples)
    good("compare(printed gain): exact 0, bounds 0", lambda: compare.compare(
        paper_sys(), forms=[("sound", "kron")], tol=1e-2).rays[0],
        lambda r: (float(r.exact) == 0 and all(b == 0 for b in r.bounds.values())) or repr(r))
    for p in (1, 2.5, "a", 0):
        bad(f"worst_in_box(points {p!r})", lambda p=p: box_oracles.worst_in_box(s, [0.1] * 3, p),
            "points")
    size("worst_in_box(points 1e308)", lambda: box_oracles.worst_in_box(s, [0.1] * 3, 1e308),
         names=("points",))
    bad("worst_in_box(taubar NaN)", lambda: box_oracles.worst_in_box(s, [np.nan] * 3), "taubar")
    bad("worst_in_box(taubar length)", lambda: box_oracles.worst_in_box(s, [0.1] * 2), "taubar")
    bad("worst_in_box(system None)", lambda: box_oracles.worst_in_box(None, [0.1] * 3), "system")
    good("worst_in_box(beyond the margin) unstable", lambda: box_oracles.worst_in_box(s, 0.6),
         lambda b: b.verdict.holds is False)
    good("worst_in_box(taubar 0)", lambda: box_oracles.worst_in_box(s, 0.0),
         lambda b: b.verdict.holds is True)
    sr = compare.slice_regions
    for n in (1, 0, 2.5, "a"):
        bad(f"slice_regions(n_rays {n!r})", lambda n=n: sr(s, 0.5, n_rays=n), "n_rays")
    bad("slice_regions(exact_rays 1)", lambda: sr(s, 0.5, exact_rays=1), "exact_rays")
    size("slice_regions(exact_rays 1e308)", lambda: sr(s, 0.5, exact_rays=1e308),
         names=("exact_rays",))
    size("slice_regions(n_rays 1e308)", lambda: sr(s, 0.5, n_rays=1e308), names=("n_rays",))
    bad("slice_regions(k1 = k2)", lambda: sr(s, 0.5, 0, 0), "k1", "k2")
    bad("slice_regions(k1 0.5)", lambda: sr(s, 0.5, 0.5, 1, n_rays=2, forms=[("sound", "kron")],
                                            tol=0.05), "k1")
    bad("slice_regions(k2 3)", lambda: sr(s, 0.5, 0, 3, n_rays=2, forms=[("sound", "kron")],
                                          tol=0.05), "k2")
    bad("slice_regions(k1 -1)", lambda: sr(s, 0.5, -1, 1, n_rays=2, forms=[("sound", "kron")],
                                           tol=0.05), "k1")
    bad("slice_regions(forms)", lambda: sr(s, 0.5, forms=[("x", "kron")]), "variant")
    bad("slice_regions(tol 0)", lambda: sr(s, 0.5, forms=[("sound", "kron")], tol=0.0), "tol")
    bad("slice_regions(mu 1)", lambda: sr(s, 1.0, forms=[("sound", "kron")]), "mu")
    good("slice_regions: certified inside exact", lambda: sr(
        s, 0.0, 0, 2, n_rays=3, forms=[("sound", "kron"), (Legendre(1), "kron")], tol=0.02,
        exact_rays=8), lambda reg: all(
        np.all(np.array(r.radii, dtype=float) <= reg.exact_radii * (1 + 1e-6))
        for r in reg.certified.values()) or "a certified radius beyond the exact one")


def _design_cases() -> None:
    s = sys3()
    A, B, adj = s.A, s.B, s.adjacency
    dg = design.delay_gain
    fast = {"order": 0, "epsilons": (0.5,), "tol": 1e-2, "alpha_max": 1.0, "decay_rate": 0.4}
    bad("delay_gain(A NaN)", lambda: dg([[np.nan, 0], [0, 1]], B, adj), "A")
    bad("delay_gain(B rows)", lambda: dg(A, np.ones((3, 1)), adj), "B")
    bad("delay_gain(adjacency self-loop)", lambda: dg(A, B, np.eye(3)), "adjacency", "self-loop")
    bad("delay_gain(no spanning tree)", lambda: dg(A, B, np.zeros((3, 3))), "spanning tree",
        "edge")
    bad("delay_gain(not stabilizable)", lambda: dg([[1.0, 0], [0, 2.0]], [[1.0], [0.0]], adj),
        "stabilizable")
    bad("delay_gain(mu 0.5)", lambda: dg(A, B, adj, 0.5), "mu")
    bad("delay_gain(direction zeros)", lambda: dg(A, B, adj, direction=[0, 0, 0]), "direction")
    bad("delay_gain(direction length)", lambda: dg(A, B, adj, direction=[1, 1]), "direction")
    bad("delay_gain(decay_rate -1)", lambda: dg(A, B, adj, decay_rate=-1.0), "decay_rate")
    bad("delay_gain(epsilons [])", lambda: dg(A, B, adj, epsilons=()), "epsilons")
    bad("delay_gain(epsilons [0])", lambda: dg(A, B, adj, epsilons=(0.0,)), "epsilons")
    bad("delay_gain(epsilons 'a')", lambda: dg(A, B, adj, epsilons="a"), "epsilons")
    bad("delay_gain(tol 0)", lambda: dg(A, B, adj, tol=0.0), "tol")
    # tol above alpha_max is a coarse search, not a wrong one (max_delay(alpha_max=tol) alike):
    # the answer is capped at alpha_max or a scale the design's form certifies
    good("delay_gain(alpha_max < tol) certified", lambda: dg(A, B, adj, **(fast | {
        "tol": 0.1, "alpha_max": 0.05})),
         lambda g: (0 < g.design_bound <= 0.05 and bool(lmi.check(
             g.system, g.design_bound, 0.0, g.form, g.structure))) or f"{g.design_bound!r}")
    bad("delay_gain(order 13)", lambda: dg(A, B, adj, order=13), "order")
    bad("delay_gain(certify 'x')", lambda: dg(A, B, adj, certify="x"), "certify")
    bad("delay_gain(structure 'x')", lambda: dg(A, B, adj, structure="x"), "structure")
    refuse("delay_gain(tol 1e-20) refuses", lambda: dg(A, B, adj, **(fast | {"tol": 1e-20})),
           "tol", within=30)
    good("delay_gain(fast): certified <= exact, and >= the design's bound",
         lambda: dg(A, B, adj, **fast), lambda res: (
             res.design_bound <= float(res.certified) + 1e-2
             and float(res.certified) <= res.exact() * (1 + 1e-6))
         or f"design {res.design_bound}, certified {res.certified!r}, exact {res.exact()}",
         timeout=180)
    refuse("delay_gain(ring of 50) refuses", lambda: dg(
        ring(50).A, ring(50).B, graphs.ring(50)), within=15)


def _inequality_cases() -> None:
    f = inequalities.random_function("trigonometric", 2)
    bad("random_function(family)", lambda: inequalities.random_function("xx"), "family")
    for n in (0, 2.5, "a", -1):
        bad(f"random_function(n={n!r})", lambda n=n: inequalities.random_function(n=n), "n")
    bad("affine_function(c NaN)", lambda: inequalities.affine_function([np.nan], [1.0]), "c")
    bad("affine_function(lengths)", lambda: inequalities.affine_function([1.0], [1.0, 2.0]),
        "c", "v")
    bad("jensen(gamma 0)", lambda: inequalities.jensen(f, 0.0), "gamma")
    bad("jensen(gamma NaN)", lambda: inequalities.jensen(f, np.nan), "gamma")
    bad("jensen(gamma 1e300)", lambda: inequalities.jensen(f, 1e300), "gamma")
    bad("jensen(X not SPD)", lambda: inequalities.jensen(f, 1.0, -np.eye(2)), "X")
    bad("jensen(X shape)", lambda: inequalities.jensen(f, 1.0, np.eye(3)), "X")
    bad("jensen(X non-symmetric)", lambda: inequalities.jensen(f, 1.0, [[1, 1], [0, 1]]), "X")
    bad("jensen(t NaN)", lambda: inequalities.jensen(f, 1.0, None, np.nan), "t")
    bad("jensen(f not a function)", lambda: inequalities.jensen(3.0, 1.0), "f", "function")
    bad("split_bound(h1 > h2)", lambda: inequalities.split_bound(f, 1.0, 0.5, 0.7), "h1", "h2")
    bad("split_bound(tau outside)", lambda: inequalities.split_bound(f, 0.1, 0.5, 0.7), "tau")
    bad("split_bound(h1 NaN)", lambda: inequalities.split_bound(f, np.nan, 0.5, 0.3), "h1")
    bad("quadratic_integral(a NaN)", lambda: inequalities._quadratic_integral(f, np.nan, 1.0), "a")
    good("quadratic_integral(b < a) = -(a to b)", lambda: inequalities._quadratic_integral(
        f, 1.0, 0.0)[0], lambda v: abs(v + inequalities._quadratic_integral(f, 0.0, 1.0)[0])
         <= 1e-12 * max(1, abs(v)))
    bad("random_spd(n=0)", lambda: inequalities.random_spd(0), "n")
    bad("random_spd(condition NaN)", lambda: inequalities.random_spd(2, condition=np.nan),
        "condition")
    bad("random_spd(condition 0.5)", lambda: inequalities.random_spd(2, condition=0.5),
        "condition")
    bad("split_matrix(Y NaN)", lambda: inequalities.split_matrix([[np.nan]]), "Y")
    bad("jensen(from_callables raising)", lambda: inequalities.jensen(
        inequalities.from_callables(boom, boom), 1.0), "user-boom")
    bad("jensen(from_callables NaN)", lambda: inequalities.jensen(
        inequalities.from_callables(lambda s: [np.nan], lambda s: [np.nan]), 1.0),
        "NaN", "z", "finite")
    bad("from_callables(not callable)", lambda: inequalities.from_callables(3, 4), "z",
        "callable")
    good("jensen holds on every family", lambda: [
        inequalities.jensen(inequalities.random_function(fam, 3, 5), 0.7).holds
        for fam in inequalities._FAMILIES], lambda h: all(h) or h)
    good("split_bound holds at tau = h1", lambda: inequalities.split_bound(f, 0.2, 0.9, 0.2),
         lambda b: b.holds)


def _size_cases() -> None:
    mu = 0.5
    size("characteristic_roots(ring N = 200)",
         lambda: roots.characteristic_roots(ring(200), 0.1, 1))
    size("characteristic_roots(ring N = 2000)",
         lambda: roots.characteristic_roots(ring(2000), 0.1, 1))
    size("delay_margin(ring N = 200)", lambda: float(margins.delay_margin(ring(200))))
    size("delay_margin(ring N = 200, non-uniform ray)",
         lambda: float(margins.delay_margin(ring(200), np.linspace(1, 2, 200))))
    size("lmi.check(ring N = 30)", lambda: lmi.check(ring(30), 0.1, mu).feasible)
    size("lmi.check(ring N = 200)", lambda: lmi.check(ring(200), 0.1, mu).feasible)
    size("lmi.check(ring N = 12, full)", lambda: lmi.check(ring(12), 0.1, mu, "sound",
                                                           "full").feasible)
    size("lmi.max_delay(ring N = 12)", lambda: lmi.max_delay(ring(12), mu))
    size("lmi.check(ring N = 10, Legendre(12))",
         lambda: lmi.check(ring(10), 0.1, 0.0, Legendre(12)).feasible)
    size("climb(ring N = 12, Legendre(3))", lambda: hierarchy.climb(ring(12), Legendre(3)))
    size("hypotheses.report(ring N = 400)", lambda: hypotheses.report(ring(400)))
    size("worst_in_box(points = 10)", lambda: box_oracles.worst_in_box(sys3(), [0.2] * 3, 10))
    size("worst_in_box(points = 40)", lambda: box_oracles.worst_in_box(sys3(), [0.2] * 3, 40))
    size("stable_region(200 x 200 grid)",
         lambda: box_oracles.stable_region(sys3(), 0, 1, np.linspace(0, 0.5, 200),
                                       np.linspace(0, 0.5, 200)))
    size("compare(ring N = 15, every form)", lambda: compare.compare(ring(15), mu=mu))
    size("slice_regions(n_rays = 64)", lambda: compare.slice_regions(sys3(), mu, n_rays=64))
    size("lmi.region(n_rays = 200)", lambda: lmi.region(sys3(), mu, n_rays=200))
    size("verify_lemma1(complete N = 60)",
         lambda: oracles.verify_lemma1(ll.MultiAgentSystem(
             [[-1.0]], [[1.0]], [[1.0]], graphs.complete(60))).holds)

    def wirtinger_refuses(call):
        def run():
            built, real = [], Wirtinger.model

            def spy(self, *args, **kwargs):
                built.append(1)
                return real(self, *args, **kwargs)

            Wirtinger.model = spy  # in the child only
            try:
                call()
            except ll.TooLarge:
                if built:
                    raise RuntimeError("refused only after building the model") from None
                raise
            return "answered"
        return run

    r12 = ring(12)
    refuse("lmi.check(Wirtinger(1), r = 12) refuses before building",
           wirtinger_refuses(lambda: lmi.check(r12, 0.1, 0.2, Wirtinger(1))), within=5)
    refuse("lmi.max_delay(Wirtinger(1), r = 12) refuses before building",
           wirtinger_refuses(lambda: lmi.max_delay(r12, 0.2, variant=Wirtinger(1))), within=5)
    refuse("compare(Wirtinger(1), r = 12) refuses before building",
           wirtinger_refuses(lambda: compare.compare(r12, forms=[(Wirtinger(1), "kron")])),
           within=10)
    good("no_limits(): nested, and restored after an exception", _no_limits_restored,
         lambda out: out == "restored" or out)


def _no_limits_restored():
    def big():
        oracles.RandomPiecewiseLinear(0.1, 0.2, 0.5, segment=1e-3, horizon=1e8)

    try:
        with ll.no_limits(), ll.no_limits():
            raise KeyError("inside")
    except KeyError:
        pass
    try:
        big()
    except ll.TooLarge as exc:
        return "restored" if is_refusal(exc) else f"unclear message: {exc}"
    return "the limits stayed lifted"


# ------------------------------------------------------------------- 3. teaching layer
class RaisingFloat:
    def __float__(self):
        raise ArithmeticError("__float__ raised")

    __complex__ = __int__ = __index__ = __float__


class RaisingArray:
    def __array__(self, *args, **kwargs):
        raise RuntimeError("__array__ raised")


class RaisingIter:
    def __iter__(self):
        raise RuntimeError("__iter__ raised")

    def __len__(self):
        raise RuntimeError("__len__ raised")

    def __getitem__(self, i):
        raise RuntimeError("__getitem__ raised")


class RaisingEverything(RaisingFloat, RaisingArray, RaisingIter):
    def __eq__(self, other):
        raise RuntimeError("__eq__ raised")

    def __bool__(self):
        raise RuntimeError("__bool__ raised")

    def __str__(self):
        raise RuntimeError("__str__ raised")

    __repr__ = __hash__ = __str__


class EvilError(Exception):
    def __str__(self):
        raise RuntimeError("the exception's __str__ raised")


def _evil(*_args):
    raise EvilError


def _answers():
    """Answers a student might give, or that no one should be able to break a check with."""
    nan_matrix = np.full((3, 3), np.nan)
    return {
        "None": None, "NaN": math.nan, "inf": math.inf, "-inf": -math.inf, "1e308": 1e308,
        "-1e308": -1e308, "10**400": 10**400, "-10**400": -(10**400), "0": 0, "True": True,
        "complex NaN": complex(math.nan, 1.0), "'1.0'": "1.0", "'abc'": "abc", "b'x'": b"x",
        "[]": [], "[[]]": [[]], "[NaN] * 3": [math.nan] * 3, "NaN matrix": nan_matrix,
        "ragged list": [[1, 2], [3]], "dict": {"a": 1}, "set": {1, 2}, "object()": object(),
        "generator": (i for i in range(3)), "1e308 matrix": np.full((2, 2), 1e308),
        "object array": np.array([None, "a"], dtype=object), "__float__ raises": RaisingFloat(),
        "__array__ raises": RaisingArray(), "__iter__ raises": RaisingIter(),
        "everything raises": RaisingEverything(),
        "[__float__ raises]": [RaisingFloat()] * 3,
        "function -> NaN": lambda *a, **k: math.nan,
        "function -> NaN matrix": lambda *a, **k: nan_matrix,
        "function -> 10**400": lambda *a, **k: 10**400,
        "function -> 'abc'": lambda *a, **k: "abc",
        "function -> None": lambda *a, **k: None,
        "function -> __array__ raises": lambda *a, **k: RaisingArray(),
        "function -> __float__ raises": lambda *a, **k: RaisingFloat(),
        "function -> everything raises": lambda *a, **k: RaisingEverything(),
        "function raising": boom, "function raising RuntimeError": lambda *a, **k: (
            _ for _ in ()).throw(RuntimeError("student's RuntimeError")),
        "function of no argument": lambda: 1.0,
        "function raising, its __str__ raising": _evil,
        "class (callable)": RaisingFloat,
    }


class CheckRaised(Exception):
    """An exercise check raised on an answer (it must return a Verdict)."""


#: Answers that may be right for some exercise (the others must never score full marks).
PLAUSIBLE = ("0", "True", "[]", "'1.0'")


def _library_frame(exc: BaseException) -> str:
    """The deepest frame of lessonlib in a traceback (where the exception escaped)."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if "lessonlib" in f.filename]
    f = (frames or traceback.extract_tb(exc.__traceback__))[-1]
    return f"{os.path.basename(f.filename)}:{f.lineno}"


def _exercise_run(check, arity):
    """Every answer, in every position: the check returns a Verdict, never raises."""
    def run():
        raised, problems = [], []
        for label, answer in _answers().items():
            for pos in range(arity):
                args = [answer if i == pos else None for i in range(arity)]
                where = f"answer {label}" + (f" in position {pos + 1}" if arity > 1 else "")
                try:
                    v = check(*args)
                    text, shown = str(v), v.to_json()
                    read = check.read(*args)
                except BaseException as exc:
                    try:
                        msg = str(exc)
                    except BaseException:
                        msg = "(its message raised too)"
                    raised.append(f"on {where}: {type(exc).__name__}: {msg[:100]} (at "
                                  f"{_library_frame(exc)})")
                    continue
                try:  # what the notebook shows, and the grader's round trip, are JSON
                    json.dumps(shown)
                    graded = check.verdict(json.loads(json.dumps(read))).status
                except Exception as exc:
                    graded = f"not JSON-ready ({type(exc).__name__}: {str(exc)[:60]})"
                if v.status not in ("correct", "not yet") or not text:
                    problems.append(f"{where}: status {v.status!r}")
                elif v.status == "correct" and label not in PLAUSIBLE:
                    problems.append(f"{where}: scored correct")
                elif graded != v.status:
                    problems.append(f"{where}: {v.status!r} here, {graded!r} when graded")
        if raised:
            raise CheckRaised(f"raised {len(raised)} time(s), " + "; ".join(raised[:3]))
        return problems or "ok"
    return run


def _arity(check) -> int:
    """How many answers a check takes (1 or 2), from public calls only."""
    try:
        check.read(None, None)
    except TypeError:
        return 1
    return 2


def _exercise_cases() -> None:
    for chk in exercises.catalogue():
        arity = _arity(chk)
        good(f"exercise {chk.number} {chk.__name__}: never raises, whatever the answer",
             _exercise_run(chk, arity), lambda out: out == "ok" or "; ".join(out[:4]),
             timeout=300)


def _teach_cases() -> None:
    bad("graph_demo(family 'x')", lambda: demos.graph_demo("x"), "family")
    bad("graph_demo(N 0)", lambda: demos.graph_demo("directed path", 0), "N")
    bad("graph_demo(N 11)", lambda: demos.graph_demo("directed path", 11), "N")
    bad("graph_demo(N 2.5)", lambda: demos.graph_demo("directed path", 2.5), "N")
    bad("graph_demo().set(unknown control)", lambda: demos.graph_demo().set(nope=1), "control")
    bad("graph_demo().for_projector(5)", lambda: demos.graph_demo().for_projector(5), "scale")
    bad("graph_demo().for_projector('a')", lambda: demos.graph_demo().for_projector("a"),
        "scale")
    bad("modes_demo(example 'x')", lambda: demos.modes_demo("x"), "example")
    bad("modes_demo(graph 'x')", lambda: demos.modes_demo(graph="x"), "graph")
    bad("inequality_demo(family 'x')", lambda: demos.inequality_demo("x"), "family")
    good("inequality_demo(h1 > h2) says so", lambda: demos.inequality_demo(h1=1.0, h2=0.5),
         lambda d: "h1 < h2" in d.status_text or d.status_text, "h1", "h2")
    good("inequality_demo(tau outside) says so", lambda: demos.inequality_demo(tau=5.0),
         lambda d: "tau" in d.status_text or d.status_text, "tau", "τ(t)")  # its slider's name
    bad("theorem1_demo(variant 'x')", lambda: demos.theorem1_demo(variant="x"), "variant")
    bad("theorem1_demo(structure 'x')", lambda: demos.theorem1_demo(structure="x"), "structure")
    good("theorem1_demo(n_rays 1): the region says so",
         lambda: (lambda d: (d.compute_region(), d.status_text))(demos.theorem1_demo(n_rays=1)),
         lambda out: (out[0] is False and "n_rays" in out[1]) or out, "n_rays")
    bad("example_demo(example 'x')", lambda: demos.example_demo("x"), "example")
    bad("example_demo(kind 'x')", lambda: demos.example_demo(kind="x"), "kind")
    bad("example_demo(tau length)", lambda: demos.example_demo(tau=[0.1, 0.2]), "tau")
    bad("example_demo(tau NaN)", lambda: demos.example_demo(tau=np.nan), "tau")
    bad("example_demo(rate 2)", lambda: demos.example_demo(kind="time-varying", rate=2.0),
        "rate")
    bad("hierarchy_demo(system object())", lambda: demos.hierarchy_demo(object()), "system")
    bad("hierarchy_demo(k1 = k2)", lambda: demos.hierarchy_demo(k1=1, k2=1), "k1", "k2")
    bad("hierarchy_demo(orders structure 'x')",
        lambda: demos.hierarchy_demo(orders={"x": (0,)}), "structure")
    bad("hierarchy_demo(orders order 99)",
        lambda: demos.hierarchy_demo(orders={"kron": (99,)}, n_rays=2, exact_rays=4), "order")
    bad("hierarchy_demo(n_rays 1)", lambda: demos.hierarchy_demo(n_rays=1), "n_rays")
    bad("graph_figure('x')", lambda: plotting.graph_figure("x"), "adjacency", "graph")
    bad("graph_figure(non-square)", lambda: plotting.graph_figure(np.ones((2, 3))), "adjacency")
    bad("trajectories_figure([], [])", lambda: plotting.trajectories_figure([], []), "run",
        "title")
    bad("figure1(a system)", lambda: plotting.figure1(sys3()), "trajectory", "run")
    bad("regions_figure(an lmi._Region)",
        lambda: plotting.regions_figure(lmi.region(sys3(), MU, n_rays=2, tol=0.05)), "regions",
        "exact")
    bad("report._prepare_folder(a file's child)",
        lambda: report._prepare_folder("/dev/null/figures"), "folder", "cannot")
    good("figure1(a simulation)", lambda: plotting.figure1(
        simulation.simulate(sys3(), examples.SIM_DELAYS, x0(), 5.0), "Figure 1").alt_text,
        lambda t: t.startswith("Figure 1"))


def _floquet_cases() -> None:
    """Periodic delays, the falsifier, the exact check and the enclosure (issues 20, 21)."""
    s, fb = sys3(), LinearDDE([[0.0]], [[[-1.0]]])
    fq, pl, saw = floquet.floquet, ll.delays.PiecewiseLinear, floquet.sawtooth
    for period in (np.nan, 0.0, -1.0, "a", None):
        bad(f"floquet(period {period!r})", lambda p=period: fq(fb, [1.0], p), "period")
    bad("floquet(two delays, one edge)", lambda: fq(fb, [1.0, 0.5], 2.0), "delay")
    bad("floquet(delays not periodic)",
        lambda: fq(fb, [ll.delays.Sinusoidal(1.0, 0.5, 1.0)], 0.7), "periodic")
    bad("floquet(a negative delay)", lambda: fq(fb, [-1.0], 2.0), "delay")
    bad("floquet(system None)", lambda: fq(None, [1.0], 2.0), "system")
    good("floquet(tau = 1, T = 2) = |e^(2 W(-1))|", lambda: fq(fb, [1.0], 2.0).rho,
         lambda r: abs(r - abs(np.exp(2 * complex(scipy.special.lambertw(-1.0))))) < 1e-9)
    size("floquet(period 1e-6 under a delay of 1)", lambda: fq(fb, [1.0], 1e-6))
    size("floquet(ring N = 60)", lambda: fq(graphs_ring_system(60), [0.1] * 60, 1.0))
    for knots, start, end, period, why in (
            ([0.0, 1.0], [0.0, 0.5], [0.5], 2.0, "as many"), ([0.5], [0.0], [0.5], 2.0, "knots"),
            ([0.0], [-1.0], [0.5], 2.0, "negative"), ([0.0], [0.0], [0.5], 0.0, "period"),
            ([0.0], [np.nan], [0.5], 2.0, "knots")):
        bad(f"PiecewiseLinear({why})", lambda a=(knots, start, end, period): pl(*a),
            "PiecewiseLinear", "delay", why)
    for args, why in (((1.0, 0.5, 0.5, 2.0), "low"), ((0.0, 1.0, 1.0, 2.0), "slope"),
                      ((0.0, 1.0, 0.5, 1.0), "period")):
        bad(f"sawtooth({why})", lambda a=args: saw(*a), "sawtooth", why)
    ds = floquet.destabilize
    bad("destabilize(mu = 1)", lambda: ds(fb, [1.0], mu=1.0), "mu")
    bad("destabilize(taubar negative)", lambda: ds(fb, [-1.0]), "taubar")
    bad("destabilize(taubar NaN)", lambda: ds(fb, [np.nan]), "taubar")
    bad("destabilize(two taubar, one edge)", lambda: ds(fb, [1.0, 1.0]), "taubar")
    good("destabilize(x' = -x(t - tau(t)), 1.55): found", lambda: ds(fb, [1.55]),
         lambda out: out.found and out.how == "periodic" and out.evidence.converged)
    good("destabilize(taubar 0): nothing", lambda: ds(s, [0.0, 0.0, 0.0], MU),
         lambda out: not out.found)
    fd = floquet.falsified_delay
    for rtol in (0.0, 1.0, np.nan, "a"):
        bad(f"falsified_delay(rtol {rtol!r})", lambda r=rtol: fd(fb, rtol=r), "rtol")
    bad("falsified_delay(direction 0)", lambda: fd(fb, direction=[0.0]), "direction")
    bad("falsified_delay(lower above the margin)", lambda: fd(fb, lower=2.0), "lower")
    good("falsified_delay(stable for every delay) = inf",
         lambda: fd(LinearDDE([[-2.0]], [[[1.0]]])), lambda a: a == math.inf)
    ve = exact.verify_exactly
    bad("verify_exactly(None)", lambda: ve(None), "verify_exactly", "lmi.check")
    bad("verify_exactly(an infeasible check)", lambda: ve(lmi.check(s, 5.0, MU)), "feasible")
    bad("verify_exactly(a hierarchy form)",
        lambda: ve(lmi.check(s, 0.1, 0.0, Legendre(1))), "form")
    good("verify_exactly(repaired at 0.1): holds", lambda: ve(lmi.check(s, 0.1, MU)),
         lambda v: v.holds is True)
    er = enclosure.enclose_root
    for guess in (np.nan, "a", None):
        bad(f"enclose_root(guess {guess!r})", lambda g=guess: er(fb, 1.0, g), "guess")
    for radius in (-1.0, np.nan, "a"):
        bad(f"enclose_root(radius {radius!r})", lambda r=radius: er(fb, 1.0, 1j, r), "radius")
    bad("enclose_root(max_boxes 0)", lambda: er(fb, 1.0, 1j, 1e-3, 0), "max_boxes")
    good("enclose_root(no root in the square): not one", lambda: er(fb, 1.0, 5 + 5j, 0.1),
         lambda v: v.holds is not True)


def graphs_ring_system(N):
    g = ll.graphs.ring(N)
    return ll.MultiAgentSystem([[0.0]], [[1.0]], [[1.0]], g)


def build() -> list[Case]:
    for make in (_example_cases, _model_cases, _graph_cases, _lemma1_cases, _protocol_cases,
                 _hypotheses_cases, _theorem1_cases, _lmi_cases, _delay_cases,
                 _simulation_cases, _roots_cases, _margin_cases, _compare_cases,
                 _design_cases, _inequality_cases, _size_cases, _exercise_cases, _teach_cases,
                 _floquet_cases):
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


def _where(exc: BaseException) -> str:
    tb = traceback.extract_tb(exc.__traceback__)[-1]
    return f"(at {os.path.basename(tb.filename)}:{tb.lineno})"


def classify(case: Case) -> tuple[str, str]:
    """Run one case here (in the child) and classify it."""
    start = time.perf_counter()
    try:
        value = case.run()
    except MemoryError as exc:
        if "Unable to allocate" in str(exc):  # numpy refused at once, giving the size
            return ("clear" if case.kind == "size" else "obscure"), f"MemoryError: {exc}"
        return "hang", "MemoryError (the memory limit was hit)"
    except case.errors as exc:
        took = time.perf_counter() - start
        msg = f"{type(exc).__name__}: {exc}"
        if case.kind == "refuse":
            if not (is_refusal(exc) or _names_in(exc, case.names)):
                return "obscure", msg
            if took > case.within:
                return "hang", f"refused only after {took:.1f} s (> {case.within:g} s): {msg}"
            return "clear", f"refused in {took:.2f} s: {msg}"
        if is_refusal(exc) and case.kind != "bad":
            return "clear", "refused: " + msg
        if case.kind == "bad":
            return ("clear" if _names_in(exc, case.names) or is_refusal(exc) else "obscure"), msg
        if case.refuse_ok and _names_in(exc, case.names):
            return "clear", "refused: " + msg
        return "obscure", f"{msg} {_where(exc)}"
    except UserBoom as exc:
        if case.kind == "bad" and "user-boom" in case.names:
            return "clear", f"the user's exception surfaced: {exc}"
        return "obscure", f"UserBoom: {exc}"
    except Exception as exc:
        if case.kind == "bad" and "user-boom" in case.names and _names_in(exc, case.names):
            return "clear", f"{type(exc).__name__}: {exc}"
        return "obscure", f"{type(exc).__name__}: {exc} {_where(exc)}"
    if case.kind == "bad":
        return "silent wrong", f"returned {_short(value)}"
    if case.kind == "refuse":
        return "silent wrong", f"answered instead of refusing: {_short(value)}"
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
    try:
        text = repr(value).replace("\n", " ")
    except Exception as exc:
        text = f"<repr raised {type(exc).__name__}>"
    return text if len(text) <= width else text[:width - 3] + "..."


def run_case(case: Case, timeout: float) -> tuple[str, str, float]:
    start = time.perf_counter()

    def work() -> tuple[str, str]:
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # the demos' progress lines
                return classify(case)
        except BaseException as exc:
            return "obscure", f"{type(exc).__name__}: {exc}"

    out = in_child(work, timeout, MEMORY_LIMIT)
    if out == TIMEOUT:
        return "hang", f"no answer within {timeout:g} s", time.perf_counter() - start
    if out == MEMORY:
        return ("hang", f"killed: resident memory above {MEMORY_LIMIT / 2**30:g} GB",
                time.perf_counter() - start)
    if out == CRASHED:
        return "hang", "the process died (an abort)", time.perf_counter() - start
    cat, msg = out
    return cat, msg, time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per case")
    parser.add_argument("--size-timeout", type=float, default=180.0,
                        help="seconds per large problem (the guard accepts up to 60 s estimated)")
    parser.add_argument("--only", default="", help="run only cases whose name matches this "
                        "regular expression (case-insensitive)")
    parser.add_argument("--verbose", action="store_true", help="print every case")
    parser.add_argument("--memory-gb", type=float, default=6.0,
                        help="resident-memory limit per case")
    args = parser.parse_args()
    global MEMORY_LIMIT
    MEMORY_LIMIT = int(args.memory_gb * 2**30)
    cases = [c for c in build() if re.search(args.only, c.name, re.IGNORECASE)]
    counts = dict.fromkeys(CATEGORIES, 0)
    start = time.perf_counter()
    for case in cases:
        limit = case.timeout or (args.size_timeout if case.kind == "size" else args.timeout)
        cat, msg, took = run_case(case, limit)
        counts[cat] += 1
        if args.verbose or cat != "clear":
            print(f"{cat:12s} {took:6.1f}s  {case.name}: {msg}", flush=True)
    print(f"\n{len(cases)} cases in {time.perf_counter() - start:.0f} s: "
          + ", ".join(f"{counts[c]} {c}" for c in CATEGORIES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
