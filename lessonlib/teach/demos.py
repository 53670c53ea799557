"""The lessons' demos, one factory each (``ll.teach.demos.graph_demo()``, ...). No mathematics.

Each factory returns a :class:`lessonlib.teach.demo.Demo`: display it as a cell's last line,
drive it from code with ``demo.set(name=value)`` and read ``demo.verdict``. Lessons 01-05
and 07: :func:`graph_demo` (a graph, L, the L_k), :func:`modes_demo` (eig(A - lambda_i BK)),
:func:`inequality_demo` (Lemmas 2 and 3), :func:`theorem1_demo` (Pi + xi^T Gamma xi, the
certified region), :func:`example_demo` (Figure 1, three answers), :func:`hierarchy_demo`
(Bessel-Legendre regions, the roots at a point).
"""

from __future__ import annotations

import html
from collections.abc import Callable, Mapping
from dataclasses import replace
from functools import partial
from typing import Any

import ipywidgets as w
import numpy as np

from .. import delays, examples, graphs, inequalities, lemma1, lmi, simulation, theorem1
from .._format import cnum, cnums, matrices_html, num
from .._validate import as_system, per_edge
from ..beyond import compare, hierarchy, roots
from ..system import MultiAgentSystem
from ..verdict import Verdict
from . import plotting
from .demo import Demo, status_html

_FAMILIES: dict[str, Callable[[int], np.ndarray]] = {
    "paper's graph": lambda N: graphs.paper_graph(),
    "directed path": graphs.path,
    "undirected path": lambda N: graphs.path(N, directed=False),
    "directed ring": graphs.ring,
    "undirected ring": lambda N: graphs.ring(N, directed=False),
    "directed star": graphs.star,
    "undirected star": lambda N: graphs.star(N, directed=False),
    "complete": graphs.complete,
    "random digraph": lambda N: graphs.random_digraph(N, p=0.3, seed=0),
}
_EXAMPLES = {"paper (as printed)": examples.paper,
             "alternative reading": examples.paper_alternative, "repaired gain": examples.repaired}
_MAX_AGENTS = 10
TAUBAR_MAX, MU_MAX = 1.0, 0.99
_VARIANTS = {"sound (V4 step repaired)": "sound", "as printed (unproven V4 step)": "paper"}
_STRUCTURES = {"I ⊗ X (as printed)": "kron", "full matrices": "full"}
_STYLE = {"description_width": "initial"}
_MARKS = {"yes": ("o", "#1b7837", "certified", "green dot"),
          "unproven": ("D", "#6a3d9a", "certified only by the LMI as printed", "purple diamond"),
          "no": ("X", "#b2182b", "not certified", "red cross"),
          "undecided": ("s", "#8c510a", "undecided", "brown square")}


def _slider(description: str, value: float, lo: float, hi: float, step: float | None = None,
            fmt: str = ".2f") -> w.FloatSlider | w.IntSlider:
    """Return a slider that answers on release (ints without ``step``), refusing off-range."""
    if not lo <= value <= hi:
        raise ValueError(f"{description.split(' |')[0]} must lie in [{lo:g}, {hi:g}]; "
                         f"got {value!r}")
    kind, more = (w.IntSlider, {}) if step is None else (w.FloatSlider, {
        "step": step, "readout_format": fmt})
    return kind(value=value, min=lo, max=hi, description=description, style=_STYLE,
                continuous_update=False, **more)


def _edges(name: str, label: str, values: Any, hi: float, step: float = 0.01,
           fmt: str = ".2f") -> dict[str, w.FloatSlider]:
    """Return one slider per edge, ``name1``, ``name2``, ..., from 0 to ``hi``."""
    return {f"{name}{k}": _slider(f"{label}{k}", float(v), 0.0, hi, step, fmt)
            for k, v in enumerate(values, 1)}


def _per_edge(values: Mapping[str, Any], name: str, r: int) -> list[float]:
    return [values[f"{name}{k}"] for k in range(1, r + 1)]


def _one_of(what: str, value: Any, choices: Any) -> None:
    if value not in choices:
        raise ValueError(f"unknown {what} {value!r}; choose one of {list(choices)}")


def _dropdown(description: str, options: Any, value: Any, what: str = "") -> w.Dropdown:
    """Return a dropdown of values or ``(label, value)`` pairs; refuse a value not offered."""
    _one_of(what or description, value, [o[1] if isinstance(o, tuple) else o for o in options])
    return w.Dropdown(options=options, value=value, description=description, style=_STYLE)


