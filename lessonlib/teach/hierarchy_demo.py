"""Lesson 07's demo: the hierarchy of certificates closing the gap, order by order, in a slice.

Built once (:func:`hierarchy_demo`), the demo computes the certified region of every order of
the Bessel-Legendre hierarchy (:mod:`lessonlib.hierarchy.legendre`, ``variant="legendre"``),
for both structures, along a few rays of one 2-D slice of delay space, and the exact stable
region along the same rays (:mod:`lessonlib.exact.regions`), printing its progress. After
that a move of a slider is a lookup in those radii plus one call of the exact oracle (the
rightmost characteristic root at the point, :func:`lessonlib.exact.spectrum.spectral_abscissa`):
well under 0.2 s.

Why a lookup is exact along a ray: the Bessel-Legendre LMIs are convex in the delays
(docs/hierarchy.md §3.4), so a certificate at ``alpha d`` certifies every ``a alpha d``,
``0 <= a <= 1``: the certified part of a ray through the origin is an interval, and the
search found its end within ``tol``. A point ``alpha d`` on a computed ray is certified when
``alpha`` is at most the radius found, not certified beyond the radius plus ``tol``, and
within ``tol`` of the end in between.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import ipywidgets as w
import numpy as np

from .. import examples
from .._format import num
from ..exact import regions as exact_regions
from ..exact import spectrum
from ..system import MultiAgentSystem
from ..verdict import Verdict
from . import plotting
from .demo import Demo, dropdown, float_slider, int_slider, set_bounds

#: The orders computed per structure by default (full matrices cost much more per order).
ORDERS = {"kron": (0, 1), "full": (0, 1)}
STRUCTURE_NAMES = {"kron": "I ⊗ X, as printed", "full": "full matrices"}
#: The answer of a lookup -> the kind of its verdict (the point's colour, marker, words).
_KINDS = {"certified": "yes", "not certified": "no", "within the search tolerance": "undecided"}


_POINT_WORDS = {"certified": "certified (green dot)", "not certified": "not certified (red cross)",
                "within the search tolerance": "within the search tolerance of the certified "
                                               "interval's end (brown square)"}


class _Moving:
    """The artists a move changes (lines, ray, point): redrawn alone (plotting.Picture)."""

    def __init__(self, artists: list[Any]) -> None:
        self.artists = artists

    def moving(self) -> list[Any]:
        """Return the moving artists."""
        return list(self.artists)


class HierarchyDemo(Demo):
    """Lesson 07: the certified region of each Bessel-Legendre order inside the exact one.

    Parameters
    ----------
    system : MultiAgentSystem
        The agents, gain and graph (default: :func:`lessonlib.examples.repaired`).
    k1, k2 : int
        The two 0-based edges of the slice (the other delays are 0).
    n_rays : int
        Rays from the ``taubar_k1`` axis to the ``taubar_k2`` axis.
    orders : mapping of str to tuple of int
        The orders computed for each structure (:data:`ORDERS`).
    tol : float
        Tolerance of each ray's search.
    progress : callable, optional
        Called with a sentence after each ray (default ``print``; ``None`` for silence).
    """

    def __init__(self, system: MultiAgentSystem | None = None, k1: int = 0, k2: int = 2,
                 n_rays: int = 5, orders: Mapping[str, tuple[int, ...]] | None = None,
                 tol: float = 3e-2, progress: Any = print) -> None:
        self.system = examples.repaired().system if system is None else system
        self.orders = {st: tuple(int(o) for o in os)
                       for st, os in (ORDERS if orders is None else orders).items()}
        if not self.orders or any(st not in STRUCTURE_NAMES or not os
                                  for st, os in self.orders.items()):
            raise ValueError(f"orders must map 'kron' and/or 'full' to orders; got {orders}")
        forms = [("legendre", st, o) for st, os in self.orders.items() for o in sorted(os)]
        self.tol = float(tol)
        tell = None if progress is None else (lambda fraction, text: progress(
            f"certified regions of every order: {text}"))
        self.regions = exact_regions.slice_regions(self.system, 0.0, k1, k2, n_rays, forms,
                                                   self.tol, progress=tell)
        degrees = np.degrees(self.regions.angles)
        first = next(iter(self.orders))
        top = float(np.nanmax(np.where(np.isfinite(self.regions.exact), self.regions.exact,
                                       np.nan)))
        top = top if np.isfinite(top) else 2.0
        controls: dict[str, w.Widget] = {
            "structure": dropdown("structure", [(STRUCTURE_NAMES[st], st) for st in self.orders],
                                  first),
            "order": int_slider("order N", max(self.orders[first]), min(self.orders[first]),
                                max(self.orders[first])),
            "ray": w.SelectionSlider(options=[(f"{d:.1f}°", i) for i, d in enumerate(degrees)],
                                     value=len(degrees) // 2, description="direction",
                                     continuous_update=False,
                                     style={"description_width": "initial"},
                                     layout=w.Layout(width="320px")),
            "scale": float_slider("scale α", round(0.5 * top, 2), 0.0, round(1.2 * top, 2),
                                  0.01, ".2f"),
        }
        fig = plotting.new_figure(5.6, 4.4)
        ax = fig.subplots()
        fig.subplots_adjust(left=0.13, right=0.97, bottom=0.12, top=0.9)
        self.ax = ax
        ex_x, ex_y = self.regions.points(np.where(np.isfinite(self.regions.exact),
                                                  self.regions.exact, np.nan))
        ax.fill(np.append(ex_x, 0.0), np.append(ex_y, 0.0), color="#dddddd",
                label="exact (constant delays)")
        self.lines = {}
        for form in forms:
            colour, style = plotting.form_style(form)
            (line,) = ax.plot([], [], style, color=colour, lw=1.4, marker=".",
                              label=plotting.form_label(form))
            self.lines[form] = line
        (self.ray_line,) = ax.plot([], [], ":", color="#555555", lw=1.0)
        (self.point,) = ax.plot([], [], "o", ms=9, zorder=5, color="#777777")
        ax.set_xlabel(f"τ̄{self.regions.k1 + 1}", fontsize=9)
        ax.set_ylabel(f"τ̄{self.regions.k2 + 1}", fontsize=9)
        ax.set_xlim(0, 1.25 * top)
        ax.set_ylim(0, 1.25 * top)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7, loc="upper right", framealpha=0.85)
        moving = _Moving([*self.lines.values(), self.ray_line, self.point])
        super().__init__("Closing the gap: the Bessel-Legendre hierarchy (lesson 07)", controls,
                         fig, {"ax": ax, "moving": moving},
                         layout=[["structure", "order"], ["ray", "scale"]])
        self.widget.children = (*self.widget.children, w.HTML(
            "<i>Each order's certified region was computed once, when the demo was built; a "
            "move only looks the radius up on the chosen ray and computes the rightmost "
            "characteristic root at the point (the exact oracle).</i>"))

    # ---------------------------------------------------------------- pipeline
    def on_control(self, name: str, value: Any) -> bool:
        """Give the order slider the orders computed for a newly chosen structure."""
        if name == "structure":
            orders = self.orders[value]
            with self.quiet():
                set_bounds(self.controls["order"], min(orders), max(orders))
                self.controls["order"].value = min(max(self.controls["order"].value,
                                                       min(orders)), max(orders))
        return True

    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Look the order's radius up on the ray; compute the rightmost root at the point."""
        structure, order = values["structure"], int(values["order"])
        if order not in self.orders[structure]:
            raise ValueError(f"order {order} was not computed for {structure} (orders "
                             f"{self.orders[structure]})")
        i = int(values["ray"])
        theta = float(self.regions.angles[i])
        d = np.zeros(self.system.r)
        d[self.regions.k1], d[self.regions.k2] = np.cos(theta), np.sin(theta)
        alpha = float(values["scale"])
        radius = float(self.regions.certified["legendre", structure, order][i])
        exact = float(self.regions.exact[i])
        abscissa = float(spectrum.spectral_abscissa(self.system, alpha * d))
        if alpha <= radius:
            answer = "certified"
        elif alpha >= radius + self.tol:
            answer = "not certified"
        else:
            answer = "within the search tolerance"
        return {"structure": structure, "order": order, "ray": i, "direction": d,
                "alpha": alpha, "radius": radius, "exact": exact, "abscissa": abscissa,
                "answer": answer, "point": alpha * d}

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Draw the orders up to the chosen one, the ray and the point; say what is known."""
        for (_, structure, order), line in self.lines.items():
            visible = structure == state["structure"] and order <= state["order"]
            x, y = self.regions.points(self.regions.certified["legendre", structure, order])
            line.set_data(x, y) if visible else line.set_data([], [])
            width = 2.6 if order == state["order"] else 1.2
            if line.get_linewidth() != width:
                line.set_linewidth(width)
        k1, k2 = self.regions.k1, self.regions.k2
        reach = 1.25 * max(self.ax.get_xlim()[1], state["alpha"])
        d = state["direction"]
        self.ray_line.set_data([0, reach * d[k1]], [0, reach * d[k2]])
        p = state["point"]
        certified = state["answer"] == "certified"
        colour, marker, _ = plotting.RegionPlot.STYLE[_KINDS[state["answer"]]]
        self.point.set_data([p[k1]], [p[k2]])
        self.point.set_color(colour)
        self.point.set_marker(marker)  # not by colour alone
        title = f"Bessel-Legendre N = {state['order']}, {STRUCTURE_NAMES[state['structure']]}"
        if self.ax.get_title() != title:  # a new title needs a full draw; the same does not
            self.ax.set_title(title, fontsize=9)
        stable = state["abscissa"] < 0
        exact = (f"exact: rightmost root Re s = {num(state['abscissa'], 3)} "
                 f"({'stable' if stable else 'unstable'} at this point; the whole segment "
                 f"is stable up to α = {num(state['exact'], 3)})")
        who = f"order {state['order']} ({STRUCTURE_NAMES[state['structure']]})"
        evidence = {"alpha": state["alpha"], "radius": state["radius"],
                    "abscissa": state["abscissa"], "exact_radius": state["exact"]}
        if certified:
            text = (f"{who} certifies every constant delay a·τ̄, 0 ≤ a ≤ 1, with α = "
                    f"{num(state['alpha'], 3)} (its radius on this ray: "
                    f"{num(state['radius'], 3)}, looked up); {exact}")
            return Verdict("certified", True, text, evidence)
        how = ("does not certify" if state["answer"] == "not certified" else
               "is at the end of its certified interval (within the search tolerance) for")
        text = (f"{who} {how} α = {num(state['alpha'], 3)} on this ray (radius "
                f"{num(state['radius'], 3)}, looked up); {exact}")
        holds = False if state["answer"] == "not certified" else None
        return Verdict(state["answer"], holds, text, evidence)

    def describe(self, state: Mapping[str, Any]) -> str:
        """Return the picture's alt text: the slice, the orders drawn, the point."""
        structure = state["structure"]
        shown = [("legendre", structure, o) for o in self.orders[structure]
                 if o <= state["order"]]
        text = plotting.describe_regions(self.regions, self.ax.get_title(), shown)
        p = state["point"]
        return (f"{text}; the point ({num(float(p[self.regions.k1]), 3)}, "
                f"{num(float(p[self.regions.k2]), 3)}) on the ray at "
                f"{np.degrees(self.regions.angles[state['ray']]):.1f}° is "
                + _POINT_WORDS[state["answer"]])


def hierarchy_demo(system: MultiAgentSystem | None = None, k1: int = 0, k2: int = 2,
                   n_rays: int = 5, orders: Mapping[str, tuple[int, ...]] | None = None,
                   tol: float = 3e-2, progress: Any = print) -> HierarchyDemo:
    """Return lesson 07's demo (it computes every order's region first: 10 to 20 s here).

    Parameters
    ----------
    system : MultiAgentSystem, optional
        Default :func:`lessonlib.examples.repaired`.
    k1, k2 : int
        The slice's two 0-based edges (default ``taubar_1`` and ``taubar_3``).
    n_rays : int
        Rays of the slice.
    orders : mapping, optional
        Orders per structure (:data:`ORDERS`).
    tol : float
        Search tolerance along each ray.
    progress : callable, optional
        Reports each ray as it is done (default ``print``).
    """
    return HierarchyDemo(system, k1, k2, n_rays, orders, tol, progress)


__all__ = ["ORDERS", "HierarchyDemo", "hierarchy_demo"]
