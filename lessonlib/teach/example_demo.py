"""The numerical example's slider demo (lesson 05): delays in, three verdicts out.

Per-edge delay sliders ``tau_k`` (held constant, or time-varying between ``tau_k / 2`` and
``tau_k`` with a chosen rate), live trajectories of every agent laid out like the paper's Figure 1,
and, side by side, the three answers the lessons compare:

* the simulation (:func:`lessonlib.simulation.simulate`): converging, diverging or
  undecided, with the measured rate;
* Theorem 1 (:func:`lessonlib.lmi.check`) at ``taubar_k = tau_k`` and the example's
  ``mu_k``, in the chosen variant and structure, and whether the delays used fit inside
  ``(taubar_k, mu_k)`` (:func:`lessonlib.delays.fits`);
* the exact oracle for the delays held constant at ``tau_k``
  (:func:`lessonlib.exact.spectrum.spectral_abscissa`).

The paper does not print its initial states; :data:`lessonlib.examples.X0` is our choice,
the same for every reading. The demo holds no mathematics of its own: it only calls the
modules above.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import ipywidgets as w
import numpy as np

from .. import delays as dl
from .. import examples, lmi, simulation, theorem1
from .._format import html_table, num
from ..exact import spectrum
from ..verdict import Verdict
from . import plotting
from ._engines import Engines, solver_status
from .demo import Demo, dropdown, float_slider, panels

TAU_MAX = 0.8
"""Largest value of the delay sliders: about twice the repaired example's exact uniform
delay margin (0.369), as the taubar sliders of lesson 04."""
RATE_MAX = 0.95
"""Largest delay rate offered (Theorem 1 and the method of steps need tau' < 1)."""
_FORMS = [("sound", "kron"), ("sound", "full"), ("paper", "kron"), ("paper", "full")]


def as_verdict(answer: Any) -> Verdict:
    """Return a simulation's consensus verdict as a :class:`lessonlib.verdict.Verdict`.

    A Verdict is returned as it is; an older verdict with ``status``, ``rate`` and
    ``reason`` becomes one ("converging" holds, "diverging" fails, anything else, such as
    "undecided", is undecided).
    """
    if isinstance(answer, Verdict):
        return answer
    holds = {"converging": True, "diverging": False}.get(answer.status)
    return Verdict(answer.status, holds, getattr(answer, "reason", ""),
                   {"rate": getattr(answer, "rate", math.nan)})


def exact_verdict(roots: Any) -> Verdict:
    """Return the exact oracle's answer for constant delays from their characteristic roots.

    The roots' own verdict when they have one (stable, unstable, or marginal: a root on the
    imaginary axis to within the roots' accuracy); otherwise the sign of the abscissa.
    """
    own = getattr(roots, "verdict", None)
    if isinstance(own, Verdict):
        return own
    absc = float(roots.abscissa)
    return Verdict("stable" if absc < 0 else "unstable", absc < 0,
                   f"rightmost root Re s = {num(absc, 3)}", {"abscissa": absc})


def _short(verdict: Verdict) -> str:
    """Return a sub-answer of the status line: its mark and its status word."""
    return f"{verdict.mark} {verdict.status}"


class ExampleDemo(Demo):
    """Lesson 05's demo; build it with :func:`example_demo`.

    Controls: ``example`` (a reading), ``tau1..tau_r``, ``kind`` (constant or time-varying),
    ``rate`` (for time-varying delays), ``variant``, ``structure`` and ``t_end``. Artists:
    ``states`` (:class:`lessonlib.teach.plotting.TrajectoryPlot`). The state holds the
    trajectory, its verdict and the bounds report (from :meth:`compute`, drawn first),
    then Theorem 1's result and the exact answer (from :meth:`finish`, which completes the
    status line and the details once the picture is out).
    """

    busy_text = "simulating…"

    def __init__(self, example: str = "repaired gain", tau: Sequence[float] | None = None,
                 kind: str = "constant", rate: float = 0.5, variant: str = "sound",
                 structure: str = "kron", t_end: float = 20.0,
                 precompile: bool | None = None) -> None:
        if example not in examples.by_name():
            raise ValueError(f"unknown example {example!r}; choose one of "
                             f"{list(examples.by_name())}")
        theorem1.check_options(variant, structure)
        ex = examples.by_name()[example]
        r = ex.system.r
        tau = ex.sim_delays if tau is None else tuple(float(t) for t in tau)
        if len(tau) != r:
            raise ValueError(f"tau needs one delay per edge (r = {r}); got {len(tau)}")
        self.precompile = precompile
        self._engines = Engines()
        self._lmi_cache: dict[tuple, lmi.LMIResult] = {}
        self._exact_cache: dict[tuple, tuple[float, Verdict]] = {}
        controls: dict[str, w.Widget] = {
            "example": dropdown("example", list(examples.by_name()), example),
            "kind": dropdown("delays", ["constant", "time-varying"], kind),
            "rate": float_slider("rate τ'", rate, 0.0, RATE_MAX, 0.05, ".2f"),
            "t_end": float_slider("horizon t", t_end, 2.0, 40.0, 1.0, ".0f"),
            "variant": dropdown("Theorem 1", [("as printed (paper)", "paper"),
                                              ("V4 repaired (sound)", "sound")], variant),
            "structure": dropdown("matrices", [("I ⊗ X, as printed", "kron"),
                                               ("full", "full")], structure),
        }
        for k in range(r):
            controls[f"tau{k + 1}"] = float_slider(f"τ{k + 1}", tau[k], 0.0, TAU_MAX, 0.005,
                                                   ".3f")
        fig = plotting.new_figure(9.6, 3.4)
        states = plotting.TrajectoryPlot(fig, ex.system.N, ex.system.n)
        layout = [["example", "kind", "rate"], [f"tau{k + 1}" for k in range(r)],
                  ["variant", "structure", "t_end"]]
        super().__init__("The numerical example: delays, trajectories, three verdicts "
                         "(lesson 05)", controls, fig, {"states": states}, layout=layout)
        self._prepare()
        if precompile:
            self._engines.work_all()

    # ------------------------------------------------------------------ helpers
    def reading(self, values: Mapping[str, Any] | None = None) -> examples.Example:
        """Return the chosen reading of the example."""
        return examples.by_name()[(values or self.values())["example"]]

    def taus(self, values: Mapping[str, Any] | None = None) -> np.ndarray:
        """Return the delay sliders' values, one per edge (Procedure 1 order)."""
        v = values or self.values()
        return np.array([v[f"tau{k + 1}"] for k in range(self.reading(v).system.r)])

    def _prepare(self, first: bool = False) -> None:
        """Queue what the next choices need: the other forms, then the other readings'."""
        if self.precompile is False:
            return
        v = self.values()
        system = self.reading().system
        others = [ex.system for ex in examples.by_name().values() if ex.system is not system]
        self._engines.prepare([(system, *form) for form in _FORMS]
                              + [(s, v["variant"], v["structure"]) for s in others],
                              first=first)

    def idle_work(self) -> bool:
        """Compile one queued form of Theorem 1 ahead of need."""
        return self.precompile is None and self._engines.work_one()

    def on_control(self, name: str, value: Any) -> bool:
        """Queue a newly chosen reading's (or form's) needs first."""
        if name in ("example", "variant", "structure"):
            self._prepare(first=True)
        return True

    def _theorem1(self, v: Mapping[str, Any], taus: np.ndarray) -> lmi.LMIResult:
        ex = self.reading(v)
        key = (v["example"], v["variant"], v["structure"], tuple(taus))
        if key not in self._lmi_cache:
            engine = self._engines.get(ex.system, v["variant"], v["structure"])
            self._lmi_cache[key] = engine.check(taus, ex.mu)
        return self._lmi_cache[key]

    def _exact(self, v: Mapping[str, Any], taus: np.ndarray) -> tuple[float, Verdict]:
        key = (v["example"], tuple(taus))
        if key not in self._exact_cache:
            try:
                roots = spectrum.characteristic_roots(self.reading(v).system, taus, 1)
            except RuntimeError as exc:  # the roots could not be certified: say so
                self._exact_cache[key] = (math.nan, Verdict("undecided", None, str(exc)))
            else:
                self._exact_cache[key] = (float(roots.abscissa), exact_verdict(roots))
        return self._exact_cache[key]

    # ----------------------------------------------------------------- pipeline
    def compute(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Simulate at the sliders' delays, and check whether they fit Theorem 1's bounds."""
        ex = self.reading(values)
        taus = self.taus(values)
        profiles = examples.delay_profiles(taus, values["kind"], float(values["rate"]))
        x0 = np.array(examples.X0)
        traj = simulation.simulate(ex.system, profiles, x0, float(values["t_end"]),
                                   dt=simulation.DEMO_DT,
                                   size_cap=1e3 * float(np.abs(x0).max()))
        return {"example": ex, "taus": taus, "trajectory": traj, "values": dict(values),
                "verdict": traj.verdict(),
                "fits": dl.fits(profiles, taus, ex.mu, t_end=float(values["t_end"])),
                "kind": values["kind"]}

    def show(self, state: Mapping[str, Any]) -> Verdict:
        """Draw the trajectories; the first verdict is the simulation's alone."""
        traj = state["trajectory"]
        self.artists["states"].update(traj.t, traj.x, traj.delays)
        return self._verdict(state, "… checking", "… checking")

    def finish(self, state: dict[str, Any]) -> Verdict:
        """Ask Theorem 1 and the exact oracle; list the three answers; complete the verdict."""
        self._set_busy("checking Theorem 1…")
        values, taus = state["values"], state["taus"]
        res = state["theorem1"] = self._theorem1(values, taus)
        absc, exact = self._exact(values, taus)
        state["abscissa"], state["exact"] = absc, exact
        t1 = res.verdict
        if not res.decided:
            t1 = Verdict(f"unknown (solver stopped: {solver_status(res)})", None, res.status)
        fits = state["fits"]
        sim = as_verdict(state["verdict"])
        rows = [
            ["simulation", f"{sim.mark} {sim.status}: {sim.sentence}"],
            [f"Theorem 1 ({res.variant}, {res.structure}) at τ̄ = τ, μ = "
             f"{tuple(state['example'].mu)}", f"{_short(t1)}: {res.status}"],
            ["the delays used fit (τ̄, μ)", "yes" if fits else "no: " + "; ".join(
                f"edge {k + 1}: {f.reason}" for k, f in enumerate(fits.fits) if not f)],
            ["exact, delays held constant at τ", f"{_short(exact)} (rightmost root Re s = "
                                                 f"{num(absc, 3)})"],
        ]
        self.details.value = html_table(["question", "answer"], rows,
                                        state["example"].provenance)
        return self._verdict(state, _short(t1), _short(exact))

    def _verdict(self, state: Mapping[str, Any], theorem1_text: str, exact_text: str
                 ) -> Verdict:
        sim = as_verdict(state["verdict"])
        inside = "" if state["fits"] else " (delays outside its bounds)"
        return Verdict(sim.status, sim.holds, f"Theorem 1 at τ̄ = τ: {theorem1_text}{inside} · "
                       f"exact (constant τ): {exact_text}", dict(sim.evidence),
                       subject="simulation")

    def describe(self, state: Mapping[str, Any]) -> str:
        """Return the alt text: the trajectories drawn, with the simulation's verdict."""
        return panels([self.artists["states"].describe(
            f"the simulation's verdict is {state['verdict'].status}")])


def example_demo(example: str = "repaired gain", tau: Sequence[float] | None = None,
                 kind: str = "constant", rate: float = 0.5, variant: str = "sound",
                 structure: str = "kron", t_end: float = 20.0,
                 precompile: bool | None = None) -> ExampleDemo:
    """Return lesson 05's slider demo (the numerical example, three verdicts side by side).

    Parameters
    ----------
    example : str
        ``"repaired gain"`` (default), ``"alternative reading"`` or ``"paper (as printed)"``.
    tau : sequence of float, optional
        Initial delays, one per edge; default the paper's simulation delays (0.25, 0.16, 0.16).
    kind : {"constant", "time-varying"}
        Delays held constant, or varying in ``[tau_k/2, tau_k]`` at ``rate``
        (:func:`lessonlib.examples.delay_profile`).
    rate : float
        Largest delay rate of the time-varying delays, in ``[0, 0.95]``.
    variant, structure : str
        The form of Theorem 1 checked (:func:`lessonlib.lmi.check`).
    t_end : float
        Simulated horizon.
    precompile : bool or None
        When to compile the other forms of Theorem 1 (and the other readings'), so that
        the first switch does not wait for cvxpy: None (default) one at a time while the
        demo is idle after a move made in the page; True at once, in a background thread;
        False never ahead of need.

    Examples
    --------
    >>> demo = example_demo(precompile=False)
    >>> demo.status_text.split(" · ")[0]
    '✔ simulation: converging'
    """
    return ExampleDemo(example, tau, kind, rate, variant, structure, t_end, precompile)


__all__ = [
    "RATE_MAX",
    "TAU_MAX",
    "ExampleDemo",
    "as_verdict",
    "exact_verdict",
    "example_demo",
]