def _forms(variant: str, structure: str, label: str = "variant") -> dict[str, w.Dropdown]:
    """Return the dropdowns of Theorem 1's form: ``variant`` and ``structure``."""
    return {"variant": _dropdown(label, list(_VARIANTS.items()), variant, "variant"),
            "structure": _dropdown("structure", list(_STRUCTURES.items()), structure)}


def _examples() -> dict[str, examples.Example]:
    return {name: build() for name, build in _EXAMPLES.items()}  # python-control once, now


def _panels(left: str, right: str) -> str:
    return f"Left: {left}. Right: {right}."


def _point(ax: Any, x: float, y: float, kind: str, top: float) -> tuple[str, str]:
    """Mark a point as :data:`_MARKS` says, axes from 0 to ``top``; return its word and shape."""
    marker, colour, word, shape = _MARKS[kind]
    ax.plot(x, y, marker, color=colour, ms=10, clip_on=False)
    ax.set(xlim=(0, top), ylim=(0, top))
    return word, shape


# --------------------------------------------------------------------------- lesson 01
class _GraphDemo(Demo):
    """Lesson 01's demo: controls ``family``, ``N``, ``listener``, ``source``, ``edge``.

    ``listener`` and ``source`` are 1-based agents; ``edge`` says whether the listener listens
    to the source (tick to add, untick to remove). ``demo.adjacency`` is the matrix shown.

    Examples
    --------
    Cutting the directed ring 1 -> 2 -> 3 -> 4 -> 1 at 4 -> 1 leaves a tree rooted at 1:

    >>> demo = graph_demo("directed ring", N=4)
    >>> demo.verdict.status
    'strongly connected'
    >>> demo.set(listener=1, source=4, edge=False).verdict.status, graphs.roots(demo.adjacency)
    ('directed spanning tree', [0])
    """

    def __init__(self, family: str = "paper's graph", N: int = 3) -> None:
        controls = {"family": _dropdown("graph family", list(_FAMILIES), family)}
        self.adjacency = _FAMILIES[family](N)
        n0 = len(self.adjacency)
        agents = list(range(1, n0 + 1))
        controls |= {"N": _slider("agents N", n0, 2, _MAX_AGENTS),
                     "listener": _dropdown("agent i", agents, min(2, n0)),
                     "source": _dropdown("listens to agent j", agents, 1),
                     "edge": w.Checkbox(bool(self.adjacency[min(2, n0) - 1, 0]), indent=False,
                                        description="edge: i listens to j")}
        controls["N"].disabled = family == "paper's graph"
        super().__init__("Graphs and Laplacians (lesson 01)", controls, size=(8.4, 3.6),
                         rows=[["family", "N"], ["listener", "source", "edge"]])

    def _sync(self, c: Mapping[str, w.Widget]) -> None:
        i, j = c["listener"].value - 1, c["source"].value - 1
        with self.quiet():
            c["edge"].value = bool(self.adjacency[i, j]) if i != j else False
            c["edge"].disabled = i == j

    def on_control(self, name: str, value: Any) -> bool:
        c = self.controls
        if name in ("family", "N"):
            self.adjacency = _FAMILIES[c["family"].value](c["N"].value)
            N = len(self.adjacency)
            with self.quiet():
                c["N"].value, c["N"].disabled = N, c["family"].value == "paper's graph"
                if len(c["listener"].options) != N:
                    c["listener"].options = c["source"].options = list(range(1, N + 1))
                    c["listener"].value, c["source"].value = 2, 1
        elif name == "edge":
            i, j = c["listener"].value - 1, c["source"].value - 1
            if i == j:
                self._sync(c)
                raise ValueError(f"agent {i + 1} cannot listen to itself (no self-loops)")
            adj = self.adjacency.copy()
            adj[i, j] = 1.0 if value else 0.0
            self.adjacency = graphs.validate_adjacency(adj)
        self._sync(c)
        return name not in ("listener", "source")

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        adj = self.adjacency
        return {"adjacency": adj, "edges": graphs.procedure1_edges(adj),
                "L": graphs.laplacian(adj), "Lk": graphs.edge_laplacians(adj),
                "spectrum": graphs.laplacian_spectrum(adj), "roots": graphs.roots(adj)}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        left, right = self.panels(1.2, 1, left=0.02, right=0.97, bottom=0.14, top=0.9,
                                  wspace=0.15)
        plotting.draw_graph(state["adjacency"], left)
        state["alt"] = _panels(plotting.describe_graph(state["adjacency"]), plotting._eigenvalues(
            right, [("eig(L)", state["spectrum"], "o")], "eigenvalues of L", shade=False))
        edges, N = state["edges"], len(state["adjacency"])
        self.details.value = matrices_html([("L = D − A", state["L"])] + [
            (f"L_{k + 1}: edge ({i + 1}, {j + 1})", L) for k, ((i, j), L) in
            enumerate(zip(edges[:8], state["Lk"], strict=False))])
        roots = [v + 1 for v in state["roots"]]
        evidence = {"agents": N, "edges": len(edges), "roots": roots}
        if len(roots) == N:
            return Verdict("strongly connected", True, "every agent is a root", evidence)
        if roots:
            return Verdict("directed spanning tree", True, f"root(s) {roots}; not strongly "
                           "connected (Assumption 1 as printed fails; Lemma 1 needs only the "
                           "tree)", evidence)
        return Verdict("no directed spanning tree", False, "no agent reaches every other, so "
                       "0 is a repeated eigenvalue of L: no gain gives consensus", evidence)


