"""The headless report: the paper's claims beside what lessonlib computes (``python -m lessonlib``).

For each reading of the numerical example (:func:`lessonlib.examples.all_examples`: the data
as printed, the alternative reading, the repaired gain) the report gives

* the hypotheses (:func:`lessonlib.hypotheses.report`);
* Theorem 1's verdict at the claimed bounds ``taubar = (0.29, 0.18, 0.18)`` and its largest
  certified bounds along the uniform ray and the claimed direction, for each variant and
  structure (:func:`lessonlib.exact.conservatism.compare`, i.e. :func:`lessonlib.lmi.max_delay`),
  with "infeasible" and the reason where nothing can be certified;
* the exact limits for constant delays along the same rays (:mod:`lessonlib.exact.spectrum`);
* beyond the paper, one row per form of the hierarchy (:data:`BEYOND`: Theorem 1's sound
  variant for reference, Jensen and Bessel-Legendre of increasing order, through
  :func:`lessonlib.lmi.max_delay` with ``variant`` and ``order``) along the uniform ray, for
  constant delays (``mu = 0``) and, for the forms that cover time-varying delays, with the
  example's ``mu``;
* the verdict for the paper's simulation delays ``(0.25, 0.16, 0.16)`` held constant
  (rightmost characteristic root).

The text contains no timings, so two runs print the same thing (a test checks it).
:func:`write_figures` saves the lessons' key figures as PNG.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import examples, graphs, hypotheses, lemma1, lmi, simulation, theorem1
from .._format import cnum, num, text_table
from ..exact import conservatism, spectrum

FORMS = theorem1.FORMS
"""Every form of Theorem 1: (variant, structure) (:data:`lessonlib.theorem1.FORMS`)."""
TOL = 1e-3
"""Absolute tolerance of the LMI bisections in the report."""
BEYOND = (("sound", None), ("wirtinger", 0), ("wirtinger", 1), ("legendre", 1),
          ("legendre", 2))
"""The forms of the report's "beyond the paper" table, ``(variant, order)``: one row each."""
NOT_RUN = {("wirtinger", 1, "kron"): "8 LMIs of side 52, seconds per check",
           ("wirtinger", 1, "full"): "8 LMIs of side 52, minutes per check",
           ("legendre", 2, "full"): "2 LMIs of side 40, 466 unknowns, seconds per check "
                                    "(order 1 is within 0.3 % of the exact limit)"}
"""Cells of the "beyond" table too slow for the report, ``(variant, order, structure)``, and
why (``benchmarks/lmi.py`` computes them)."""
NAMES = {"sound": "Theorem 1, sound", "wirtinger": "Jensen/Wirtinger + RCC",
         "legendre": "Bessel-Legendre"}
"""Short names of the forms in the report."""


def _why_nothing(report: hypotheses.HypothesisReport, structure: str) -> str:
    """Why no taubar > 0 is certified, from the hypotheses (lmi.max_delay_search's shortcut)."""
    if not report["zero_delay_consensus"].holds:
        return "no consensus even without delay"
    if structure == "kron" and not report["common_lyapunov"].holds:
        return "no common Lyapunov matrix for I kron P"
    return "Pi < 0 has no solution at taubar = 0"


def possible_structures(system) -> tuple[str, ...]:
    """Return the structures in which Theorem 1 might certify something (necessary conditions).

    A certificate at any taubar forces ``Pbig F + F^T Pbig < 0`` for ``F = I kron A - Lbar kron
    BK`` (:mod:`lessonlib.hypotheses`): with a mode whose abscissa is >= 0 (or no spanning
    tree) no form can certify anything; when no common Lyapunov matrix exists (a definite
    negative margin, not an undecided one) the ``I kron X`` structure cannot. Those LMIs are
    then not solved at all.
    """
    modes = lemma1.mode_decomposition(system)
    if not graphs.roots(system.adjacency) or np.max(modes.abscissae) >= 0:
        return ()
    common = hypotheses.common_lyapunov(system.A, system.BK, modes.laplacian_eigenvalues)
    return ("full",) if common.margin < -hypotheses.MARGIN_TOL else ("kron", "full")


