"""The headless report: the paper's claims beside what lessonlib computes (``python -m lessonlib``).

For each reading of the example (:func:`lessonlib.examples.all_examples`): the hypotheses,
Theorem 1 at the claimed bounds in its four forms, the largest certified scale along two rays
beside the exact constant-delay limit (:func:`lessonlib.beyond.compare.compare`), the forms
beyond the paper (:data:`BEYOND`) along the uniform ray, the bracket of the true limit for
time-varying delays (:mod:`lessonlib.beyond.floquet`), and the simulation delays held
constant (rightmost root). Where nothing is certified the hypotheses say why. No timings: two
runs print the same.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from .. import examples, hypotheses, lmi, simulation, theorem1
from .._format import cnum, num, text_table
from ..beyond import compare, floquet, hierarchy, roots

_TOL = 1e-3  # absolute tolerance of the report's bisections
_BEYOND = (lmi.Theorem1("sound"), hierarchy.Wirtinger(0), hierarchy.Wirtinger(1),
          hierarchy.Legendre(1), hierarchy.Legendre(2))
_NAMES = {"sound": "Theorem 1, sound", "wirtinger": "Jensen/Wirtinger + RCC",
         "legendre": "Bessel-Legendre"}
_NOT_RUN = {"wirtinger N=1/kron": "8 LMIs of side 52, seconds per check",
           "wirtinger N=1/full": "8 LMIs of side 52, a minute per check",
           "legendre N=2/full": "2 LMIs of side 40, seconds per check (order 1 is at the limit)"}
"""Cells too slow for the report, and why (``benchmarks/lmi.py`` computes them)."""


def _why(hyp: hypotheses._HypothesisReport, structure: str) -> str:
    """Why no bound can be certified, from the hypotheses ("" when they do not say)."""
    if not hyp["zero_delay_consensus"].holds:
        return "no consensus even without delay"
    if structure == "kron" and hyp["common_lyapunov"].holds is False:
        return "no common Lyapunov matrix for I kron P"
    return ""


def _indent(text: str) -> list[str]:
    return ["  " + line for line in str(text).splitlines()]


def _reading_report(example: examples.Example) -> str:
    """Return the report's section for one reading of the example."""
    s, mu, hyp = example.system, example.mu, hypotheses.report(example.system)
    lines = [f"== {example.name}: {example.provenance}", "", "Hypotheses:",
             *_indent(repr(hyp)), "", f"Theorem 1 at the claimed taubar = "
             f"{example.claimed_taubar}, mu = {mu} (the paper: certified):"]
    rows = []
    for v, st in theorem1.FORMS:
        res = lmi.check(s, example.claimed_taubar, mu, v, st)
        why = "" if res.feasible else _why(hyp, st)
        rows.append([res.form, res.verdict.status + (f" ({why})" if why else "")])
    lines += _indent(text_table(["form", "verdict"], rows))
    cmp = compare.compare(s, [np.ones(s.r), example.claimed_taubar], mu, None, _TOL)
    lines += ["", f"Largest certified scale alpha (taubar = alpha d, tol {_TOL:g}) beside the "
              "exact limit for constant delays:", *_indent(repr(cmp))]
    lines += [f"  0: nothing certified with {st} ({_why(hyp, st)})" for st in
              theorem1.STRUCTURES if _why(hyp, st)]
    known: dict = {}
    lines += _beyond_report(example, hyp, cmp.rays[0], known)
    lines += _bracket_report(example, hyp, cmp.rays[0], known)
    found = roots.characteristic_roots(s, example.sim_delays, k=2)
    answer = {True: "consensus", False: "NO consensus"}.get(found.verdict.holds, "undecided "
                                                             "(a root on the imaginary axis)")
    return "\n".join([*lines, "", f"The paper's simulation delays {example.sim_delays} held "
                      f"constant (the paper: consensus):\n  {answer}: rightmost "
                      f"characteristic root {cnum(complex(found.roots[0]), 4)}", ""])