graph_demo = _GraphDemo


# --------------------------------------------------------------------------- lesson 02
class _ModesDemo(Demo):
    """Lesson 02's demo: controls ``example``, ``graph`` and the gain's ``K11``, ``K12``.

    Examples
    --------
    >>> demo = modes_demo()
    >>> demo.verdict.status
    'no consensus without delay'
    >>> demo.set(example="repaired gain").verdict.status
    'consensus without delay'
    """

    def __init__(self, example: str = "paper (as printed)", graph: str = "paper's graph") -> None:
        controls = {"example": _dropdown("example", list(_EXAMPLES), example),
                    "graph": _dropdown("graph (3 agents)", list(_FAMILIES), graph, "graph")}
        self._examples = _examples()
        K = self._examples[example].system.K
        self._gains = [f"K{a + 1}{b + 1}" for a in range(K.shape[0]) for b in range(K.shape[1])]
        controls |= {g: _slider(f"K[{g[1]},{g[2]}]", float(v), -6.0, 6.0, 0.05)
                     for g, v in zip(self._gains, K.ravel(), strict=True)}
        super().__init__("Lemma 1 and the zero-delay modes (lesson 02)", controls,
                         size=(7.2, 3.8))

    def on_control(self, name: str, value: Any) -> bool:
        if name == "example":
            with self.quiet():
                for g, v in zip(self._gains, self._examples[value].system.K.ravel(), strict=True):
                    self.controls[g].value = float(v)
        return True

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        base = self._examples[values["example"]].system
        K = np.array([values[g] for g in self._gains]).reshape(base.K.shape)
        system = MultiAgentSystem(base.A, base.B, K, _FAMILIES[values["graph"]](3))
        return {"system": system, "modes": lemma1.modes(system)}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        m, system = state["modes"], state["system"]
        (ax,) = self.panels(1, left=0.1, right=0.66, bottom=0.14, top=0.9)
        modes = list(enumerate(zip(m.laplacian_eigenvalues, m.mode_eigenvalues, strict=True), 1))
        state["alt"] = plotting._eigenvalues(ax, [
            *((f"λ{i} = {cnum(lam, 3)}", ev, "o") for i, (lam, ev) in modes),
            ("eig(I⊗A − L̄⊗BK)", m.global_eigenvalues, "x")],
            "zero-delay modes: eig(A − λᵢBK)") + "."
        self.details.value = "<br>".join(f"λ{i} = {cnum(lam, 4)}: eig(A − λ{i}BK) = "
                                         f"{cnums(ev, 4)}" for i, (lam, ev) in modes)
        worst = int(np.argmax(m.abscissae))
        evidence = {"abscissae": m.abscissae.tolist(), "K": system.K.ravel().tolist()}
        if m.hurwitz:
            return Verdict("consensus without delay", True, "every mode A − λᵢBK is Hurwitz "
                           f"(rightmost Re = {num(m.abscissae.max(), 3)})", evidence)
        return Verdict("no consensus without delay", False, f"the mode of λ{worst + 1} = "
                       f"{cnum(m.laplacian_eigenvalues[worst], 3)} has an eigenvalue at Re = "
                       f"{num(m.abscissae[worst], 3)} ≥ 0", evidence)


modes_demo = _ModesDemo


