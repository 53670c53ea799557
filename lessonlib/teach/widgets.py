"""The lessons' interactive demos, one factory each: ``ll.teach.widgets.graph_demo()`` and so on.

Every factory returns a :class:`lessonlib.teach.demo.Demo` (display it as the last line of a
cell; move its controls in the browser, or from Python with ``demo.controls[name].value``
or ``demo.set(...)``). The pattern, the rendering choice (a PNG in an ``ipywidgets.Image``)
and the error handling are described in :mod:`lessonlib.teach.demo`. This module holds no
mathematics: each demo only calls lessonlib's modules and draws what they return.

================================  ========  =====================================================
factory                           lesson    what moves, what it shows
================================  ========  =====================================================
:func:`graph_demo`                01        graph family, N, add/remove an edge: the drawing with
                                            Procedure 1's k, L, the L_k, the spectrum, the checks
:func:`modes_demo`                02        example, graph, the entries of K: the zero-delay modes
                                            eig(A - lambda_i BK) in the complex plane, the report
:func:`inequality_demo`           03        function family, seed, h1, h2, tau(t) in [h1, h2]: both
                                            sides of Lemmas 2 and 3 (and of the printed Lemma 3)
:func:`theorem1_demo`             04        example, variant, structure, each taubar_k and mu_k: the
                                            verified verdict and margin, M block by block, the
                                            certified region in a 2-D slice (on a button)
================================  ========  =====================================================
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import ipywidgets as w
import numpy as np

from .. import examples, graphs, hypotheses, inequalities, lemma1, theorem1
from .. import lmi as lessonlib_lmi
from .._arrays import integer, per_edge
from .._format import cnum, html_table, matrices_html, num
from ..system import MultiAgentSystem
from ..verdict import Verdict
from . import plotting
from ._engines import Engines, solver_status
from .demo import Demo, dropdown, float_slider, int_slider, panels, set_bounds
from .example_demo import ExampleDemo, example_demo  # lesson 05's demo, in its own module

__all__ = ["Demo", "ExampleDemo", "GraphDemo", "InequalityDemo", "ModesDemo", "Theorem1Demo",
           "Verdict", "example_demo", "graph_demo", "inequality_demo", "modes_demo",
           "theorem1_demo"]

PAPER_GRAPH = "paper example (3 agents)"
GRAPHS: dict[str, Callable[[int], np.ndarray]] = {
    PAPER_GRAPH: lambda N: graphs.paper_graph(), **graphs.FAMILIES,
}
"""The graphs the demos offer: the paper's, then the families of :data:`graphs.FAMILIES`."""

MAX_AGENTS = 12
"""Largest N offered by the sliders (the drawings stay readable up to about this size)."""

_MAX_LABELLED_EDGES = 24
_MAX_LISTED_EDGE_LAPLACIANS = 8


def _agent_options(N: int) -> list[tuple[str, int]]:
    return [(str(i + 1), i) for i in range(N)]