def reading_report(example: examples.Example) -> str:
    """Return the report's section for one reading of the example."""
    s, mu = example.system, np.array(example.mu)
    claimed, sim = np.array(example.claimed_taubar), np.array(example.sim_delays)
    report = hypotheses.report(s)
    structures = possible_structures(s)
    lines = [f"== {example.name}: {example.provenance}", "", "Hypotheses:"]
    for key, check in report.items():
        word = {True: "holds", False: "FAILS", None: "UNDECIDED"}[check.holds]
        lines.append(f"  {word}  {key}: {check.sentence}")
    lines += ["", f"Theorem 1 at the claimed taubar = {tuple(example.claimed_taubar)}, "
              f"mu = {tuple(example.mu)} (the paper: certified):"]
    rows = []
    for v, st in FORMS:
        res = lmi.check(s, claimed, mu, v, st) if st in structures else None
        rows.append([f"{v}/{st}", res.answer if res is not None else
                     f"not certified ({_why_nothing(report, st)})"])
    lines += ["  " + row for row in text_table(["form", "verdict"], rows).splitlines()]
    cmp = conservatism.compare(s, [np.ones(s.r), claimed], mu=mu, tol=TOL,
                               structures=structures)
    lines += ["", f"Largest certified scale alpha (taubar = alpha d, tol {TOL:g}) beside the "
              "exact limit for constant delays:"]
    header = ["direction d", "exact (constant delays)", *(f"{v}/{st}" for v, st in FORMS)]
    rows = []
    for ray in cmp.rays:
        cells = [", ".join(num(x, 3) for x in ray.direction), f"{float(ray.exact):.3f}"]
        for v, st in FORMS:
            b = ray.bounds.get((v, st), 0.0)
            flag = ("" if getattr(b, "decided", True) else
                    " (lower bound: the solver stopped)")
            cells.append(f"{b:.3f}{flag}" if b > 0 else
                         f"infeasible ({_why_nothing(report, st)})" + flag)
        rows.append(cells)
    lines += ["  " + row for row in text_table(header, rows).splitlines()]
    if cmp.counterexamples:
        lines.append("  NOTE: a certified bound exceeds the exact limit: "
                     + "; ".join(f"{v}/{st} along {ray.direction}"
                                 for ray, v, st in cmp.counterexamples))
    lines += beyond_report(example, structures, report)
    roots = spectrum.characteristic_roots(s, sim, k=2)
    answer = {True: "consensus", False: "NO consensus",
              None: "undecided (marginal: a root on the imaginary axis to within the accuracy)"}
    lines += ["", f"The paper's simulation delays {tuple(example.sim_delays)} held constant "
              "(the paper: consensus):",
              f"  {answer[roots.verdict.holds]}: rightmost characteristic root "
              f"{cnum(complex(roots.roots[0]), 4)}", ""]
    return "\n".join(lines)


def beyond_report(example: examples.Example, structures: Sequence[str],
                  report: hypotheses.HypothesisReport) -> list[str]:
    """Return the "beyond the paper" table of one reading: a row per form of :data:`BEYOND`."""
    s, mu = example.system, np.array(example.mu)
    ones = np.ones(s.r)
    lines = ["", "Beyond the paper: the hierarchy of certificates (lessonlib.lmi variant, order "
             f"N), largest certified uniform bound (d = 1, 1, 1; tol {TOL:g})"]
    if not structures:
        return [lines[0], lines[1] + ":",
                f"  nothing to certify in any form ({_why_nothing(report, 'full')})"]
    exact = float(spectrum.delay_margin(s, ones))
    lines[1] += f"; the exact limit for constant delays is {exact:.3f}:"
    header = ["form", "N", "delays", "kron, mu = 0", "full, mu = 0", "kron, example's mu",
              "full, example's mu"]
    rows, notes = [], {}
    for variant, order in BEYOND:
        cells = []
        for m in (np.zeros(s.r), mu):
            for st in ("kron", "full"):
                if variant == "legendre" and np.any(m > 0):
                    cells.append("-")
                elif (variant, order, st) in NOT_RUN:
                    cells.append("not run (a)")
                    notes["a"] = "not run here (benchmarks/lmi.py has it): " + "; ".join(
                        f"{lmi.form_name(*key[::2], key[1])} {why}"
                        for key, why in NOT_RUN.items())
                elif st not in structures:
                    cells.append("infeasible (b)")
                    notes["b"] = f"infeasible: {_why_nothing(report, st)}"
                else:
                    b = lmi.max_delay(s, m, ones, variant, st, TOL, order=order)
                    cells.append((f"{b:.3f}" if b > 0 else "0")
                                 + ("" if b.decided else " (lower bound: the solver stopped)"))
        kind = "constant" if variant == "legendre" else "time-varying"
        rows.append([NAMES[variant], "-" if order is None else str(order), kind, *cells])
    lines += ["  " + row for row in text_table(header, rows).splitlines()]
    return lines + [f"  ({key}) {text}" for key, text in sorted(notes.items())]