# --------------------------------------------------------------------------- lesson 03
class _InequalityDemo(Demo):
    """Lesson 03's demo: controls ``family``, ``seed``, ``h1``, ``h2``, ``tau``.

    ``demo.bars`` holds the four values drawn (integral side, Lemma 2, Lemma 3, printed).

    Examples
    --------
    On an affine z Lemma 2 is an equality:

    >>> b = inequality_demo(family="affine").bars
    >>> bool(np.isclose(b["integral side"], b["Lemma 2"])), b["Lemma 3"] > b["Lemma 2"]
    (True, True)
    """

    def __init__(self, family: str = "trigonometric", seed: int = 0, h1: float = 0.0,
                 h2: float = 1.0, tau: float = 0.5) -> None:
        controls = {"family": _dropdown("function z", list(inequalities._FAMILIES), family,
                                        "function family"),
                    "seed": _slider("seed", seed, 0, 20),
                    **{k: _slider(label, v, 0.0, 3.0, 0.05) for k, label, v in (
                        ("h1", "h1", h1), ("h2", "h2", h2), ("tau", "τ(t)", tau))}}
        super().__init__("Lemmas 2 and 3 on a function (lesson 03)", controls, size=(8.4, 3.4))

    @property
    def bars(self) -> dict[str, float]:
        """The values shown: the integral side, then the right sides of Lemma 2, 3, printed 3."""
        return dict(self.state["bars"])

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        f = inequalities.random_function(values["family"], n=2, seed=values["seed"])
        h1, h2, tau = values["h1"], values["h2"], values["tau"]
        three = inequalities.split_bound(f, h1, h2, tau)
        printed = inequalities.split_bound(f, h1, h2, tau, printed=True)
        two = inequalities.jensen(f, gamma=h2 - h1, t=-h1)
        return {"f": f, "bounds": (two, three, printed), "at": (h1, tau, h2),
                "bars": {"integral side": three.lhs, "Lemma 2": two.rhs, "Lemma 3": three.rhs,
                         "Lemma 3 printed (+Y)": printed.rhs}}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        left, right = self.panels(1.2, 1, left=0.07, right=0.97, bottom=0.15, top=0.88,
                                  wspace=0.55)
        (h1, tau, h2), f = state["at"], state["f"]
        reach = plotting._steady(left, "_reach", max(h2, 1.0) + 0.3)  # steady axes: fewer
        s = np.linspace(-reach, 0.3, 300)                              # full redraws
        z = f(s)
        left.axvspan(-h2, -h1, color="#dddddd")
        for c, colour in enumerate(plotting._COLOURS[:2]):
            left.plot(s, z[:, c], color=colour, lw=1.6)
            left.text(s[0], z[0, c], f" z{c + 1}", va="bottom", color=colour, fontsize=9)
            left.plot([-h1, -tau, -h2], f(np.array([-h1, -tau, -h2]))[:, c], "o", color=colour,
                      ms=6)
        for at, name, y in ((-h2, "t−h2", 1.0), (-tau, "t−τ", 0.0), (-h1, "t−h1", 1.0)):
            left.axvline(at, color="#777777", lw=0.8, ls=":")
            left.annotate(name, (at, y), xycoords=("data", "axes fraction"), ha="center",
                          va="bottom", fontsize=9)
        lo, hi = 1.1 * min(z.min(), 0.0), 1.1 * max(z.max(), 0.0)
        left.set(xlabel="s", ylim=(-plotting._steady(left, "_low", -lo) if lo < 0 else 0,
                                   plotting._steady(left, "_high", hi) if hi > 0 else 1))
        left.set_title("z(s) at t = 0; grey: [t−h2, t−h1], dots: ζ", fontsize=9, pad=16)
        left.text(0.02, 0.97, f.name, transform=left.transAxes, va="top", fontsize=9)
        state["alt"] = _panels(
            f"the two components of {f.name} for s from {num(s[0], 3)} to {num(s[-1], 3)}, "
            f"the interval [{num(-h2, 3)}, {num(-h1, 3)}] shaded and the samples at s = "
            f"{num(-h1, 3)}, {num(-tau, 3)}, {num(-h2, 3)}",
            plotting._bars(right, state["bars"], "both sides (≤ must hold)"))
        two, three, printed = state["bounds"]
        ok = all(b.holds for b in state["bounds"])
        self.details.value = "<br>".join(str(b) for b in state["bounds"])
        return Verdict("both bounds hold" if ok else "a bound FAILS", ok,
                       f"integral side {num(three.lhs, 4)} ≤ Lemma 2 {num(two.rhs, 4)}, Lemma 3 "
                       f"{num(three.rhs, 4)}, printed {num(printed.rhs, 4)}; "
                       f"{'Lemma 3' if three.rhs < two.rhs else 'Lemma 2'} is tighter here",
                       dict(state["bars"]))