# ------------------------------------------------------------------------ lesson 01
class GraphDemo(Demo):
    """Lesson 01: build a graph and see its drawing, ``L``, the ``L_k`` and its spectrum.

    The graph is the chosen family at the chosen N, with the edges added or removed by the
    edge box applied on top (they are forgotten when the family or N changes).
    """

    def __init__(self, family: str = PAPER_GRAPH, N: int = 3) -> None:
        if family not in GRAPHS:
            raise ValueError(f"unknown graph {family!r}; choose one of {list(GRAPHS)}")
        N0 = GRAPHS[family](N).shape[0]
        self._edits: dict[tuple[int, int], bool] = {}
        controls = {
            "family": dropdown("graph", list(GRAPHS), family),
            "N": int_slider("agents N", N0, 1, MAX_AGENTS),
            "listener": dropdown("agent i", _agent_options(N0), min(1, N0 - 1)),
            "source": dropdown("listens to agent j", _agent_options(N0), 0),
            "edge": w.Checkbox(value=False, description="edge (i, j) present", indent=False),
        }
        controls["N"].disabled = family == PAPER_GRAPH
        fig = plotting.new_figure(8.4, 3.6)
        ax_graph, ax_spec = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1]})
        fig.subplots_adjust(left=0.02, right=0.97, bottom=0.14, top=0.9, wspace=0.2)
        spectrum = plotting.EigenvaluePlot(ax_spec, "eigenvalues of L", shade_unstable=False)
        super().__init__("Graphs and Laplacians (lesson 01)", controls, fig,
                         {"graph_axes": ax_graph, "spectrum": spectrum},
                         layout=[["family", "N"], ["listener", "source", "edge"]])
        self._sync_edge_box()

    @property
    def adjacency(self) -> np.ndarray:
        """The adjacency matrix shown now (the last valid one)."""
        return self.state["adjacency"]

    def on_control(self, name: str, value: Any) -> bool:
        """Reset the edits (family, N), sync the edge box (i, j), or record an edit (edge)."""
        c = self.controls
        if name in ("family", "N"):
            self._edits.clear()
            c["N"].disabled = c["family"].value == PAPER_GRAPH
            try:
                N = GRAPHS[c["family"].value](c["N"].value).shape[0]
            except ValueError:
                return True  # compute() raises it again and the demo shows the message
            with self.quiet():
                if c["N"].value != N:
                    c["N"].value = N
                if len(c["listener"].options) != N:
                    c["listener"].options = _agent_options(N)
                    c["source"].options = _agent_options(N)
                    c["listener"].value = min(1, N - 1)
                    c["source"].value = 0
            self._sync_edge_box(self._family_graph())
            return True
        if name in ("listener", "source"):
            self._sync_edge_box()
            return False  # the graph did not change
        i, j = c["listener"].value, c["source"].value  # name == "edge"
        if i == j:
            with self.quiet():
                c["edge"].value = False
            raise ValueError(f"agent {i + 1} cannot listen to itself: self-loops are not edges")
        self._edits[(i, j)] = bool(value)
        return True

    def _family_graph(self) -> np.ndarray:
        return GRAPHS[self.controls["family"].value](self.controls["N"].value)

    def _sync_edge_box(self, adjacency: np.ndarray | None = None) -> None:
        adj = self.adjacency if adjacency is None else adjacency
        i, j = self.controls["listener"].value, self.controls["source"].value
        box = self.controls["edge"]
        with self.quiet():
            box.value = bool(adj[i, j]) if i != j else False
            box.disabled = i == j
            box.description = (f"edge ({i + 1}, {j + 1}): {i + 1} listens to {j + 1}"
                               if i != j else "choose two different agents")

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Return the graph's Laplacian, per-edge Laplacians, spectrum and connectivity."""
        adj = GRAPHS[values["family"]](values["N"]).copy()
        for (i, j), present in self._edits.items():
            adj[i, j] = 1.0 if present else 0.0
        adj = graphs.validate_adjacency(adj)
        return {
            "adjacency": adj,
            "edges": graphs.procedure1_edges(adj),
            "L": graphs.laplacian(adj),
            "Lk": graphs.edge_laplacians(adj),
            "spectrum": graphs.laplacian_spectrum(adj),
            "roots": graphs.roots(adj),
            "strong": graphs.is_strongly_connected(adj),
        }

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Redraw the graph and the spectrum; list L and the L_k; state the connectivity."""
        ax = self.artists["graph_axes"]
        ax.clear()
        r = len(state["edges"])
        N = state["adjacency"].shape[0]
        plotting.draw_graph(state["adjacency"], ax, edge_labels=r <= _MAX_LABELLED_EDGES,
                            title=f"{N} agents, r = {r} edges (arrow: information flow)")
        self.artists["spectrum"].update([("eig(L)", state["spectrum"])])
        named = [("L = D - A", state["L"])]
        if r <= _MAX_LISTED_EDGE_LAPLACIANS:
            named += [(f"L_{k + 1}, edge ({i + 1}, {j + 1})", Lk)
                      for k, ((i, j), Lk) in enumerate(zip(state["edges"], state["Lk"],
                                                           strict=True))]
        summed = bool(np.array_equal(state["Lk"].sum(axis=0), state["L"])) if r else True
        spec = ", ".join(cnum(v) for v in state["spectrum"])
        note = (f"r = {r} edges in Procedure 1 order: "
                + ", ".join(f"k={k + 1}: ({i + 1}, {j + 1})" for k, (i, j) in
                            enumerate(state["edges"][:_MAX_LISTED_EDGE_LAPLACIANS]))
                + (" …" if r > _MAX_LISTED_EDGE_LAPLACIANS else "")
                + f"; sum of the L_k equals L: {'yes' if summed else 'NO'}; eig(L) = {spec}")
        self.details.value = f"<div style='font-size:90%'>{note}</div>" + matrices_html(named)
        roots = [v + 1 for v in state["roots"]]
        evidence = {"agents": N, "edges": r, "roots": roots}
        if N == 1:
            return Verdict("one agent", True, "there is nothing to agree on", evidence)
        if state["strong"]:
            return Verdict("strongly connected", True, "every agent is a root (Assumption 1 "
                           "as printed holds)", evidence)
        if roots:
            return Verdict("directed spanning tree", True, f"root(s) {roots}; not strongly "
                           "connected, so Assumption 1 as printed fails, but Lemma 1 only "
                           "needs the tree", evidence)
        return Verdict("no directed spanning tree", False, "no agent reaches all others, so "
                       "the zero eigenvalue of L is repeated: no gain K can make the groups "
                       "agree (unless A itself is Hurwitz, when every agent decays to 0)",
                       evidence)

    def describe(self, state: Mapping[str, Any]) -> str:
        """Return the alt text: the graph drawn (agents, arrows, roots) and the spectrum of L."""
        return panels([plotting.describe_graph(state["adjacency"]),
                       self.artists["spectrum"].describe()])


def graph_demo(family: str = PAPER_GRAPH, N: int = 3) -> GraphDemo:
    """Return lesson 01's demo: choose a graph family and N, add or remove edges.

    Parameters
    ----------
    family : str
        A key of :data:`GRAPHS` (default: the paper's 3-agent graph).
    N : int
        Number of agents for the families (ignored for the paper's graph).
    """
    return GraphDemo(family, N)


# ------------------------------------------------------------------------ lesson 02
_EXAMPLES = {"paper (as printed)": examples.paper,
             "alternative reading": examples.paper_alternative,
             "repaired gain": examples.repaired}


class ModesDemo(Demo):
    """Lesson 02: the gain ``K`` and the graph set the zero-delay modes ``A - lambda_i BK``."""

    def __init__(self, example: str = "paper (as printed)", graph: str = PAPER_GRAPH,
                 N: int = 3) -> None:
        if example not in _EXAMPLES:
            raise ValueError(f"unknown example {example!r}; choose one of {list(_EXAMPLES)}")
        if graph not in GRAPHS:
            raise ValueError(f"unknown graph {graph!r}; choose one of {list(GRAPHS)}")
        # all three now: the repaired gain imports python-control (about 1 s, once), and a
        # dropdown move must answer in 0.2 s
        self._examples = {name: build().system for name, build in _EXAMPLES.items()}
        base = self._examples[example]
        controls: dict[str, w.Widget] = {
            "example": dropdown("example", list(_EXAMPLES), example),
            "graph": dropdown("graph", list(GRAPHS), graph),
            "N": int_slider("agents N", N, 2, MAX_AGENTS),
        }
        controls["N"].disabled = graph == PAPER_GRAPH
        self._gain_names = [f"K{a + 1}{b + 1}" for a in range(base.m) for b in range(base.n)]
        for name, value in zip(self._gain_names, base.K.ravel(), strict=True):
            lim = _gain_limit(base.K)
            controls[name] = float_slider(f"K[{name[1]},{name[2]}]", float(value), -lim, lim,
                                          0.05, ".2f")
        fig = plotting.new_figure(8.4, 3.6)
        ax_modes, ax_graph = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1]})
        fig.subplots_adjust(left=0.07, right=0.98, bottom=0.14, top=0.9, wspace=0.12)
        modes = plotting.EigenvaluePlot(ax_modes, "zero-delay modes: eig(A - λ_i BK)")
        self._drawn: np.ndarray | None = None
        rows = [["example", "graph"], ["N"], self._gain_names]
        super().__init__("Lemma 1 and the zero-delay modes (lesson 02)", controls, fig,
                         {"modes": modes, "graph_axes": ax_graph}, layout=rows)

    def on_control(self, name: str, value: Any) -> bool:
        """Reset A, B and the gain sliders for a new example; enable N for a graph family."""
        c = self.controls
        if name == "example":
            base = self._examples[value]
            lim = _gain_limit(base.K)
            with self.quiet():
                for g, v in zip(self._gain_names, base.K.ravel(), strict=True):
                    set_bounds(c[g], -lim, lim)
                    c[g].value = float(v)
        if name == "graph":
            c["N"].disabled = value == PAPER_GRAPH
        return True

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Return the system, its mode decomposition and its hypothesis report."""
        base = self._examples[values["example"]]
        K = np.array([values[g] for g in self._gain_names]).reshape(base.m, base.n)
        adj = GRAPHS[values["graph"]](values["N"])
        system = MultiAgentSystem(base.A, base.B, K, adj)
        return {"system": system, "modes": lemma1.mode_decomposition(system),
                "report": hypotheses.report(system)}

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Plot each mode's eigenvalues and those of the whole z-system; show the report."""
        modes, report, system = state["modes"], state["report"], state["system"]
        groups = [(f"λ_{i + 1} = {cnum(lam, 3)}", ev) for i, (lam, ev) in
                  enumerate(zip(modes.laplacian_eigenvalues, modes.mode_eigenvalues,
                                strict=True))]
        groups.append(("eig(I⊗A − L̄⊗BK)", modes.global_eigenvalues))
        self.artists["modes"].update(groups, markers=["o"] * (len(groups) - 1) + ["x"])
        if self._drawn is None or not np.array_equal(self._drawn, system.adjacency):
            ax = self.artists["graph_axes"]
            ax.clear()
            plotting.draw_graph(system, ax, edge_labels=system.r <= _MAX_LABELLED_EDGES,
                                title=f"graph: {system.N} agents, r = {system.r} edges")
            self._drawn = system.adjacency
        self.details.value = report._repr_html_()
        zdc, cl = report["zero_delay_consensus"], report["common_lyapunov"]
        tail = {True: "; a common Lyapunov P exists, so Theorem 1 can certify small delays",
                False: "; but no common Lyapunov P: Theorem 1 (I⊗P) certifies no delay",
                None: "; whether a common Lyapunov P exists could not be decided"}[cl.holds]
        evidence = {"abscissae": [float(a) for a in modes.abscissae]}
        if zdc.holds:
            slow = num(float(modes.abscissae.max()), 3)
            return Verdict("consensus without delay", True, f"every A − λ_i BK is Hurwitz "
                           f"(slowest mode Re = {slow})" + tail, evidence)
        worst = int(np.argmax(modes.abscissae))
        tree = ("" if report["spanning_tree"].holds else
                "; no directed spanning tree: L has a repeated zero eigenvalue, whose mode is "
                "A itself, whatever K is")
        return Verdict("no consensus even without delay", False,
                       f"the mode λ_{worst + 1} = {cnum(modes.laplacian_eigenvalues[worst], 3)}"
                       f" has Re eig = {num(float(modes.abscissae[worst]), 3)} ≥ 0" + tree,
                       evidence)

    def describe(self, state: Mapping[str, Any]) -> str:
        """Return the alt text: the modes in the complex plane, then the graph drawn."""
        return panels([self.artists["modes"].describe(),
                       plotting.describe_graph(state["system"])])


def _gain_limit(K: np.ndarray) -> float:
    return float(max(5.0, np.ceil(3 * np.abs(K).max())))


def modes_demo(example: str = "paper (as printed)", graph: str = PAPER_GRAPH,
               N: int = 3) -> ModesDemo:
    """Return lesson 02's demo: the gain K and the graph, the modes and the hypothesis report.

    Parameters
    ----------
    example : str
        ``"paper (as printed)"``, ``"alternative reading"`` or ``"repaired gain"``
        (:mod:`lessonlib.examples`): sets ``A``, ``B`` and the initial ``K``.
    graph : str
        A key of :data:`GRAPHS`.
    N : int
        Number of agents for the graph families.
    """
    return ModesDemo(example, graph, N)


# ------------------------------------------------------------------------ lesson 03
_BARS = ("−(h2−h1)∫ ż'Yż", "Lemma 2 (Jensen)", "Lemma 3", "Lemma 3 printed (+Y)")


class InequalityDemo(Demo):
    """Lesson 03: both sides of Lemmas 2 and 3 for a function ``z`` and a delay ``tau(t)``."""

    def __init__(self, family: str = "trigonometric", seed: int = 0, h1: float = 0.0,
                 h2: float = 1.0, tau: float = 0.4) -> None:
        if family not in inequalities.FAMILIES:
            raise ValueError(f"unknown family {family!r}; choose one of "
                             f"{list(inequalities.FAMILIES)}")
        controls = {
            "family": dropdown("function z", list(inequalities.FAMILIES), family),
            "seed": int_slider("seed", seed, 0, 99),
            "h1": float_slider("h1", h1, 0.0, 2.0, 0.05),
            "h2": float_slider("h2", h2, 0.05, 3.0, 0.05),
            "tau": float_slider("τ(t)", tau, min(h1, h2), max(h1, h2), 0.01),
        }
        fig = plotting.new_figure(8.4, 3.4)
        ax_f, ax_b = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.2, 1]})
        fig.subplots_adjust(left=0.06, right=0.97, bottom=0.15, top=0.86, wspace=0.55)
        curve = plotting.SampledFunctionPlot(ax_f, 2, ["t−h2", "t−τ", "t−h1"],
                                             "z on [t − h2, t] (t = 0), integral shaded")
        bars = plotting.BarPanel(ax_b, _BARS, "left side and three right sides",
                                 colours=["#4c72b0", "#55a868", "#dd8452", "#c44e52"])
        super().__init__("Integral inequalities: Lemmas 2 and 3 (lesson 03)", controls, fig,
                         {"curve": curve, "bars": bars},
                         layout=[["family", "seed"], ["h1", "h2"], ["tau"]])

    def on_control(self, name: str, value: Any) -> bool:
        """Keep the tau slider inside [h1, h2] when h1 or h2 moves."""
        if name in ("h1", "h2"):
            h1, h2 = self.controls["h1"].value, self.controls["h2"].value
            if h1 < h2:
                with self.quiet():
                    set_bounds(self.controls["tau"], h1, h2)
        return True

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Return the function, both lemmas' sides and the printed Lemma 3 (t = 0)."""
        h1, h2, tau = values["h1"], values["h2"], values["tau"]
        if not h1 < h2:
            raise ValueError(f"Lemma 3 needs h1 < h2; got h1 = {h1:g}, h2 = {h2:g}")
        f = inequalities.random_function(values["family"], 2, values["seed"])
        Y = inequalities.random_spd(2, values["seed"])
        lemma3 = inequalities.split_bound(f, h1, h2, tau, Y)
        printed = inequalities.split_bound(f, h1, h2, tau, Y, printed=True)
        lemma2 = inequalities.jensen(f, h2 - h1, Y, t=-h1)  # the same interval [t-h2, t-h1]
        s = np.linspace(-h2 - 0.1 * (h2 - h1), 0.0, 300)
        return {"f": f, "Y": Y, "s": s, "z": f(s), "lemma2": lemma2, "lemma3": lemma3,
                "printed": printed, "h1": h1, "h2": h2, "tau": tau}

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Draw z with the interval and samples, the four bars, and the numbers."""
        h1, h2, tau = state["h1"], state["h2"], state["tau"]
        l2, l3, pr = state["lemma2"], state["lemma3"], state["printed"]
        self.artists["curve"].update(state["s"], state["z"], (-h2, -h1),
                                     {"t−h2": -h2, "t−τ": -tau, "t−h1": -h1},
                                     l3.samples.reshape(3, -1)[::-1])
        self.artists["bars"].update([l3.lhs, l2.rhs, l3.rhs, pr.rhs])
        rows = [[b.lemma, num(b.lhs, 6), num(b.rhs, 6), num(b.gap, 4), num(b.relative_gap, 3),
                 "yes" if b.holds else "NO"] for b in (l2, l3, pr)]
        Ytxt = np.array2string(state["Y"], precision=3, suppress_small=True)
        self.details.value = html_table(["inequality", "left", "right", "gap", "gap / |side|",
                                         "holds"], rows,
                                        f"{state['f'].name}; Y = {Ytxt}; t = 0")
        evidence = {"lemma2_gap": l2.gap, "lemma3_gap": l3.gap, "printed_extra": pr.rhs - l3.rhs}
        if not (l2.holds and l3.holds):  # would be a bug in the lemma or the quadrature
            return Verdict("an inequality fails", False, f"{l2}; {l3}", evidence)
        tight = [b.lemma for b in (l2, l3) if abs(b.gap) <= 1e-9 * max(1.0, abs(b.lhs))]
        text = (f"gap of Lemma 2 = {num(l2.gap, 3)}, of Lemma 3 = {num(l3.gap, 3)}"
                + (f"; equality (to quadrature accuracy) in {' and '.join(tight)}" if tight
                   else "")
                + f"; the printed +Y version adds {num(pr.rhs - l3.rhs, 3)} to Lemma 3's side")
        return Verdict("both hold", True, text, evidence)


def inequality_demo(family: str = "trigonometric", seed: int = 0, h1: float = 0.0,
                    h2: float = 1.0, tau: float = 0.4) -> InequalityDemo:
    """Return lesson 03's demo: a function z and a delay tau(t) in [h1, h2], both lemmas' sides.

    Parameters
    ----------
    family : str
        A key of :data:`lessonlib.inequalities.FAMILIES`.
    seed : int
        Seed of the random function and of ``Y``.
    h1, h2, tau : float
        The interval and the delay; ``h1 = 0, h2 = taubar_k`` is how Theorem 1 uses Lemma 3.
    """
    return InequalityDemo(family, seed, h1, h2, tau)


# ------------------------------------------------------------------------ lesson 04
TAUBAR_MAX = 0.8
"""Largest value of the taubar sliders (seconds): about twice the repaired example's exact
uniform delay margin (0.369, :func:`lessonlib.exact.spectrum.delay_margin`), past which no
constant delays, and so no bounds, keep consensus; Theorem 1's uniform bounds lie below it
(0.18 to 0.27 by form). The certified region's plot widens beyond it when a region does."""
MU_MAX = 0.99
"""Largest delay-rate bound offered by the mu sliders (Theorem 1 needs mu_k < 1)."""
_FORM_NAMES = {"paper": "as printed", "sound": "V4 repaired"}
SLOW_SOLVE_S = 0.12
"""A form whose last check took longer than this says so while it solves (seconds)."""


