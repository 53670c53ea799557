"""``python -m lessonlib reproduce``: stable text whose numbers are lmi's and beyond's."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from lessonlib import examples, lmi
from lessonlib.beyond import compare, floquet, hierarchy, margins, roots
from lessonlib.teach import report

ENV = dict(os.environ, MPLBACKEND="Agg")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    figures = tmp_path_factory.mktemp("figures")
    done = subprocess.run([sys.executable, "-m", "lessonlib", "reproduce", "--figures",
                           str(figures)], capture_output=True, text=True, env=ENV, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout, figures


def section(text, name):
    start = text.index(f"== {name}")
    end = text.find("\n== ", start + 1)
    return text[start:end if end > 0 else None]


def beyond_rows(part):
    """The cells of a reading's "beyond the paper" table, by (form, N)."""
    rows = {}
    for line in part[part.index("Beyond the paper:"):].splitlines()[3:]:
        if not line.startswith("  ") or line.startswith("  ("):
            break
        cells = [c.strip() for c in line.strip().split("  ") if c.strip()]
        rows[cells[0], cells[1]] = cells[2:]
    return rows


def test_two_runs_print_the_same(run):
    # no timings, no noise: the first two readings (the falsifier's search included) computed
    # again are the subprocess's text word for word (the third would cost 40 s more)
    assert report.report(examples.all_examples()[:2]) in run[0]


def test_the_printed_data_certify_nothing_and_say_why(run):
    part = section(run[0], "paper (as printed)")
    assert part.count("not certified (no consensus even without delay)") == 4
    assert "0: nothing certified with full (no consensus even without delay)" in part
    assert "nothing to certify in any form (no consensus even without delay)" in part
    assert "feedback_hurwitz      NO" in part and "NO consensus" in part


def test_the_comparison_is_compares_and_the_roots_are_the_oracles(run):
    ex = examples.repaired()
    part = section(run[0], ex.name)
    table = compare.compare(ex, [np.ones(3), ex.claimed_taubar], ex.mu, None, report._TOL)
    assert "\n".join("  " + line for line in repr(table).splitlines()) in part
    found = roots.characteristic_roots(ex, ex.sim_delays, 2)
    assert f"consensus: rightmost characteristic root {found.roots[0].real:.4g}" in part
    assert "paper/kron  certified by the LMI as printed (unproven)" in part
    assert "sound/kron  not certified\n" in part and "sound/full  certified\n" in part
    alt = section(run[0], "alternative reading")
    assert alt.count("not certified (no common Lyapunov matrix for I kron P)") == 2
    assert "NO consensus: rightmost characteristic root 0.09602" in alt


def test_the_beyond_rows_are_the_engines_bounds(run):
    ex = examples.repaired()
    part = section(run[0], ex.name)
    assert (f"the exact limit for constant delays is "
            f"{float(margins.delay_margin(ex)):.3f}") in part
    rows = beyond_rows(part)
    assert rows["Theorem 1, sound", "-"][1:] == ["0.190", "0.333", "0.180", "0.271"]
    assert rows["Jensen/Wirtinger + RCC", "1"][1:] == ["not run (a)"] * 4
    w0 = lmi.max_delay(ex, 0.0, None, hierarchy.Wirtinger(0), "full", report._TOL)
    assert rows["Jensen/Wirtinger + RCC", "0"][2] == f"{w0:.3f}"
    l1 = hierarchy.climb(ex, hierarchy.Legendre(1), None, "full", report._TOL)
    assert rows["Bessel-Legendre", "1"] == ["constant", rows["Bessel-Legendre", "1"][1],
                                            f"{l1:.3f}", "-", "-"]
    assert l1 >= 0.99 * float(margins.delay_margin(ex))  # the gap closes with full matrices
    assert rows["Bessel-Legendre", "2"][2:] == ["not run (a)", "-", "-"]
    alt = beyond_rows(section(run[0], "alternative reading"))
    assert alt["Theorem 1, sound", "-"][1] == "infeasible (b)"


def test_the_figures_are_written_as_png(run):
    files = sorted(run[1].glob("*.png"))
    assert len(files) == 5 and not list(run[1].glob(".*"))
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000


@pytest.mark.parametrize("folder, why", [("/dev/null/figs", "/dev/null is not a folder"),
                                         ("/proc/lessonlib-figures", "")])
def test_a_bad_figures_folder_is_refused_before_computing(folder, why):
    done = subprocess.run([sys.executable, "-m", "lessonlib", "reproduce", "--figures", folder],
                          capture_output=True, text=True, env=ENV, timeout=120)
    assert done.returncode == 2 and done.stdout == ""  # nothing computed, nothing printed
    assert f"--figures: cannot write figures into {folder}: {why}" in done.stderr
    assert "Traceback" not in done.stderr


def test_an_unknown_command_is_refused():
    done = subprocess.run([sys.executable, "-m", "lessonlib", "nonsense"], capture_output=True,
                          text=True, env=ENV)
    assert done.returncode == 2 and "invalid choice" in done.stderr


def test_the_bracket_orders_certified_falsified_and_exact_and_its_falsifier_holds(run):
    ex = examples.repaired()
    part = section(run[0], ex.name)
    lines = part[part.index("Time-varying delays along the uniform ray"):].splitlines()
    rows = {line.split("  ")[1].strip(): [c.strip() for c in line.strip().split("  ")
                                         if c.strip()][1:] for line in lines[3:5]}
    exact = f"{float(margins.delay_margin(ex)):.3f}"
    beyond = beyond_rows(part)
    w0 = {m: beyond["Jensen/Wirtinger + RCC", "0"][i] for m, i in (("0", 2), ("paper", 4))}
    for m in ("0", "(0.7, 0.8, 0.9)"):
        best, falsified, limit = rows[f"mu = {m}"][:3]
        assert limit == exact and float(best) <= float(falsified) <= float(limit)
        assert best == w0["0" if m == "0" else "paper"]  # the best sound form: Jensen + RCC
    falsified = float(rows["mu = (0.7, 0.8, 0.9)"][1])  # a moving delay does worse:
    assert falsified < float(exact) - 0.005
    found = floquet.destabilize(ex, np.full(3, falsified + 0.0005), ex.mu)
    assert found.found and found.how == "periodic" and found.evidence.converged