inequality_demo = _InequalityDemo


# --------------------------------------------------------------------------- lesson 04
class _Theorem1Demo(Demo):
    """Lesson 04's demo: each move solves, verifies Theorem 1 (:func:`lessonlib.lmi.check`).

    Controls ``example``, ``variant`` (``"sound"``, default, or ``"paper"``: the LMI as
    printed, labelled unproven), ``structure`` (``"kron"`` or ``"full"``), ``slice`` (two
    edges), ``taubar1``.. and ``mu1``..; the button (or ``demo.compute_region()``) bisects
    the certified region of the slice along ``n_rays`` rays. The verdict is the
    :class:`lessonlib.lmi._LMIResult`'s.

    Examples
    --------
    >>> demo = theorem1_demo()
    >>> demo.status_text[:11]
    '✔ certified'
    >>> demo.set(variant="paper").status_text[:45]
    '✔? certified by the LMI as printed (unproven)'
    """

    def __init__(self, example: str = "repaired gain", variant: str = "sound",
                 structure: str = "kron", n_rays: int = 7) -> None:
        controls = {"example": _dropdown("example", list(_EXAMPLES), example),
                    **_forms(variant, structure)}
        self._examples, self.n_rays, self.regions = _examples(), n_rays, {}
        ex = self._examples[example]
        r = ex.system.r
        pairs = [(f"τ̄{k + 1}, τ̄{j + 1}", (k, j)) for k, j in theorem1.pairs(r)]
        controls |= {"slice": _dropdown("slice", pairs, pairs[0][1]),
                     **_edges("taubar", "τ̄", [0.1] * r, TAUBAR_MAX, 0.005, ".3f"),
                     **_edges("mu", "μ", ex.mu, MU_MAX)}
        self.button = w.Button(description="certified region", tooltip="bisect along rays")
        self.button.on_click(lambda _: self.compute_region())
        rows = [["example", "variant"], ["structure", "slice"],
                *([f"taubar{k + 1}", f"mu{k + 1}"] for k in range(r))]
        super().__init__("Theorem 1's LMI, live (lesson 04)", controls, rows, (8.4, 3.9),
                         [self.button])

    def _bounds(self, v: Mapping[str, Any]) -> tuple[list[float], list[float]]:
        r = self._examples[v["example"]].system.r
        return _per_edge(v, "taubar", r), _per_edge(v, "mu", r)

    def _key(self, v: Mapping[str, Any]) -> tuple:
        taubar, mu = self._bounds(v)
        rest = tuple(t for k, t in enumerate(taubar) if k not in v["slice"])
        return v["example"], v["variant"], v["structure"], v["slice"], tuple(mu), rest

    def compute_region(self) -> bool:
        """Bisect the certified region of the slice (:func:`lessonlib.lmi.region`), then redraw."""
        v = self.values()
        taubar, mu = self._bounds(v)
        system = self._examples[v["example"]].system.replace()  # not the sliders' engine
        key = self._key(v)
        return self.run_job(f"certified region along {self.n_rays} rays", lambda: lmi.region(
            system, mu, *v["slice"], n_rays=self.n_rays, variant=v["variant"],
            structure=v["structure"], tol=5e-3, others=taubar, alpha_max=2 * TAUBAR_MAX),
            lambda found: self.regions.__setitem__(key, found))

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        system = self._examples[values["example"]].system
        taubar, mu = self._bounds(values)
        result = lmi.check(system, taubar, mu, values["variant"], values["structure"])
        cert = result.certificate
        if cert is None:  # no certificate: show the block pattern with identities
            side = system.n if values["structure"] == "kron" else (system.N - 1) * system.n
            cert = dict.fromkeys(["P", *(f"{L}{k + 1}" for L in "QR" for k in range(system.r)),
                                  *(f"S{k + 1}{j + 1}" for k, j in theorem1.pairs(system.r))],
                                 np.eye(side))
        blocks = theorem1.blocks(system, cert, taubar, mu, values["variant"])
        return {"result": result, "blocks": blocks, "taubar": taubar, "r": system.r,
                "region": self.regions.get(self._key(values)), "slice": values["slice"]}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        res, B, region = state["result"], state["blocks"], state["region"]
        left, right = self.panels(1.35, 1, left=0.1, right=0.97, bottom=0.2, top=0.9,
                                  wspace=0.35)
        title = (f"Π + ξᵀΓξ (eq. 20), certificate{'' if res.proven else ', LMI as printed'}"
                 if res.certificate is not None else "no certificate: Π + ξᵀΓξ with P=Q=R=S=I")
        text = plotting._block_matrix(left, B.compact, theorem1.block_labels(state["r"]), B.d,
                                      title)
        (k1, k2), tb, note = state["slice"], state["taubar"], ""
        if region is not None:
            x, y = region.points()
            right.fill(np.r_[0, x, 0], np.r_[0, y, 0], color="#c7e9c0")
            note = (f"; the certified region of {region.form} reaches {num(x[0], 3)} and "
                    f"{num(y[-1], 3)} on the axes")
        word, shape = _point(right, tb[k1], tb[k2], res.verdict.kind,
                             0.6 if max(tb[k1], tb[k2]) <= 0.55 else TAUBAR_MAX)
        right.set(xlabel=f"τ̄{k1 + 1}", ylabel=f"τ̄{k2 + 1}")
        right.set_title(f"sliders' point: {word}" + (f"\ngreen: certified by {region.form}" if
                        region is not None else "\n(“certified region” shades it)"),
                        fontsize=9)
        state["alt"] = _panels(text, f"the slice of τ̄{k1 + 1} and τ̄{k2 + 1}: the sliders' "
                               f"point ({num(tb[k1], 3)}, {num(tb[k2], 3)}) is {word} ({shape})"
                               + note)
        self.details.value = (f"{res.form}, τ̄ = {tb}, μ = {list(res.mu)}: Clarabel "
                              f"{res.solve_time * 1e3:.0f} ms, whole check "
                              f"{res.total_time * 1e3:.0f} ms")
        return res.verdict


