"""``python -m lessonlib reproduce``: stable text whose numbers are the library's."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from lessonlib.exact import spectrum

from lessonlib import examples, lmi
from lessonlib.teach import report


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    figures = tmp_path_factory.mktemp("figures")
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-m", "lessonlib", "reproduce", "--figures",
                           str(figures)], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout, figures


def section(text, name):
    start = text.index(f"== {name}")
    end = text.find("\n== ", start + 1)
    return text[start:end if end > 0 else None]


def test_the_report_is_stable_text(run):
    out, _ = run
    assert report.report() in out  # a second run prints the same (no timings, no noise)


def test_printed_data_are_infeasible_with_the_reason(run):
    part = section(run[0], "paper (as printed)")
    assert part.count("infeasible (no consensus even without delay)") == 8  # 2 rays x 4 forms
    assert "FAILS  feedback_hurwitz" in part and "FAILS  zero_delay_consensus" in part
    assert "NO consensus" in part  # the simulation delays, held constant
    assert "certified\n" not in part.replace("not certified", "")


def test_claims_are_shown_beside_the_computed_numbers(run):
    out = run[0]
    assert "taubar = (0.29, 0.18, 0.18)" in out and "(0.25, 0.16, 0.16)" in out
    ex = examples.repaired()
    part = section(out, ex.name)
    row = next(line for line in part.splitlines() if line.strip().startswith("1, 1, 1"))
    exact = float(spectrum.delay_margin(ex.system))
    bounds = [lmi.max_delay(ex.system, ex.mu, variant=v, structure=s, tol=report.TOL)
              for v, s in report.FORMS]
    assert row.split()[3:] == [f"{exact:.3f}"] + [f"{b:.3f}" for b in bounds]
    alt = section(out, "alternative reading")
    assert alt.count("infeasible (no common Lyapunov matrix for I kron P)") == 4
    abscissa = spectrum.spectral_abscissa(examples.paper_alternative().system,
                                          examples.SIM_DELAYS)
    assert abscissa > 0 and "NO consensus" in alt
    assert f"{abscissa:.4g}"[:5] in alt


def test_figures_are_written_as_png(run):
    _, folder = run
    files = sorted(folder.glob("*.png"))
    assert len(files) == 5
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 5000


def test_unknown_command_is_refused():
    done = subprocess.run([sys.executable, "-m", "lessonlib", "nonsense"], capture_output=True,
                          text=True)
    assert done.returncode == 2 and "invalid choice" in done.stderr


def beyond_rows(part):
    """The rows of a reading's "beyond the paper" table, by (form name, N)."""
    lines = part[part.index("Beyond the paper:"):].splitlines()
    rows = {}
    for line in lines[3:]:
        if not line.startswith("  ") or line.startswith("  ("):
            break
        cells = [c for c in line.strip().split("  ") if c.strip()]
        rows[cells[0].strip(), cells[1].strip()] = [c.strip() for c in cells[2:]]
    return rows


def test_the_hierarchy_rows_are_the_engines_bounds(run):
    ex = examples.repaired()
    part = section(run[0], ex.name)
    exact = float(spectrum.delay_margin(ex.system))
    assert f"the exact limit for constant delays is {exact:.3f}" in part
    rows = beyond_rows(part)
    assert len(rows) == len(report.BEYOND)  # one row per form
    for variant, order in report.BEYOND:
        cells = rows[report.NAMES[variant], "-" if order is None else str(order)]
        assert cells[0] == ("constant" if variant == "legendre" else "time-varying")
        for i, (mu, structure) in enumerate([(0.0, "kron"), (0.0, "full"), (ex.mu, "kron"),
                                             (ex.mu, "full")]):
            cell = cells[1 + i]
            if variant == "legendre" and i >= 2:
                assert cell == "-"  # constant delays only: no time-varying bound
            elif (variant, order, structure) in report.NOT_RUN:
                assert cell == "not run (a)"
            else:
                b = lmi.max_delay(ex.system, mu, None, variant, structure, report.TOL,
                                  order=order)
                assert cell == f"{b:.3f}" and b <= exact
    # the gap closes: Bessel-Legendre order 1 with full matrices is within 1 % of the limit
    assert float(rows["Bessel-Legendre", "1"][2]) >= 0.99 * exact
    assert "(a) not run here" in part


def test_the_hierarchy_table_says_why_a_form_cannot_certify(run):
    alt = section(run[0], "alternative reading")
    rows = beyond_rows(alt)
    for variant, order in report.BEYOND:  # kron, mu = 0: the I kron X structure cannot
        cell = rows[report.NAMES[variant], "-" if order is None else str(order)][1]
        assert cell == ("not run (a)" if (variant, order, "kron") in report.NOT_RUN
                        else "infeasible (b)")
    assert "(b) infeasible: no common Lyapunov matrix for I kron P" in alt
    printed = section(run[0], "paper (as printed)")
    assert "nothing to certify in any form (no consensus even without delay)" in printed
