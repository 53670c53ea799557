"""Number formatting for reports: short, stable, readable in a terminal and a notebook."""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence

import numpy as np

#: In a matrix or a list of eigenvalues, entries below this fraction of the largest entry
#: are rounding noise.
MATRIX_NOISE = 1e-12


def num(x: float, digits: int = 4) -> str:
    """Format a real number with ``digits`` significant digits (``-0`` printed as ``0``).

    Only an exact zero prints as ``0``: ``num(-7.45e-9) == "-7.45e-09"`` (the sign of an
    abscissa or an LMI margin is the answer); :func:`matrix` hides noise at its own scale.
    """
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def cnum(z: complex, digits: int = 4) -> str:
    """Format a complex number, dropping a negligible imaginary part."""
    z = complex(z)
    scale = max(1.0, abs(z))
    if abs(z.imag) <= 1e-10 * scale:
        return num(z.real, digits)
    sign = "+" if z.imag > 0 else "-"
    return f"{num(z.real, digits)}{sign}{num(abs(z.imag), digits)}j"


def cnums(values: Iterable[complex], digits: int = 4) -> str:
    """Format several (possibly complex) numbers, conjugate pairs as ``a ± bj``.

    A part below :data:`MATRIX_NOISE` times the largest modulus prints as ``0`` (rounding:
    a Laplacian's zero eigenvalue comes out as +-2e-16); larger ones keep sign and size.

    Examples
    --------
    >>> cnums([2, 1 + 1j, 1 - 1j, -2.04e-16])
    '2, 1 ± 1j, 0'
    >>> cnums([-7.45e-9, 0.5])
    '0.5, -7.45e-09'
    """
    vals = [complex(v) for v in values]
    finite = [abs(z) for z in vals if np.isfinite(z)]
    noise = MATRIX_NOISE * max(finite, default=0.0)
    vals = [complex(0.0 if abs(z.real) < noise else z.real, 0.0 if abs(z.imag) < noise
                    else z.imag) for z in vals]
    vals.sort(key=lambda z: (-z.real, -z.imag))
    out, used = [], [False] * len(vals)
    for a, za in enumerate(vals):
        if used[a]:
            continue
        used[a] = True
        if abs(za.imag) > 1e-10 * max(1.0, abs(za)):
            for b in range(a + 1, len(vals)):
                if not used[b] and abs(vals[b] - za.conjugate()) <= 1e-9 * max(1.0, abs(za)):
                    used[b] = True
                    out.append(f"{num(za.real, digits)} ± {num(abs(za.imag), digits)}j")
                    break
            else:
                out.append(cnum(za, digits))
        else:
            out.append(num(za.real, digits))
    return ", ".join(out)


def agents(indices: Iterable[int]) -> str:
    """Format 0-based agent indices as the paper's 1-based labels."""
    labels = [str(int(i) + 1) for i in indices]
    return ", ".join(labels) if labels else "none"


def text_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Render rows as a plain-text table with aligned columns."""
    cells = [list(header)] + [list(r) for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
             for row in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def html_table(header: Sequence[str], rows: Sequence[Sequence[str]], caption: str = "") -> str:
    """Render rows as a small HTML table (left-aligned, for notebooks)."""
    head = "".join(f"<th style='text-align:left'>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td style='text-align:left'>{html.escape(c)}</td>" for c in r) + "</tr>"
        for r in rows
    )
    cap = f"<caption style='text-align:left'>{html.escape(caption)}</caption>" if caption else ""
    return f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def matrix(M: np.ndarray, digits: int = 3) -> str:
    """Format a real matrix as aligned rows; entries below :data:`MATRIX_NOISE` of the max: 0."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    finite = np.abs(M[np.isfinite(M)])
    noise = MATRIX_NOISE * float(finite.max()) if finite.size else 0.0
    cells = [[num(0.0 if abs(v) < noise else v, digits) for v in row] for row in M]
    width = max((len(c) for row in cells for c in row), default=1)
    return "\n".join("[ " + "  ".join(c.rjust(width) for c in row) + " ]" for row in cells)


def matrices_html(named: Sequence[tuple[str, np.ndarray]], digits: int = 3) -> str:
    """Render named matrices side by side as HTML ``<pre>`` blocks (for the demos)."""
    blocks = "".join(
        f"<div style='margin-right:1.5em'><div>{html.escape(name)}</div>"
        f"<pre style='margin:0;font-size:85%'>{html.escape(matrix(M, digits))}</pre></div>"
        for name, M in named
    )
    return f"<div style='display:flex;flex-wrap:wrap;align-items:flex-start'>{blocks}</div>"