theorem1_demo = _Theorem1Demo


# --------------------------------------------------------------------------- lesson 05
_KINDS, _T_END = ("constant", "time-varying"), 20.0  # delays offered; seconds, as Figure 1


class _ExampleDemo(Demo):
    """Lesson 05's demo: a reading, per-edge delays, the agents and three answers.

    Controls ``example``, ``kind`` (``"constant"`` or ``"time-varying"``: between
    ``tau_k / 2`` and ``tau_k`` at ``rate``), ``rate``, ``tau1``.. (default the delays of
    Figure 1), ``variant`` and ``structure`` (Theorem 1's form). ``demo.answers`` holds the
    simulation's verdict (with its measured rate), Theorem 1's at ``taubar = tau`` with the
    example's ``mu`` (whether the delays fit those bounds: ``demo.state["fits"]``) and the
    exact one for the delays held constant; ``demo.trajectory`` is the run drawn.

    Examples
    --------
    >>> demo = example_demo()
    >>> [v.status for v in demo.answers.values()]
    ['converging', 'not certified', 'stable']
    >>> demo.set(tau1=0.45, tau2=0.45, tau3=0.45).answers["exact"].status
    'unstable'
    """

    def __init__(self, example: str = "repaired gain", tau: Any = None,
                 kind: str = "constant", rate: float = 0.5, variant: str = "sound",
                 structure: str = "kron") -> None:
        head = {"example": _dropdown("example", list(_EXAMPLES), example),
                "kind": _dropdown("delays", list(_KINDS), kind, "delay kind"),
                "rate": _slider("rate |τ'| ≤", rate, 0.0, MU_MAX, 0.01)}
        forms = _forms(variant, structure, "Theorem 1")
        self._examples = _examples()
        r = self._examples[example].system.r
        tau = per_edge("tau", examples.SIM_DELAYS if tau is None else tau, r)
        controls = {**head, **_edges("tau", "τ", tau, TAUBAR_MAX), **forms}
        controls["rate"].disabled = kind == "constant"
        rows = [["example", "kind", "rate"], [f"tau{k + 1}" for k in range(r)],
                ["variant", "structure"]]
        super().__init__("The numerical example: delays, agents, three answers (lesson 05)",
                         controls, rows, size=(10.5, 3.5))

    answers = property(lambda self: dict(self.state["answers"]), doc="The three verdicts: "
                       "``simulation``, ``Theorem 1`` (at taubar = tau) and ``exact``.")
    trajectory = property(lambda self: self.state["run"], doc="The simulation shown.")

    def on_control(self, name: str, value: Any) -> bool:
        constant = self.controls["kind"].value == "constant"
        self.controls["rate"].disabled = constant
        return not (name == "rate" and constant)

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        ex = self._examples[values["example"]]
        tau = _per_edge(values, "tau", ex.system.r)
        profiles = examples.delay_profiles(tau, values["kind"], values["rate"])
        run = simulation.simulate(ex.system, profiles, examples.X0, _T_END, simulation.DEMO_DT)
        result = lmi.check(ex.system, tau, ex.mu, values["variant"], values["structure"])
        exact = roots.characteristic_roots(ex.system, tau, k=2)
        return {"run": run, "fits": delays.fits(profiles, tau, ex.mu), "result": result,
                "answers": {"simulation": run.verdict(), "Theorem 1": result.verdict,
                            "exact": exact.verdict}, "mu": ex.mu}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        axes = self.panels(1, 1, 0.8, **plotting._ROW | {"top": 0.9})
        state["alt"] = plotting._trajectory_panels(axes, state["run"])
        sim, thm, exact = (state["answers"][k] for k in ("simulation", "Theorem 1", "exact"))
        fit, rate = state["fits"], sim.evidence.get("rate", np.nan)
        said = ("the delays fit its bounds" if fit.holds else "the delays do not fit its "
                "bounds, so it says nothing about them: " + "; ".join(
                    f"edge {k + 1}: {why}" for k, why in enumerate(fit.reasons) if why))
        self.details.value = "<br>".join(
            [status_html(replace(v, subject=f"{name}{where}")) for name, where, v in (
                ("simulation", f" ({num(_T_END)} s, dt = {simulation.DEMO_DT})", sim),
                ("Theorem 1", f" ({state['result'].form}, τ̄ = τ, μ = {state['mu']})", thm),
                ("exact", ", the delays held constant at τ", exact))]
            + [html.escape(said), *map(html.escape, state["run"].notes)])
        return Verdict(
            sim.status, sim.holds, (f"rate {num(rate, 2)} per s · " if np.isfinite(rate) else "")
            + f"Theorem 1 (τ̄ = τ): {thm.mark} {thm.status}, {said.split(',')[0]} · exact "
            f"(constant τ): {exact.mark} {exact.status}, rightmost root "
            f"{cnum(exact.evidence['rightmost_root'], 3)}", state["answers"], subject="simulation")