def report(readings: Sequence[examples.Example] | None = None) -> str:
    """Return the whole report (stable text: no timings)."""
    readings = examples.all_examples() if readings is None else list(readings)
    head = [
        "Bhusal & Subbarao, 'Consensus Control of Linear Multi-Agent Systems with Non-uniform",
        "Time-varying Communication Delays', Section V: the claims beside lessonlib's numbers.",
        f"Claimed: Theorem 1 certifies taubar = {examples.CLAIMED_TAUBAR} for mu = "
        f"{examples.MU_PAPER}; with tau = {examples.SIM_DELAYS} the three agents reach "
        "consensus (Figure 1).",
        "Forms of Theorem 1: paper = the LMI as printed, sound = the V4 step repaired; "
        "kron = I kron X as printed, full = full symmetric matrices.",
        "Beyond the paper (lessonlib.lmi variants): wirtinger = Jensen (order 0) or "
        "Wirtinger (order 1) with reciprocal convexity (Seuret & Gouaisbaut 2013, Park, Ko & "
        "Jeong 2011), time-varying delays; legendre = the Bessel-Legendre hierarchy of order "
        "N (Seuret & Gouaisbaut 2015), constant delays.",
        "",
    ]
    return "\n".join(head) + "\n" + "\n".join(reading_report(ex) for ex in readings)


def write_figures(folder: str | Path) -> list[Path]:
    """Write the lessons' key figures as PNG into ``folder``; return the paths written."""
    from . import plotting  # matplotlib only when figures are asked for

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    printed, alternative, repaired = examples.all_examples()
    fig = plotting.new_figure(4.0, 3.2)
    plotting.draw_graph(printed.system.adjacency, ax=fig.subplots())
    written.append(_save(fig, out / "graph_procedure1.png"))
    x0 = np.array(examples.X0)
    sim = list(examples.SIM_DELAYS)
    for name, ex, t_end in (("repaired", repaired, 20.0), ("alternative", alternative, 60.0),
                            ("printed", printed, 6.0)):
        traj = simulation.simulate(ex.system, sim, x0, t_end)
        title = f"{ex.name}, constant delays {tuple(sim)}: {traj.verdict().status}"
        written.append(_save(plotting.figure1(traj, title), out / f"figure1_{name}.png"))
    box = 0.9 * lmi.max_delay(repaired.system, repaired.mu, variant="sound")
    profiles = examples.delay_profiles(np.full(repaired.system.r, box), "time-varying", repaired.mu)
    traj = simulation.simulate(repaired.system, profiles, x0, 20.0)
    title = (f"repaired gain, time-varying delays in [{box / 2:.3f}, {box:.3f}], rates mu_k "
             f"(certified, sound variant): {traj.verdict().status}")
    written.append(_save(plotting.figure1(traj, title), out / "figure1_repaired_varying.png"))
    return written


def _save(fig, path: Path) -> Path:
    fig.savefig(path, format="png")
    return path


__all__ = ["BEYOND", "FORMS", "NAMES", "NOT_RUN", "TOL", "beyond_report", "reading_report",
           "report", "write_figures"]