def _beyond_report(example: examples.Example, hyp: hypotheses._HypothesisReport,
                  uniform: compare._Ray, known: dict) -> list[str]:
    """Return one reading's "beyond the paper" table, a row per form of :data:`BEYOND`.

    ``known`` receives each bound computed, by (form name, mu).
    """
    s, head = example.system, ["", "Beyond the paper: the largest certified uniform bound "
                               f"(d = 1, 1, 1; tol {_TOL:g}) of each form"]
    if _why(hyp, "full"):
        return [*head, f"  nothing to certify in any form ({_why(hyp, 'full')})"]
    known.update({(name, example.mu): b for name, b in uniform.bounds.items()})
    rows, notes = [], {}
    for form in _BEYOND:
        cells = []
        for m, st in [(m, st) for m in (0.0, example.mu) for st in theorem1.STRUCTURES]:
            name = compare.form_name((form, st))
            if (form.constant_delays and m) or name in _NOT_RUN:  # "-": no time-varying bound
                cells.append("-" if form.constant_delays and m else "not run (a)")
                notes["a"] = "not run here (benchmarks/lmi.py has it): " + "; ".join(
                    f"{key} {why}" for key, why in _NOT_RUN.items())
                continue
            if (name, m) not in known:
                known[name, m] = (hierarchy.climb(s, form, None, st, _TOL) if form.constant_delays
                                  else lmi.max_delay(s, m, None, form, st, _TOL))
            bound = known[name, m]
            if bound == 0 and _why(hyp, st):
                cells.append("infeasible (b)")
                notes["b"] = f"infeasible: {_why(hyp, st)}"
            else:
                cells.append(f"{bound:.3f}" + ("" if getattr(bound, "decided", True) else
                                               " (lower bound: the solver stopped)"))
        order = getattr(form, "order", None)
        rows.append([_NAMES[form.name.split()[0]], "-" if order is None else str(order),
                     "constant" if form.constant_delays else "time-varying", *cells])
    head[1] += f"; the exact limit for constant delays is {float(uniform.exact):.3f}:"
    table = text_table(["form", "N", "delays", "kron, mu = 0", "full, mu = 0",
                        "kron, example's mu", "full, example's mu"], rows)
    return head + _indent(table) + [f"  ({k}) {text}" for k, text in sorted(notes.items())]


def _bracket_report(example: examples.Example, hyp: hypotheses._HypothesisReport,
                    uniform: compare._Ray, known: dict) -> list[str]:
    """Return the bracket of the true time-varying limit along the uniform ray, per mu."""
    head = ["", "Time-varying delays along the uniform ray: certified <= true limit <= "
            "falsified <= exact for constant delays"]
    if _why(hyp, "full"):
        return [*head, f"  no bracket ({_why(hyp, 'full')})"]
    exact, rows = float(uniform.exact), []
    for m in (0.0, example.mu):
        best = max([float(b) for (name, mu), b in known.items() if mu == m and
                    name.split(" ")[0].split("/")[0] in ("sound", "wirtinger")], default=0.0)
        falsified = floquet.falsified_delay(example.system, m, rtol=0.01, lower=best)
        real = (exact - falsified) / (exact - best) if exact > best else 0.0
        rows.append([f"mu = {m or 0}", f"{best:.3f}", f"{falsified:.3f}", f"{exact:.3f}",
                     f"{100 * (falsified - best) / falsified:.0f} %", f"{100 * real:.0f} %"])
    table = text_table(["", "certified (best sound form)", "falsified", "exact, constant",
                        "bracket width", "share of the gap that is real"], rows)
    return [*head, *_indent(table), "  (falsified: the smallest scale, to 1 %, at which "
            "beyond.floquet.destabilize finds an admissible delay under which consensus fails:",
            "  a constant delay in the box, or a periodic sawtooth judged by its Floquet "
            "multipliers; with mu = 0 a periodic delay is constant)"]