example_demo = _ExampleDemo


# --------------------------------------------------------------------------- lesson 07
class _HierarchyDemo(Demo):
    """Lesson 07's demo: each Bessel-Legendre order's certified region, computed once.

    At construction (progress printed) the exact region of the slice ``(taubar_k1,
    taubar_k2)`` (others 0, constant delays) and each order's certified region on ``n_rays``
    rays (:func:`lessonlib.beyond.compare.slice_regions`, ``demo.regions``, certified keyed by
    ``demo.names[structure, order]``); ``orders`` by structure, default 0 and 1 in each. Then
    controls ``structure``, ``order``, ``ray`` (an index of ``demo.regions.angles``) and
    ``scale`` (``alpha``: the point ``alpha (cos theta, sin theta)``) look up whether the order
    certifies the segment to the point (to ``demo.tol``) and find the rightmost roots there.

    Examples
    --------
    >>> demo = hierarchy_demo(orders={"kron": (0,)}, n_rays=2, tol=0.05, exact_rays=4)
    ... # doctest: +ELLIPSIS
    hierarchy_demo: ...
    >>> demo.set(ray=0, scale=0.01).verdict.status, demo.verdict.evidence["exact"].status
    ('certified', 'stable')
    """

    def __init__(self, system: Any = None, k1: int = 0, k2: int = 2,
                 orders: Mapping[str, Any] | None = None, n_rays: int = 5, tol: float = 5e-3,
                 exact_rays: int = 64) -> None:
        self.system = examples.repaired().system if system is None else as_system(system)
        self.orders = {st: tuple(Ns) for st, Ns in (orders or {"full": (0, 1),
                                                               "kron": (0, 1)}).items()}
        for st in self.orders:
            _one_of("structure", st, _STRUCTURES.values())
        self.tol, self.names = tol, {(st, N): compare.form_name((hierarchy.Legendre(N), st))
                                     for st, Ns in self.orders.items() for N in Ns}
        self.regions = self._compute(k1, k2, n_rays, exact_rays)
        first, edge = next(iter(self.orders)), np.r_[self.regions.exact]
        self._top = plotting._nice(1.1 * float(edge[np.isfinite(edge)].max(initial=0.9)))
        controls = {"structure": _dropdown("structure", [(k, v) for k, v in _STRUCTURES.items()
                                                         if v in self.orders], first),
                    "order": _dropdown("order N", list(self.orders[first]),
                                       self.orders[first][-1]),
                    "ray": w.SelectionSlider(options=[(f"{np.degrees(q):.0f}°", i) for i, q in
                                                      enumerate(self.regions.angles)],
                                             value=0, description="ray θ", style=_STYLE,
                                             continuous_update=False),
                    "scale": _slider("α", 0.5 * self._top, 0.0, self._top, 0.01)}
        super().__init__("Bessel-Legendre orders: certified inside exact (lesson 07)",
                         controls, size=(8.4, 3.8))

    def _compute(self, k1: int, k2: int, n_rays: int, exact_rays: int) -> Any:
        forms = [(hierarchy.Legendre(N), st) for st, N in self.names]
        names = [compare.form_name(form) for form in forms]

        say = partial(print, "hierarchy_demo:", flush=True)
        say(f"the exact region on {exact_rays} rays and {names[0]} on {n_rays} rays ...")
        regions = compare.slice_regions(self.system, 0.0, k1, k2, n_rays, forms[:1], self.tol,
                                        exact_rays)
        certified = dict(regions.certified)
        for i, (form, name) in enumerate(zip(forms[1:], names[1:], strict=True), 2):
            say(f"{i}/{len(forms)}, {name} on {n_rays} rays ...")
            certified[name] = lmi.region(self.system, 0.0, k1, k2, n_rays, *form, self.tol)
        say("done; a move now looks up a radius and finds the roots at the point")
        return replace(regions, certified=certified)

    def on_control(self, name: str, value: Any) -> bool:
        if name == "structure":
            with self.quiet():
                self.controls["order"].options = list(self.orders[value])
        return True

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        name = self.names[values["structure"], values["order"]]
        q, alpha = self.regions.angles[values["ray"]], values["scale"]
        d = np.zeros(self.system.r)
        d[self.regions.k1], d[self.regions.k2] = np.cos(q), np.sin(q)
        return {"name": name, "radius": self.regions.certified[name].radii[values["ray"]],
                "point": alpha * d, "roots": roots.characteristic_roots(self.system, alpha * d,
                                                                         k=4),
                "ray": (np.cos(q), np.sin(q)), "alpha": alpha}

    def show(self, state: Mapping[str, Any], figure: Any) -> Verdict:
        left, right = self.panels(1, 1, left=0.09, right=0.8, bottom=0.15, top=0.88, wspace=0.3)
        text, _ = plotting._regions(left, self.regions, [state["name"]])
        (c, s), r, alpha = state["ray"], float(state["radius"]), state["alpha"]
        holds = True if alpha <= r else None if alpha <= r + self.tol else False
        word = {True: "certified", None: "within the search tolerance", False: "not certified"}
        left.plot([0, 2 * self._top * c], [0, 2 * self._top * s], ":", color="#555555", lw=1)
        _, shape = _point(left, alpha * c, alpha * s,
                          {True: "yes", None: "undecided", False: "no"}[holds], self._top)
        left.set_title(f"{state['name']}: {word[holds]}", fontsize=10)
        exact = state["roots"].verdict
        state["alt"] = _panels(
            text + f"; the point ({num(alpha * c, 3)}, {num(alpha * s, 3)}, a {shape}) is "
            f"{word[holds]}", plotting._eigenvalues(right, [("roots", state["roots"].roots, "x")],
                                                    "rightmost roots at the point"))
        self.details.value = html.escape(self.regions.method) + "<br>" + status_html(exact)
        point = ", ".join(num(v, 3) for v in state["point"])
        return Verdict(word[holds], holds, f"{state['name']} on the segment to τ = ({point}) "
                       f"(its radius on this ray {num(r, 4)}, to ±{num(self.tol)}"
                       f"{'' if getattr(state['radius'], 'decided', True) else ', undecided'}); "
                       f"exact at the point: {exact.status}", {"exact": exact, "radius": r})


hierarchy_demo = _HierarchyDemo