def _unit_certificate(system: MultiAgentSystem, structure: str) -> theorem1.Certificate:
    """P = Q_k = R_k = S_kj = I: shows where each block of the LMI sits, with no solution."""
    size = system.n if structure == "kron" else (system.N - 1) * system.n
    eye = np.eye(size)
    r = system.r
    return theorem1.Certificate(eye, (eye,) * r, (eye,) * r,
                                {kj: eye for kj in theorem1.pairs(r)}, structure)


def theorem1_verdict(result: lessonlib_lmi.LMIResult, why_not: str = "") -> Verdict:
    """Return the demo's verdict on one check of Theorem 1 (its form and bounds in words).

    Certified by the sound variant: "certified" (✔). Certified by the LMI as printed, whose
    V4 step has a gap: "certified by the LMI as printed (proof has a gap)", not proven (✔?).
    A solver stopped by a limit: "unknown (solver stopped: <status>)", undecided (?), never
    "not certified". Otherwise "not certified" (✘) and ``why_not``.
    """
    answer = result.verdict
    form = f"Theorem 1 ({_FORM_NAMES[result.variant]}, {result.structure})"
    tb = ", ".join(f"{t:.3g}" for t in result.taubar)
    evidence = {**answer.evidence, "taubar": list(result.taubar), "mu": list(result.mu)}
    if result.feasible:
        gap = "" if answer.proven else "; not a proof of consensus (lesson 06)"
        return Verdict(answer.status, True, f"{form} for τ̄ = ({tb}): margin "
                       f"{num(result.margin, 3)}, verified with numpy" + gap, evidence,
                       proven=answer.proven)
    if not result.decided:
        return Verdict(f"unknown (solver stopped: {solver_status(result)})", None,
                       f"{form} at τ̄ = ({tb}): the solver hit a limit, so nothing is decided "
                       "either way", evidence)
    return Verdict("not certified", False, f"by {form} for τ̄ = ({tb})"
                   + (f": {why_not}" if why_not else ""), evidence)