def report(readings: Sequence[examples.Example] | None = None) -> str:
    """Return the whole report (stable text: no timings)."""
    return "\n".join(sections(readings))


def sections(readings: Sequence[examples.Example] | None = None) -> Iterator[str]:
    """Yield the report's header, then one section per reading as soon as it is computed.

    Examples
    --------
    >>> import lessonlib as ll
    >>> next(sections([ll.examples.paper()])).splitlines()[0].startswith("Bhusal & Subbarao")
    True
    """
    yield "\n".join([
        "Bhusal & Subbarao, 'Consensus Control of Linear Multi-Agent Systems with Non-uniform",
        "Time-varying Communication Delays', Section V: the claims beside lessonlib's numbers.",
        f"Claimed: Theorem 1 certifies taubar = {examples.CLAIMED_TAUBAR} for mu = "
        f"{examples.MU_PAPER}; with tau = {examples.SIM_DELAYS} the three agents reach "
        "consensus (Figure 1).\nForms of Theorem 1: paper = the LMI as printed (a yes is "
        "unproven), sound = the V4 step repaired; kron = I kron X as printed, full = full "
        "symmetric matrices.\nBeyond the paper (lessonlib.beyond.hierarchy): Jensen (N = 0) or "
        "Wirtinger (N = 1) with reciprocal convexity (Seuret & Gouaisbaut 2013, Park, Ko & "
        "Jeong 2011), time-varying delays; the Bessel-Legendre hierarchy of order N (Seuret & "
        "Gouaisbaut 2015), constant delays.\n"])
    for ex in examples.all_examples() if readings is None else readings:
        yield _reading_report(ex)


def _prepare_folder(folder: str | Path) -> Path:
    """Return ``folder`` made if missing, or raise ValueError saying why it cannot hold files.

    Examples
    --------
    >>> _prepare_folder("/dev/null/figures")
    Traceback (most recent call last):
    ...
    ValueError: cannot write figures into /dev/null/figures: /dev/null is not a folder
    """
    out = Path(folder)
    for part in (out, *out.parents):
        if part.exists() and not part.is_dir():
            raise ValueError(f"cannot write figures into {out}: {part} is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / ".lessonlib-write-check").touch()
        (out / ".lessonlib-write-check").unlink()
    except OSError as exc:
        raise ValueError(f"cannot write figures into {out}: {exc.strerror or exc}") from exc
    return out


def _write_figures(folder: str | Path) -> list[Path]:
    """Write the lessons' key figures as PNG into ``folder``; return the paths written."""
    from . import plotting  # matplotlib only when figures are asked for

    out, (printed, alternative, repaired) = _prepare_folder(folder), examples.all_examples()
    fig = plotting._new_figure(4.0, 3.2)
    plotting.draw_graph(printed.system.adjacency, ax=fig.subplots())
    figures = {"graph_procedure1": fig}
    for name, ex, t_end in (("repaired", repaired, 20.0), ("alternative", alternative, 60.0),
                            ("printed", printed, 6.0)):
        run = simulation.simulate(ex.system, ex.sim_delays, examples.X0, t_end)
        figures[f"figure1_{name}"] = plotting.figure1(run, f"{ex.name}, constant delays "
                                                      f"{ex.sim_delays}: {run.verdict().status}")
    box = 0.9 * lmi.max_delay(repaired.system, repaired.mu)
    profiles = examples.delay_profiles([box] * repaired.system.r, "time-varying", repaired.mu)
    run = simulation.simulate(repaired.system, profiles, examples.X0, 20.0)
    figures["figure1_repaired_varying"] = plotting.figure1(run, (
        f"repaired gain, time-varying delays in [{num(box / 2, 3)}, {num(box, 3)}], rates mu_k "
        f"(certified, sound form): {run.verdict().status}"))
    for name, fig in figures.items():
        fig.savefig(out / f"{name}.png", format="png")
    return [out / f"{name}.png" for name in figures]