class Theorem1Demo(Demo):
    """Lesson 04: Theorem 1's verdict for the sliders' ``taubar_k`` and ``mu_k``, live.

    Every move solves the LMI of eq. (8) (label lmi_delay) once and verifies it with
    numpy; the LMI is compiled once per example, variant and structure (the other forms,
    and the other examples' hypothesis reports, are built ahead while the demo is idle:
    ``precompile``). The left panel is
    the LMI matrix ``M`` block by block (with the solver's certificate when there is one,
    else with every matrix variable set to ``I``, which shows the block structure only).
    The right panel is a 2-D slice of delay-bound space: the sliders' point, and the
    certified region, computed along rays when the button is pressed (in the background,
    ray by ray in the status line, while the sliders keep answering) and kept (per example,
    variant, structure, mu, slice and the other bounds) for later.
    """

    busy_text = "solving the LMI…"

    def __init__(self, example: str = "repaired gain", variant: str = "paper",
                 structure: str = "kron", taubar: Any = 0.1, mu: Any = None,
                 n_rays: int = 12, precompile: bool | None = None) -> None:
        if example not in _EXAMPLES:
            raise ValueError(f"unknown example {example!r}; choose one of {list(_EXAMPLES)}")
        theorem1.check_options(variant, structure)
        built = {name: build() for name, build in _EXAMPLES.items()}
        self._examples = {name: ex.system for name, ex in built.items()}
        self._default_mu = {name: ex.mu for name, ex in built.items()}
        r = self._examples[example].r
        if any(s.r != r for s in self._examples.values()):
            raise ValueError("the examples must share the number of edges r")
        tb = per_edge("taubar", taubar, r)
        mus = per_edge("mu", self._default_mu[example] if mu is None else mu, r)
        self.n_rays = integer("n_rays", n_rays, minimum=2)  # a region needs two rays
        self.precompile = precompile
        self._engines = Engines()
        self._solve_times: dict[tuple, float] = {}
        self._region_systems: dict[str, MultiAgentSystem] = {}
        self._regions: dict[tuple, lessonlib_lmi.Region] = {}
        controls: dict[str, w.Widget] = {
            "example": dropdown("example", list(_EXAMPLES), example),
            "variant": dropdown("variant", [("as printed (paper)", "paper"),
                                            ("V4 repaired (sound)", "sound")], variant),
            "structure": dropdown("structure", [("I ⊗ X, as printed", "kron"),
                                                ("full matrices", "full")], structure),
            "slice": dropdown("region slice", [(f"τ̄{k + 1} – τ̄{j + 1}", (k, j))
                                               for k, j in theorem1.pairs(r)], (0, 1)),
        }
        for k in range(r):
            controls[f"taubar{k + 1}"] = float_slider(f"τ̄{k + 1}", float(tb[k]), 0.0,
                                                      TAUBAR_MAX, 0.005, ".3f")
        for k in range(r):
            controls[f"mu{k + 1}"] = float_slider(f"μ{k + 1}", float(mus[k]), 0.0, MU_MAX,
                                                  0.01, ".2f")
        self.region_button = w.Button(description="certified region", icon="map",
                                      tooltip="compute the certified region in this slice "
                                      "(a few seconds; the sliders keep answering)")
        self.region_button.on_click(lambda _b: self.compute_region(wait=False))
        fig = plotting.new_figure(8.6, 4.0)
        ax_m, ax_r = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.1, 1]})
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.22, top=0.9, wspace=0.3)
        blocks = plotting.BlockMatrixPlot(ax_m, "the LMI M of eq. (8)")
        region = plotting.RegionPlot(ax_r, "delay bounds: certified or not", extent=TAUBAR_MAX)
        layout = [["example", "variant", "structure"],
                  [f"taubar{k + 1}" for k in range(r)], [f"mu{k + 1}" for k in range(r)],
                  ["slice"]]
        super().__init__("Theorem 1: the LMI, live (lesson 04)", controls, fig,
                         {"blocks": blocks, "region": region}, layout=layout)
        box = self.widget.children[1]
        last = box.children[-1]
        box.children = (*box.children[:-1], w.HBox([*last.children, self.region_button]))
        self._prepare(example)
        if precompile:
            self._engines.work_all()

    # ---------------------------------------------------------------- helpers
    def system(self, values: Mapping[str, Any] | None = None) -> MultiAgentSystem:
        """Return the system of the chosen example."""
        return self._examples[(values or self.values())["example"]]

    def bounds(self, values: Mapping[str, Any] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(taubar, mu)`` from the sliders, one entry per edge (Procedure 1 order)."""
        v = values or self.values()
        r = self.system(v).r
        return (np.array([v[f"taubar{k + 1}"] for k in range(r)]),
                np.array([v[f"mu{k + 1}"] for k in range(r)]))

    def _prepare(self, example: str, first: bool = False) -> None:
        """Queue what the next choices need: other forms, then other examples and reports."""
        if self.precompile is False:
            return
        v, st = self.controls["variant"].value, self.controls["structure"].value
        other_v = {"paper": "sound", "sound": "paper"}[v]
        other_st = {"kron": "full", "full": "kron"}[st]
        system = self._examples[example]
        others = [s for name, s in self._examples.items() if name != example]
        self._engines.prepare([(system, other_v, st), (system, v, other_st),
                               (system, other_v, other_st)] + [(s, v, st) for s in others],
                              reports=others, first=first)

    def idle_work(self) -> bool:
        """Compile one queued form of Theorem 1 (or compute one report) ahead of need."""
        return self.precompile is None and self._engines.work_one()

    def _region_key(self, values: Mapping[str, Any]) -> tuple:
        taubar, mu = self.bounds(values)
        k1, k2 = values["slice"]
        others = tuple(float(t) for i, t in enumerate(taubar) if i not in (k1, k2))
        return (values["example"], values["variant"], values["structure"],
                tuple(float(m) for m in mu), (k1, k2), others)

    def compute_region(self, wait: bool = True) -> bool:
        """Compute the certified region in the chosen slice (the button), then redraw.

        Ray by ray (:func:`lessonlib.lmi.region`), with "ray i of n" in the status line.
        ``wait=False`` (the button) runs it in a background thread: the sliders keep
        answering meanwhile, and the region is drawn when it is done (:meth:`wait` joins
        it). A region already computed for these settings is drawn at once. Returns False
        when a region is being computed already.
        """
        values = self.values()
        key = self._region_key(values)
        if key in self._regions:
            self.refresh()
            return True
        taubar, mu = self.bounds(values)
        k1, k2 = values["slice"]
        name = values["example"]
        if name not in self._region_systems:
            # its own copy, hence its own compiled LMI in lmi.compiled's cache: the job's
            # solver is never the one the sliders use from the main thread
            s = self._examples[name]
            self._region_systems[name] = MultiAgentSystem(s.A, s.B, s.K, s.adjacency)
        system = self._region_systems[name]

        def work(progress: Callable[[int, int], None]) -> lessonlib_lmi.Region:
            def tell(fraction: float, _text: str) -> None:  # lmi's convention: (fraction, text)
                progress(round(fraction * self.n_rays), self.n_rays)

            return lessonlib_lmi.region(
                system, mu, k1, k2, taubar=taubar, n_rays=self.n_rays,
                variant=values["variant"], structure=values["structure"], tol=2e-3,
                alpha_max=4 * TAUBAR_MAX, progress=tell)

        def done(found: lessonlib_lmi.Region) -> None:
            self._regions[key] = found

        return self.run_job("certified region", "ray", work, done, wait=wait)

    def on_job(self, running: bool) -> None:
        """Disable the region button while its region is computed."""
        self.region_button.disabled = running
        self.region_button.description = ("computing the region…" if running else
                                          "certified region")

    def on_control(self, name: str, value: Any) -> bool:
        """Reset mu to the printed bounds of a newly chosen example (and compile ahead)."""
        if name == "example":
            with self.quiet():
                for k, m in enumerate(self._default_mu[value]):
                    self.controls[f"mu{k + 1}"].value = float(m)
        if name in ("example", "variant", "structure"):
            self._prepare(self.controls["example"].value, first=True)
        return True

    # ---------------------------------------------------------------- pipeline
    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Solve and verify Theorem 1 at the sliders' bounds; assemble M for the picture."""
        system = self.system(values)
        taubar, mu = self.bounds(values)
        form = (system, values["variant"], values["structure"])
        if not self._engines.ready(*form):
            self._set_busy("compiling this form of the LMI (once)…")
        elif self._solve_times.get(form, 0.0) > SLOW_SOLVE_S:
            self._set_busy(f"solving the LMI (the last solve took "
                           f"{self._solve_times[form]:.2g} s)…")
        problem = self._engines.get(*form)
        result = problem.check(taubar, mu)
        self._solve_times[form] = result.total_time
        cert = result.certificate or _unit_certificate(system, values["structure"])
        blocks = theorem1.blocks(system, cert, taubar, mu, values["variant"])
        return {"system": system, "taubar": taubar, "mu": mu, "result": result,
                "blocks": blocks, "report": self._engines.report(system),
                "region": self._regions.get(self._region_key(values)),
                "slice": values["slice"], "problem": problem}

    def _why_not(self, state: Mapping[str, Any]) -> str:
        report, res = state["report"], state["result"]
        if report["zero_delay_consensus"].holds is False:
            return "no consensus even without delay, so no τ̄ can be certified"
        if res.structure == "kron" and report["common_lyapunov"].holds is False:
            return ("no common Lyapunov P for the modes A − λ_i BK, so the I ⊗ X form "
                    "certifies no τ̄ at all; try full matrices")
        return "try smaller bounds, or the other variant or structure"

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Draw M and the slice; list the certificate; say certified or not, and why."""
        res, B = state["result"], state["blocks"]
        verdict = theorem1_verdict(res, self._why_not(state))
        title = ("M of eq. (8) with the certificate found" if res.feasible else
                 "block structure of M (P = Q = R = S = I: no certificate)")
        self.artists["blocks"].update(B.M, B.labels, B.d, title)
        k1, k2 = state["slice"]
        reg = state["region"]
        taubar = state["taubar"]
        note = "" if reg is not None else "press “certified region”\nto compute it here"
        self.artists["region"].update((taubar[k1], taubar[k2]), verdict.kind,
                                      None if reg is None else (reg.x, reg.y),
                                      (f"τ̄{k1 + 1}", f"τ̄{k2 + 1}"), note)
        prob = state["problem"]
        rows = [["answer", f"{verdict.mark} {verdict.status}"],
                ["margin (normalised, > 0 when certified)", num(res.margin, 4)],
                ["LMI size, scalar variables", f"{prob.lmi_size}, {prob.n_variables}"],
                ["solve time (Clarabel), total", f"{res.solve_time * 1e3:.1f} ms, "
                 f"{res.total_time * 1e3:.1f} ms"]]
        if res.verification is not None:
            v = res.verification
            rows += [["largest eig of Π + ξᵀΓξ (numpy)", num(v.max_compact_eig, 4)],
                     ["smallest eig of the variables", num(v.min_variable_eig, 4)]]
        html_out = html_table(["quantity", "value"], rows, res.status)
        if res.certificate is not None:
            html_out += matrices_html(list(res.certificate.matrices().items()))
        self.details.value = html_out
        return verdict


def theorem1_demo(example: str = "repaired gain", variant: str = "paper",
                  structure: str = "kron", taubar: Any = 0.1, mu: Any = None,
                  n_rays: int = 12, precompile: bool | None = None) -> Theorem1Demo:
    """Return lesson 04's demo: sliders for each taubar_k and mu_k, Theorem 1's live verdict.

    Parameters
    ----------
    example : str
        ``"repaired gain"`` (default; Theorem 1 works for it), ``"paper (as printed)"`` or
        ``"alternative reading"`` (:mod:`lessonlib.examples`).
    variant : {"paper", "sound"}
        The LMI as printed (its verdict reads "certified by the LMI as printed (proof has a
        gap)"), or with the V4 step repaired (:mod:`lessonlib.theorem1`).
    structure : {"kron", "full"}
        ``I kron X`` matrices as printed, or full symmetric matrices.
    taubar, mu : float or sequence of float
        Initial slider values, one per edge (a scalar applies to every edge); ``mu``
        defaults to the example's printed bounds (0.7, 0.8, 0.9).
    n_rays : int
        Rays used for the certified region (more rays: finer boundary, longer wait).
    precompile : bool or None
        When to compile the LMI's other forms (and the other examples' reports), so that
        the first switch of variant, structure or example does not wait for cvxpy: None
        (default) one at a time while the demo is idle after a move made in the page (a
        notebook run from code never pays for it); True at once, in a background thread;
        False never ahead of need.

    Examples
    --------
    >>> demo = theorem1_demo(precompile=False)
    >>> demo.verdict.status, demo.verdict.proven
    ('certified by the LMI as printed (proof has a gap)', False)
    >>> demo.controls["variant"].value = "sound"
    >>> demo.status_text.startswith("✔ certified: Theorem 1 (V4 repaired, kron)")
    True
    """
    return Theorem1Demo(example, variant, structure, taubar, mu, n_rays, precompile)
